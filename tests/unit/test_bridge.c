/*
 * Phase II, unloading bridge: geometry, analytic rates against finite differences, the trolley's
 * Newton equation, and input validation.
 */
#include "test_support.h"

static const double TIMES[] = {0.3, 1.7, 4.2, 7.9, 9.6, 10.4, 13.1, 16.6, 19.2};

static crane_bridge_setpoint_t bridge_at(const crane_bridge_params_t *p, const crane_trajectory_t *tr, double t,
                                         crane_payload_state_t *payload)
{
    crane_bridge_setpoint_t sp;
    crane_payload_state_t s = eval_ok(tr, t, CRANE_SIDE_RIGHT);
    assert_int_equal(crane_bridge_eval(p, &s, &sp, NULL), CRANE_OK);
    if (payload != NULL) { *payload = s; }
    return sp;
}

static void check_direction(crane_direction_t dir)
{
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(CRANE_MACHINE_BRIDGE, NULL, &rq);
    rq.direction = dir;
    const crane_trajectory_t tr = solve_ok(&rq);
    const double h = FD_STEP;
    for (size_t i = 0; i < (sizeof TIMES / sizeof TIMES[0]); i++) {
        crane_payload_state_t p;
        crane_bridge_setpoint_t s[5];
        for (int32_t j = 0; j < 5; j++) {
            s[j] = bridge_at(&m.bridge, &tr, TIMES[i] + ((double)(j - 2) * h), (j == 2) ? &p : NULL);
        }
        const crane_bridge_setpoint_t *c = &s[2];
        /* the payload hangs from the trolley at the rope's end */
        assert_close(c->rope.xi[0] - (c->rope.l[0] * sin(p.psi[0])), p.x[0], TOL(1e-12, VALUE_ULPS), 10.0);
        assert_close(m.bridge.zt - (c->rope.l[0] * cos(p.psi[0])), p.z[0], TOL(1e-12, VALUE_ULPS), 10.0);
        double f[3][5];
        for (int32_t j = 0; j < 5; j++) {
            f[0][j] = s[j].rope.xi[0];
            f[1][j] = s[j].rope.xi[1];
            f[2][j] = s[j].rope.l[1];
        }
        double g[5];
        for (int32_t j = 0; j < 5; j++) { g[j] = s[j].rope.l[0]; }
        assert_close(central_diff(f[0], h), c->rope.xi[1], FD_TOL(1e-9), 1.0);
        assert_close(central_diff(f[1], h), c->rope.xi[2], FD_TOL(1e-9), 1.0);
        assert_close(central_diff(g, h), c->rope.l[1], FD_TOL(1e-9), 1.0);
        assert_close(central_diff(f[2], h), c->rope.l[2], FD_TOL(1e-9), 1.0);
        /* eq. (1b): m1 xi'' = F_d - F sin(psi), with xi'' from differencing xi', F = m S */
        const double xi_dd = central_diff(f[1], h);
        assert_close(c->Fd - (m.bridge.m * p.S[0] * sin(p.psi[0])), m.bridge.m1 * xi_dd, FD_TOL(1e-7), fabs(c->Fd));
        assert_close(c->F, m.bridge.m * p.S[0], TOL(1e-15, 4.0), c->F); /* one rounded product */
    }
    /* at rest the rope hangs vertically and the drive holds no force */
    crane_payload_state_t rest;
    const crane_bridge_setpoint_t r = bridge_at(&m.bridge, &tr, -1.0, &rest);
    assert_true(r.Fd == 0.0);
    assert_close(r.rope.l[0], m.bridge.zt - rest.z[0], TOL(1e-15, 4.0), 10.0); /* one rounded difference */
    assert_close(r.F, m.bridge.m * rq.g, TOL(1e-15, 4.0), r.F);
}

static void test_bridge_transfer(void **state)
{
    (void)state;
    check_direction(CRANE_DIRECTION_TO_HOPPER);
}

static void test_bridge_return(void **state)
{
    (void)state;
    check_direction(CRANE_DIRECTION_TO_VESSEL);
}

/* The paper's example (xk 9 m, zk 8 m, tc 20 s; zt 17 m, m1 15 t, m 12.5 t) against an independent
 * 50-digit mpmath evaluation of the same model (bench/float_accuracy.py's reference_bridge, at
 * t + 1e-30: the right-hand limit). Parameters are spelled out so a change of config/crane.ini
 * does not move the reference. Measured error: <= 2.5 ulp of max(1, scale) in either build; the
 * budget is 16 ulp (a pointwise comparison, no error chain beyond one evaluation). */
#define REFERENCE_ULPS 16.0
static void test_paper_example_reference(void **state)
{
    (void)state;
    const crane_trajectory_request_t rq = {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(9.0), CRANE_R(8.0), CRANE_R(20.0),
                                           CRANE_R(9.81), CRANE_DIRECTION_TO_HOPPER};
    const crane_bridge_params_t bp = {CRANE_R(17.0), CRANE_R(15000.0), CRANE_R(12500.0)};
    static const double T[4] = {3.0, 7.0, 11.0, 15.0};
    static const double X[4] = {0.23371070185860848, 2.1950359909618449, 5.3004296243881805, 8.0199008512559686};
    static const double XDD[4] = {0.13877949469468026, 0.072481545115691812, -0.024047515491713758, -0.11906612559916059};
    static const double Z[4] = {1.30464, 6.69536, 8.0, 8.0};
    static const double PSI[4] = {0.01358741180071955, 0.007705076194215477, -0.002451321847572973, -0.012136623801096686};
    static const double XI_DD[4] = {0.091082167213064294, 0.079063478359278447, -0.024148091798916357, -0.11433769843297567};
    static const double FD[4] = {3100.9761918794675, 2091.9714893353243, -662.81532063016732, -3203.3920464841426};
    const crane_trajectory_t tr = solve_ok(&rq);
    for (int32_t i = 0; i < 4; i++) {
        crane_payload_state_t p;
        const crane_bridge_setpoint_t sp = bridge_at(&bp, &tr, T[i], &p);
        assert_close(p.x[0], X[i], TOL(1e-13, REFERENCE_ULPS), 9.0);
        assert_close(p.x[2], XDD[i], TOL(1e-13, REFERENCE_ULPS), 0.14);
        assert_close(p.z[0], Z[i], TOL(1e-13, REFERENCE_ULPS), 8.0);
        assert_close(p.psi[0], PSI[i], TOL(1e-13, REFERENCE_ULPS), 0.014);
        assert_close(sp.rope.xi[2], XI_DD[i], TOL(1e-13, REFERENCE_ULPS), 0.12);
        assert_close(sp.Fd, FD[i], TOL(1e-13, REFERENCE_ULPS), 3300.0);
    }
    crane_real_t j = CRANE_R(0.0);
    assert_int_equal(crane_trajectory_cost(&tr, &j), CRANE_OK);
    assert_close(j, 0.3378862341132633, TOL(1e-13, REFERENCE_ULPS), 1.0);
}

static void test_bridge_invalid(void **state)
{
    (void)state;
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(CRANE_MACHINE_BRIDGE, NULL, &rq);
    const crane_trajectory_t tr = solve_ok(&rq);
    const crane_payload_state_t p = eval_ok(&tr, 3.0, CRANE_SIDE_RIGHT);
    const char *names[3] = {"zt", "m1", "m"};
    const double bad[3] = {250.0, 0.0, 2e6};
    crane_bridge_setpoint_t sp;
    for (int32_t f = 0; f < 3; f++) {
        crane_bridge_params_t a = m.bridge;
        crane_bridge_params_t b = m.bridge;
        *(&a.zt + f) = NAN;
        *(&b.zt + f) = R(bad[f]);
        crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
        assert_int_equal(crane_bridge_eval(&a, &p, &sp, &d), CRANE_E_NOT_FINITE);
        assert_string_equal(d.field, names[f]);
        assert_int_equal(crane_bridge_eval(&b, &p, &sp, &d), CRANE_E_RANGE);
        assert_string_equal(d.field, names[f]);
        assert_true(d.value == R(bad[f]));
    }
    /* the trolley rail below the payload's path: no rope can do that */
    crane_bridge_params_t low = m.bridge;
    low.zt = 4.0;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    const crane_payload_state_t high = eval_ok(&tr, 15.0, CRANE_SIDE_RIGHT);
    assert_int_equal(crane_bridge_eval(&low, &high, &sp, &d), CRANE_E_DOMAIN);
    assert_string_equal(d.field, "zt");
    assert_true((d.value == 4.0) && (d.min > 4.0) && (d.min <= high.z[0] + CRANE_ROPE_MIN));
    assert_int_equal(crane_bridge_eval(NULL, &p, &sp, NULL), CRANE_E_NULL);
    assert_int_equal(crane_bridge_eval(&m.bridge, NULL, &sp, NULL), CRANE_E_NULL);
    assert_int_equal(crane_rope_from_height(NAN, &p, &sp.rope, &d), CRANE_E_NOT_FINITE);
    assert_int_equal(crane_bridge_params_validate(NULL, NULL), CRANE_E_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bridge_transfer),
        cmocka_unit_test(test_bridge_return),
        cmocka_unit_test(test_paper_example_reference),
        cmocka_unit_test(test_bridge_invalid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
