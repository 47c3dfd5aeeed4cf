/*
 * cmocka tests of the runtime's program (state machine, safety reactions, setpoints) driven through
 * the CAN mapping over the can/ memory double: every transition and every fault reaction, each with
 * its cycle count asserted (the bounds of docs/RUNTIME.md).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "cranecan/can_port_mem.h"
#include "craneopt/defaults.h"
#include "craneruntime/canmap.h"
#include "craneruntime/program.h"
#include "craneruntime/servo.h"

#define N_FB 3U
#define N_HB 50U
#define N_ST 15U
#define R 50U
#define B 20U

typedef struct {
    crane_program_config_t cfg;
    crane_program_t prog;
    crane_can_port_t port;
    crane_canmap_t map;
    crane_tx_t peer;          /* the drives' side */
    crane_rx_t peer_rx;
    crane_program_outputs_t out;
    crane_program_outputs_t prev_out; /* outputs of the cycle before */
    bool allow_tx_error;
    crane_program_inputs_t in;
    uint64_t cycle;
    /* peer behaviour */
    bool drop[CRANE_AXIS_COUNT];
    bool corrupt[CRANE_AXIS_COUNT];
    bool no_heartbeat;
    bool no_status;
    bool fault_status;
    bool emcy;
    double pos[CRANE_AXIS_COUNT];
    double vel[CRANE_AXIS_COUNT];
    /* the load cell (RopeLoad): off unless a test sets load_cell */
    bool load_cell;
    bool load_stuck;           /* the last reading repeated */
    double load_mass;          /* true payload mass [kg] */
    double load_noise;         /* rms [N] */
    double load_last;
    uint32_t rng;
    /* what the runtime sent this cycle */
    uint32_t syncs;
    uint8_t sync_counter;
    double force_sent;
    double slew_sent;
    double luff_sent;
    crane_hoist_setpoint_t hoist_sent;
    crane_command_t cmd_sent;
} env_t;

static env_t E;

static void config_defaults(crane_program_config_t *c, crane_machine_kind_t kind)
{
    crane_trajectory_request_t ex;
    (void)memset(c, 0, sizeof(*c));
    assert_int_equal(crane_default_machine(kind, &c->transfer_machine, &c->limits, &ex), CRANE_OK);
    c->kind = kind;
    c->return_machine = c->transfer_machine;
    c->return_machine.bridge.m = 5000.0;
    c->return_machine.harbour.m = 10000.0;
    c->period = 0.01;
    c->g = ex.g;
    c->hopper_x = ex.x0 + ex.xk;
    c->hopper_z = ex.z0 + ex.zk;
    c->end_x[0] = 0.0;
    c->end_z[0] = 0.0;
    c->end_x[1] = 0.0;
    c->end_z[1] = -2.0;
    c->end_x[2] = 0.0;
    c->end_z[2] = -4.0;
    c->transfer_tc = 20.0;
    c->return_tc = 20.0;
    c->start_tolerance = 0.5;
    c->rest_speed = 0.05;
    c->dwell_cycles = 300U;
    c->handback_cycles = 50U;
    c->feedback_timeout_cycles = N_FB;
    c->status_timeout_cycles = N_ST;
    c->heartbeat_timeout_cycles = N_HB;
    c->ramp_cycles = R;
    c->brake_delay_cycles = B;
    c->reset_timeout_cycles = 50U;
    c->force_rate = 2.0e6;
    c->torque_rate = 5.0e7;
    c->hoist_accel = 5.0;
    c->hold[CRANE_AXIS_TROLLEY] = CRANE_HOLD_ZERO;
    c->hold[CRANE_AXIS_SLEW] = CRANE_HOLD_BRAKE;
    c->hold[CRANE_AXIS_LUFF] = CRANE_HOLD_BRAKE;
    c->hold[CRANE_AXIS_HOIST] = CRANE_HOLD_BRAKE;
    c->servo_bandwidth = 6.0; /* the harbour joint servo (and the bridge's classic references) */
}

static void env_init(const crane_program_config_t *c)
{
    crane_can_filter_t f[8];
    uint32_t n = 0U;
    crane_diag_t d;
    (void)memset(&E, 0, sizeof(E));
    E.cfg = *c;
    assert_int_equal(crane_program_init(&E.prog, &E.cfg, &d), CRANE_RT_OK);
    assert_int_equal(crane_canmap_filters(crane_rt_machine_of(c->kind), f, 8U, &n), CRANE_RT_OK);
    assert_int_equal(crane_can_port_open_memory(&E.port, f, n), CRANE_CAN_OK);
    assert_int_equal(crane_canmap_init(&E.map, &E.port, crane_rt_machine_of(c->kind), 10U), CRANE_RT_OK);
    assert_int_equal(crane_tx_init(&E.peer), CRANE_CAN_OK);
    assert_int_equal(crane_rx_init(&E.peer_rx, NULL), CRANE_CAN_OK);
    if (c->kind == CRANE_MACHINE_BRIDGE) {
        E.pos[CRANE_AXIS_TROLLEY] = 0.0;
        E.pos[CRANE_AXIS_HOIST] = c->transfer_machine.bridge.zt; /* payload at (0, 0) */
    }
}

static void inject(crane_can_frame_t *f, bool corrupt)
{
    if (corrupt) {
        f->data[7] ^= 0x01U; /* after E2E: the CRC check fails */
    }
    assert_int_equal(crane_can_port_mem_inject(&E.port, f, 0U), CRANE_CAN_OK);
}

/* The drives' answer to the last SYNC. */
static void peer_answer(void)
{
    static const crane_msg_t FB[4] = {CRANE_MSG_TROLLEY_FEEDBACK, CRANE_MSG_SLEW_FEEDBACK, CRANE_MSG_LUFF_FEEDBACK,
                                      CRANE_MSG_HOIST_FEEDBACK};
    static const crane_msg_t ST[4] = {CRANE_MSG_TROLLEY_STATUS, CRANE_MSG_SLEW_STATUS, CRANE_MSG_LUFF_STATUS,
                                      CRANE_MSG_HOIST_STATUS};
    static const crane_msg_t HB[5] = {CRANE_MSG_HEARTBEAT_TROLLEY, CRANE_MSG_HEARTBEAT_SLEW, CRANE_MSG_HEARTBEAT_LUFF,
                                      CRANE_MSG_HEARTBEAT_HOIST, CRANE_MSG_HEARTBEAT_ROPE_SENS};
    crane_can_frame_t f;
    uint32_t a;
    if (E.load_cell) {
        /* first, as the rope sensor sends it; noise: a sum of 12 uniforms, unit variance */
        crane_rope_load_t rl = {true, E.load_last};
        if (!E.load_stuck) {
            double z = -6.0;
            for (a = 0U; a < 12U; a++) {
                E.rng = (E.rng * 1664525U) + 1013904223U;
                z += (double)(E.rng >> 8) / 16777216.0;
            }
            rl.force_n = (E.load_mass * E.cfg.g) + (E.load_noise * z);
            E.load_last = rl.force_n;
        }
        assert_int_equal(crane_encode_rope_load(&E.peer, &rl, &f), CRANE_CAN_OK);
        inject(&f, false);
    }
    for (a = 0U; a < 4U; a++) {
        if (crane_program_axis_required(E.cfg.kind, (crane_axis_t)a)) {
            crane_axis_feedback_t fb = {E.pos[a], E.vel[a]};
            crane_drive_status_t ds = {(uint16_t)(E.fault_status ? 0x0208U : 0x0237U), 10, 0U};
            if (!E.drop[a]) {
                assert_int_equal(crane_encode_axis_feedback(&E.peer, FB[a], &fb, &f), CRANE_CAN_OK);
                inject(&f, E.corrupt[a]);
            }
            if (!E.no_status) {
                assert_int_equal(crane_encode_drive_status(&E.peer, ST[a], &ds, &f), CRANE_CAN_OK);
                inject(&f, false);
            }
        }
    }
    if (!E.drop[CRANE_AXIS_ROPESENS]) {
        crane_rope_angle_t ra = {true, 0.0, 0.0};
        assert_int_equal(crane_encode_rope_angle(&E.peer, &ra, &f), CRANE_CAN_OK);
        inject(&f, E.corrupt[CRANE_AXIS_ROPESENS]);
    }
    if (!E.no_heartbeat && ((E.cycle % 10U) == 0U)) {
        for (a = 0U; a < 5U; a++) {
            if (crane_program_axis_required(E.cfg.kind, (crane_axis_t)a)) {
                assert_int_equal(crane_encode_heartbeat(HB[a], 5U, &f), CRANE_CAN_OK);
                inject(&f, false);
            }
        }
    }
    if (E.emcy) {
        crane_emcy_t em = {0x5000U, 1U, 7U, 0U};
        assert_int_equal(crane_encode_emcy(CRANE_MSG_EMCY_HOIST, &em, &f), CRANE_CAN_OK);
        inject(&f, false);
        E.emcy = false;
    }
}

/* What the runtime sent: decoded with the peer's own codec state. */
static void take_sent(void)
{
    crane_can_frame_t f;
    E.syncs = 0U;
    while (crane_can_port_mem_take_tx(&E.port, &f) == CRANE_CAN_OK) {
        crane_decoded_t d;
        assert_int_equal(crane_decode_any(&E.peer_rx, &f, &d), CRANE_CAN_OK);
        switch (d.msg) {
        case CRANE_MSG_SYNC:
            E.syncs++;
            E.sync_counter = d.sync_counter;
            break;
        case CRANE_MSG_COMMAND:
            E.cmd_sent = d.command;
            break;
        case CRANE_MSG_TROLLEY_SETPOINT:
            E.force_sent = d.trolley_setpoint.force_n;
            break;
        case CRANE_MSG_SLEW_SETPOINT:
            E.slew_sent = d.torque_setpoint.torque_nm;
            break;
        case CRANE_MSG_LUFF_SETPOINT:
            E.luff_sent = d.torque_setpoint.torque_nm;
            break;
        case CRANE_MSG_HOIST_SETPOINT:
            E.hoist_sent = d.hoist_setpoint;
            break;
        default:
            break;
        }
    }
}

/* One scan cycle: inputs (the answer to the previous SYNC), program, outputs. */
static void step_cmd(crane_cmd_kind_t kind, double x0, double z0, uint32_t idx)
{
    if (E.cycle > 0U) {
        peer_answer();
    }
    assert_int_equal(crane_canmap_drain(&E.map), CRANE_RT_OK);
    assert_int_equal(crane_canmap_take_inputs(&E.map, &E.in), CRANE_RT_OK);
    E.in.cmd.kind = kind;
    E.in.cmd.x0 = x0;
    E.in.cmd.z0 = z0;
    E.in.cmd.end_point = idx;
    E.prev_out = E.out;
    assert_int_equal(crane_program_step(&E.prog, &E.in, &E.out), CRANE_RT_OK);
    if (E.allow_tx_error) {
        (void)crane_canmap_write(&E.map, &E.out); /* bus off: the port refuses every frame */
        take_sent();
    } else {
        assert_int_equal(crane_canmap_write(&E.map, &E.out), CRANE_RT_OK);
        take_sent();
        assert_int_equal(E.syncs, 1U); /* a SYNC every cycle */
        assert_int_equal(E.cmd_sent.tick, (uint16_t)(E.cycle & 0xFFFFU));
    }
    assert_true(isfinite(E.out.effort[CRANE_AXIS_TROLLEY]) && isfinite(E.out.hoist_length) && isfinite(E.out.hoist_speed));
    E.cycle++;
    if (E.cfg.kind == CRANE_MACHINE_BRIDGE) {
        /* the peer's trolley follows the reference (payload path at rest at both ends) */
        E.pos[CRANE_AXIS_TROLLEY] = E.out.ref_x + (E.out.hoist_length * sin(E.out.ref_psi));
        if (E.out.hoist_mode == 1U) {
            E.pos[CRANE_AXIS_HOIST] = E.out.hoist_length;
        }
    }
}

static void step(void)
{
    step_cmd(CRANE_CMD_NONE, 0.0, 0.0, 0U);
}

/* Runs until the phase changes (at most max cycles); returns the cycles taken (1 = the next step). */
static uint32_t run_until_change(uint32_t max)
{
    uint32_t n = 0U;
    const crane_phase_t ph = E.prog.phase;
    while ((E.prog.phase == ph) && (n < max)) {
        step();
        n++;
    }
    return n;
}

static void settle(void)
{
    uint32_t i;
    for (i = 0U; i < 12U; i++) {
        step();
    }
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
}

static void start_transfer(void)
{
    settle();
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_true(E.out.event.phase_changed);
    assert_int_equal(E.cmd_sent.mode, CRANE_MODE_AUTOMATIC);
    assert_true(E.cmd_sent.enable);
}

/* ---- transitions --------------------------------------------------------------------------- */

static void test_full_cycle_bridge(void **state)
{
    crane_program_config_t c;
    uint32_t n;
    uint32_t k;
    double fpeak = 0.0;
    (void)state;
    config_defaults(&c, CRANE_MACHINE_BRIDGE);
    env_init(&c);
    settle();
    assert_int_equal(E.cmd_sent.mode, CRANE_MODE_MANUAL);
    assert_false(E.cmd_sent.enable);
    assert_int_equal(E.hoist_sent.mode, CRANE_HOIST_HOLD);
    /* WAIT_HANDOVER -> TRANSFER_TO_HOPPER in the cycle of the start command (0 cycles) */
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_int_equal(E.hoist_sent.mode, CRANE_HOIST_LENGTH);
    assert_true(fabs(E.force_sent - 5133.4) < 1.0); /* F_d(0+) of the paper's example */
    assert_true(fabs(E.hoist_sent.length_m - 17.0) < 1e-4);
    /* TRANSFER lasts exactly tc / period = 2000 cycles */
    for (k = 1U; k < 2000U; k++) {
        step();
        assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
        fpeak = fmax(fpeak, fabs(E.force_sent));
        assert_true(fabs(E.force_sent - E.out.effort[CRANE_AXIS_TROLLEY]) <= 0.05 + 1e-9); /* 0.1 N wire step */
        assert_true(fabs(E.hoist_sent.speed_mps) <= c.limits.max[CRANE_LIMIT_HOIST_SPEED]);
    }
    assert_true(fpeak < c.limits.max[CRANE_LIMIT_DRIVE_FORCE]);
    step();
    assert_int_equal(E.prog.phase, CRANE_PHASE_DISCHARGE);
    assert_true(fabs(E.out.ref_x - 9.0) < 1e-9);
    assert_true(fabs(E.out.ref_z - 8.0) < 1e-9);
    assert_true(fabs(E.hoist_sent.length_m - 9.0) < 1e-4);
    /* DISCHARGE: the dwell, 300 cycles */
    n = run_until_change(1000U);
    assert_int_equal(n, 300U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_RETURN_TO_VESSEL);
    assert_int_equal(E.prog.end_point, 1U);
    n = run_until_change(3000U);
    assert_int_equal(n, 2000U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_HANDBACK);
    assert_true(fabs(E.pos[CRANE_AXIS_HOIST] - 19.0) < 1e-4); /* end point 1: z = -2, rope 17 + 2 */
    assert_int_equal(E.cmd_sent.mode, CRANE_MODE_MANUAL);
    n = run_until_change(1000U);
    /* HANDBACK lasts handback_cycles, at least the brake-in (brake delay + ramp) */
    assert_int_equal(n, (50U > (R + B)) ? 50U : (R + B));
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    assert_int_equal(E.map.counters.e2e_errors, 0U);
}

/* tc = auto (and lift = overlap): the sequencer plans over several scans (plan.h, the planning state).
 * The start waits in WAIT_HANDOVER with outputs.planning set and the drives held, then the transfer
 * starts with the plan; the return is planned after the dwell while DISCHARGE holds; the plan's
 * tc is the one-shot search's (crane_rt_plan_phase). A stop while planning ends the search. */
static void planned_cycle(crane_lift_t lift)
{
    crane_program_config_t c;
    uint32_t n = 0U;
    config_defaults(&c, CRANE_MACHINE_BRIDGE);
    c.transfer_tc = CRANE_RT_TC_AUTO;
    c.return_tc = CRANE_RT_TC_AUTO;
    c.utilisation_margin = 0.95;
    c.lift = lift;
    env_init(&c);
    settle();
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_false(E.out.event.rejected);
    assert_true(E.out.event.planning); /* the event channel says the planning began */
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    assert_true(E.out.planning);
    while ((E.prog.phase == CRANE_PHASE_WAIT_HANDOVER) && (n < 10000U)) {
        assert_true(E.out.planning);
        assert_int_equal(E.cmd_sent.mode, CRANE_MODE_MANUAL);
        assert_true(E.force_sent == 0.0);
        step();
        n++;
    }
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_false(E.out.planning);
    assert_true(E.out.event.phase_changed);
    print_message("lift %d: transfer planned in %u scans, tc %.2f s\n", (int)lift, (unsigned)(n + 1U),
                  E.prog.plan.traj.request.tc);
    assert_true(n >= 1U);
    assert_int_equal(E.prog.end_point, 1U);
    assert_true(run_until_change(60000U) < 60000U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_DISCHARGE);
    n = 0U;
    while ((E.prog.phase == CRANE_PHASE_DISCHARGE) && (n < 10000U)) {
        step();
        n++;
        /* the dwell, then the return's planning: DISCHARGE's hold goes on, planning set */
        assert_true((E.prog.phase != CRANE_PHASE_DISCHARGE) || (E.out.planning == (n >= c.dwell_cycles)));
    }
    assert_true(n > (c.dwell_cycles + 1U));
    assert_int_equal(E.prog.phase, CRANE_PHASE_RETURN_TO_VESSEL);
    assert_string_equal(E.out.event.text, "return planned");
    assert_int_equal(E.prog.plan.traj.request.direction, CRANE_DIRECTION_TO_VESSEL); /* the return's own plan */
    assert_false(E.out.planning);
    assert_true(run_until_change(60000U) < 60000U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_HANDBACK);
    /* a stop while planning: SAFE_STOP, the search ends */
    assert_true(run_until_change(1000U) < 1000U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    settle();
    step_cmd(CRANE_CMD_START, E.out.meas_x, E.out.meas_z, 0U);
    assert_true(E.out.planning);
    step_cmd(CRANE_CMD_STOP, 0.0, 0.0, 0U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    assert_false(E.out.planning);
}

static void test_planned_cycle_auto(void **state)
{
    (void)state;
    planned_cycle(CRANE_LIFT_PAPER);
}

static void test_planned_cycle_overlap(void **state)
{
    (void)state;
    planned_cycle(CRANE_LIFT_OVERLAP);
}

static void test_sync_counter_wraps(void **state)
{
    crane_program_config_t c;
    uint32_t k;
    (void)state;
    config_defaults(&c, CRANE_MACHINE_BRIDGE);
    env_init(&c);
    for (k = 0U; k < 245U; k++) {
        step();
        assert_int_equal(E.sync_counter, (uint8_t)((k % 240U) + 1U));
    }
}

static void test_start_rejections(void **state)
{
    crane_program_config_t c;
    (void)state;
    config_defaults(&c, CRANE_MACHINE_BRIDGE);
    env_init(&c);
    settle();
    step_cmd(CRANE_CMD_START, 2.0, 0.0, 0U); /* declared start 2 m off the measured one */
    assert_true(E.out.event.rejected);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 3U); /* no such end point */
    assert_true(E.out.event.rejected);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    step_cmd(CRANE_CMD_RESET, 0.0, 0.0, 0U);
    assert_true(E.out.event.rejected);
    /* feedback missing in WAIT_HANDOVER: no SAFE_STOP (the operator drives), but no start either */
    E.drop[CRANE_AXIS_HOIST] = true;
    step();
    step();
    step();
    step();
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 0U);
    assert_true(E.out.event.rejected);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
}

/* A planned value beyond a drive limit is a planning error at phase entry, never a clamp. */
static void test_plan_error_at_entry(void **state)
{
    crane_program_config_t c;
    (void)state;
    config_defaults(&c, CRANE_MACHINE_BRIDGE);
    c.limits.max[CRANE_LIMIT_DRIVE_FORCE] = 4000.0; /* F_d(0+) = 5133 N */
    c.force_rate = 1.0e7;
    env_init(&c);
    settle();
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 0U);
    assert_true(E.out.event.rejected);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    assert_true(E.force_sent == 0.0);
    /* the refusal names the field, its value and the limit (issue 17) */
    assert_non_null(E.out.event.why.field);
    assert_string_equal(E.out.event.why.field, "drive_force");
    assert_true(E.out.event.why.max == 4000.0);
    assert_true(E.out.event.why.value > E.out.event.why.max);
}

/* A value that only the tick grid catches (the rate on the wire between two ticks): named with the
 * sent rate and the configured one, the axis in the detail. */
static void test_plan_error_names_rate(void **state)
{
    crane_program_config_t c;
    (void)state;
    config_defaults(&c, CRANE_MACHINE_BRIDGE);
    c.force_rate = 3.0e5; /* F_d(0+) = 5133 N in one 10 ms tick: 5.1e5 N/s */
    c.ramp_cycles = 100U;
    env_init(&c);
    settle();
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 0U);
    assert_true(E.out.event.rejected);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    assert_int_equal(E.out.event.detail, (int32_t)CRANE_AXIS_TROLLEY);
    assert_non_null(E.out.event.why.field);
    assert_string_equal(E.out.event.why.field, "plan: trolley force rate [N/s]");
    assert_true(E.out.event.why.max == c.force_rate);
    assert_true(fabs(E.out.event.why.value) > c.force_rate);
}

/* ---- fault reactions ------------------------------------------------------------------------ */

/* SAFE_STOP entered exactly `bound` cycles after the trigger's first cycle, then the ramp. */
static void expect_stop_after(uint32_t bound, crane_cause_t cause)
{
    uint32_t n = 0U;
    while ((E.prog.phase != CRANE_PHASE_SAFE_STOP) && (E.prog.phase != CRANE_PHASE_FAULT) && (n < 1000U)) {
        step();
        n++;
    }
    assert_int_equal(n, bound);
    assert_int_equal(E.prog.cause, cause);
}

/* The ramp to the holding action: force monotonic to 0 in R cycles, hoist HOLD at R, disabled at R + B. */
static void expect_ramp_bridge(double f0)
{
    uint32_t k;
    double prev = f0;
    /* the trigger cycle already sent ramp step 0 */
    assert_true(fabs(E.out.effort[CRANE_AXIS_TROLLEY]) <= fabs(prev));
    prev = E.out.effort[CRANE_AXIS_TROLLEY];
    for (k = 1U; k < (R + B + 1U); k++) {
        step();
        assert_true(fabs(E.out.effort[CRANE_AXIS_TROLLEY]) <= fabs(prev) + 1e-9);
        assert_true(fabs(E.out.effort[CRANE_AXIS_TROLLEY] - prev) <= (2.0e6 * 0.01) + 1e-6); /* within the rate limit */
        prev = E.out.effort[CRANE_AXIS_TROLLEY];
        if (k == (R - 1U)) {
            assert_true(E.out.effort[CRANE_AXIS_TROLLEY] == 0.0);
        }
        if (k == R) {
            assert_int_equal(E.hoist_sent.mode, CRANE_HOIST_HOLD);
            assert_false(E.cmd_sent.brake_release);
        }
        if (k < (R + B)) {
            assert_true(E.cmd_sent.enable);
        }
    }
    assert_false(E.cmd_sent.enable); /* holding reached after R + B cycles */
    assert_true(E.force_sent == 0.0);
}

static void into_transfer(uint32_t ticks)
{
    crane_program_config_t c;
    uint32_t k;
    config_defaults(&c, CRANE_MACHINE_BRIDGE);
    env_init(&c);
    start_transfer();
    for (k = 0U; k < ticks; k++) {
        step();
    }
}

static void test_feedback_missing(void **state)
{
    (void)state;
    into_transfer(500U);
    const double f0 = E.out.effort[CRANE_AXIS_TROLLEY];
    E.drop[CRANE_AXIS_TROLLEY] = true; /* the next cycle is the first without it */
    expect_stop_after(N_FB, CRANE_CAUSE_FEEDBACK_MISSING);
    assert_true(E.map.counters.missing >= N_FB);
    expect_ramp_bridge(f0);
}

static void test_e2e_failure_counts_as_missing(void **state)
{
    (void)state;
    into_transfer(300U);
    const double f0 = E.out.effort[CRANE_AXIS_TROLLEY];
    E.corrupt[CRANE_AXIS_HOIST] = true;
    expect_stop_after(N_FB, CRANE_CAUSE_FEEDBACK_MISSING);
    assert_int_equal(E.map.counters.e2e_errors, N_FB);
    expect_ramp_bridge(f0);
}

/* One corrupted frame: counted, no reaction. Two in a row: the next good frame's counter jump (3) exceeds
 * max_delta 2 and is rejected too, so the third bad cycle trips (docs/RUNTIME.md). */
static void test_e2e_single_vs_double_corruption(void **state)
{
    uint32_t k;
    (void)state;
    into_transfer(300U);
    E.corrupt[CRANE_AXIS_HOIST] = true;
    step();
    E.corrupt[CRANE_AXIS_HOIST] = false;
    for (k = 0U; k < 10U; k++) {
        step();
    }
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_int_equal(E.map.counters.e2e_errors, 1U);
    E.corrupt[CRANE_AXIS_HOIST] = true;
    step();
    step();
    E.corrupt[CRANE_AXIS_HOIST] = false;
    step(); /* good frame, counter jump 3: rejected -> third bad cycle */
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    assert_int_equal(E.prog.cause, CRANE_CAUSE_FEEDBACK_MISSING);
    assert_int_equal(E.map.counters.e2e_errors, 4U);
}

static void test_rope_sensor_missing(void **state)
{
    (void)state;
    into_transfer(100U);
    E.drop[CRANE_AXIS_ROPESENS] = true;
    expect_stop_after(N_FB, CRANE_CAUSE_FEEDBACK_MISSING);
}

static void test_drive_fault_status(void **state)
{
    (void)state;
    into_transfer(200U);
    const double f0 = E.out.effort[CRANE_AXIS_TROLLEY];
    E.fault_status = true;
    expect_stop_after(1U, CRANE_CAUSE_DRIVE_FAULT); /* the cycle that reads the status */
    expect_ramp_bridge(f0);
}

static void test_drive_emcy(void **state)
{
    (void)state;
    into_transfer(200U);
    E.emcy = true;
    expect_stop_after(1U, CRANE_CAUSE_DRIVE_FAULT);
}

static void test_status_missing(void **state)
{
    (void)state;
    into_transfer(200U);
    E.no_status = true;
    expect_stop_after(N_ST, CRANE_CAUSE_STATUS_MISSING);
}

static void test_heartbeat_lost(void **state)
{
    (void)state;
    into_transfer(200U);
    /* heartbeats come every 10 cycles; the last one was answered to the SYNC of cycle 200 */
    while ((E.cycle % 10U) != 1U) {
        step();
    }
    /* E.cycle % 10 == 1: the heartbeat of the last SYNC has just been read */
    E.no_heartbeat = true;
    expect_stop_after(N_HB, CRANE_CAUSE_HEARTBEAT_LOST);
}

static void test_setpoint_rate_limit(void **state)
{
    (void)state;
    into_transfer(20U);
    const double f_last = E.out.effort[CRANE_AXIS_TROLLEY];
    /* the rate limit falls below the planned change per tick: the next value would leave it */
    E.prog.cfg.force_rate = 1.0;
    step();
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    assert_int_equal(E.prog.cause, CRANE_CAUSE_SETPOINT_RATE);
    /* the violating value was never sent: the first ramp step from the last sent value */
    assert_true(fabs(E.out.effort[CRANE_AXIS_TROLLEY] - (f_last * (1.0 - (1.0 / (double)R)))) < 1e-9);
}

static void test_setpoint_limit(void **state)
{
    (void)state;
    into_transfer(10U);
    E.prog.cfg.limits.max[CRANE_LIMIT_DRIVE_FORCE] = 1.0;
    step();
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    assert_int_equal(E.prog.cause, CRANE_CAUSE_SETPOINT_LIMIT);
}

static void test_bus_off(void **state)
{
    uint8_t data[8] = {0};
    (void)state;
    into_transfer(50U);
    assert_int_equal(crane_can_port_apply_error_frame(&E.port, CRANE_CAN_ERRCLASS_BUSOFF, data), CRANE_CAN_OK);
    E.allow_tx_error = true;
    expect_stop_after(1U, CRANE_CAUSE_BUS_OFF);
    assert_true(E.map.counters.tx_errors > 0U);
}

static void test_operator_stop_and_overrun_fault(void **state)
{
    (void)state;
    into_transfer(50U);
    step_cmd(CRANE_CMD_STOP, 0.0, 0.0, 0U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    assert_int_equal(E.prog.cause, CRANE_CAUSE_OPERATOR_STOP);
    into_transfer(50U);
    E.in.overrun_fault = true;
    peer_answer();
    assert_int_equal(crane_canmap_drain(&E.map), CRANE_RT_OK);
    assert_int_equal(crane_canmap_take_inputs(&E.map, &E.in), CRANE_RT_OK);
    E.in.overrun_fault = true;
    assert_int_equal(crane_program_step(&E.prog, &E.in, &E.out), CRANE_RT_OK);
    assert_int_equal(E.prog.phase, CRANE_PHASE_FAULT);
    assert_int_equal(E.prog.cause, CRANE_CAUSE_OVERRUN);
}

/* Restart only by an explicit command, once holding is reached and the drives are healthy. */
static void test_restart(void **state)
{
    uint32_t k;
    (void)state;
    into_transfer(100U);
    E.fault_status = true;
    expect_stop_after(1U, CRANE_CAUSE_DRIVE_FAULT);
    step_cmd(CRANE_CMD_RESET, 0.0, 0.0, 0U); /* too early: ramp not done */
    assert_true(E.out.event.rejected);
    for (k = 0U; k < (R + B + 5U); k++) {
        step();
    }
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP); /* stays without a command */
    /* the drive still reports its fault: the reset pulses FaultReset, then waits, then fails */
    step_cmd(CRANE_CMD_RESET, 0.0, 0.0, 0U);
    assert_true(E.cmd_sent.fault_reset);
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    for (k = 0U; k < 52U; k++) {
        step();
    }
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    /* the fault is cleared (acknowledged): reset -> HANDBACK in the next cycle -> WAIT_HANDOVER */
    E.fault_status = false;
    step_cmd(CRANE_CMD_RESET, 0.0, 0.0, 0U);
    assert_true(E.cmd_sent.fault_reset);
    step();
    assert_int_equal(E.prog.phase, CRANE_PHASE_HANDBACK);
    assert_int_equal(run_until_change(100U), (50U > (R + B)) ? 50U : (R + B));
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    /* a new start works again */
    step_cmd(CRANE_CMD_START, E.prog.meas_x, E.prog.meas_z, 0U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
}

static void test_reset_needs_feedback(void **state)
{
    uint32_t k;
    (void)state;
    into_transfer(100U);
    E.drop[CRANE_AXIS_HOIST] = true;
    expect_stop_after(N_FB, CRANE_CAUSE_FEEDBACK_MISSING);
    for (k = 0U; k < (R + B + 2U); k++) {
        step();
    }
    step_cmd(CRANE_CMD_RESET, 0.0, 0.0, 0U);
    assert_true(E.out.event.rejected);
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
}

/* ---- harbour crane -------------------------------------------------------------------------- */

static void harbour_pose(const crane_program_config_t *c, double *phi, double *theta, double *l)
{
    crane_trajectory_request_t rq = {0.0, 0.0, c->hopper_x, c->hopper_z, 20.0, c->g, CRANE_DIRECTION_TO_HOPPER};
    crane_trajectory_t tr;
    crane_setpoint_t sp;
    crane_diag_t d;
    assert_int_equal(crane_trajectory_solve(&rq, &tr, &d), CRANE_OK);
    assert_int_equal(crane_machine_eval(&c->transfer_machine, &tr, 0.0, CRANE_SIDE_RIGHT, &sp, &d), CRANE_OK);
    *phi = sp.harbour.phi[0];
    *theta = sp.harbour.theta[0];
    *l = sp.harbour.rope.l[0];
}

static void test_harbour_geometry(void **state)
{
    crane_program_config_t c;
    crane_axis_input_t ax[CRANE_AXIS_COUNT];
    double x = 1.0;
    double z = 1.0;
    (void)state;
    config_defaults(&c, CRANE_MACHINE_HARBOUR);
    (void)memset(ax, 0, sizeof(ax));
    harbour_pose(&c, &ax[CRANE_AXIS_SLEW].position, &ax[CRANE_AXIS_LUFF].position, &ax[CRANE_AXIS_HOIST].position);
    assert_int_equal(crane_program_payload_from_feedback(&c, ax, 0.0, &x, &z), CRANE_RT_OK);
    assert_true(fabs(x) < 1e-9);
    assert_true(fabs(z) < 1e-9);
}

static void harbour_env(crane_program_config_t *c)
{
    double phi;
    double th;
    double l;
    env_init(c);
    harbour_pose(c, &phi, &th, &l);
    E.pos[CRANE_AXIS_SLEW] = phi;
    E.pos[CRANE_AXIS_LUFF] = th;
    E.pos[CRANE_AXIS_HOIST] = l;
}

/* A crane whose static jib moment exceeds the DBC's SlewSetpoint range (+-20 MN m) while its drive
 * limits would allow it: a planning error at phase entry, never a clamp. Double jib, lever and
 * payload masses give ~21 MN m at the start pose. The default crane (11.5 MN m) plans and starts. */
static void test_harbour_wire_range_is_plan_error(void **state)
{
    crane_program_config_t c;
    (void)state;
    config_defaults(&c, CRANE_MACHINE_HARBOUR);
    harbour_env(&c);
    settle();
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 0U);
    assert_false(E.out.event.rejected);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);

    config_defaults(&c, CRANE_MACHINE_HARBOUR);
    c.transfer_machine.harbour.m1 = 70000.0;
    c.transfer_machine.harbour.J_A = 2.1e7;
    c.transfer_machine.harbour.m2 = 24000.0;
    c.transfer_machine.harbour.m = 50000.0;
    c.limits.max[CRANE_LIMIT_JIB_TORQUE] = 5.0e7;
    c.limits.max[CRANE_LIMIT_LEVER_TORQUE] = 5.0e7;
    harbour_env(&c);
    settle();
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 0U);
    assert_true(E.out.event.rejected);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
}

/* A lighter jib fits the wire range: transfer, then a safe stop with brake holding of the jib. */
static void test_harbour_transfer_and_brake_hold(void **state)
{
    crane_program_config_t c;
    uint32_t k;
    double m0;
    (void)state;
    config_defaults(&c, CRANE_MACHINE_HARBOUR);
    c.transfer_machine.harbour.m1 = 20000.0;
    c.transfer_machine.harbour.J_A = 6.0e6;
    c.return_machine.harbour.m1 = 20000.0;
    c.return_machine.harbour.J_A = 6.0e6;
    harbour_env(&c);
    settle();
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 0U);
    assert_false(E.out.event.rejected);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_true(fabs(E.slew_sent - E.out.effort[CRANE_AXIS_SLEW]) <= 0.5 + 1e-9);
    for (k = 0U; k < 100U; k++) {
        /* drives that follow the joint reference exactly: the joint servo adds nothing */
        E.pos[CRANE_AXIS_SLEW] = E.prog.law.ref.phi;
        E.vel[CRANE_AXIS_SLEW] = E.prog.law.ref.phi_dot;
        E.pos[CRANE_AXIS_LUFF] = E.prog.law.ref.theta;
        E.vel[CRANE_AXIS_LUFF] = E.prog.law.ref.theta_dot;
        step();
    }
    assert_true(E.out.effort[CRANE_AXIS_SLEW] > 1.0e6);
    E.drop[CRANE_AXIS_LUFF] = true;
    expect_stop_after(N_FB, CRANE_CAUSE_FEEDBACK_MISSING);
    m0 = E.prev_out.effort[CRANE_AXIS_SLEW]; /* the last value sent before the trigger */
    assert_true(E.out.effort[CRANE_AXIS_SLEW] == m0);
    /* brake axis: the jib torque is held until the brake has closed (R + B), then ramped over R */
    for (k = 1U; k < (R + B); k++) {
        step();
        assert_true(E.out.effort[CRANE_AXIS_SLEW] == m0);
    }
    for (k = 0U; k < R; k++) {
        step();
        assert_true(fabs(E.out.effort[CRANE_AXIS_SLEW]) < fabs(m0));
    }
    assert_true(E.out.effort[CRANE_AXIS_SLEW] == 0.0);
    step();
    assert_false(E.cmd_sent.enable);
}

/* ---- the load cell (load.h) ---------------------------------------------------------------- */

static void config_load(crane_program_config_t *c, bool measured)
{
    config_defaults(c, CRANE_MACHINE_BRIDGE);
    c->load.supervise = true;
    c->load.measured = measured;
    c->load.overload_factor = 1.1;
    c->load.change_tolerance = 0.1;
    c->load.window_cycles = 50U;
    c->load.stuck_cycles = 100U;
}

static void env_load(const crane_program_config_t *c, double mass, double noise)
{
    env_init(c);
    E.load_cell = true;
    E.load_mass = mass;
    E.load_noise = noise;
    E.rng = 12345U;
}

static void settle_n(uint32_t n)
{
    uint32_t i;
    for (i = 0U; i < n; i++) {
        step();
    }
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
}

static void test_load_estimate_converges(void **state)
{
    crane_program_config_t c;
    double m = 0.0;
    const double truth = 9000.0;
    (void)state;
    config_load(&c, false);
    /* 2 kN rms: a single reading is off by up to 3 % of the weight, the mean of 50 by ~0.3 % */
    env_load(&c, truth, 2000.0);
    settle_n(20U);
    assert_false(crane_load_estimate(&E.prog.load, &E.prog.cfg, &m)); /* window not yet full */
    settle_n(60U);
    assert_true(crane_load_estimate(&E.prog.load, &E.prog.cfg, &m));
    assert_true(fabs(m - truth) < 0.02 * truth);
    assert_true(fabs(E.out.load_mass - m) < 1e-9); /* the telemetry's value */
    /* a start is accepted with the configured mass (mass_source = configured) */
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_ptr_equal(E.prog.active_machine, &E.prog.cfg.transfer_machine);
}

static void test_load_overload_refused(void **state)
{
    crane_program_config_t c;
    (void)state;
    config_load(&c, false);
    env_load(&c, 1.2 * c.transfer_machine.bridge.m, 200.0);
    settle_n(60U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    assert_true(E.out.event.rejected);
    assert_non_null(strstr(E.out.event.text, "overload"));
    assert_non_null(E.out.event.why.field);
    assert_non_null(strstr(E.out.event.why.field, "overload_factor"));
    assert_true(fabs(E.out.event.why.max - (1.1 * c.transfer_machine.bridge.m)) < 1e-6);
    assert_true(E.out.event.why.value > E.out.event.why.max);
    /* 1.05 x m is within the factor: accepted */
    E.load_mass = 1.05 * c.transfer_machine.bridge.m;
    settle_n(60U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
}

static void test_load_change_trips(void **state)
{
    crane_program_config_t c;
    uint32_t n;
    (void)state;
    config_load(&c, false);
    env_load(&c, c.transfer_machine.bridge.m, 200.0);
    settle_n(60U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    for (n = 0U; n < 500U; n++) {
        step();
    }
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER); /* noise alone: no trip */
    E.load_mass = 0.7 * c.transfer_machine.bridge.m; /* cargo lost: 30 % of m */
    n = run_until_change(1000U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    assert_int_equal(E.prog.cause, CRANE_CAUSE_LOAD_CHANGE);
    /* the mean of 50 moves by 30/50 % of m per scan: past the 10 % tolerance in 17 */
    assert_true((n >= 16U) && (n <= 18U));
    assert_non_null(strstr(E.out.event.text, "payload mass changed"));
    assert_string_equal(crane_cause_name(CRANE_CAUSE_LOAD_CHANGE), "load_change");
    assert_true(E.out.event.why.value < E.out.event.why.min);
}

static void test_load_cell_silent(void **state)
{
    crane_program_config_t c;
    uint32_t n;
    (void)state;
    config_load(&c, false);
    env_init(&c); /* no load cell at all: the start is refused, nothing moves */
    settle_n(60U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    assert_non_null(strstr(E.out.event.text, "silent"));
    /* silent in the transfer: SAFE_STOP after feedback_timeout_cycles */
    env_load(&c, c.transfer_machine.bridge.m, 200.0);
    settle_n(60U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    step();
    E.load_cell = false;
    n = run_until_change(100U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    assert_int_equal(E.prog.cause, CRANE_CAUSE_LOAD_CELL);
    assert_true(n <= N_FB + 1U); /* the frame of the scan before the loss, then N missing */
    assert_non_null(strstr(E.out.event.text, "silent"));
}

static void test_load_cell_stuck(void **state)
{
    crane_program_config_t c;
    uint32_t n;
    (void)state;
    config_load(&c, false);
    env_load(&c, c.transfer_machine.bridge.m, 0.0);
    /* noise-free and at rest: the same reading every scan is no fault */
    settle_n(250U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    E.load_noise = 200.0;
    step();
    E.load_stuck = true;
    E.vel[CRANE_AXIS_TROLLEY] = 0.5; /* moving */
    n = run_until_change(500U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    assert_int_equal(E.prog.cause, CRANE_CAUSE_LOAD_CELL);
    assert_true((n >= c.load.stuck_cycles) && (n <= c.load.stuck_cycles + 2U));
    assert_non_null(strstr(E.out.event.text, "stuck"));
}

static void test_load_measured_plan(void **state)
{
    crane_program_config_t c;
    crane_program_config_t off;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    crane_program_t scratch;
    const double full = 10000.0;
    const double empty = 5600.0;
    double f_configured;
    uint32_t n;
    (void)state;
    /* measured needs the load cell required */
    config_load(&off, true);
    off.load.supervise = false;
    assert_int_equal(crane_program_init(&scratch, &off, &d), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(d.field, "mass_source"));
    /* the configured mass's first force, for comparison */
    config_load(&c, false);
    env_load(&c, full, 200.0);
    settle_n(60U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    for (n = 0U; n < 500U; n++) {
        step();
    }
    f_configured = E.force_sent;
    config_load(&c, true);
    env_load(&c, full, 200.0);
    settle_n(60U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_ptr_equal(E.prog.active_machine, &E.prog.measured_transfer);
    assert_true(fabs(E.prog.active_machine->bridge.m - full) < 0.02 * full);
    for (n = 0U; n < 500U; n++) {
        step();
    }
    /* 5 s in, F_d = m1 xi'' + m x_P'' + friction: the force follows the estimated m, not m of
     * the configuration (F_d(0+) = m1 xi''(0+) alone, the payload still at rest) */
    assert_true(fabs(E.force_sent - f_configured) > 100.0);
    n = run_until_change(3000U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_DISCHARGE);
    /* the grab opens in the dwell's first 100 cycles; the window of 50 sees only the empty grab */
    for (n = 0U; n < 100U; n++) {
        step();
    }
    E.load_mass = empty;
    n = run_until_change(1000U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_RETURN_TO_VESSEL);
    assert_ptr_equal(E.prog.active_machine, &E.prog.measured_return);
    assert_true(fabs(E.prog.active_machine->bridge.m - empty) < 0.02 * empty);
    assert_true(fabs(E.prog.cfg.return_machine.bridge.m - 5000.0) < 1e-9); /* configured: untouched */
}

/* The joint servo's correction at the end of DISCHARGE (a wind-blown or swinging payload drags the
 * jib off its reference) carries over unchanged into the return: the return's first tick is
 * checked against the hold's feedforward with [cycle] start_window on (no plan error, no step),
 * against the corrected outputs without it (today's plan_error, the correction counted as a step). */
static void test_harbour_return_from_the_hold(void **state)
{
    uint32_t pass;
    (void)state;
    for (pass = 0U; pass < 2U; pass++) {
        crane_program_config_t c;
        crane_fb_ref_t r0;
        double dma = 0.0;
        double dmb = 0.0;
        double delta;
        double last_slew = 0.0;
        uint32_t k;
        config_defaults(&c, CRANE_MACHINE_HARBOUR);
        c.transfer_machine.harbour.m1 = 20000.0;
        c.transfer_machine.harbour.J_A = 6.0e6;
        c.return_machine.harbour.m1 = 20000.0;
        c.return_machine.harbour.J_A = 6.0e6;
        c.start_window_cycles = (pass == 1U) ? 20U : 0U;
        /* the 20 ms scan: at 10 ms the paper's jib torque step at the return's end (0.7 MN m at tc)
         * alone exceeds one scan's torque_rate step (docs/CONTROL.md) */
        c.period = 0.02;
        harbour_env(&c);
        for (k = 0U; k < 30U; k++) {
            step();
        }
        step_cmd(CRANE_CMD_START, 0.0, 0.0, 0U);
        assert_false(E.out.event.rejected);
        for (k = 0U; (k < 5000U) && (E.prog.phase == CRANE_PHASE_TRANSFER_TO_HOPPER); k++) {
            E.pos[CRANE_AXIS_SLEW] = E.prog.law.ref.phi;
            E.vel[CRANE_AXIS_SLEW] = E.prog.law.ref.phi_dot;
            E.pos[CRANE_AXIS_LUFF] = E.prog.law.ref.theta;
            E.vel[CRANE_AXIS_LUFF] = E.prog.law.ref.theta_dot;
            step();
        }
        assert_int_equal(E.prog.phase, CRANE_PHASE_DISCHARGE);
        /* the jib offset whose servo correction is 1.5 times the torque step one scan allows */
        r0 = E.prog.law.ref;
        crane_fb_harbour_joint_servo(&c.transfer_machine.harbour, c.servo_bandwidth, &r0, r0.phi + 1e-3, 0.0,
                                     r0.theta, 0.0, &dma, &dmb);
        assert_true(fabs(dma) > 0.0);
        delta = 1e-3 * 1.5 * c.torque_rate * c.period / fabs(dma);
        for (k = 0U; (k < 1000U) && (E.prog.phase == CRANE_PHASE_DISCHARGE); k++) {
            /* dragged off slowly (no rate), then held off */
            E.pos[CRANE_AXIS_SLEW] = E.prog.law.ref.phi + (delta * fmin(1.0, (double)k / 200.0));
            E.vel[CRANE_AXIS_SLEW] = 0.0;
            E.pos[CRANE_AXIS_LUFF] = E.prog.law.ref.theta;
            E.vel[CRANE_AXIS_LUFF] = 0.0;
            last_slew = E.out.effort[CRANE_AXIS_SLEW];
            step();
        }
        if (pass == 0U) {
            assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
            assert_int_equal(E.prog.cause, CRANE_CAUSE_PLAN_ERROR);
            assert_int_equal(E.out.event.detail, (int32_t)CRANE_AXIS_SLEW);
        } else {
            assert_int_equal(E.prog.phase, CRANE_PHASE_RETURN_TO_VESSEL);
            /* the sent torque is continuous: the correction went on, the feedforward matched */
            assert_true(fabs(E.out.effort[CRANE_AXIS_SLEW] - last_slew) <= (c.torque_rate * c.period));
        }
    }
}

/* ---- the start's wait for the load cell ([cycle] load_wait, program_start.c) ---------------- */

/* Steps until a command's rejection or a phase change (at most max); returns the steps taken. */
static uint32_t run_until_event(uint32_t max)
{
    uint32_t n = 0U;
    const crane_phase_t ph = E.prog.phase;
    do {
        step();
        n++;
    } while ((E.prog.phase == ph) && !E.out.event.rejected && (n < max));
    return n;
}

static void test_load_wait_ready_in_time(void **state)
{
    crane_program_config_t c;
    double m = 0.0;
    uint32_t n;
    (void)state;
    config_load(&c, true);
    c.load.wait_cycles = 200U;
    env_load(&c, 0.9 * c.transfer_machine.bridge.m, 200.0);
    settle_n(5U);
    /* pressed before the window is full: the start waits, weighing the grab, nothing refused */
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 2U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    assert_false(E.out.event.rejected);
    assert_true(E.out.event.waiting);
    assert_non_null(strstr(E.out.event.text, "load_wait"));
    assert_false(crane_load_estimate(&E.prog.load, &E.prog.cfg, &m));
    /* pressed again while waiting: the wait goes on from its first press (no second event) */
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_false(E.out.event.waiting || E.out.event.rejected);
    n = run_until_event(c.load.wait_cycles);
    /* started the scan the window of N samples at rest is full, not before, with the estimate */
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_true(crane_load_estimate(&E.prog.load, &E.prog.cfg, &m));
    assert_true(n + 7U >= c.load.window_cycles); /* 5 settling, 2 start scans: none of them early */
    assert_true(n + 7U <= c.load.window_cycles + 3U);
    assert_int_equal(E.prog.end_point, 1U); /* the last press's command */
    assert_ptr_equal(E.prog.active_machine, &E.prog.measured_transfer);
    assert_true(fabs(E.prog.measured_transfer.bridge.m - m) < 1e-9);
    assert_true(fabs(m - (0.9 * c.transfer_machine.bridge.m)) < 0.02 * m);
    assert_false(E.prog.start_wait);
}

static void test_load_wait_timeout(void **state)
{
    crane_program_config_t c;
    uint32_t n;
    (void)state;
    config_load(&c, false);
    c.load.wait_cycles = 20U; /* shorter than the 50-scan window: the estimate cannot be made */
    env_load(&c, c.transfer_machine.bridge.m, 200.0);
    settle_n(5U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_true(E.out.event.waiting);
    n = run_until_event(200U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    assert_true(E.out.event.rejected);
    assert_int_equal(n, c.load.wait_cycles); /* refused the scan the wait is over */
    assert_non_null(strstr(E.out.event.text, "load cell"));
    assert_non_null(strstr(E.out.event.text, "cycle.load_wait"));
    assert_non_null(E.out.event.why.field);
    assert_non_null(strstr(E.out.event.why.field, "load_window_cycles"));
    assert_true(E.out.event.why.value < E.out.event.why.min);
    /* the refused start is gone: the window fills, nothing starts by itself */
    settle_n(100U);
    assert_false(E.prog.start_wait);
    /* no wait configured: refused at once, as before the wait existed */
    c.load.wait_cycles = 0U;
    env_load(&c, c.transfer_machine.bridge.m, 200.0);
    settle_n(5U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_true(E.out.event.rejected);
    assert_non_null(strstr(E.out.event.text, "not yet estimated"));
}

static void test_load_wait_cell_fault(void **state)
{
    crane_program_config_t c;
    uint32_t n;
    (void)state;
    config_load(&c, true);
    c.load.wait_cycles = 300U;
    env_load(&c, c.transfer_machine.bridge.m, 200.0);
    settle_n(5U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_true(E.out.event.waiting);
    E.load_cell = false; /* the cell falls silent while the grab is weighed */
    n = run_until_event(c.load.wait_cycles);
    assert_int_equal(E.prog.phase, CRANE_PHASE_WAIT_HANDOVER);
    assert_true(E.out.event.rejected);
    assert_true(n <= N_FB + 1U); /* at the cell's timeout, not the wait's end */
    assert_non_null(strstr(E.out.event.text, "load cell silent"));
    assert_non_null(strstr(E.out.event.text, "load_wait"));
    assert_false(E.prog.start_wait);
    /* a stop while waiting ends the wait: SAFE_STOP, the start never follows */
    env_load(&c, c.transfer_machine.bridge.m, 200.0);
    settle_n(5U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    assert_true(E.prog.start_wait);
    step_cmd(CRANE_CMD_STOP, 0.0, 0.0, 0U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    assert_false(E.prog.start_wait);
    /* leaving rest while waiting refuses the start for that reason */
    env_load(&c, c.transfer_machine.bridge.m, 200.0);
    settle_n(5U);
    step_cmd(CRANE_CMD_START, 0.0, 0.0, 1U);
    E.vel[CRANE_AXIS_TROLLEY] = 1.0;
    n = run_until_event(c.load.wait_cycles);
    assert_true(E.out.event.rejected);
    assert_non_null(strstr(E.out.event.text, "not at rest"));
    assert_false(E.prog.start_wait);
    /* the admission's inputs are checked */
    {
        double x = 0.0;
        double z = 0.0;
        double m = 0.0;
        assert_int_equal(crane_rt_start_admit(NULL, &E.in.cmd, true, &E.out, &x, &z, &m), CRANE_RT_ADMIT_REFUSED);
        assert_int_equal(crane_rt_start_admit(&E.prog, &E.in.cmd, true, &E.out, &x, &z, NULL), CRANE_RT_ADMIT_REFUSED);
        assert_false(crane_load_weighing(NULL, &c));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_full_cycle_bridge),
        cmocka_unit_test(test_planned_cycle_auto),
        cmocka_unit_test(test_planned_cycle_overlap),
        cmocka_unit_test(test_sync_counter_wraps),
        cmocka_unit_test(test_start_rejections),
        cmocka_unit_test(test_plan_error_at_entry),
        cmocka_unit_test(test_plan_error_names_rate),
        cmocka_unit_test(test_feedback_missing),
        cmocka_unit_test(test_e2e_failure_counts_as_missing),
        cmocka_unit_test(test_e2e_single_vs_double_corruption),
        cmocka_unit_test(test_rope_sensor_missing),
        cmocka_unit_test(test_drive_fault_status),
        cmocka_unit_test(test_drive_emcy),
        cmocka_unit_test(test_status_missing),
        cmocka_unit_test(test_heartbeat_lost),
        cmocka_unit_test(test_setpoint_rate_limit),
        cmocka_unit_test(test_setpoint_limit),
        cmocka_unit_test(test_bus_off),
        cmocka_unit_test(test_operator_stop_and_overrun_fault),
        cmocka_unit_test(test_restart),
        cmocka_unit_test(test_reset_needs_feedback),
        cmocka_unit_test(test_harbour_geometry),
        cmocka_unit_test(test_harbour_wire_range_is_plan_error),
        cmocka_unit_test(test_harbour_transfer_and_brake_hold),
        cmocka_unit_test(test_load_estimate_converges),
        cmocka_unit_test(test_load_overload_refused),
        cmocka_unit_test(test_load_change_trips),
        cmocka_unit_test(test_load_cell_silent),
        cmocka_unit_test(test_load_cell_stuck),
        cmocka_unit_test(test_load_measured_plan),
        cmocka_unit_test(test_load_wait_ready_in_time),
        cmocka_unit_test(test_load_wait_timeout),
        cmocka_unit_test(test_load_wait_cell_fault),
        cmocka_unit_test(test_harbour_return_from_the_hold),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
