/*
 * cmocka tests of the classic reference moves (runtime/src/shaper.c, craneruntime/shaper.h):
 * boundary conditions of the trapezoid, the shapers' defining property on the linear pendulum
 * (zero residual sway at the design rope length), ZVD's robustness against ZV's, and the input
 * errors. The pendulum is integrated independently of the shaper's formulas (RK4 on
 * l psi'' = xi'' - g psi with the move's acceleration), so the sway checks do not restate them.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "craneruntime/shaper.h"

#define G 9.81
#define assert_double_equal(a, b, eps) assert_true(fabs((a) - (b)) <= (eps))
#define TWO_PI 6.283185307179586

static void eval(const crane_shaped_move_t *mv, double t, double *x, double *v, double *a)
{
    assert_int_equal(crane_shaped_move_eval(mv, t, x, v, a), CRANE_RT_OK);
}

static void test_trapezoid_boundaries(void **state)
{
    (void)state;
    const crane_reference_t kinds[3] = {CRANE_REF_TRAPEZOID, CRANE_REF_ZV, CRANE_REF_ZVD};
    for (uint32_t k = 0U; k < 3U; k++) {
        crane_shaped_move_t mv;
        double x = 0.0;
        double v = 0.0;
        double a = 0.0;
        assert_int_equal(crane_shaped_move_init(&mv, kinds[k], 1.5, -7.5, 20.0, 13.0, G, NULL), CRANE_RT_OK);
        eval(&mv, 0.0, &x, &v, &a);
        assert_double_equal(x, 1.5, 1e-12);
        assert_double_equal(v, 0.0, 1e-12);
        eval(&mv, 20.0, &x, &v, &a);   /* ends exactly at the phase time */
        assert_double_equal(x, -7.5, 1e-9);
        assert_double_equal(v, 0.0, 1e-9);
        assert_double_equal(a, 0.0, 1e-9);
        eval(&mv, 25.0, &x, &v, &a);
        assert_double_equal(x, -7.5, 1e-12);
        eval(&mv, -1.0, &x, &v, &a);
        assert_double_equal(x, 1.5, 1e-12);
        /* continuity of x and v on a fine grid; v never changes sign; |a| bounded by the plain one */
        double xp = 1.5;
        double vp = 0.0;
        double vmax = 0.0;
        for (uint32_t i = 1U; i <= 20000U; i++) {
            const double t = 1e-3 * (double)i;
            eval(&mv, t, &x, &v, &a);
            assert_true(fabs(x - xp) <= (fabs(v) * 1e-3) + 1e-9 + (0.5 * fabs(mv.accel) * 1e-6));
            assert_true(fabs(v - vp) <= (fabs(mv.accel) * 1e-3) + 1e-12);
            assert_true(v <= 1e-15);
            vmax = fmax(vmax, fabs(v));
            xp = x;
            vp = v;
        }
        assert_true(vmax <= fabs(mv.v_peak) + 1e-12);
    }
}

/*
 * Residual sway amplitude [rad] of the linear pendulum of constant length l after the move. The
 * move's acceleration is piecewise constant; over each 0.1 ms step it is sampled at the step's
 * middle and the pendulum advanced exactly (l psi'' = a - g psi about psi_eq = a / g). A step
 * that contains a switch of a is wrong by at most half a step of timing: ~2e-7 rad per switch.
 */
static double residual_sway(const crane_shaped_move_t *mv, double l, double t_end)
{
    const double h = 1e-4;
    const double w0 = sqrt(G / l);
    const double c = cos(w0 * h);
    const double s = sin(w0 * h);
    double psi = 0.0;
    double rate = 0.0;
    const uint32_t n = (uint32_t)llround(t_end / h);
    for (uint32_t i = 0U; i < n; i++) {
        double x = 0.0;
        double v = 0.0;
        double a = 0.0;
        eval(mv, ((double)i + 0.5) * h, &x, &v, &a);
        const double eq = a / G;
        const double d = psi - eq;
        psi = eq + (d * c) + ((rate / w0) * s);
        rate = (-d * w0 * s) + (rate * c);
    }
    return hypot(psi, rate / w0);
}

static void test_shapers_cancel_the_sway_at_the_design_length(void **state)
{
    (void)state;
    crane_shaped_move_t trap;
    crane_shaped_move_t zv;
    crane_shaped_move_t zvd;
    const double l = 13.0;
    /* tc chosen so that the plain trapezoid does excite the pendulum */
    assert_int_equal(crane_shaped_move_init(&trap, CRANE_REF_TRAPEZOID, 0.0, 9.0, 20.0, l, G, NULL), CRANE_RT_OK);
    assert_int_equal(crane_shaped_move_init(&zv, CRANE_REF_ZV, 0.0, 9.0, 20.0, l, G, NULL), CRANE_RT_OK);
    assert_int_equal(crane_shaped_move_init(&zvd, CRANE_REF_ZVD, 0.0, 9.0, 20.0, l, G, NULL), CRANE_RT_OK);
    const double r_trap = residual_sway(&trap, l, 24.0);
    const double r_zv = residual_sway(&zv, l, 24.0);
    const double r_zvd = residual_sway(&zvd, l, 24.0);
    assert_true(r_trap > 1e-3);          /* > 0.06 deg: the problem the shapers solve */
    assert_true(r_zv < 1e-5);          /* 0.0006 deg: the integration's own error */
    assert_true(r_zvd < 1e-5);
    /* ZV's impulses: half a period apart */
    assert_double_equal(zv.delay[1], 0.5 * TWO_PI * sqrt(l / G), 1e-12);
    /* robustness: 20 % longer rope than designed, ZVD leaves less than ZV */
    const double r_zv_off = residual_sway(&zv, 1.2 * l, 24.0);
    const double r_zvd_off = residual_sway(&zvd, 1.2 * l, 24.0);
    assert_true(r_zvd_off < 0.5 * r_zv_off);
    assert_true(r_zv_off > 1e-4);
}

static void test_errors_name_the_input(void **state)
{
    (void)state;
    crane_shaped_move_t mv;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    double x = 0.0;
    double v = 0.0;
    double a = 0.0;
    assert_int_equal(crane_shaped_move_init(NULL, CRANE_REF_ZV, 0.0, 1.0, 20.0, 13.0, G, &d), CRANE_RT_E_NULL);
    assert_int_equal(crane_shaped_move_init(&mv, CRANE_REF_OPTIMAL, 0.0, 1.0, 20.0, 13.0, G, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "control.reference");
    assert_int_equal(crane_shaped_move_init(&mv, CRANE_REF_ZV, NAN, 1.0, 20.0, 13.0, G, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "shaper.x0");
    assert_int_equal(crane_shaped_move_init(&mv, CRANE_REF_ZV, 0.0, INFINITY, 20.0, 13.0, G, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "shaper.x1");
    assert_int_equal(crane_shaped_move_init(&mv, CRANE_REF_ZV, 0.0, 1.0, 0.0, 13.0, G, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "shaper.duration");
    assert_int_equal(crane_shaped_move_init(&mv, CRANE_REF_ZV, 0.0, 1.0, 20.0, -1.0, G, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "shaper.rope_length");
    assert_int_equal(crane_shaped_move_init(&mv, CRANE_REF_ZV, 0.0, 1.0, 20.0, 13.0, 0.0, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "shaper.g");
    /* ZVD at 50 m lasts one period, 14.2 s: more than 2/3 of a 10 s phase; the minimum is named */
    assert_int_equal(crane_shaped_move_init(&mv, CRANE_REF_ZVD, 0.0, 1.0, 10.0, 50.0, G, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "shaper.duration");
    assert_double_equal(d.min, 1.5 * TWO_PI * sqrt(50.0 / G), 1e-9);
    assert_int_equal(crane_shaped_move_init(&mv, CRANE_REF_ZV, 0.0, 1.0, 20.0, 13.0, G, NULL), CRANE_RT_OK);
    assert_int_equal(crane_shaped_move_eval(&mv, NAN, &x, &v, &a), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_shaped_move_eval(NULL, 0.0, &x, &v, &a), CRANE_RT_E_NULL);
    assert_int_equal(crane_shaped_move_eval(&mv, 0.0, NULL, &v, &a), CRANE_RT_E_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_trapezoid_boundaries),
        cmocka_unit_test(test_shapers_cancel_the_sway_at_the_design_length),
        cmocka_unit_test(test_errors_name_the_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
