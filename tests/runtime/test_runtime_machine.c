/*
 * The machine descriptor is the seam (craneruntime/machine.h, docs/EXTENDING.md): a third machine,
 * defined only here, runs the whole automatic cycle through the unchanged sequencer.
 *
 * The machine: a trolley on a girder carrying the payload on a rope of fixed length (no hoist
 * drive, no hoist frames), with a rope-angle sensor. Its law is a minimum-jerk trolley move from
 * the planned start to the planned end of the payload path with the rigid-body feedforward; the
 * plant of the test follows the reference exactly. Nothing in runtime/src knows this machine.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "craneruntime/config.h"
#include "craneruntime/program.h"
#include "craneruntime/wire_limits.h"

static crane_runtime_config_t RCFG;
static crane_config_errors_t RERR;
static crane_program_t PROG;

/* The fixed rope hangs from the girder down to z = 0, where the vessel's end point 0 is. */
static double rope_length(const crane_program_config_t *cfg)
{
    return cfg->transfer_machine.bridge.zt;
}

static crane_rt_status_t fixed_payload(const crane_program_config_t *cfg, const crane_axis_input_t *axes,
                                       double psi, double *x, double *z)
{
    const double l = rope_length(cfg);
    *x = axes[CRANE_AXIS_TROLLEY].position - (l * sin(psi));
    *z = cfg->transfer_machine.bridge.zt - (l * cos(psi));
    return ((isfinite(*x) != 0) && (isfinite(*z) != 0)) ? CRANE_RT_OK : CRANE_RT_E_PLAN;
}

/* Minimum-jerk move of the trolley over the phase: position, velocity and acceleration at t. */
static void min_jerk(const crane_trajectory_request_t *rq, double t, double *x, double *v, double *a)
{
    const double s = fmin(1.0, fmax(0.0, t / rq->tc));
    const double s2 = s * s;
    const double s3 = s2 * s;
    *x = rq->x0 + (rq->xk * ((10.0 * s3) - (15.0 * s3 * s) + (6.0 * s3 * s2)));
    *v = rq->xk * ((30.0 * s2) - (60.0 * s3) + (30.0 * s2 * s2)) / rq->tc;
    *a = rq->xk * ((60.0 * s) - (180.0 * s2) + (120.0 * s3)) / (rq->tc * rq->tc);
}

static crane_status_t fixed_eval(const crane_program_config_t *cfg, const crane_machine_t *params,
                                 const crane_rt_plan_t *plan, double t, crane_program_outputs_t *out,
                                 crane_fb_ref_t *ref)
{
    double x = 0.0;
    double v = 0.0;
    double a = 0.0;
    uint32_t i;
    min_jerk(&plan->traj.request, t, &x, &v, &a);
    for (i = 0U; i < (uint32_t)CRANE_AXIS_COUNT; i++) {
        out->effort[i] = 0.0;
    }
    out->effort[CRANE_AXIS_TROLLEY] = (params->bridge.m1 + params->bridge.m) * a;
    out->ref_x = x;
    out->ref_z = cfg->transfer_machine.bridge.zt - rope_length(cfg);
    out->ref_psi = 0.0;
    out->hoist_mode = CRANE_WIRE_HOIST_HOLD;
    out->hoist_length = 0.0;
    out->hoist_speed = 0.0;
    if (ref != NULL) {
        (void)memset(ref, 0, sizeof(*ref));
        ref->xi = x;
        ref->xi_dot = v;
    }
    return CRANE_OK;
}

static int corrections; /* the sequencer calls the law's per-tick hook */

static void fixed_correct(const crane_program_config_t *cfg, const crane_machine_t *params, crane_rt_law_t *law,
                          const crane_axis_input_t *meas, crane_program_outputs_t *out)
{
    (void)cfg;
    (void)params;
    (void)law;
    (void)meas;
    (void)out;
    corrections++;
}

static const crane_rt_machine_t FIXED_ROPE_TROLLEY = {
    .name = "fixed-rope trolley (test)",
    .axis = {
        [CRANE_AXIS_TROLLEY] = {.required = true, .drive = true, .effort = true, .static_load = false,
                                .limit = CRANE_LIMIT_DRIVE_FORCE, .wire_max = CRANE_WIRE_FORCE_MAX,
                                .rate = CRANE_RT_RATE_FORCE},
        [CRANE_AXIS_ROPESENS] = {.required = true, .drive = false, .effort = false},
    },
    .payload_needs = 1U << (uint32_t)CRANE_AXIS_TROLLEY,
    .closed_loop = false,
    .sway_feedback = false,
    .classic_references = false,
    .feedback_refusal = "control.feedback (not offered by the fixed-rope trolley)",
    .config_check = NULL,
    .payload = &fixed_payload,
    .prepare = NULL,
    .eval = &fixed_eval,
    .finish = NULL,
    .correct = &fixed_correct,
};

/* The plant: the trolley where the last setpoint's reference put it, everything healthy; only the
 * machine's two axes report. */
static void plant(crane_program_inputs_t *in, double x, double v)
{
    (void)memset(in, 0, sizeof(*in));
    in->axis[CRANE_AXIS_TROLLEY].valid = true;
    in->axis[CRANE_AXIS_TROLLEY].position = x;
    in->axis[CRANE_AXIS_TROLLEY].velocity = v;
    in->node[CRANE_AXIS_TROLLEY].received = true;
    in->node[CRANE_AXIS_TROLLEY].status_word = 0x0237U;
    in->node[CRANE_AXIS_TROLLEY].heartbeat = true;
    in->node[CRANE_AXIS_TROLLEY].nmt_state = 5U;
    in->axis[CRANE_AXIS_ROPESENS].valid = true;
    in->node[CRANE_AXIS_ROPESENS].heartbeat = true;
    in->node[CRANE_AXIS_ROPESENS].nmt_state = 5U;
    in->rope_angle_valid = true;
}

static crane_program_config_t config(void)
{
    crane_program_config_t c;
    assert_int_equal(crane_config_load(CRANE_SOURCE_DIR "/config/runtime.ini", &RCFG, &RERR), CRANE_RT_OK);
    c = RCFG.program;
    /* no load cell in this test's inputs (it tests a third machine descriptor, not the cell,
     * test_runtime_program.c does): the configured masses, as [can] load_cell = off and
     * [cycle] mass_source = configured would give */
    c.load.supervise = false;
    c.load.measured = false;
    c.feedback.enabled = false;
    c.reference = CRANE_REF_OPTIMAL;
    return c;
}

static void test_third_machine_full_cycle(void **state)
{
    const crane_program_config_t c = config();
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    crane_phase_t seen[8];
    uint32_t n_seen = 0U;
    double x = 0.0;
    double v = 0.0;
    double x_max = 0.0;
    uint32_t k;
    (void)state;
    assert_int_equal(crane_rt_program_init_machine(&PROG, &c, &FIXED_ROPE_TROLLEY, &d), CRANE_RT_OK);
    corrections = 0;
    seen[n_seen++] = PROG.phase;
    for (k = 0U; k < 200000U; k++) {
        const double x_prev = x;
        plant(&in, x, v);
        if (k == 10U) {
            in.cmd.kind = CRANE_CMD_START;
            in.cmd.x0 = PROG.meas_x;
            in.cmd.z0 = PROG.meas_z;
            in.cmd.end_point = 0U;
        }
        assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
        assert_false(out.event.rejected);
        assert_int_equal(PROG.cause, CRANE_CAUSE_NONE);
        /* only the machine's own axis carries an effort; no hoist setpoint is ever asked for */
        assert_true(out.effort[CRANE_AXIS_SLEW] == 0.0);
        assert_true(out.effort[CRANE_AXIS_LUFF] == 0.0);
        assert_int_equal(out.hoist_mode, CRANE_WIRE_HOIST_HOLD);
        assert_true(fabs(out.effort[CRANE_AXIS_TROLLEY]) <= c.limits.max[CRANE_LIMIT_DRIVE_FORCE]);
        if (out.event.phase_changed) {
            assert_true(n_seen < 8U);
            seen[n_seen++] = out.event.to;
        }
        if (out.mode == CRANE_WIRE_MODE_AUTOMATIC) {
            x = out.ref_x; /* a perfect plant */
        }
        v = (x - x_prev) / c.period;
        x_max = fmax(x_max, x);
        if ((k > 10U) && (PROG.phase == CRANE_PHASE_WAIT_HANDOVER)) {
            break;
        }
    }
    assert_int_equal(n_seen, 6U);
    assert_int_equal(seen[0], CRANE_PHASE_WAIT_HANDOVER);
    assert_int_equal(seen[1], CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_int_equal(seen[2], CRANE_PHASE_DISCHARGE);
    assert_int_equal(seen[3], CRANE_PHASE_RETURN_TO_VESSEL);
    assert_int_equal(seen[4], CRANE_PHASE_HANDBACK);
    assert_int_equal(seen[5], CRANE_PHASE_WAIT_HANDOVER);
    /* the trolley went to the hopper (DISCHARGE holds the move's end) and came back to the end
     * point, by the machine's own law; the last automatic tick of the return is one period before
     * tc, where the minimum-jerk move is within 10 xk (T / tc)^3 of its end */
    assert_true(fabs(x_max - c.hopper_x) < 1e-9);
    assert_true(fabs(x - c.end_x[0]) < 10.0 * fabs(c.hopper_x - c.end_x[0]) * pow(c.period / c.return_tc, 3.0));
    assert_true(corrections > 0);
}

/* The sequencer's safety reactions work on it too: its trolley feedback lost -> SAFE_STOP. */
static void test_third_machine_feedback_timeout(void **state)
{
    const crane_program_config_t c = config();
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    uint32_t k;
    (void)state;
    assert_int_equal(crane_rt_program_init_machine(&PROG, &c, &FIXED_ROPE_TROLLEY, &d), CRANE_RT_OK);
    plant(&in, 0.0, 0.0);
    assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
    in.cmd.kind = CRANE_CMD_START;
    in.cmd.x0 = PROG.meas_x;
    in.cmd.z0 = PROG.meas_z;
    assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
    assert_int_equal(PROG.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    for (k = 0U; k < c.feedback_timeout_cycles; k++) {
        plant(&in, out.ref_x, 0.0);
        in.axis[CRANE_AXIS_TROLLEY].valid = false;
        assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
    }
    assert_int_equal(PROG.phase, CRANE_PHASE_SAFE_STOP);
    assert_int_equal(PROG.cause, CRANE_CAUSE_FEEDBACK_MISSING);
    assert_int_equal(out.event.detail, (int32_t)CRANE_AXIS_TROLLEY);
}

/* The machine's descriptor decides what the configuration may ask of it. */
static void test_third_machine_refuses_feedback(void **state)
{
    crane_program_config_t c = config();
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    (void)state;
    c.feedback.enabled = true;
    assert_int_equal(crane_rt_program_init_machine(&PROG, &c, &FIXED_ROPE_TROLLEY, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, FIXED_ROPE_TROLLEY.feedback_refusal);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_third_machine_full_cycle),
        cmocka_unit_test(test_third_machine_feedback_timeout),
        cmocka_unit_test(test_third_machine_refuses_feedback),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
