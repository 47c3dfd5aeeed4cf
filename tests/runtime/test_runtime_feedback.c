/*
 * cmocka tests of the tracking feedback (runtime/src/feedback.c, docs/CONTROL.md): the DARE
 * solution and its residual, closed-loop stability over the gain table, the interpolation, a
 * closed-loop simulation of the linear model with a heavier payload than the design, and the
 * program with the feedback off (bit-identical to the feedforward) and on (active hold, the
 * existing limit reaction for an excessive correction).
 *
 * `test_runtime_feedback --print-gains` prints the gains of config/runtime.ini's weights for the
 * shipped bridge at 9 m and 21 m (bench/control_margins.py --c-gains compares them).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "craneopt/defaults.h"
#include "craneruntime/config.h"
#include "craneruntime/feedback.h"
#include "craneruntime/program.h"
#include "craneruntime/servo.h"
#include "craneruntime/wire_limits.h"

#define NZ CRANE_FB_NZ
#define DEG (3.14159265358979323846 / 180.0)

static crane_runtime_config_t RCFG;
static crane_config_errors_t RERR;

/* The shipped configuration (feedback switched on here). */
static void shipped(crane_feedback_config_t *fc, crane_fb_model_t *mdl)
{
    assert_int_equal(crane_config_load(CRANE_SOURCE_DIR "/config/runtime.ini", &RCFG, &RERR), CRANE_RT_OK);
    *fc = RCFG.program.feedback;
    fc->enabled = true;
    mdl->m1 = RCFG.program.transfer_machine.bridge.m1;
    mdl->m = RCFG.program.transfer_machine.bridge.m;
    mdl->g = RCFG.program.g;
    mdl->l = 17.0;
    mdl->period = RCFG.program.period;
    mdl->f_scale = RCFG.program.limits.max[CRANE_LIMIT_DRIVE_FORCE];
}

static void mul(double a[NZ][NZ], double b[NZ][NZ], double c[NZ][NZ])
{
    uint32_t i;
    uint32_t j;
    uint32_t k;
    for (i = 0U; i < NZ; i++) {
        for (j = 0U; j < NZ; j++) {
            double s = 0.0;
            for (k = 0U; k < NZ; k++) {
                s += a[i][k] * b[k][j];
            }
            c[i][j] = s;
        }
    }
}

static double maxabs(double a[NZ][NZ])
{
    double m = 0.0;
    uint32_t i;
    uint32_t j;
    for (i = 0U; i < NZ; i++) {
        for (j = 0U; j < NZ; j++) {
            m = fmax(m, fabs(a[i][j]));
        }
    }
    return m;
}

/* Closed loop Az - Bz K and an upper estimate of its spectral radius, ||M^N||^(1/N), N = 2^14. */
static double spectral_radius_estimate(const crane_fb_model_t *mdl, const double k[NZ])
{
    double az[NZ][NZ];
    double bz[NZ];
    double m[NZ][NZ];
    double t[NZ][NZ];
    double lognorm = 0.0;
    uint32_t i;
    uint32_t j;
    uint32_t s;
    assert_int_equal(crane_fb_augmented(mdl, az, bz), CRANE_RT_OK);
    for (i = 0U; i < NZ; i++) {
        for (j = 0U; j < NZ; j++) {
            m[i][j] = az[i][j] - (bz[i] * k[j]);
        }
    }
    /* repeated squaring with renormalisation: log ||M^(2^s)|| */
    for (s = 0U; s < 14U; s++) {
        double n;
        mul(m, m, t);
        n = maxabs(t);
        assert_true(n > 0.0);
        lognorm = (2.0 * lognorm) + log(n);
        for (i = 0U; i < NZ; i++) {
            for (j = 0U; j < NZ; j++) {
                m[i][j] = t[i][j] / n;
            }
        }
    }
    return exp(lognorm / 16384.0);
}

static void test_dare_residual(void **state)
{
    crane_feedback_config_t fc;
    crane_fb_model_t mdl;
    const double lengths[4] = {2.0, 9.0, 17.0, 21.0};
    uint32_t n;
    (void)state;
    shipped(&fc, &mdl);
    for (n = 0U; n < 4U; n++) {
        double az[NZ][NZ];
        double bz[NZ];
        double q[NZ][NZ];
        double p[NZ][NZ];
        double k[NZ];
        double res[NZ][NZ];
        double r = 0.0;
        double pb[NZ];
        double bpb;
        uint32_t i;
        uint32_t j;
        uint32_t a;
        uint32_t b;
        mdl.l = lengths[n];
        assert_int_equal(crane_fb_design(&fc, &mdl, k, p), CRANE_RT_OK);
        assert_int_equal(crane_fb_augmented(&mdl, az, bz), CRANE_RT_OK);
        assert_int_equal(crane_fb_weights(&fc, &mdl, q, &r), CRANE_RT_OK);
        /* residual of A'PA - A'PB (R + B'PB)^-1 B'PA + Q - P, relative to |P| */
        for (i = 0U; i < NZ; i++) {
            pb[i] = 0.0;
            for (j = 0U; j < NZ; j++) {
                pb[i] += p[i][j] * bz[j];
            }
        }
        bpb = 0.0;
        for (i = 0U; i < NZ; i++) {
            bpb += bz[i] * pb[i];
        }
        for (i = 0U; i < NZ; i++) {
            for (j = 0U; j < NZ; j++) {
                double apa = 0.0;
                double apb_i = 0.0;
                double apb_j = 0.0;
                for (a = 0U; a < NZ; a++) {
                    apb_i += az[a][i] * pb[a];
                    apb_j += az[a][j] * pb[a];
                    for (b = 0U; b < NZ; b++) {
                        apa += az[a][i] * p[a][b] * az[b][j];
                    }
                }
                res[i][j] = apa - ((apb_i * apb_j) / (r + bpb)) + q[i][j] - p[i][j];
            }
        }
        assert_true((maxabs(res) / maxabs(p)) < 1e-9);
        /* the gain is the one of this P */
        for (j = 0U; j < NZ; j++) {
            double kj = 0.0;
            for (a = 0U; a < NZ; a++) {
                kj += pb[a] * az[a][j];
            }
            assert_true(fabs((kj / (r + bpb)) - k[j]) <= (1e-12 * (fabs(k[j]) + 1e-6)));
        }
    }
}

static void test_stable_over_table(void **state)
{
    crane_feedback_config_t fc;
    crane_fb_model_t mdl;
    crane_fb_table_t tab;
    uint32_t i;
    (void)state;
    shipped(&fc, &mdl);
    assert_int_equal(crane_fb_table_build(&fc, &mdl, 9.0, 21.0, &tab), CRANE_RT_OK);
    assert_true(tab.valid);
    assert_true(tab.l[0] == 9.0);
    assert_true(tab.l[CRANE_FB_TABLE - 1U] == 21.0);
    for (i = 0U; i < CRANE_FB_TABLE; i++) {
        crane_fb_model_t pt = mdl;
        double rho;
        pt.l = tab.l[i];
        rho = spectral_radius_estimate(&pt, tab.k[i]);
        assert_true(rho < 0.999);
        /* and with the 20 % heavier / lighter true payload */
        pt.m = 1.2 * mdl.m;
        assert_true(spectral_radius_estimate(&pt, tab.k[i]) < 0.999);
        pt.m = 0.8 * mdl.m;
        assert_true(spectral_radius_estimate(&pt, tab.k[i]) < 0.999);
    }
    /* one repeated point */
    assert_int_equal(crane_fb_table_build(&fc, &mdl, 12.0, 12.0, &tab), CRANE_RT_OK);
    assert_true(tab.l[3] == 12.0);
    assert_int_equal(crane_fb_table_build(&fc, &mdl, 12.0, 11.0, &tab), CRANE_RT_E_PLAN);
    mdl.m1 = NAN;
    assert_int_equal(crane_fb_table_build(&fc, &mdl, 9.0, 21.0, &tab), CRANE_RT_E_PLAN);
}

static void test_interpolation(void **state)
{
    crane_feedback_config_t fc;
    crane_fb_model_t mdl;
    crane_fb_table_t tab;
    double k0[NZ];
    double k1[NZ];
    double slope[NZ];
    uint32_t i;
    uint32_t j;
    (void)state;
    shipped(&fc, &mdl);
    assert_int_equal(crane_fb_table_build(&fc, &mdl, 9.0, 21.0, &tab), CRANE_RT_OK);
    /* at the grid points: the table; outside: clamped */
    for (i = 0U; i < CRANE_FB_TABLE; i++) {
        crane_fb_gains(&tab, tab.l[i], k0);
        for (j = 0U; j < NZ; j++) {
            assert_true(fabs(k0[j] - tab.k[i][j]) <= (1e-12 * fabs(tab.k[i][j])));
        }
    }
    crane_fb_gains(&tab, 1.0, k0);
    crane_fb_gains(&tab, 30.0, k1);
    for (j = 0U; j < NZ; j++) {
        assert_true(k0[j] == tab.k[0][j]);
        assert_true(k1[j] == tab.k[CRANE_FB_TABLE - 1U][j]);
        slope[j] = 0.0;
    }
    /* continuous: Lipschitz with the largest table slope, on a fine sweep through every joint */
    for (i = 0U; (i + 1U) < CRANE_FB_TABLE; i++) {
        for (j = 0U; j < NZ; j++) {
            slope[j] = fmax(slope[j], fabs(tab.k[i + 1U][j] - tab.k[i][j]) / (tab.l[i + 1U] - tab.l[i]));
        }
    }
    crane_fb_gains(&tab, 8.0, k0);
    for (i = 1U; i <= 14000U; i++) {
        const double l = 8.0 + (1e-3 * (double)i);
        crane_fb_gains(&tab, l, k1);
        for (j = 0U; j < NZ; j++) {
            assert_true(fabs(k1[j] - k0[j]) <= ((slope[j] * 1e-3 * (1.0 + 1e-9)) + 1e-15));
            k0[j] = k1[j];
        }
    }
    /* the scheduled gain at an intermediate length is close to the gain designed there */
    {
        crane_fb_model_t pt = mdl;
        double kd[NZ];
        pt.l = 14.3;
        assert_int_equal(crane_fb_design(&fc, &pt, kd, NULL), CRANE_RT_OK);
        crane_fb_gains(&tab, 14.3, k0);
        for (j = 0U; j < NZ; j++) {
            assert_true(fabs(k0[j] - kd[j]) <= (0.02 * (fabs(kd[j]) + 1e-3)));
        }
    }
}

/*
 * The linear model (exact ZOH, the true payload 20 % heavier than the design), one cycle of
 * latency, the controller exactly as the runtime runs it (crane_fb_step: measured angle, filtered
 * rate, interpolated gains), reference at rest: 1 deg of initial sway is damped below 0.01 deg and
 * the trolley and the payload brought within 1 cm within the hold time.
 */
static void sim_hold(double l, double mass_factor, double psi0, double xi0, double *psi_end, double *xi_end,
                     double *x_end, double *f_peak)
{
    crane_feedback_config_t fc;
    crane_fb_model_t mdl;
    crane_fb_model_t truth;
    crane_feedback_t fb;
    crane_fb_ref_t ref = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    double az[NZ][NZ];
    double bz[NZ];
    double x[4] = {0.0, 0.0, 0.0, 0.0};
    double applied = 0.0; /* u of the cycle before (scaled) */
    uint32_t k;
    uint32_t i;
    uint32_t hold;
    shipped(&fc, &mdl);
    hold = fc.hold_cycles;
    (void)memset(&fb, 0, sizeof(fb));
    assert_int_equal(crane_fb_table_build(&fc, &mdl, 9.0, 21.0, &fb.table), CRANE_RT_OK);
    crane_fb_reset(&fb);
    truth = mdl;
    truth.m = mass_factor * mdl.m;
    truth.l = l;
    assert_int_equal(crane_fb_augmented(&truth, az, bz), CRANE_RT_OK);
    x[0] = xi0;
    x[2] = psi0;
    *f_peak = 0.0;
    for (k = 0U; k < hold; k++) {
        const double df = crane_fb_step(&fb, &fc, mdl.period, &ref, x[0], x[1], x[2], l);
        double xn[4];
        *f_peak = fmax(*f_peak, fabs(df));
        /* the plant applies the previous cycle's setpoint during this cycle */
        for (i = 0U; i < 4U; i++) {
            xn[i] = (az[i][0] * x[0]) + (az[i][1] * x[1]) + (az[i][2] * x[2]) + (az[i][3] * x[3]) +
                    (az[i][4] * applied);
        }
        applied = df / mdl.f_scale;
        (void)memcpy(x, xn, sizeof(x));
    }
    *psi_end = x[2];
    *xi_end = x[0];
    *x_end = x[0] - (l * x[2]);
}

static void test_closed_loop_heavier_payload(void **state)
{
    const double lengths[3] = {9.0, 15.0, 21.0};
    uint32_t n;
    (void)state;
    for (n = 0U; n < 3U; n++) {
        double psi = 0.0;
        double xi = 0.0;
        double x = 0.0;
        double fpk = 0.0;
        sim_hold(lengths[n], 1.2, 1.0 * DEG, 0.0, &psi, &xi, &x, &fpk);
        print_message("l = %4.1f m, m x1.2, psi0 1 deg: psi %.2e deg, xi %.2e m, x %.2e m, |dF| <= %.0f N\n",
                      lengths[n], psi / DEG, xi, x, fpk);
        assert_true(fabs(psi) < (0.01 * DEG));
        assert_true(fabs(xi) < 0.01);
        assert_true(fabs(x) < 0.01);
        /* the linear model has no limits; inside the 60 kN drive limit up to 15 m (1 deg at 21 m puts
         * the payload 37 cm off and asks for ~ 82 kN at once: in the program a setpoint-limit trip) */
        if (lengths[n] < 16.0) {
            assert_true(fpk < 60000.0);
        }
        /* a lighter payload than the design damps a little slower (0.01 deg after ~6.1 s at 21 m) */
        sim_hold(lengths[n], 0.8, -1.0 * DEG, 0.0, &psi, &xi, &x, &fpk);
        print_message("l = %4.1f m, m x0.8, psi0 -1 deg: psi %.2e deg, xi %.2e m, x %.2e m, |dF| <= %.0f N\n",
                      lengths[n], psi / DEG, xi, x, fpk);
        assert_true(fabs(psi) < (0.02 * DEG));
        assert_true(fabs(xi) < 0.01);
    }
}

/* ---- the program ------------------------------------------------------------------------ */

static crane_program_t PROG;

static void program_config(crane_program_config_t *c, bool feedback)
{
    crane_feedback_config_t fc;
    crane_fb_model_t mdl;
    shipped(&fc, &mdl);
    *c = RCFG.program;
    c->feedback = fc;
    c->feedback.enabled = feedback;
}

static void healthy(crane_program_inputs_t *in, double xi, double xid, double l, double psi)
{
    uint32_t a;
    (void)memset(in, 0, sizeof(*in));
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        in->node[a].received = true;
        in->node[a].heartbeat = true;
        in->node[a].nmt_state = 5U;
    }
    in->axis[CRANE_AXIS_TROLLEY].valid = true;
    in->axis[CRANE_AXIS_TROLLEY].position = xi;
    in->axis[CRANE_AXIS_TROLLEY].velocity = xid;
    in->axis[CRANE_AXIS_HOIST].valid = true;
    in->axis[CRANE_AXIS_HOIST].position = l;
    in->axis[CRANE_AXIS_ROPESENS].valid = true;
    in->axis[CRANE_AXIS_ROPESENS].position = psi;
    in->rope_angle_valid = true;
}

/* Drives the program through a transfer with the measurement = the reference (a perfect plant);
 * returns the number of steps until DISCHARGE. With check_ff, every force equals the planner's. */
static uint32_t run_transfer(const crane_program_config_t *c, bool check_ff, double *max_corr)
{
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    crane_diag_t d;
    crane_trajectory_request_t rq;
    crane_trajectory_t traj;
    crane_setpoint_t sp;
    uint32_t k;
    const double l0 = c->transfer_machine.bridge.zt;
    assert_int_equal(crane_program_init(&PROG, c, &d), CRANE_RT_OK);
    healthy(&in, 0.0, 0.0, l0, 0.0);
    assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
    rq.x0 = 0.0;
    rq.z0 = 0.0;
    rq.xk = c->hopper_x;
    rq.zk = c->hopper_z;
    rq.tc = c->transfer_tc;
    rq.g = c->g;
    rq.direction = CRANE_DIRECTION_TO_HOPPER;
    assert_int_equal(crane_trajectory_solve(&rq, &traj, &d), CRANE_OK);
    in.cmd.kind = CRANE_CMD_START;
    in.cmd.x0 = 0.0;
    in.cmd.z0 = 0.0;
    in.cmd.end_point = 0U;
    *max_corr = 0.0;
    for (k = 0U; k < 5000U; k++) {
        assert_int_equal(crane_machine_eval(&c->transfer_machine, &traj, (double)k * c->period, CRANE_SIDE_RIGHT,
                                            &sp, &d),
                         CRANE_OK);
        if (k > 0U) {
            /* perfect plant: the measurement at this SYNC = the reference of this tick */
            healthy(&in, sp.bridge.rope.xi[0], sp.bridge.rope.xi[1], sp.bridge.rope.l[0], sp.payload.psi[0]);
        }
        assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
        if (out.phase != (uint8_t)CRANE_PHASE_TRANSFER_TO_HOPPER) {
            break;
        }
        if (check_ff) {
            /* the paper's force plus the documented friction feedforward on the reference speed:
             * Coulomb coeff (m1 + m) g with a linear sign ramp over +-1 cm/s, plus viscous */
            const double v = sp.bridge.rope.xi[1];
            const double sgn = fmax(-1.0, fmin(1.0, v / 0.01));
            const double fr = (c->friction_coeff * (c->transfer_machine.bridge.m1 + c->transfer_machine.bridge.m) *
                               c->g * sgn) + (c->friction_viscous * v);
            if (fr == 0.0) {
                assert_true(out.effort[CRANE_AXIS_TROLLEY] == sp.bridge.Fd); /* bit-identical */
            } else {
                assert_true(fabs(out.effort[CRANE_AXIS_TROLLEY] - (sp.bridge.Fd + fr)) <= 1e-9 * (1.0 + fabs(fr)));
            }
            assert_true(out.fb_correction == 0.0);
        }
        *max_corr = fmax(*max_corr, fabs(out.fb_correction));
    }
    return k;
}

static void test_feedback_off_is_feedforward(void **state)
{
    crane_program_config_t c;
    double mc = 0.0;
    uint32_t n;
    (void)state;
    program_config(&c, false);
    assert_true(c.friction_coeff > 0.0); /* the shipped configuration compensates friction */
    n = run_transfer(&c, true, &mc);
    assert_int_equal(n, 2000U);
    assert_int_equal(PROG.phase, CRANE_PHASE_DISCHARGE);
    assert_true(mc == 0.0);
    /* without friction terms the outputs are the planner's, bit for bit */
    c.friction_coeff = 0.0;
    c.friction_viscous = 0.0;
    n = run_transfer(&c, true, &mc);
    assert_int_equal(n, 2000U);
}

static void test_feedback_on_cycle_and_hold(void **state)
{
    crane_program_config_t c;
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    double mc = 0.0;
    uint32_t n;
    uint32_t k;
    uint32_t hold_steps = 0U;
    (void)state;
    program_config(&c, true);
    n = run_transfer(&c, false, &mc);
    assert_int_equal(n, 2000U);
    assert_int_equal(PROG.phase, CRANE_PHASE_DISCHARGE);
    assert_true(PROG.law.fb.table.valid);
    /* perfect tracking: no correction beyond rounding */
    print_message("perfect plant: max |dF| = %.3g N\n", mc);
    assert_true(mc < 1.0);
    /* the rest of the cycle at the end points, measurement at rest */
    healthy(&in, c.hopper_x, 0.0, c.transfer_machine.bridge.zt - c.hopper_z, 0.0);
    for (k = 0U; (k < 20000U) && (PROG.phase == CRANE_PHASE_DISCHARGE); k++) {
        assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
    }
    assert_int_equal(PROG.phase, CRANE_PHASE_RETURN_TO_VESSEL);
    for (k = 0U; (k < 20000U) && (PROG.phase == CRANE_PHASE_RETURN_TO_VESSEL); k++) {
        /* perfect plant on the return: the measurement = this tick's reference */
        crane_setpoint_t sp;
        crane_diag_t d;
        const double t = (double)(PROG.cycle - PROG.entry_cycle) * c.period;
        assert_int_equal(crane_machine_eval(&c.return_machine, &PROG.plan.traj, t, CRANE_SIDE_RIGHT, &sp, &d), CRANE_OK);
        healthy(&in, sp.bridge.rope.xi[0], sp.bridge.rope.xi[1], sp.bridge.rope.l[0], sp.payload.psi[0]);
        assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
        assert_int_equal(out.event.cause, CRANE_CAUSE_NONE);
    }
    assert_int_equal(PROG.phase, CRANE_PHASE_HANDBACK);
    /* HANDBACK: active hold (automatic, drives on, a correction against the sway), then manual.
     * The plant: the linear model about the end point, 20 % heavier than the design, residual sway
     * 0.02 deg appearing at the entry, the program's force applied one cycle late. */
    {
        crane_fb_model_t truth;
        double az[NZ][NZ];
        double bz[NZ];
        double x[4] = {0.0, 0.0, 0.02 * DEG, 0.0};
        double applied = 0.0;
        const double l = c.transfer_machine.bridge.zt;
        uint32_t i;
        truth.m1 = c.transfer_machine.bridge.m1;
        truth.m = 1.2 * c.return_machine.bridge.m;
        truth.g = c.g;
        truth.l = l;
        truth.period = c.period;
        truth.f_scale = 1.0; /* input in N */
        assert_int_equal(crane_fb_augmented(&truth, az, bz), CRANE_RT_OK);
        while ((PROG.phase == CRANE_PHASE_HANDBACK) && (hold_steps < 20000U)) {
            double xn[4];
            healthy(&in, x[0], x[1], l, x[2]);
            assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
            for (i = 0U; i < 4U; i++) {
                xn[i] = (az[i][0] * x[0]) + (az[i][1] * x[1]) + (az[i][2] * x[2]) + (az[i][3] * x[3]) +
                        (az[i][4] * applied);
            }
            applied = (out.mode == CRANE_WIRE_MODE_AUTOMATIC) ? out.effort[CRANE_AXIS_TROLLEY] : 0.0;
            (void)memcpy(x, xn, sizeof(x));
            if (out.mode == CRANE_WIRE_MODE_AUTOMATIC) {
                hold_steps++;
                assert_true(out.enable);
                assert_true(fabs(out.fb_correction) > 0.0);
            }
        }
        print_message("HANDBACK hold: sway 0.02 deg -> %.2e deg, trolley %.2e m after %u cycles\n", x[2] / DEG, x[0],
                      hold_steps);
        assert_true(fabs(x[2]) < (0.002 * DEG));
        assert_true(fabs(x[0]) < 0.01);
    }
    assert_int_equal(hold_steps + 1U, c.feedback.hold_cycles); /* + the entry tick (in the loop above) */
    assert_int_equal(PROG.phase, CRANE_PHASE_WAIT_HANDOVER);
}

/* A correction beyond the drive limit is not clamped: the program's limit check trips. */
static void test_excessive_correction_trips(void **state)
{
    crane_program_config_t c;
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    double mc = 0.0;
    uint32_t k;
    (void)state;
    program_config(&c, true);
    c.transfer_tc = 20.0;
    (void)run_transfer(&c, false, &mc);
    assert_int_equal(PROG.phase, CRANE_PHASE_DISCHARGE);
    /* a 0.5 m trolley position error at the hopper: K_x ~ 3e5 N/m asks for ~ 150 kN */
    healthy(&in, c.hopper_x + 0.5, 0.0, c.transfer_machine.bridge.zt - c.hopper_z, 0.0);
    for (k = 0U; (k < 10U) && (PROG.phase == CRANE_PHASE_DISCHARGE); k++) {
        assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
    }
    assert_int_equal(PROG.phase, CRANE_PHASE_SAFE_STOP);
    assert_true((PROG.cause == CRANE_CAUSE_SETPOINT_LIMIT) || (PROG.cause == CRANE_CAUSE_SETPOINT_RATE));
    assert_int_equal(out.event.detail, (int32_t)CRANE_AXIS_TROLLEY);
}

static void test_config_check(void **state)
{
    crane_program_config_t c;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    (void)state;
    program_config(&c, true);
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_OK);
    c.feedback.r_force = 0.0;
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "control.r_force");
    c.feedback.enabled = false; /* off: the weights are not used */
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_OK);
    program_config(&c, true);
    c.feedback.q_position = NAN;
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "control.q_position");
}

/* Harbour: the Jacobian transpose against finite differences of C_x, the equivalent mass. */
static void test_harbour_mapping(void **state)
{
    crane_machine_t m;
    crane_limits_t lim;
    crane_trajectory_request_t ex;
    const double phi = 0.8;
    const double th = 0.3;
    const double h = 1e-6;
    double dma = 0.0;
    double dmb = 0.0;
    double meq;
    (void)state;
    assert_int_equal(crane_default_machine(CRANE_MACHINE_HARBOUR, &m, &lim, &ex), CRANE_OK);
    {
        const crane_harbour_params_t *p = &m.harbour;
        /* central differences of C_x = x_A - l1 cos phi - l2 sin theta */
        const double dphi = ((p->l1 * cos(phi - h)) - (p->l1 * cos(phi + h))) / (2.0 * h);
        const double dth = ((p->l2 * sin(th - h)) - (p->l2 * sin(th + h))) / (2.0 * h);
        crane_fb_harbour_torques(p, phi, th, 1000.0, &dma, &dmb);
        assert_true(fabs(dma - (1000.0 * dphi)) < (1e-5 * fabs(dma)));
        assert_true(fabs(dmb - (1000.0 * dth)) < (1e-5 * fabs(dmb)));
        meq = crane_fb_harbour_equiv_mass(p, phi, th);
        assert_true(isfinite(meq) != 0);
        assert_true(meq > 0.0);
        print_message("harbour: equivalent sheave mass at phi 0.8, theta 0.3: %.0f kg\n", meq);
    }
}

/* Harbour: the sway feedback is refused (not validated); with it off, a transfer against a perfect
 * plant (measured joints = the reference) runs through to DISCHARGE and the joint servo adds
 * nothing to the feedforward. */
static void test_harbour_program(void **state)
{
    crane_program_config_t c;
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    crane_diag_t d;
    crane_trajectory_request_t rq;
    crane_trajectory_t traj;
    crane_setpoint_t sp;
    crane_trajectory_request_t ex;
    uint32_t k;
    uint32_t a;
    double maxc = 0.0;
    (void)state;
    (void)memset(&c, 0, sizeof(c));
    program_config(&c, true);
    c.kind = CRANE_MACHINE_HARBOUR;
    c.servo_bandwidth = 6.0;
    assert_int_equal(crane_default_machine(CRANE_MACHINE_HARBOUR, &c.transfer_machine, &c.limits, &ex), CRANE_OK);
    c.return_machine = c.transfer_machine;
    c.return_machine.harbour.m = 10000.0;
    c.g = ex.g;
    c.hopper_x = ex.x0 + ex.xk;
    c.hopper_z = ex.z0 + ex.zk;
    /* the harbour crane's sway feedback is not validated: refused, naming the key */
    assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(d.field, "control.feedback"));
    /* feedback off: the joint servo; with a perfect plant it adds nothing to the feedforward */
    c.feedback.enabled = false;
    assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_OK);
    rq.x0 = 0.0;
    rq.z0 = 0.0;
    rq.xk = c.hopper_x;
    rq.zk = c.hopper_z;
    rq.tc = c.transfer_tc;
    rq.g = c.g;
    rq.direction = CRANE_DIRECTION_TO_HOPPER;
    assert_int_equal(crane_trajectory_solve(&rq, &traj, &d), CRANE_OK);
    (void)memset(&in, 0, sizeof(in));
    for (k = 0U; k < 5000U; k++) {
        /* the START is step 1: the transfer's tick j = k - 1 */
        const double t = (k > 0U) ? ((double)(k - 1U) * c.period) : 0.0;
        assert_int_equal(crane_machine_eval(&c.transfer_machine, &traj, t, CRANE_SIDE_RIGHT, &sp, &d), CRANE_OK);
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            in.node[a].received = true;
            in.node[a].heartbeat = true;
            in.node[a].nmt_state = 5U;
            in.axis[a].valid = true;
        }
        in.axis[CRANE_AXIS_SLEW].position = sp.harbour.phi[0];
        in.axis[CRANE_AXIS_SLEW].velocity = sp.harbour.phi[1];
        in.axis[CRANE_AXIS_LUFF].position = sp.harbour.theta[0];
        in.axis[CRANE_AXIS_LUFF].velocity = sp.harbour.theta[1];
        in.axis[CRANE_AXIS_HOIST].position = sp.harbour.rope.l[0];
        in.axis[CRANE_AXIS_ROPESENS].position = sp.payload.psi[0];
        in.rope_angle_valid = true;
        in.cmd.kind = (k == 1U) ? CRANE_CMD_START : CRANE_CMD_NONE;
        assert_int_equal(crane_program_step(&PROG, &in, &out), CRANE_RT_OK);
        if ((k > 1U) && (out.phase != (uint8_t)CRANE_PHASE_TRANSFER_TO_HOPPER)) {
            break;
        }
        if (k > 1U) {
            maxc = fmax(maxc, fmax(fabs(out.effort[CRANE_AXIS_SLEW] - sp.harbour.M_A), fabs(out.effort[CRANE_AXIS_LUFF] - sp.harbour.M_B)));
        }
    }
    if (PROG.phase != CRANE_PHASE_DISCHARGE) {
        print_message("harbour: phase %d cause %d at step %u\n", (int)PROG.phase, (int)PROG.cause, (unsigned)k);
    }
    assert_int_equal(PROG.phase, CRANE_PHASE_DISCHARGE);
    print_message("harbour perfect plant: max |M - M_ff| = %.3g N m\n", maxc);
    assert_true(maxc < 1e-3); /* N m, of ~1e7: rounding of the servo's zero */
}

static int print_gains(void)
{
    crane_feedback_config_t fc;
    crane_fb_model_t mdl;
    const double lengths[2] = {9.0, 21.0};
    uint32_t n;
    uint32_t j;
    if (crane_config_load(CRANE_SOURCE_DIR "/config/runtime.ini", &RCFG, &RERR) != CRANE_RT_OK) {
        return 1;
    }
    fc = RCFG.program.feedback;
    mdl.m1 = RCFG.program.transfer_machine.bridge.m1;
    mdl.m = RCFG.program.transfer_machine.bridge.m;
    mdl.g = RCFG.program.g;
    mdl.period = RCFG.program.period;
    mdl.f_scale = RCFG.program.limits.max[CRANE_LIMIT_DRIVE_FORCE];
    for (n = 0U; n < 2U; n++) {
        double k[NZ];
        mdl.l = lengths[n];
        if (crane_fb_design(&fc, &mdl, k, NULL) != CRANE_RT_OK) {
            return 1;
        }
        double m[CRANE_FB_NX][CRANE_FB_NY];
        uint32_t i;
        if (crane_fb_observer(&fc, &mdl, m) != CRANE_RT_OK) {
            return 1;
        }
        (void)printf("l = %.3f m  K =", mdl.l);
        for (j = 0U; j < NZ; j++) {
            (void)printf(" %.10e", k[j]);
        }
        (void)printf("\nl = %.3f m  M =", mdl.l);
        for (i = 0U; i < CRANE_FB_NX; i++) {
            for (j = 0U; j < CRANE_FB_NY; j++) {
                (void)printf(" %.10e", m[i][j]);
            }
        }
        (void)printf("\n");
    }
    return 0;
}

int main(int argc, char **argv)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dare_residual),
        cmocka_unit_test(test_stable_over_table),
        cmocka_unit_test(test_interpolation),
        cmocka_unit_test(test_closed_loop_heavier_payload),
        cmocka_unit_test(test_feedback_off_is_feedforward),
        cmocka_unit_test(test_feedback_on_cycle_and_hold),
        cmocka_unit_test(test_excessive_correction_trips),
        cmocka_unit_test(test_config_check),
        cmocka_unit_test(test_harbour_mapping),
        cmocka_unit_test(test_harbour_program),
    };
    if ((argc > 1) && (strcmp(argv[1], "--print-gains") == 0)) {
        return print_gains();
    }
    return cmocka_run_group_tests(tests, NULL, NULL);
}
