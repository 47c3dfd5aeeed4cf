/*
 * Instruction-count harness (deploy/baremetal/icount.py): one trajectory solve (phase entry) and one
 * scan-cycle tick (crane_machine_eval) of each default machine, between calls of icount_mark, so a
 * single-stepped qemu trace can attribute every executed instruction to one of them.
 *
 * Linked for qemu's Linux user mode, not for a board: qemu loads the segments (and zeroes .bss), so
 * the only OS contact is the final exit system call. The library code is the bare-metal build's
 * (same compiler, flags and newlib-nano libm/libgcc), so the counts are the target's instruction
 * path lengths.
 */
#include <stdint.h>

#include "craneopt/defaults.h"
#include "craneopt/planner.h"

void _start(void);
void icount_mark(int32_t id);

volatile crane_real_t icount_sink;

/* A call the trace can see: the counts are the instructions between two of them. */
__attribute__((noinline)) void icount_mark(int32_t id)
{
    __asm__ volatile("" : : "r"(id) : "memory");
}

static void sys_exit(int32_t code)
{
    register int32_t r0 __asm__("r0") = code;
    register int32_t r7 __asm__("r7") = 1; /* Linux EABI exit */
    __asm__ volatile("svc 0" : : "r"(r0), "r"(r7) : "memory");
}

static crane_status_t one_machine(crane_machine_kind_t kind, int32_t mark)
{
    crane_machine_t machine;
    crane_limits_t limits;
    crane_trajectory_request_t request;
    crane_trajectory_t trajectory;
    crane_setpoint_t sp;
    crane_status_t st = crane_default_machine(kind, &machine, &limits, &request);
    icount_mark(mark);
    if (st == CRANE_OK) {
        st = crane_trajectory_solve(&request, &trajectory, NULL);
    }
    icount_mark(mark + 1);
    if (st == CRANE_OK) {
        /* a tick inside the transfer, off the joints: every branch of the evaluation runs */
        st = crane_machine_eval(&machine, &trajectory, CRANE_R(0.37) * request.tc, CRANE_SIDE_RIGHT, &sp, NULL);
    }
    icount_mark(mark + 2);
    if (st == CRANE_OK) {
        icount_sink = (kind == CRANE_MACHINE_BRIDGE) ? sp.bridge.Fd : sp.harbour.M_A;
    }
    return st;
}

void _start(void)
{
    crane_status_t st = one_machine(CRANE_MACHINE_BRIDGE, 10);
    if (st == CRANE_OK) {
        st = one_machine(CRANE_MACHINE_HARBOUR, 20);
    }
    sys_exit((st == CRANE_OK) ? 0 : 1);
    for (;;) {
        /* not reached */
    }
}
