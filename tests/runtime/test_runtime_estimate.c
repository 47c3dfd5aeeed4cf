/*
 * The start state from an estimate ([cycle] start_window) and the friction-aware DISCHARGE hold
 * ([control] discharge_hold), on the bridge of the shipped runtime.ini, driven through the program
 * with direct inputs (no CAN layer): a noisy payload position is an alternating trolley reading.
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

static crane_program_config_t config(void)
{
    crane_program_config_t c;
    assert_int_equal(crane_config_load(CRANE_SOURCE_DIR "/config/runtime.ini", &RCFG, &RERR), CRANE_RT_OK);
    c = RCFG.program;
    assert_int_equal(c.kind, CRANE_MACHINE_BRIDGE);
    c.feedback.enabled = false;
    c.reference = CRANE_REF_OPTIMAL;
    return c;
}

/* Healthy bridge inputs: trolley at x (speed v), the rope paid out to the payload height z. */
static void plant(const crane_program_config_t *c, crane_program_inputs_t *in, double x, double v, double z)
{
    static const crane_axis_t AX[3] = {CRANE_AXIS_TROLLEY, CRANE_AXIS_HOIST, CRANE_AXIS_ROPESENS};
    uint32_t i;
    (void)memset(in, 0, sizeof(*in));
    for (i = 0U; i < 3U; i++) {
        const crane_axis_t a = AX[i];
        in->axis[a].valid = true;
        in->node[a].received = true;
        in->node[a].status_word = 0x0237U;
        in->node[a].heartbeat = true;
        in->node[a].nmt_state = 5U;
    }
    in->axis[CRANE_AXIS_TROLLEY].position = x;
    in->axis[CRANE_AXIS_TROLLEY].velocity = v;
    in->axis[CRANE_AXIS_HOIST].position = c->transfer_machine.bridge.zt - z;
    in->rope_angle_valid = true;
}

/* One scan at rest with the payload reading x; the start command when start is true. */
static void scan(const crane_program_config_t *c, double x, bool start, double x0, crane_program_outputs_t *out)
{
    crane_program_inputs_t in;
    plant(c, &in, x, 0.0, 0.0);
    if (start) {
        in.cmd.kind = CRANE_CMD_START;
        in.cmd.x0 = x0;
        in.cmd.z0 = 0.0;
        in.cmd.end_point = 0U;
    }
    assert_int_equal(crane_program_step(&PROG, &in, out), CRANE_RT_OK);
}

/* The reading alternates between 0 and 1.2 m: its mean is 0.6 m, every single sample 0.6 m off it. */
static double noisy(uint32_t k)
{
    return ((k % 2U) == 0U) ? 0.0 : 1.2;
}

/* Window off: the start point is the last sample (today's behaviour). */
static void test_start_from_last_sample(void **state)
{
    crane_program_config_t c = config();
    crane_program_outputs_t out;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    uint32_t k;
    (void)state;
    c.start_window_cycles = 0U;
    assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_OK);
    for (k = 0U; k < 30U; k++) {
        scan(&c, noisy(k), false, 0.0, &out);
    }
    scan(&c, noisy(30U), true, 0.0, &out); /* the last sample reads 0 */
    assert_false(out.event.rejected);
    assert_int_equal(PROG.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_true(fabs(PROG.plan.traj.request.x0 - noisy(30U)) < 1e-12);
}

/* Window on: the start point, the tolerance check and the at-rest check use the window's mean. */
static void test_start_from_window_mean(void **state)
{
    crane_program_config_t c = config();
    crane_program_outputs_t out;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    const uint32_t n = 20U;
    uint32_t k;
    (void)state;
    c.start_window_cycles = n;
    assert_true(c.start_tolerance < 0.6); /* the refusal below relies on it */
    assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_OK);
    /* not yet n scans at rest: refused, naming the window */
    for (k = 0U; k < (n - 2U); k++) {
        scan(&c, noisy(k), false, 0.0, &out);
    }
    scan(&c, noisy(k), true, 0.6, &out);
    k++;
    assert_true(out.event.rejected);
    assert_non_null(strstr(out.event.text, "start_window"));
    assert_int_equal(PROG.phase, CRANE_PHASE_WAIT_HANDOVER);
    for (; k < 40U; k++) {
        scan(&c, noisy(k), false, 0.0, &out);
    }
    /* the last sample (0) matches the declared 0, the estimate (0.6) does not: refused */
    scan(&c, noisy(k), true, 0.0, &out);
    k++;
    assert_true(out.event.rejected);
    assert_non_null(strstr(out.event.text, "differs"));
    /* one scan in motion empties the window: refused again until n more scans at rest */
    {
        crane_program_inputs_t in;
        plant(&c, &in, 0.0, 2.0 * c.rest_speed, 0.0);
        assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
    }
    scan(&c, noisy(k), true, 0.6, &out);
    k++;
    assert_true(out.event.rejected);
    assert_non_null(strstr(out.event.text, "start_window"));
    for (; k < 80U; k++) {
        scan(&c, noisy(k), false, 0.0, &out);
    }
    /* the declared 0.6 matches the estimate; the plan starts from it, not from the sample */
    scan(&c, noisy(k), true, 0.6, &out);
    assert_false(out.event.rejected);
    assert_int_equal(PROG.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_true(fabs(PROG.plan.traj.request.x0 - 0.6) < 1e-9);
    assert_true(fabs(PROG.plan.traj.request.z0) < 1e-9);
}

/* A window beyond the ring is refused at init, naming the key and the limit. */
static void test_start_window_too_long(void **state)
{
    crane_program_config_t c = config();
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    (void)state;
    c.start_window_cycles = CRANE_RT_START_WINDOW_MAX + 1U;
    assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(d.field, "cycle.start_window"));
    assert_true(fabs(d.max - (double)CRANE_RT_START_WINDOW_MAX) < 1e-12);
}

/* The bridge's correction under the friction-aware hold: the servo's own correction (the classic
 * reference's trolley servo) faded by the weight, never beyond it, with its sign. */
static void test_hold_fade(void **state)
{
    static const double W[4] = {0.0, 0.25, 0.5, 1.0};
    crane_program_config_t c = config();
    const crane_machine_t *params = &c.transfer_machine;
    crane_axis_input_t meas[CRANE_AXIS_COUNT];
    crane_rt_law_t law;
    int32_t i;
    (void)state;
    c.reference = CRANE_REF_TRAPEZOID;
    c.discharge_friction_aware = true;
    (void)memset(meas, 0, sizeof(meas));
    (void)memset(&law, 0, sizeof(law));
    for (i = -20; i <= 20; i++) {
        crane_program_outputs_t servo;
        uint32_t j;
        (void)memset(&servo, 0, sizeof(servo));
        meas[CRANE_AXIS_TROLLEY].position = 1e-3 * (double)i; /* up to 2 cm off the held reference */
        meas[CRANE_AXIS_TROLLEY].velocity = -1e-3 * (double)i;
        law.hold_weight = 0.0;
        crane_rt_machine_bridge.correct(&c, params, &law, meas, &servo);
        if (i != 0) {
            assert_true(fabs(servo.effort[CRANE_AXIS_TROLLEY]) > 0.0); /* the servo acts */
        }
        for (j = 0U; j < 4U; j++) {
            crane_program_outputs_t held;
            (void)memset(&held, 0, sizeof(held));
            law.hold_weight = W[j];
            crane_rt_machine_bridge.correct(&c, params, &law, meas, &held);
            assert_true(fabs(held.effort[CRANE_AXIS_TROLLEY] - ((1.0 - W[j]) * servo.effort[CRANE_AXIS_TROLLEY])) <=
                        (1e-12 * fabs(servo.effort[CRANE_AXIS_TROLLEY])));
            assert_true((held.effort[CRANE_AXIS_TROLLEY] * servo.effort[CRANE_AXIS_TROLLEY]) >= 0.0);
            assert_true(fabs(held.effort[CRANE_AXIS_TROLLEY]) <= fabs(servo.effort[CRANE_AXIS_TROLLEY]));
            assert_true(fabs(held.fb_correction - held.effort[CRANE_AXIS_TROLLEY]) < 1e-12);
        }
        /* fully held: nothing beyond the feedforward */
        law.hold_weight = 1.0;
        {
            crane_program_outputs_t held;
            (void)memset(&held, 0, sizeof(held));
            crane_rt_machine_bridge.correct(&c, params, &law, meas, &held);
            assert_true(held.effort[CRANE_AXIS_TROLLEY] == 0.0);
        }
    }
}

/* The hold needs a Coulomb level, and is the bridge's only. */
static void test_hold_config_refusals(void **state)
{
    crane_program_config_t c = config();
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    (void)state;
    c.discharge_friction_aware = true;
    c.friction_coeff = 0.0;
    assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(d.field, "control.friction_coeff"));
    c = config();
    c.discharge_friction_aware = true;
    assert_int_equal(crane_rt_machine_harbour.config_check(&c, &d), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(d.field, "discharge_hold"));
}

/* Through a full transfer and dwell: the hold's weight is 0 outside DISCHARGE and without the
 * option, ramps in over ramp_cycles after the arrival and out over the dwell's last ramp_cycles. */
static void test_hold_weight_over_the_dwell(void **state)
{
    uint32_t pass;
    (void)state;
    for (pass = 0U; pass < 2U; pass++) {
        crane_program_config_t c = config();
        crane_program_outputs_t out;
        crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
        double x = 0.0;
        double w_max = 0.0;
        double w_prev = 0.0;
        double w_last = 0.0;
        uint32_t in_dwell = 0U;
        uint32_t k;
        c.discharge_friction_aware = (pass == 1U);
        assert_true(c.dwell_cycles > (2U * c.ramp_cycles));
        assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_OK);
        scan(&c, 0.0, false, 0.0, &out);
        scan(&c, 0.0, true, 0.0, &out);
        assert_int_equal(PROG.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
        for (k = 0U; (k < 100000U) && (PROG.phase != CRANE_PHASE_RETURN_TO_VESSEL); k++) {
            crane_program_inputs_t in;
            plant(&c, &in, x, 0.0, out.ref_z);
            in.axis[CRANE_AXIS_HOIST].position = out.hoist_length;
            assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
            x = out.ref_x + (out.hoist_length * sin(out.ref_psi)); /* a perfect trolley */
            if (PROG.phase == CRANE_PHASE_DISCHARGE) {
                const double w = PROG.law.hold_weight;
                if (in_dwell == 0U) {
                    assert_true(fabs(w - (c.discharge_friction_aware ? (1.0 / (double)c.ramp_cycles) : 0.0)) < 1e-12);
                } else {
                    assert_true(fabs(w - w_prev) <= ((1.0 / (double)c.ramp_cycles) + 1e-12));
                }
                w_prev = w;
                w_last = w;
                w_max = fmax(w_max, w);
                in_dwell++;
            } else {
                assert_true(PROG.law.hold_weight == 0.0);
            }
        }
        assert_int_equal(PROG.phase, CRANE_PHASE_RETURN_TO_VESSEL);
        assert_int_equal(in_dwell, c.dwell_cycles);
        assert_true(fabs(w_max - (c.discharge_friction_aware ? 1.0 : 0.0)) < 1e-12);
        assert_true(w_last <= (1.0 / (double)c.ramp_cycles) + 1e-12); /* released before the return */
    }
}

/* HANDBACK's active hold (feedback on), a perfect plant (the measurement = this tick's reference in
 * the moves, at rest at the end point in DISCHARGE and HANDBACK): with the friction-aware hold the
 * correction is faded out from the hold's first scan to its last (exactly nothing added to the
 * feedforward), with the servo hold never; the other phases but DISCHARGE have no weight. */
static void test_hold_weight_in_handback(void **state)
{
    uint32_t pass;
    (void)state;
    for (pass = 0U; pass < 2U; pass++) {
        crane_program_config_t c = config();
        crane_program_outputs_t out;
        crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
        uint32_t in_hold = 0U;
        uint32_t k;
        c.feedback.enabled = true;
        c.discharge_friction_aware = (pass == 1U);
        assert_true(c.feedback.hold_cycles > 0U);
        assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_OK);
        scan(&c, 0.0, false, 0.0, &out);
        scan(&c, 0.0, true, 0.0, &out);
        assert_int_equal(PROG.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
        for (k = 0U; (k < 100000U) && ((PROG.phase != CRANE_PHASE_HANDBACK) || PROG.hold_active); k++) {
            crane_program_inputs_t in;
            const bool moving = (PROG.phase == CRANE_PHASE_TRANSFER_TO_HOPPER) ||
                                (PROG.phase == CRANE_PHASE_RETURN_TO_VESSEL);
            if (moving) {
                crane_setpoint_t sp;
                const double t = (double)(PROG.cycle - PROG.entry_cycle) * c.period;
                assert_int_equal(crane_machine_eval(PROG.active_machine, &PROG.plan.traj, t, CRANE_SIDE_RIGHT, &sp, &d),
                                 CRANE_OK);
                plant(&c, &in, sp.bridge.rope.xi[0], sp.bridge.rope.xi[1], 0.0);
                in.axis[CRANE_AXIS_HOIST].position = sp.bridge.rope.l[0];
                in.axis[CRANE_AXIS_ROPESENS].position = sp.payload.psi[0];
            } else if (PROG.phase == CRANE_PHASE_DISCHARGE) {
                plant(&c, &in, c.hopper_x, 0.0, c.hopper_z);
            } else {
                plant(&c, &in, c.end_x[0], 0.0, c.end_z[0]);
            }
            assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
            assert_int_equal(out.event.cause, CRANE_CAUSE_NONE);
            if ((PROG.phase == CRANE_PHASE_HANDBACK) && PROG.hold_active) {
                assert_true(PROG.law.hold_weight == (c.discharge_friction_aware ? 1.0 : 0.0));
                if (c.discharge_friction_aware) {
                    assert_true(out.fb_correction == 0.0);
                }
                in_hold++;
            } else if ((PROG.phase != CRANE_PHASE_DISCHARGE) && (PROG.phase != CRANE_PHASE_HANDBACK)) {
                assert_true(PROG.law.hold_weight == 0.0);
            } else {
                /* DISCHARGE: test_hold_weight_over_the_dwell; the manual hold has no correction */
            }
        }
        assert_int_equal(PROG.phase, CRANE_PHASE_HANDBACK);
        assert_int_equal(in_hold, c.feedback.hold_cycles);
    }
}

/* The bridge integral (bridge_integral = on) against a steady wind: in DISCHARGE at the hopper a
 * linear trolley-pendulum (m1 xi'' = F - m g psi, l psi'' = xi'' - g psi - F_w / m, the trolley
 * frictionless) takes the program's force with a steady 1 kN on the payload. The LQR alone leaves a
 * steady payload offset (its angle weight resists standing the trolley upwind); with the integral
 * the offset goes to a small share of it. */
static double wind_offset(bool integral)
{
    crane_program_config_t c = config();
    crane_program_outputs_t out;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    const double fw = 1000.0;
    const uint32_t sub = 10U;
    double xi;
    double xid = 0.0;
    double psi = 0.0;
    double psid = 0.0;
    double l;
    double m1;
    double m;
    uint32_t k;
    c.feedback.enabled = true;
    c.discharge_friction_aware = false;
    c.feedback.bridge_integral = integral;
    c.dwell_cycles = (uint32_t)(60.0 / c.period);
    m1 = c.transfer_machine.bridge.m1;
    m = c.transfer_machine.bridge.m;
    assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_OK);
    scan(&c, 0.0, false, 0.0, &out);
    scan(&c, 0.0, true, 0.0, &out);
    for (k = 0U; (k < 100000U) && (PROG.phase == CRANE_PHASE_TRANSFER_TO_HOPPER); k++) {
        crane_program_inputs_t in;
        crane_setpoint_t sp;
        const double t = (double)(PROG.cycle - PROG.entry_cycle) * c.period;
        assert_int_equal(crane_machine_eval(PROG.active_machine, &PROG.plan.traj, t, CRANE_SIDE_RIGHT, &sp, &d),
                         CRANE_OK);
        plant(&c, &in, sp.bridge.rope.xi[0], sp.bridge.rope.xi[1], 0.0);
        in.axis[CRANE_AXIS_HOIST].position = sp.bridge.rope.l[0];
        in.axis[CRANE_AXIS_ROPESENS].position = sp.payload.psi[0];
        assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
    }
    assert_int_equal(PROG.phase, CRANE_PHASE_DISCHARGE);
    xi = c.hopper_x;
    l = c.transfer_machine.bridge.zt - c.hopper_z;
    for (k = 0U; k < (uint32_t)(40.0 / c.period); k++) {
        crane_program_inputs_t in;
        uint32_t s;
        plant(&c, &in, xi, xid, c.hopper_z);
        in.axis[CRANE_AXIS_ROPESENS].position = psi;
        assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
        assert_int_equal(PROG.phase, CRANE_PHASE_DISCHARGE);
        assert_int_equal(out.event.cause, CRANE_CAUSE_NONE);
        for (s = 0U; s < sub; s++) {
            const double h = c.period / (double)sub;
            const double xidd = (out.effort[CRANE_AXIS_TROLLEY] - (m * c.g * psi)) / m1;
            const double psidd = (xidd - (c.g * psi) - (fw / m)) / l;
            xi += h * xid;
            xid += h * xidd;
            psi += h * psid;
            psid += h * psidd;
        }
    }
    print_message("bridge integral %s: payload offset %.4f m under a steady %.0f N wind\n", integral ? "on" : "off",
                  (xi - (l * psi)) - c.hopper_x, fw);
    return (xi - (l * psi)) - c.hopper_x;
}

static void test_bridge_integral(void **state)
{
    const double off = wind_offset(false);
    const double on = wind_offset(true);
    (void)state;
    assert_true(fabs(off) > 0.01);
    assert_true(fabs(on) < (0.1 * fabs(off)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_start_from_last_sample),
        cmocka_unit_test(test_bridge_integral),
        cmocka_unit_test(test_start_from_window_mean),
        cmocka_unit_test(test_start_window_too_long),
        cmocka_unit_test(test_hold_fade),
        cmocka_unit_test(test_hold_config_refusals),
        cmocka_unit_test(test_hold_weight_over_the_dwell),
        cmocka_unit_test(test_hold_weight_in_handback),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
