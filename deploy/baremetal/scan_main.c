/*
 * Bare-metal image of the scan program (crane_runtime_scan): the runtime's sequencer, supervision,
 * planning and control laws as a drive controller would run them, with no OS, no heap and no
 * stdio. One automatic cycle of each machine (bridge with its tracking feedback, harbour with its
 * joint servo) against the perfect plant of deploy/scan_cost/perfect_plant.c; the CAN mapping and
 * the configuration parser stay on the host side (an MCU port brings its own CAN driver).
 *
 * The program configuration is lib's default crane (crane_default_machine, generated from
 * config/crane.ini) with the runtime values below: a demonstration set, the shipped ones are
 * config/runtime.ini's. The results go to a volatile block a debugger reads.
 */
#include <stdint.h>
#include <string.h>

#include "craneopt/defaults.h"
#include "craneruntime/program.h"
#include "perfect_plant.h"

typedef struct {
    int32_t status;       /* first failure (a crane_rt_status_t), or 0 */
    uint32_t scans;       /* scan cycles run, both machines */
    uint32_t cycles;      /* automatic cycles completed */
    uint32_t phase;       /* last phase */
} crane_scan_demo_result_t;

volatile crane_scan_demo_result_t crane_scan_demo_result;

static crane_program_t g_prog;
static crane_program_config_t g_cfg;

static crane_rt_status_t demo_config(crane_machine_kind_t kind, crane_program_config_t *c)
{
    crane_trajectory_request_t ex;
    crane_rt_status_t st = CRANE_RT_OK;
    (void)memset(c, 0, sizeof(*c));
    if (crane_default_machine(kind, &c->transfer_machine, &c->limits, &ex) != CRANE_OK) {
        st = CRANE_RT_E_CONFIG;
    } else {
        c->kind = kind;
        c->return_machine = c->transfer_machine;
        c->return_machine.bridge.m = 5000.0;
        c->return_machine.harbour.m = 10000.0;
        c->period = 0.01;
        c->g = ex.g;
        c->hopper_x = ex.x0 + ex.xk;
        c->hopper_z = ex.z0 + ex.zk;
        c->transfer_tc = 20.0;
        c->return_tc = 20.0;
        c->start_tolerance = 0.5;
        c->rest_speed = 0.05;
        c->dwell_cycles = 300U;
        c->handback_cycles = 50U;
        c->feedback_timeout_cycles = 3U;
        c->status_timeout_cycles = 3U;
        c->heartbeat_timeout_cycles = 30U;
        c->ramp_cycles = 50U;
        c->brake_delay_cycles = 20U;
        c->reset_timeout_cycles = 50U;
        c->force_rate = 2.0e6;
        c->torque_rate = 5.0e7;
        c->hoist_accel = 5.0;
        c->hold[CRANE_AXIS_SLEW] = CRANE_HOLD_BRAKE;
        c->hold[CRANE_AXIS_LUFF] = CRANE_HOLD_BRAKE;
        c->hold[CRANE_AXIS_HOIST] = CRANE_HOLD_BRAKE;
        c->servo_bandwidth = 6.0;
        c->feedback.enabled = (kind == CRANE_MACHINE_BRIDGE);
        c->feedback.q_position = 3.0e4;
        c->feedback.q_velocity = 3.0e3;
        c->feedback.q_angle = 3.0e6;
        c->feedback.q_rate = 3.0e5;
        c->feedback.r_force = 1.0e-5;
        c->feedback.angle_noise = 0.03;
        c->feedback.force_noise = 5000.0;
        c->feedback.hold_cycles = 800U;
    }
    return st;
}

static crane_rt_status_t run_machine(crane_machine_kind_t kind)
{
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    bool done = false;
    crane_rt_status_t st = demo_config(kind, &g_cfg);
    if (st == CRANE_RT_OK) {
        st = crane_program_init(&g_prog, &g_cfg, &diag);
    }
    (void)memset(&in, 0, sizeof(in));
    if ((st == CRANE_RT_OK) && (crane_plant_rest_pose(&g_cfg, &in) != CRANE_OK)) {
        st = CRANE_RT_E_PLAN;
    }
    for (uint32_t k = 0U; (st == CRANE_RT_OK) && !done && (k < 20000U); k++) {
        crane_plant_inputs(&g_prog, &in);
        st = crane_program_step(&g_prog, &in, &out);
        crane_scan_demo_result.scans = crane_scan_demo_result.scans + 1U;
        if ((st == CRANE_RT_OK) && (out.event.rejected || (g_prog.cause != CRANE_CAUSE_NONE))) {
            st = CRANE_RT_E_STATE;
        }
        done = out.event.phase_changed && (out.event.to == CRANE_PHASE_WAIT_HANDOVER);
    }
    if ((st == CRANE_RT_OK) && done) {
        crane_scan_demo_result.cycles = crane_scan_demo_result.cycles + 1U;
    }
    crane_scan_demo_result.phase = (uint32_t)g_prog.phase;
    return st;
}

int main(void)
{
    crane_rt_status_t st = run_machine(CRANE_MACHINE_BRIDGE);
    if (st == CRANE_RT_OK) {
        st = run_machine(CRANE_MACHINE_HARBOUR);
    }
    crane_scan_demo_result.status = st;
    for (;;) {
        /* a real controller runs its scan cycle here, from the CAN driver's interrupt */
    }
}
