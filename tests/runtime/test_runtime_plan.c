/*
 * tc = auto and [cycle] programme (craneruntime/plan.h, docs/RUNTIME.md "tc = auto"): the shortest
 * tc the search finds passes every check the phase entry makes and tc - CRANE_RT_TC_AUTO_STEP does
 * not; the utilisation margin lets a start point 5 cm off still pass; the smooth programme sends
 * continuous setpoints; the configuration accepts auto and refuses what it cannot run.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "craneruntime/config.h"
#include "craneruntime/plan.h"
#include "craneruntime/program.h"

#include "shipped_text.h"

static crane_runtime_config_t RCFG;
static crane_config_errors_t RERR;
static char RUNTIME_TEXT[TEXT_MAX];
static char CRANE_TEXT[TEXT_MAX];
static char EDITED[TEXT_MAX];

/* The shipped runtime.ini with kind, the programme and both phase times replaced (extra: appended
 * lines of [cycle], or ""), loaded with the shipped crane.ini. */
static crane_rt_status_t load(const char *kind, const char *programme, const char *tc, const char *extra)
{
    const char *cycle = strstr(RUNTIME_TEXT, "[cycle]\n");
    const char *safety = strstr(RUNTIME_TEXT, "[safety]\n");
    char machine[128];
    assert_non_null(cycle);
    assert_non_null(safety);
    (void)snprintf(machine, sizeof(machine), "[machine]\nkind = %s\ncrane = crane.ini\n", kind);
    /* [cycle] rewritten: the shipped keys but for the replaced ones, then ours */
    (void)snprintf(EDITED, sizeof(EDITED),
                   "%s%.*s[cycle]\nhopper_x = 9.0\nhopper_z = 8.0\nend_x0 = 0.0\nend_z0 = 0.0\nend_x1 = 0.0\n"
                   "end_z1 = -2.0\nend_x2 = 0.0\nend_z2 = -4.0\ntransfer_tc = %s\nreturn_tc = %s\n"
                   "programme = %s\nempty_grab_mass = 5000.0\n%s\n%s",
                   machine, (int)(cycle - strstr(RUNTIME_TEXT, "[runtime]")), strstr(RUNTIME_TEXT, "[runtime]"),
                   tc, tc, programme, extra, safety);
    if (strcmp(kind, "harbour") == 0) {
        /* the harbour crane's own hopper: crane.ini's xk, zk (the derived default) */
        char *h = strstr(EDITED, "hopper_x = 9.0\nhopper_z = 8.0\n");
        assert_non_null(h);
        (void)memset(h, ' ', strlen("hopper_x = 9.0\nhopper_z = 8.0"));
    }
    return crane_config_load_strings(EDITED, CRANE_TEXT, &RCFG, &RERR);
}

/* The phase entry of the transfer from (x0, z0) after the handover, from a zero hold value. */
static crane_rt_status_t plan_at(const crane_program_config_t *c, double x0, double z0, double tc,
                                 crane_rt_plan_t *plan, crane_diag_t *d)
{
    static crane_rt_law_t law;
    crane_rt_supervision_t sv;
    crane_program_outputs_t last;
    int32_t detail = -1;
    const crane_rt_phase_request_t rq = {CRANE_DIRECTION_TO_HOPPER, x0, z0, c->hopper_x, c->hopper_z, tc, true};
    (void)memset(&sv, 0, sizeof(sv));
    (void)memset(&last, 0, sizeof(last));
    return crane_rt_plan_phase(c, crane_rt_machine_of(c->kind), &c->transfer_machine, &sv, &last, &rq, plan, &law,
                               d, &detail);
}

static double shortest(const crane_program_config_t *c, double x0, double z0, uint32_t *checks)
{
    crane_rt_supervision_t sv;
    crane_program_outputs_t last;
    crane_rt_plan_t plan;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    int32_t detail = -1;
    const crane_rt_phase_request_t rq = {CRANE_DIRECTION_TO_HOPPER, x0, z0, c->hopper_x, c->hopper_z,
                                         CRANE_RT_TC_AUTO, true};
    (void)memset(&sv, 0, sizeof(sv));
    (void)memset(&last, 0, sizeof(last));
    assert_int_equal(crane_rt_plan_shortest(c, crane_rt_machine_of(c->kind), &c->transfer_machine, &sv, &last, &rq,
                                            &plan, checks, &d, &detail),
                     CRANE_RT_OK);
    return plan.traj.request.tc;
}

/* The search's cost in evaluations: a descriptor that counts its law's evals (the tick checks); lib's
 * grid check adds CHECK_INTERVALS (2000) per candidate. Each candidate's tc is at most twice the tc
 * found (the scan doubles, the bisection stays inside its bracket), so the ticks are bounded by
 * CRANE_RT_TC_AUTO_CHECKS * (2 tc / period + 2); the instructions: tc_auto_cost.sh (callgrind). */
static const crane_rt_machine_t *COUNTED;
static uint32_t EVALS;
static crane_status_t counting_eval(const crane_program_config_t *cfg, const crane_machine_t *params,
                                    const crane_rt_plan_t *plan, double t, crane_program_outputs_t *out,
                                    crane_fb_ref_t *ref)
{
    EVALS++;
    return COUNTED->eval(cfg, params, plan, t, out, ref);
}

static void cost(const char *kind)
{
    crane_rt_machine_t m;
    crane_rt_supervision_t sv;
    crane_program_outputs_t last;
    crane_rt_plan_t plan;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    int32_t detail = -1;
    uint32_t checks = 0U;
    const crane_program_config_t *c = &RCFG.program;
    assert_int_equal(load(kind, "smooth", "auto", ""), CRANE_RT_OK);
    {
        const crane_rt_phase_request_t rq = {CRANE_DIRECTION_TO_HOPPER, 0.0, 0.0, c->hopper_x, c->hopper_z,
                                             CRANE_RT_TC_AUTO, true};
        COUNTED = crane_rt_machine_of(c->kind);
        m = *COUNTED;
        m.eval = &counting_eval;
        EVALS = 0U;
        (void)memset(&sv, 0, sizeof(sv));
        (void)memset(&last, 0, sizeof(last));
        assert_int_equal(crane_rt_plan_shortest(c, &m, &c->transfer_machine, &sv, &last, &rq, &plan, &checks, &d,
                                                &detail),
                         CRANE_RT_OK);
    }
    print_message("%s: %u candidates, %u tick evaluations (+ %u of lib's grid)\n", kind, (unsigned)checks,
                  (unsigned)EVALS, (unsigned)(checks * 2000U));
    assert_true(checks <= CRANE_RT_TC_AUTO_CHECKS);
    assert_true((double)EVALS <= ((double)CRANE_RT_TC_AUTO_CHECKS * ((2.0 * plan.traj.request.tc / c->period) + 2.0)));
}

/* [control] hoist_lag (docs/CONTROL.md "Hoist lag"): a hoist whose speed loop lags its setpoint by
 * tau, with its position loop on the length setpoint (the plant's hoist law, sim_plant/params.py
 * HoistParams: l'' = (v_set + kp (l_set - l) - l') / tau), tracks the planned rope length with an
 * error of about tau |l''| / kp when it gets the planned speed (e'' tau + e' + kp e = tau l_set''),
 * and closer when the setpoint leads by tau l'' (then the scan's hold is what is left). Both machines, the smooth programme at 20 s
 * (the transfer's lift and its blends); the plan and its checks are the phase entry's. */
static double hoist_tracking(const char *kind, const char *lag, double tau, double kp, double *vmax)
{
    crane_rt_plan_t plan;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    const crane_program_config_t *c = &RCFG.program;
    char *ctl;
    double l = 0.0;
    double ld = 0.0;
    double worst = 0.0;
    uint32_t k;
    uint32_t n;
    assert_int_equal(load(kind, "smooth", "20.0", ""), CRANE_RT_OK);
    ctl = strstr(EDITED, "\n[control]\n");
    assert_non_null(ctl);
    {
        static char with_lag[TEXT_MAX];
        (void)snprintf(with_lag, sizeof(with_lag), "%.*s\n[control]\nhoist_lag = %s\n%s", (int)(ctl - EDITED), EDITED,
                       lag, &ctl[11]);
        assert_int_equal(crane_config_load_strings(with_lag, CRANE_TEXT, &RCFG, &RERR), CRANE_RT_OK);
    }
    assert_int_equal(plan_at(c, 0.0, 0.0, 20.0, &plan, &d), CRANE_RT_OK);
    n = (uint32_t)lround(plan.traj.request.tc / c->period);
    for (k = 0U; k <= n; k++) {
        crane_program_outputs_t out;
        const double t = (double)k * c->period;
        uint32_t j;
        (void)memset(&out, 0, sizeof(out));
        assert_int_equal(crane_rt_machine_of(c->kind)->eval(c, &c->transfer_machine, &plan, t, &out, NULL), CRANE_OK);
        if (k == 0U) {
            l = out.hoist_length;
        }
        worst = fmax(worst, fabs(l - out.hoist_length));
        *vmax = fmax(*vmax, fabs(out.hoist_speed));
        for (j = 0U; j < 100U; j++) { /* the scan's setpoints held, 100 Euler steps */
            const double h = c->period / 100.0;
            const double ldd = (out.hoist_speed + (kp * (out.hoist_length - l)) - ld) / tau;
            l += h * ld;
            ld += h * ldd;
        }
    }
    return worst;
}

static void test_hoist_lag(void **state)
{
    static const char *const kinds[2] = {"bridge", "harbour"};
    uint32_t m;
    (void)state;
    for (m = 0U; m < 2U; m++) {
        double vmax = 0.0;
        const double plain = hoist_tracking(kinds[m], "0.0", 0.1, 2.0, &vmax);
        const double led = hoist_tracking(kinds[m], "0.1", 0.1, 2.0, &vmax);
        print_message("%s: rope length error, tau 0.1 s, kp 2/s: %.4f m with the planned speed, %.4f m led by "
                      "hoist_lag = 0.1 s (max |l'| %.3f m/s)\n", kinds[m], plain, led, vmax);
        /* what the lead cannot remove is the scan's hold: the length setpoint held over a scan lags
         * the plan by up to |l'| T, which the position loop answers with about that much error */
        assert_true(led < (0.5 * plain));
        assert_true(led <= (vmax * RCFG.program.period));
    }
    /* the range: refused naming the key */
    assert_int_equal(load("bridge", "smooth", "20.0", ""), CRANE_RT_OK);
    {
        static char bad[TEXT_MAX];
        char *ctl = strstr(EDITED, "\n[control]\n");
        assert_non_null(ctl);
        (void)snprintf(bad, sizeof(bad), "%.*s\n[control]\nhoist_lag = 1.5\n%s", (int)(ctl - EDITED), EDITED, &ctl[11]);
        assert_int_equal(crane_config_load_strings(bad, CRANE_TEXT, &RCFG, &RERR), CRANE_RT_E_CONFIG);
        print_message("%s\n", RERR.text[0]);
        assert_non_null(strstr(RERR.text[0], "hoist_lag"));
    }
    { /* and the program's own check, for a configuration built without the file */
        static crane_program_t prog;
        crane_program_config_t c = RCFG.program;
        crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
        c.hoist_lag = -0.1;
        assert_int_equal(crane_program_init(&prog, &c, &d), CRANE_RT_E_CONFIG);
        assert_non_null(d.field);
        assert_non_null(strstr(d.field, "control.hoist_lag"));
        c.hoist_lag = 0.1;
        assert_int_equal(crane_program_init(&prog, &c, &d), CRANE_RT_OK);
    }
}

static void test_cost_bridge(void **state)
{
    (void)state;
    cost("bridge");
}

static void test_cost_harbour(void **state)
{
    (void)state;
    cost("harbour");
}

/* Every limit the search scales, scaled by m: the explicit plan at tc passes these too. */
static crane_program_config_t scaled(const crane_program_config_t *c, double m)
{
    crane_program_config_t s = *c;
    uint32_t i;
    for (i = 0U; i < (uint32_t)CRANE_LIMIT_COUNT; i++) {
        s.limits.max[i] *= m;
    }
    s.force_rate *= m;
    s.torque_rate *= m;
    s.hoist_accel *= m;
    return s;
}

static void tight(const char *kind, const char *programme)
{
    crane_rt_plan_t plan;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    uint32_t checks = 0U;
    double tc;
    assert_int_equal(load(kind, programme, "auto", "utilisation_margin = 1.0"), CRANE_RT_OK);
    assert_true(RCFG.program.transfer_tc == CRANE_RT_TC_AUTO);
    tc = shortest(&RCFG.program, 0.0, 0.0, &checks);
    print_message("%s %s: shortest tc %.2f s after %u checks\n", kind, programme, tc, (unsigned)checks);
    assert_true(checks <= CRANE_RT_TC_AUTO_CHECKS);
    assert_true((tc > 1.0) && (tc < 60.0));
    /* on the grid, accepted by every check of an explicit phase entry, and tc - step refused */
    assert_true(fabs((tc / CRANE_RT_TC_AUTO_STEP) - round(tc / CRANE_RT_TC_AUTO_STEP)) < 1e-6);
    assert_int_equal(plan_at(&RCFG.program, 0.0, 0.0, tc, &plan, &d), CRANE_RT_OK);
    assert_int_equal(plan_at(&RCFG.program, 0.0, 0.0, tc - CRANE_RT_TC_AUTO_STEP, &plan, &d), CRANE_RT_E_PLAN);
    assert_non_null(d.field);
    print_message("  tc - 0.01 s refused: %s = %g outside [%g, %g]\n", d.field, d.value, d.min, d.max);
    /* the whole cycle through plan_phase with auto gives the same tc */
    assert_int_equal(plan_at(&RCFG.program, 0.0, 0.0, CRANE_RT_TC_AUTO, &plan, &d), CRANE_RT_OK);
    assert_true(plan.traj.request.tc == tc);
}

static void test_tight_bridge_paper(void **state)
{
    (void)state;
    tight("bridge", "paper");
}

static void test_tight_bridge_smooth(void **state)
{
    (void)state;
    tight("bridge", "smooth");
}

static void test_tight_harbour_paper(void **state)
{
    (void)state;
    tight("harbour", "paper");
}

static void test_tight_harbour_smooth(void **state)
{
    (void)state;
    tight("harbour", "smooth");
}

/* With the margin 0.95 the plan uses at most 95 % of every limit, and a start point 5 cm off the
 * declared one (the tc planned from the declared point, the phase planned from the measured one)
 * still passes every check. */
static void margin(const char *kind)
{
    static const double OFF[4][2] = {{0.05, 0.0}, {-0.05, 0.0}, {0.0, 0.05}, {0.0, -0.05}};
    crane_rt_plan_t plan;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    crane_program_config_t s;
    uint32_t checks = 0U;
    uint32_t i;
    double tc;
    assert_int_equal(load(kind, "smooth", "auto", "utilisation_margin = 0.95"), CRANE_RT_OK);
    tc = shortest(&RCFG.program, 0.0, 0.0, &checks);
    s = scaled(&RCFG.program, 0.95);
    assert_int_equal(plan_at(&s, 0.0, 0.0, tc, &plan, &d), CRANE_RT_OK);
    for (i = 0U; i < 4U; i++) {
        assert_int_equal(plan_at(&RCFG.program, OFF[i][0], OFF[i][1], tc, &plan, &d), CRANE_RT_OK);
    }
    print_message("%s smooth, margin 0.95: tc %.2f s; 5 cm off in x and z accepted\n", kind, tc);
}

static void test_margin_bridge(void **state)
{
    (void)state;
    margin("bridge");
}

static void test_margin_harbour(void **state)
{
    (void)state;
    margin("harbour");
}

/* programme = smooth: what the program sends starts and ends at rest (force continuous at 0 and
 * tc), its first step below the per-scan rate limit; the paper's steps. Bridge, feedback off:
 * the program's outputs are the law's eval (docs/CONTROL.md). */
static void test_smooth_continuous(void **state)
{
    static const char *const PROGRAMME[2] = {"paper", "smooth"};
    double first[2] = {0.0, 0.0};
    uint32_t p;
    (void)state;
    for (p = 0U; p < 2U; p++) {
        crane_rt_plan_t plan;
        crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
        crane_program_outputs_t o0;
        crane_program_outputs_t o1;
        crane_program_outputs_t oe;
        const crane_rt_machine_t *m = NULL;
        double tc;
        double dt;
        assert_int_equal(load("bridge", PROGRAMME[p], "auto", ""), CRANE_RT_OK);
        m = crane_rt_machine_of(RCFG.program.kind);
        dt = RCFG.program.period;
        assert_int_equal(plan_at(&RCFG.program, 0.0, 0.0, CRANE_RT_TC_AUTO, &plan, &d), CRANE_RT_OK);
        assert_true(plan.traj.programme == ((p == 0U) ? CRANE_PROGRAMME_PAPER : CRANE_PROGRAMME_SMOOTH));
        tc = plan.traj.request.tc;
        (void)memset(&o0, 0, sizeof(o0));
        o1 = o0;
        oe = o0;
        assert_int_equal(m->eval(&RCFG.program, &RCFG.program.transfer_machine, &plan, 0.0, &o0, NULL), CRANE_OK);
        assert_int_equal(m->eval(&RCFG.program, &RCFG.program.transfer_machine, &plan, dt, &o1, NULL), CRANE_OK);
        assert_int_equal(m->eval(&RCFG.program, &RCFG.program.transfer_machine, &plan, tc - 1e-9, &oe, NULL),
                         CRANE_OK);
        first[p] = fabs(o0.effort[CRANE_AXIS_TROLLEY]);
        print_message("%s: F_d(0) = %g N, F_d(dt) - F_d(0) = %g N, F_d(tc-) = %g N (rate limit %g N per scan)\n",
                      PROGRAMME[p], o0.effort[CRANE_AXIS_TROLLEY],
                      o1.effort[CRANE_AXIS_TROLLEY] - o0.effort[CRANE_AXIS_TROLLEY], oe.effort[CRANE_AXIS_TROLLEY],
                      RCFG.program.force_rate * dt);
        if (p == 1U) {
            const double step = RCFG.program.force_rate * dt;
            /* continuous at 0 and tc: both ends at the hold value 0 up to a small part of one scan's step */
            assert_true(fabs(o0.effort[CRANE_AXIS_TROLLEY]) < (1e-3 * step));
            assert_true(fabs(oe.effort[CRANE_AXIS_TROLLEY]) < (1e-3 * step));
            assert_true(fabs(o1.effort[CRANE_AXIS_TROLLEY] - o0.effort[CRANE_AXIS_TROLLEY]) < step);
        }
    }
    /* the paper's force steps at 0 by far more than the smooth one's */
    assert_true(first[0] > (1e3 * fmax(first[1], 1e-3)));
}

/* The keys: auto parses, a word that is not auto is refused naming "or auto"; the program check
 * refuses a margin outside (0, 1] with auto and a smooth tc below the programme's shortest. */
static void test_config_keys(void **state)
{
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    crane_program_config_t c;
    (void)state;
    assert_int_equal(load("bridge", "smooth", "auto", ""), CRANE_RT_OK);
    assert_true(RCFG.program.return_tc == CRANE_RT_TC_AUTO);
    assert_true(RCFG.program.programme == CRANE_PROGRAMME_SMOOTH);
    assert_true(RCFG.program.utilisation_margin == 0.95);
    assert_int_equal(load("bridge", "paper", "automatic", ""), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(RERR.text[0], "transfer_tc"));
    assert_non_null(strstr(RERR.text[0], "or auto"));
    assert_int_equal(load("bridge", "paper", "0.5", ""), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(RERR.text[0], "outside the allowed range [1, 600] s or auto"));
    assert_int_equal(load("bridge", "cubic", "20", ""), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(RERR.text[0], "programme"));
    assert_int_equal(load("bridge", "paper", "auto", "utilisation_margin = 1.2"), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(RERR.text[0], "utilisation_margin"));
    assert_int_equal(load("bridge", "paper", "20", ""), CRANE_RT_OK);
    assert_true(RCFG.program.programme == CRANE_PROGRAMME_PAPER);
    c = RCFG.program;
    c.transfer_tc = CRANE_RT_TC_AUTO;
    c.utilisation_margin = 0.0;
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "cycle.utilisation_margin");
    c = RCFG.program;
    c.programme = CRANE_PROGRAMME_SMOOTH;
    c.transfer_tc = 1.5;
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "cycle.transfer_tc");
    assert_true(d.min == CRANE_SMOOTH_TC_MIN);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_config_keys),
        cmocka_unit_test(test_tight_bridge_paper),
        cmocka_unit_test(test_tight_bridge_smooth),
        cmocka_unit_test(test_tight_harbour_paper),
        cmocka_unit_test(test_tight_harbour_smooth),
        cmocka_unit_test(test_margin_bridge),
        cmocka_unit_test(test_margin_harbour),
        cmocka_unit_test(test_smooth_continuous),
        cmocka_unit_test(test_cost_bridge),
        cmocka_unit_test(test_cost_harbour),
        cmocka_unit_test(test_hoist_lag),
    };
    read_text(CRANE_SOURCE_DIR "/config/runtime.ini", RUNTIME_TEXT);
    read_text(CRANE_SOURCE_DIR "/config/crane.ini", CRANE_TEXT);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
