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
 * rate, interpolated gains), reference at rest, 1 deg of initial sway: within the hold time the sway
 * falls by 10x (the model is linear: a phase end at the 0.1 deg target is damped below the nominal
 * 0.01 deg), the trolley and the payload are brought within 1 cm, and the correction stays inside the
 * 60 kN drive limit at every rope length. (The noise design's regulator is slower than the previous
 * one, which damped 100x in 8 s but asked for ~82 kN at once for 1 deg at 21 m; docs/CONTROL.md.)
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
        assert_true(fabs(psi) < (0.1 * DEG));
        assert_true(fabs(xi) < 0.01);
        assert_true(fabs(x) < 0.01);
        /* the linear model has no limits: the correction itself inside the 60 kN drive limit */
        assert_true(fpk < 60000.0);
        /* a lighter payload than the design */
        sim_hold(lengths[n], 0.8, -1.0 * DEG, 0.0, &psi, &xi, &x, &fpk);
        print_message("l = %4.1f m, m x0.8, psi0 -1 deg: psi %.2e deg, xi %.2e m, x %.2e m, |dF| <= %.0f N\n",
                      lengths[n], psi / DEG, xi, x, fpk);
        assert_true(fabs(psi) < (0.1 * DEG));
        assert_true(fabs(xi) < 0.01);
        assert_true(fpk < 60000.0);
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

/* Harbour: the joint servo's inertias are the diagonal of the joint-space inertia with the payload
 * riding the sheave's vertical motion: against the kinetic energy of a joint rate (finite differences
 * of the sheave height), the jib body's inertia as lib states it (counterweight included), and the
 * servo's torque for a unit error = inertia w^2; bad input gives an error and no correction. */
static void test_harbour_joint_inertia(void **state)
{
    crane_machine_t m;
    crane_limits_t lim;
    crane_trajectory_request_t ex;
    const double phi = 1.2;
    const double th = 0.5;
    const double eps = 1e-6;
    double mj[2] = {0.0, 0.0};
    double dma = 1.0;
    double dmb = 1.0;
    crane_real_t jj = CRANE_R(0.0);
    crane_fb_ref_t ref;
    (void)state;
    memset(&ref, 0, sizeof(ref));
    assert_int_equal(crane_default_machine(CRANE_MACHINE_HARBOUR, &m, &lim, &ex), CRANE_OK);
    {
        crane_harbour_params_t p = m.harbour;
        p.m_cw = 40000.0;
        p.l_cw = 8.0;
        assert_int_equal(crane_harbour_jib_inertia(&p, &jj, NULL), CRANE_OK);
        assert_int_equal(crane_fb_harbour_joint_inertia(&p, phi, th, mj), CRANE_RT_OK);
        {
            /* C_z = z_A + l1 sin phi - l2 cos theta: the payload's share m (dC_z/dq)^2 */
            const double dzp = (p.l1 * (sin(phi + eps) - sin(phi - eps))) / (2.0 * eps);
            const double dzt = (-p.l2 * (cos(th + eps) - cos(th - eps))) / (2.0 * eps);
            const double m11 = (double)jj + (p.m2 * p.l1 * p.l1) + (p.m * dzp * dzp);
            const double m22 = p.J_c2 + (p.m2 * p.lc2 * p.lc2) + (p.m * dzt * dzt);
            assert_true(fabs(mj[0] - m11) < (1e-8 * m11));
            assert_true(fabs(mj[1] - m22) < (1e-8 * m22));
            /* never more than the payload at the full link length (the old sizing) */
            assert_true(mj[1] < (p.J_c2 + (p.m2 * p.lc2 * p.lc2) + (p.m * p.l2 * p.l2)));
            /* the counterweight is in: more than the jib's own inertia alone */
            assert_true(mj[0] > (p.J_A + (p.m2 * p.l1 * p.l1) + (p.m * dzp * dzp)));
        }
        ref.phi = phi;
        ref.theta = th;
        crane_fb_harbour_joint_servo(&p, 2.0, &ref, phi - 1e-3, 0.0, th - 1e-3, 0.0, &dma, &dmb);
        assert_true(fabs(dma - (mj[0] * 4.0 * 1e-3)) < (1e-9 * fabs(dma)));
        assert_true(fabs(dmb - (mj[1] * 4.0 * 1e-3)) < (1e-9 * fabs(dmb)));
        assert_int_equal(crane_fb_harbour_joint_inertia(NULL, phi, th, mj), CRANE_RT_E_NULL);
        assert_int_equal(crane_fb_harbour_joint_inertia(&p, phi, th, NULL), CRANE_RT_E_NULL);
        assert_int_equal(crane_fb_harbour_joint_inertia(&p, NAN, th, mj), CRANE_RT_E_CONFIG);
        p.l1 = -1.0; /* invalid parameters: no inertia, no correction */
        assert_int_equal(crane_fb_harbour_joint_inertia(&p, phi, th, mj), CRANE_RT_E_CONFIG);
        crane_fb_harbour_joint_servo(&p, 2.0, &ref, phi - 1e-3, 0.0, th - 1e-3, 0.0, &dma, &dmb);
        assert_true((dma == 0.0) && (dmb == 0.0));
        dmb = 1.0;
        crane_fb_harbour_joint_servo(&p, 2.0, &ref, phi - 1e-3, 0.0, th - 1e-3, 0.0, NULL, &dmb);
        assert_true(dmb == 1.0); /* nothing written without both outputs */
        assert_false(isfinite(crane_fb_harbour_equiv_mass(&p, phi, th)) != 0);
        {
            crane_feedback_config_t fc;
            crane_harbour_meas_t meas;
            crane_harbour_loop_t s;
            const double ff[2] = {0.0, 0.0};
            const double lm[2] = {1e7, 1e7};
            memset(&fc, 0, sizeof(fc));
            memset(&meas, 0, sizeof(meas));
            memset(&s, 0, sizeof(s));
            fc.harbour_integral = true;
            meas.phi = phi - 1e-3;
            meas.theta = th;
            meas.l = 20.0;
            dma = 1.0;
            dmb = 1.0;
            crane_fb_harbour_law(&p, &fc, 2.0, 0.02, &ref, &meas, ff, lm, &s, &dma, &dmb);
            assert_true((dma == 0.0) && (dmb == 0.0));
        }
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
    /* the harbour options' cross-field checks name the key, the value and the limit */
    c.feedback.harbour_integral = true;
    c.feedback.integral_bandwidth = 3.0; /* not below servo_bandwidth / 2 */
    assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(d.field, "control.integral_bandwidth"));
    assert_true(fabs(d.value - 3.0) < 1e-12);
    c.feedback.harbour_integral = false;
    c.feedback.harbour_cascade = true;
    c.feedback.sway_observer = 1.0 / c.period;
    assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(d.field, "control.sway_observer"));
    c.feedback.harbour_cascade = false;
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
    /* the cascade and the integral on (the angle without latency, as this plant sends it): against
     * the perfect plant they add nothing either */
    c.feedback.harbour_cascade = true;
    c.feedback.harbour_integral = true;
    c.feedback.sway_bandwidth = 0.8;
    c.feedback.sway_observer = 6.0;
    c.feedback.sway_latency = 0.0;
    c.feedback.integral_bandwidth = 0.6;
    assert_int_equal(crane_program_init(&PROG, &c, &d), CRANE_RT_OK);
    maxc = 0.0;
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
    assert_int_equal(PROG.phase, CRANE_PHASE_DISCHARGE);
    print_message("harbour perfect plant, cascade + integral: max |M - M_ff| = %.3g N m\n", maxc);
    assert_true(maxc < 1e-3);
}

/* ---------------------------------------------------------------- harbour: sway cascade, integral */

#define HN 16U /* closed-loop state of the harbour's linear test model (harbour_tick) */

/* The shipped harbour crane and [control] with both harbour options on. */
static void harbour_setup(crane_harbour_params_t *h, crane_feedback_config_t *fc, double *period, double *w)
{
    crane_machine_t m;
    crane_limits_t lim;
    crane_trajectory_request_t ex;
    assert_int_equal(crane_config_load(CRANE_SOURCE_DIR "/config/runtime.ini", &RCFG, &RERR), CRANE_RT_OK);
    assert_int_equal(crane_default_machine(CRANE_MACHINE_HARBOUR, &m, &lim, &ex), CRANE_OK);
    *h = m.harbour;
    *fc = RCFG.program.feedback;
    /* shipped off: the options change nothing unless configured */
    assert_false(fc->harbour_cascade);
    assert_false(fc->harbour_integral);
    fc->harbour_cascade = true;
    fc->harbour_integral = true;
    *period = RCFG.program.period;
    *w = RCFG.program.servo_bandwidth;
}

/* A level-luffing pose (sheave at z_A + tip_height) for a jib angle. */
static double harbour_theta(const crane_harbour_params_t *h, double phi)
{
    return acos(((h->l1 * sin(phi)) - h->tip_height) / h->l2);
}

/*
 * One scan of the linearised harbour crane about a pose at rest, independent of servo.c's model:
 * jib and lever with their full 2 x 2 inertia plus the payload riding the sheave's vertical motion
 * (the rope stiff lengthwise), loaded by the rope's horizontal pull at the sheave (-m g psi, through
 * J^T), the payload a pendulum under the sheave (gravity's stiffness of the jib not modelled);
 * the torques the law computed at the last scan are applied over this one (one cycle of latency),
 * integrated by RK4 (20 substeps). z: [dphi, phi', dtheta, theta', e_x, e_x', M_A, M_B (pending),
 * xh, vh, ec_prev, d, d', a, i_phi, i_theta].
 */
static void harbour_tick(const crane_harbour_params_t *h, const crane_feedback_config_t *fc, double period, double w,
                         double phi0, double th0, double l, double mass, const double z[HN], double zn[HN])
{
    const double j1 = h->l1 * sin(phi0);
    const double j2 = -h->l2 * cos(th0);
    /* the rope is stiff lengthwise: the payload rides the sheave's vertical motion dC_z = [jz1, jz2] dq */
    const double jz1 = h->l1 * cos(phi0);
    const double jz2 = h->l2 * sin(th0);
    const double m11 = h->J_A + (h->m2 * h->l1 * h->l1) + (mass * jz1 * jz1);
    const double m12 = (-h->m2 * h->lc2 * h->l1 * sin(phi0 - th0)) + (mass * jz1 * jz2);
    const double m22 = h->J_c2 + (h->m2 * h->lc2 * h->lc2) + (mass * jz2 * jz2);
    const double det = (m11 * m22) - (m12 * m12);
    const double ff[2] = {0.0, 0.0};
    const double lim[2] = {1e12, 1e12};
    crane_harbour_loop_t s;
    crane_harbour_meas_t meas;
    crane_fb_ref_t ref;
    double x[6];
    double dma = 0.0;
    double dmb = 0.0;
    uint32_t i;
    uint32_t n;
    (void)memset(&ref, 0, sizeof(ref));
    ref.phi = phi0;
    ref.theta = th0;
    (void)memset(&s, 0, sizeof(s));
    s.xh = z[8];
    s.vh = z[9];
    s.ec_prev = z[10];
    s.d = z[11];
    s.d_dot = z[12];
    s.a = z[13];
    s.i_phi = z[14];
    s.i_theta = z[15];
    s.primed = true;
    meas.phi = phi0 + z[0];
    meas.phi_dot = z[1];
    meas.theta = th0 + z[2];
    meas.theta_dot = z[3];
    meas.psi = asin(((j1 * z[0]) + (j2 * z[2]) - z[4]) / l);
    meas.l = l;
    crane_fb_harbour_law(h, fc, w, period, &ref, &meas, ff, lim, &s, &dma, &dmb);
    for (i = 0U; i < 6U; i++) {
        x[i] = z[i];
    }
    for (n = 0U; n < 20U; n++) {
        const double dt = period / 20.0;
        double k[4][6];
        uint32_t st;
        for (st = 0U; st < 4U; st++) {
            const double f = (st == 0U) ? 0.0 : ((st == 3U) ? 1.0 : 0.5);
            double y[6];
            for (i = 0U; i < 6U; i++) {
                y[i] = x[i] + ((st == 0U) ? 0.0 : (f * dt * k[st - 1U][i]));
            }
            {
                const double ec = (j1 * y[0]) + (j2 * y[2]);
                const double fx = -mass * h->g * (ec - y[4]) / l; /* the rope's pull on the sheave */
                const double ta = z[6] + (j1 * fx);
                const double tb = z[7] + (j2 * fx);
                k[st][0] = y[1];
                k[st][1] = ((m22 * ta) - (m12 * tb)) / det;
                k[st][2] = y[3];
                k[st][3] = ((m11 * tb) - (m12 * ta)) / det;
                k[st][4] = y[5];
                k[st][5] = h->g * (ec - y[4]) / l;
            }
        }
        for (i = 0U; i < 6U; i++) {
            x[i] += (dt / 6.0) * (k[0][i] + (2.0 * k[1][i]) + (2.0 * k[2][i]) + k[3][i]);
        }
    }
    for (i = 0U; i < 6U; i++) {
        zn[i] = x[i];
    }
    zn[6] = dma;
    zn[7] = dmb;
    zn[8] = s.xh;
    zn[9] = s.vh;
    zn[10] = s.ec_prev;
    zn[11] = s.d;
    zn[12] = s.d_dot;
    zn[13] = s.a;
    zn[14] = s.i_phi;
    zn[15] = s.i_theta;
}

/* ||M^N||^(1/N), N = 2^14, of the HN x HN closed-loop matrix (max-norm, renormalised squaring). */
static double harbour_radius(double m[HN][HN])
{
    double t[HN][HN];
    double lognorm = 0.0;
    uint32_t s;
    uint32_t i;
    uint32_t j;
    uint32_t k;
    for (s = 0U; s < 14U; s++) {
        double n = 0.0;
        for (i = 0U; i < HN; i++) {
            for (j = 0U; j < HN; j++) {
                double a = 0.0;
                for (k = 0U; k < HN; k++) {
                    a += m[i][k] * m[k][j];
                }
                t[i][j] = a;
                n = fmax(n, fabs(a));
            }
        }
        assert_true(n > 0.0);
        lognorm = (2.0 * lognorm) + log(n);
        for (i = 0U; i < HN; i++) {
            for (j = 0U; j < HN; j++) {
                m[i][j] = t[i][j] / n;
            }
        }
    }
    return exp(lognorm / 16384.0);
}

/* Closed-loop eigenvalues inside the unit circle over the schedule: rope lengths 8 .. 34 m, jib
 * angles from the vessel to the hopper (outreach 32.4 .. 12 m), payload the empty grab (the
 * return's design) and the full one, nominal and +50 % (the transfer's design), 10 and 20 ms scans; cascade and integral on, the cascade only, the
 * integral only, and neither. Each column of the one-scan map from a small perturbation of one state (the law is linear
 * about rest). Without the cascade nothing damps the pendulum (its modes stay on the unit circle:
 * the joint servo alone leaves the sway undamped), so there the joint loop is checked with the
 * payload's swing cut out (the pendulum states' columns zero: the joints' own closed loop). */
static void test_harbour_cascade_stable(void **state)
{
    crane_harbour_params_t h;
    crane_feedback_config_t fc;
    double w;
    const double lengths[5] = {8.0, 14.0, 20.0, 28.0, 34.0};
    const double phis[4] = {0.8, 0.95, 1.1, 1.322}; /* outreach 32.4, 27.6, 21.8, 12.0 m: vessel to hopper */
    const double masses[3] = {0.2, 1.0, 1.5}; /* the shipped empty grab (5 t) to 1.5x the full one */
    double shipped_period;
    double worst = 0.0;
    uint32_t fails = 0U;
    uint32_t a;
    uint32_t b;
    uint32_t c;
    uint32_t opt;
    (void)state;
    harbour_setup(&h, &fc, &shipped_period, &w);
    (void)shipped_period;
    for (opt = 0U; opt < 8U; opt++) {
        crane_feedback_config_t f = fc;
        const double period = (opt < 4U) ? 0.01 : 0.02; /* the runtime's scans: 10 ms and the demo's 20 ms */
        f.harbour_cascade = ((opt % 4U) < 2U);
        f.harbour_integral = ((opt % 2U) == 0U);
        for (a = 0U; a < 5U; a++) {
            for (b = 0U; b < 4U; b++) {
                for (c = 0U; c < 3U; c++) {
                    /* the hopper pose at 20 ms too: the joint servo sized on the payload's vertical
                     * arm has margin there (it had none with the payload at the full lever length) */
                    const double phi0 = phis[b];
                    const double th0 = harbour_theta(&h, phi0);
                    crane_harbour_params_t hd = h;
                    const double scale[HN] = {1e-6, 1e-6, 1e-6, 1e-6, 1e-5, 1e-5, 1e2, 1e2,
                                              1e-5, 1e-5, 1e-5, 1e-5, 1e-5, 1e-5, 1e-6, 1e-6};
                    double m[HN][HN];
                    uint32_t i;
                    uint32_t j;
                    double rho;
                    assert_true(fabs(cos(phi0 - th0)) > h.min_cos_gamma);
                    hd.m = (c == 0U) ? (masses[0] * h.m) : h.m;
                    for (j = 0U; j < HN; j++) {
                        double z[HN] = {0.0};
                        double zn[HN];
                        z[j] = scale[j];
                        /* the plant's payload masses[c] x; the law designs with the phase's machine:
                         * the empty grab's on the return, the full grab's (25 t) otherwise */
                        harbour_tick(&hd, &f, period, w, phi0, th0, lengths[a], masses[c] * h.m, z, zn);
                        for (i = 0U; i < HN; i++) {
                            /* the states of an option that is off are never updated (eigenvalue 1 of
                             * a state that influences nothing): left out */
                            const bool unused = ((j >= 8U) && (j < 14U) && !f.harbour_cascade) ||
                                                ((j >= 14U) && !f.harbour_integral) ||
                                                (((j == 4U) || (j == 5U)) && !f.harbour_cascade);
                            m[i][j] = unused ? 0.0 : (zn[i] / scale[j]);
                        }
                    }
                    rho = harbour_radius(m);
                    worst = fmax(worst, rho);
                    if (!(rho < 0.9999)) {
                        print_message("harbour: not stable at l %.1f m, phi %.2f, mass x%.1f, option %u: %.6f\n",
                                      lengths[a], phi0, masses[c], (unsigned)opt, rho);
                    }
                    fails += (rho < 0.9999) ? 0U : 1U;
                }
            }
        }
    }
    print_message("harbour: worst spectral radius over the schedule and options %.6f\n", worst);
    assert_int_equal(fails, 0U);
}

/* At rest with zero error and zero sway, the cascade's correction and the integral stay exactly 0. */
static void test_harbour_cascade_rest(void **state)
{
    crane_harbour_params_t h;
    crane_feedback_config_t fc;
    double period;
    double w;
    double z[HN] = {0.0};
    double zn[HN];
    uint32_t k;
    uint32_t i;
    (void)state;
    harbour_setup(&h, &fc, &period, &w);
    for (k = 0U; k < 500U; k++) {
        harbour_tick(&h, &fc, period, w, 0.8, harbour_theta(&h, 0.8), 25.0, h.m, z, zn);
        for (i = 0U; i < HN; i++) {
            z[i] = zn[i];
        }
    }
    for (i = 0U; i < HN; i++) {
        assert_true(z[i] == 0.0);
    }
    /* and the reference correction is zero on the first (priming) tick of a transfer */
    {
        crane_harbour_loop_t s;
        crane_harbour_sway_gains_t g;
        (void)memset(&s, 0, sizeof(s));
        assert_int_equal(crane_fb_harbour_sway_gains(h.g, 25.0, period, fc.sway_bandwidth, fc.sway_observer, &g),
                         CRANE_RT_OK);
        crane_fb_harbour_sway_step(&s, &g, period, 0.0, 0.0);
        assert_true((s.d == 0.0) && (s.d_dot == 0.0) && (s.a == 0.0));
    }
}

/* The cascade damps a sway: 1 deg at 25 m (the payload 44 cm off the sheave), payload +20 %, on the
 * linear model above: below 0.01 deg and 1 cm within 20 s. */
static void test_harbour_cascade_damps(void **state)
{
    crane_harbour_params_t h;
    crane_feedback_config_t fc;
    double period;
    double w;
    double z[HN] = {0.0};
    double zn[HN];
    const double l = 25.0;
    uint32_t k;
    uint32_t i;
    (void)state;
    harbour_setup(&h, &fc, &period, &w);
    z[4] = -l * sin(DEG); /* payload behind the sheave: psi = +1 deg */
    z[8] = z[4];           /* the observer primed with the measurement */
    for (k = 0U; k < (uint32_t)(20.0 / period); k++) {
        harbour_tick(&h, &fc, period, w, 0.8, harbour_theta(&h, 0.8), l, 1.2 * h.m, z, zn);
        for (i = 0U; i < HN; i++) {
            z[i] = zn[i];
        }
    }
    {
        const double ec = (h.l1 * sin(0.8) * z[0]) - (h.l2 * cos(harbour_theta(&h, 0.8)) * z[2]);
        const double psi = (ec - z[4]) / l;
        print_message("harbour cascade: 1 deg at 25 m -> %.4f deg, payload %.4f m after 20 s\n", psi / DEG, z[4]);
        assert_true(fabs(psi) < (0.01 * DEG));
        assert_true(fabs(z[4]) < 0.01);
    }
}

/* Anti-windup: the integral stops growing while the effort is at the drive limit in the error's
 * direction, resumes when the error reverses, and never asks for more than the limit alone. */
static void test_harbour_anti_windup(void **state)
{
    double integral = 0.0;
    const double gain = 1e6;  /* N m per rad s */
    const double limit = 5e6; /* N m */
    double out = 0.0;
    uint32_t k;
    (void)state;
    /* below the limit: integrates */
    out = crane_fb_integral_step(&integral, 0.01, 0.02, gain, 1e6, limit);
    assert_true(integral > 0.0);
    assert_true(fabs(out - (gain * integral)) < 1e-9);
    /* at the limit, error pushing further: frozen */
    {
        const double before = integral;
        for (k = 0U; k < 1000U; k++) {
            out = crane_fb_integral_step(&integral, 0.01, 0.02, gain, limit, limit);
        }
        assert_true(integral == before);
        for (k = 0U; k < 1000U; k++) {
            out = crane_fb_integral_step(&integral, -0.01, 0.02, gain, -limit - (gain * integral), limit);
        }
        assert_true(integral == before); /* at the negative limit, error negative: frozen too */
    }
    /* at the limit, error pulling back: integrates (unwinds) */
    {
        const double before = integral;
        out = crane_fb_integral_step(&integral, -0.01, 0.02, gain, limit, limit);
        assert_true(integral < before);
    }
    /* the integral's own effort is bounded by the limit */
    for (k = 0U; k < 100000U; k++) {
        out = crane_fb_integral_step(&integral, 1.0, 0.02, gain, 0.0 - (gain * integral), limit);
    }
    assert_true(fabs(out) <= limit);
    assert_true(isfinite(out) != 0);
    /* through the harbour law: with the feedforward at the jib's limit and the jib low, the jib's
     * integral does not move */
    {
        crane_harbour_params_t h;
        crane_feedback_config_t fc;
        double period;
        double w;
        crane_harbour_loop_t s;
        crane_harbour_meas_t meas;
        crane_fb_ref_t ref;
        const double lim[2] = {2e7, 2e7};
        const double ff[2] = {2e7, 0.0};
        double dma;
        double dmb;
        harbour_setup(&h, &fc, &period, &w);
        fc.harbour_cascade = false;
        (void)memset(&s, 0, sizeof(s));
        (void)memset(&ref, 0, sizeof(ref));
        ref.phi = 0.8;
        ref.theta = harbour_theta(&h, 0.8);
        meas.phi = 0.8 - 1e-3; /* drooped: the servo asks for more torque */
        meas.phi_dot = 0.0;
        meas.theta = ref.theta;
        meas.theta_dot = 0.0;
        meas.psi = 0.0;
        meas.l = 25.0;
        for (k = 0U; k < 100U; k++) {
            crane_fb_harbour_law(&h, &fc, w, period, &ref, &meas, ff, lim, &s, &dma, &dmb);
        }
        assert_true(s.i_phi == 0.0);
        assert_true(s.i_theta == 0.0);
        /* without the feedforward at the limit it integrates */
        {
            const double ff0[2] = {0.0, 0.0};
            crane_fb_harbour_law(&h, &fc, w, period, &ref, &meas, ff0, lim, &s, &dma, &dmb);
            assert_true(s.i_phi > 0.0);
        }
    }
}

/* Bad arguments: gains refuse a rope length <= 0, a non-finite value, a pole too fast for the
 * scan; the mapping refuses the singular pose. */
static void test_harbour_cascade_args(void **state)
{
    crane_harbour_sway_gains_t g;
    crane_harbour_params_t h;
    crane_feedback_config_t fc;
    double period;
    double w;
    double dp;
    double dt;
    (void)state;
    harbour_setup(&h, &fc, &period, &w);
    assert_int_equal(crane_fb_harbour_sway_gains(9.81, 0.0, 0.02, 0.8, 6.0, &g), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_fb_harbour_sway_gains(9.81, NAN, 0.02, 0.8, 6.0, &g), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_fb_harbour_sway_gains(9.81, 25.0, 0.02, 0.8, 60.0, &g), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_fb_harbour_sway_gains(9.81, 25.0, 0.02, 0.8, 6.0, NULL), CRANE_RT_E_NULL);
    assert_int_equal(crane_fb_harbour_sway_gains(9.81, 25.0, 0.02, 0.8, 6.0, &g), CRANE_RT_OK);
    assert_int_equal(crane_fb_harbour_sheave_to_joints(&h, 0.8, 0.8 + (0.5 * 3.14159265358979323846), 1.0, &dp, &dt),
                     CRANE_RT_E_PLAN);
    assert_int_equal(crane_fb_harbour_sheave_to_joints(&h, 0.8, harbour_theta(&h, 0.8), 1.0, &dp, &dt), CRANE_RT_OK);
    /* the joint motion moves the sheave horizontally by 1 m, its height by 0 (to first order) */
    {
        const double th = harbour_theta(&h, 0.8);
        const double dx = (h.l1 * sin(0.8) * dp) - (h.l2 * cos(th) * dt);
        const double dz = (h.l1 * cos(0.8) * dp) + (h.l2 * sin(th) * dt);
        assert_true(fabs(dx - 1.0) < 1e-12);
        assert_true(fabs(dz) < 1e-12);
    }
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
        cmocka_unit_test(test_harbour_joint_inertia),
        cmocka_unit_test(test_harbour_program),
        cmocka_unit_test(test_harbour_cascade_stable),
        cmocka_unit_test(test_harbour_cascade_rest),
        cmocka_unit_test(test_harbour_cascade_damps),
        cmocka_unit_test(test_harbour_anti_windup),
        cmocka_unit_test(test_harbour_cascade_args),
    };
    if ((argc > 1) && (strcmp(argv[1], "--print-gains") == 0)) {
        return print_gains();
    }
    return cmocka_run_group_tests(tests, NULL, NULL);
}
