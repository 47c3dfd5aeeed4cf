/*
 * Minimal bare-metal image of the planner core (lib/): phase entry and scan cycle as a drive
 * controller would run them, with no OS, no heap and no stdio.
 *
 * Phase entry: the default bridge machine (the paper's example), the shortest safe tc within the
 * limits, the trajectory solve and the limit check. Scan cycle: crane_machine_eval every 10 ms
 * until tc, for both machines. The results go to a volatile block a debugger (or the application's
 * fieldbus) reads; the image itself has no output.
 */
#include <stdint.h>

#include "craneopt/defaults.h"
#include "craneopt/planner.h"

#define TICK_S CRANE_R(0.01)

typedef struct {
    crane_status_t status;   /* first failure, or CRANE_OK */
    uint32_t ticks;          /* scan cycles evaluated */
    crane_real_t tc;         /* shortest safe transfer time found [s] */
    crane_real_t cost;       /* the paper's J of the planned path */
    crane_real_t x_end;      /* payload x at tc (the transfer's xk) */
    crane_real_t fd_peak;    /* largest |F_d| of the bridge over the scan cycles [N] */
    crane_real_t ma_peak;    /* largest |M_A| of the harbour crane [N m] */
} crane_demo_result_t;

volatile crane_demo_result_t crane_demo_result;

static crane_real_t abs_r(crane_real_t v)
{
    return (v < CRANE_R(0.0)) ? -v : v;
}

static crane_status_t run_machine(crane_machine_kind_t kind, crane_real_t *peak)
{
    crane_machine_t machine;
    crane_limits_t limits;
    crane_trajectory_request_t request;
    crane_trajectory_t trajectory;
    crane_tc_result_t best;
    crane_limit_t binding = CRANE_LIMIT_SUSPENSION_SPEED;
    crane_diag_t diag = {0};
    crane_status_t st = crane_default_machine(kind, &machine, &limits, &request);
    if (st == CRANE_OK) {
        st = crane_plan_shortest_tc(&machine, &request, &limits, CRANE_R(5.0), CRANE_R(60.0), CRANE_R(0.01), 400, &best, &diag);
    }
    if (st == CRANE_OK) {
        request.tc = best.tc;
        st = crane_trajectory_solve(&request, &trajectory, &diag);
    }
    if (st == CRANE_OK) {
        st = crane_plan_check(&machine, &trajectory, &limits, 2000, &binding, &diag);
    }
    if ((st == CRANE_OK) && (kind == CRANE_MACHINE_BRIDGE)) {
        crane_real_t cost = CRANE_R(0.0);
        st = crane_trajectory_cost(&trajectory, &cost);
        crane_demo_result.tc = best.tc;
        crane_demo_result.cost = cost;
    }
    *peak = CRANE_R(0.0);
    crane_setpoint_t sp;
    for (uint32_t k = 0U; (st == CRANE_OK) && (((crane_real_t)k * TICK_S) <= request.tc); k++) {
        st = crane_machine_eval(&machine, &trajectory, (crane_real_t)k * TICK_S, CRANE_SIDE_RIGHT, &sp, &diag);
        if (st == CRANE_OK) {
            const crane_real_t v = (kind == CRANE_MACHINE_BRIDGE) ? sp.bridge.Fd : sp.harbour.M_A;
            *peak = (abs_r(v) > *peak) ? abs_r(v) : *peak;
            crane_demo_result.ticks = crane_demo_result.ticks + 1U;
            crane_demo_result.x_end = sp.payload.x[0];
        }
    }
    return st;
}

int main(void)
{
    crane_real_t fd_peak = CRANE_R(0.0);
    crane_real_t ma_peak = CRANE_R(0.0);
    crane_status_t st = run_machine(CRANE_MACHINE_BRIDGE, &fd_peak);
    if (st == CRANE_OK) {
        st = run_machine(CRANE_MACHINE_HARBOUR, &ma_peak);
    }
    crane_demo_result.fd_peak = fd_peak;
    crane_demo_result.ma_peak = ma_peak;
    crane_demo_result.status = st;
    for (;;) {
        /* a real controller runs its scan cycle here */
    }
}
