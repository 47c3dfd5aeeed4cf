/*
 * Phase-entry planning: limit checks, the shortest safe tc and its binding limit, and validation.
 */
#include "test_support.h"

#define INTERVALS 2000
/* [s] upper end of the tc searches: 120 s, or the real type's cap (60 s in float) */
#define TC_SEARCH_MAX R(fmin(120.0, (double)CRANE_TC_MAX))

static crane_tc_result_t shortest(const crane_machine_t *m, const crane_trajectory_request_t *rq,
                                  const crane_limits_t *lim)
{
    crane_tc_result_t r;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_plan_shortest_tc(m, rq, lim, CRANE_R(2.0), TC_SEARCH_MAX, CRANE_R(1e-3), INTERVALS, &r, &d), CRANE_OK);
    return r;
}

static crane_status_t check_at(const crane_machine_t *m, crane_trajectory_request_t rq, const crane_limits_t *lim,
                               double tc, crane_limit_t *binding, crane_diag_t *d)
{
    rq.tc = R(tc);
    const crane_trajectory_t tr = solve_ok(&rq);
    return crane_plan_check(m, &tr, lim, INTERVALS, binding, d);
}

static void shortest_is_tight(crane_machine_kind_t kind, crane_direction_t dir)
{
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(kind, &lim, &rq);
    rq.direction = dir;
    const crane_tc_result_t r = shortest(&m, &rq, &lim);
    /* feasible at the result, with the search margin on the binding limit ... */
    crane_limit_t b = CRANE_LIMIT_COUNT;
    assert_int_equal(check_at(&m, rq, &lim, r.tc, &b, NULL), CRANE_OK);
    assert_int_equal(b, r.binding);
    assert_true(r.utilisation <= (1.0 - CRANE_LIMIT_MARGIN));
    assert_true(r.peaks.value[r.binding] <= lim.max[r.binding]);
    /* ... and the binding limit is violated 10 ms sooner once the margin is taken away */
    crane_limits_t tight = lim;
    for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_COUNT; i++) { tight.max[i] *= (CRANE_R(1.0) - CRANE_LIMIT_MARGIN); }
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(check_at(&m, rq, &tight, r.tc - 0.01, NULL, &d), CRANE_E_INFEASIBLE);
    assert_string_equal(d.field, crane_limit_name(r.binding));
    assert_true(d.value > d.max);
}

static void test_shortest_bridge(void **state)
{
    (void)state;
    shortest_is_tight(CRANE_MACHINE_BRIDGE, CRANE_DIRECTION_TO_HOPPER);
    shortest_is_tight(CRANE_MACHINE_BRIDGE, CRANE_DIRECTION_TO_VESSEL);
}

static void test_shortest_harbour(void **state)
{
    (void)state;
    shortest_is_tight(CRANE_MACHINE_HARBOUR, CRANE_DIRECTION_TO_HOPPER);
    shortest_is_tight(CRANE_MACHINE_HARBOUR, CRANE_DIRECTION_TO_VESSEL);
}

static void test_binding_follows_the_limits(void **state)
{
    (void)state;
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(CRANE_MACHINE_BRIDGE, &lim, &rq);
    /* make each limit in turn the only tight one: the search must name it (0.3 of the default: the
     * hoist-speed-bound transfer then takes 50 s, inside the float build's 60 s cap) */
    const crane_limit_t order[5] = {CRANE_LIMIT_SUSPENSION_SPEED, CRANE_LIMIT_SUSPENSION_ACCEL, CRANE_LIMIT_DRIVE_FORCE,
                                    CRANE_LIMIT_ROPE_ANGLE, CRANE_LIMIT_HOIST_SPEED};
    for (int32_t k = 0; k < 5; k++) {
        crane_limits_t one = lim;
        for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_COUNT; i++) { one.max[i] = 1e9; }
        one.max[order[k]] = lim.max[order[k]] * CRANE_R(0.3);
        const crane_tc_result_t r = shortest(&m, &rq, &one);
        assert_int_equal(r.binding, order[k]);
        assert_true(r.tc > 2.0);
    }
    /* a rope-angle limit on psi scales like xk/tc^2 for long tc: halving the limit lengthens tc */
    crane_limits_t a = lim;
    for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_COUNT; i++) { a.max[i] = 1e9; }
    a.max[CRANE_LIMIT_ROPE_ANGLE] = CRANE_R(0.01);
    const double t1 = shortest(&m, &rq, &a).tc;
    a.max[CRANE_LIMIT_ROPE_ANGLE] = CRANE_R(0.005);
    const double t2 = shortest(&m, &rq, &a).tc;
    assert_true(t2 > t1);
}

static void test_infeasible(void **state)
{
    (void)state;
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    crane_tc_result_t r;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    const crane_machine_t h = default_machine(CRANE_MACHINE_HARBOUR, &lim, &rq);
    /* a jib drive weaker than the static moment: no tc helps */
    crane_limits_t weak = lim;
    weak.max[CRANE_LIMIT_JIB_TORQUE] = 5e6;
    assert_int_equal(crane_plan_shortest_tc(&h, &rq, &weak, CRANE_R(2.0), TC_SEARCH_MAX, CRANE_R(1e-3), INTERVALS, &r, &d), CRANE_E_INFEASIBLE);
    assert_string_equal(d.field, "jib_torque");
    assert_true(d.value > 5e6);
    /* the planned example checked against a drive force below its peak: a planning error naming it */
    const crane_machine_t b = default_machine(CRANE_MACHINE_BRIDGE, &lim, &rq);
    const crane_trajectory_t tr = solve_ok(&rq);
    crane_peaks_t pk;
    assert_int_equal(crane_plan_peaks(&b, &tr, INTERVALS, &pk, NULL), CRANE_OK);
    crane_limits_t low = lim;
    low.max[CRANE_LIMIT_DRIVE_FORCE] = CRANE_R(0.5) * pk.value[CRANE_LIMIT_DRIVE_FORCE];
    assert_int_equal(crane_plan_check(&b, &tr, &low, INTERVALS, NULL, &d), CRANE_E_INFEASIBLE);
    assert_string_equal(d.field, "drive_force");
    assert_true(d.value == pk.value[CRANE_LIMIT_DRIVE_FORCE]);
    assert_true(d.max == low.max[CRANE_LIMIT_DRIVE_FORCE]);
    /* the peak of F_d is the step at t = 0: the right-hand limit there is sampled */
    crane_setpoint_t sp;
    assert_int_equal(crane_machine_eval(&b, &tr, 0.0, CRANE_SIDE_RIGHT, &sp, NULL), CRANE_OK);
    assert_true(pk.value[CRANE_LIMIT_DRIVE_FORCE] >= fabs(sp.bridge.Fd));
}

static void test_invalid(void **state)
{
    (void)state;
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    crane_tc_result_t r;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    crane_machine_t m = default_machine(CRANE_MACHINE_BRIDGE, &lim, &rq);
    for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_COUNT; i++) {
        crane_limits_t bad = lim;
        bad.max[i] = NAN;
        const crane_status_t want = crane_limit_applies(m.kind, (crane_limit_t)i) ? CRANE_E_NOT_FINITE : CRANE_OK;
        assert_int_equal(crane_limits_validate(&m, &bad, &d), want);
        if (want != CRANE_OK) { assert_string_equal(d.field, crane_limit_name((crane_limit_t)i)); }
        bad.max[i] = 0.0;
        assert_int_equal(crane_limits_validate(&m, &bad, &d), (want == CRANE_OK) ? CRANE_OK : CRANE_E_RANGE);
    }
    assert_int_equal(crane_plan_shortest_tc(&m, &rq, &lim, CRANE_R(0.5), TC_SEARCH_MAX, CRANE_R(1e-3), INTERVALS, &r, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "tc_min");
    assert_int_equal(crane_plan_shortest_tc(&m, &rq, &lim, CRANE_R(20.0), CRANE_R(10.0), CRANE_R(1e-3), INTERVALS, &r, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "tc_max");
    assert_int_equal(crane_plan_shortest_tc(&m, &rq, &lim, 2.0, 10.0, 0.0, INTERVALS, &r, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "tolerance");
    /* the finest tolerance follows the real type: below a few ulp of tc a bisection step would not
     * move the bracket (1e-6 s double, 1e-4 s float) */
    assert_int_equal(crane_plan_shortest_tc(&m, &rq, &lim, CRANE_R(2.0), CRANE_R(10.0), CRANE_R(0.5) * CRANE_TC_TOLERANCE_MIN,
                                            INTERVALS, &r, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "tolerance");
    assert_true(d.min == CRANE_TC_TOLERANCE_MIN);
    /* a search above the real type's tc cap is a range error on tc_max, never a silent clamp */
    assert_int_equal(crane_plan_shortest_tc(&m, &rq, &lim, CRANE_R(2.0), CRANE_TC_MAX * CRANE_R(1.01), CRANE_R(1e-3),
                                            INTERVALS, &r, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "tc_max");
    assert_true(d.max == CRANE_TC_MAX);
    const crane_trajectory_t tr = solve_ok(&rq);
    crane_peaks_t pk;
    assert_int_equal(crane_plan_peaks(&m, &tr, 3, &pk, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "intervals");
    m.kind = (crane_machine_kind_t)9;
    crane_setpoint_t sp;
    assert_int_equal(crane_machine_eval(&m, &tr, 1.0, CRANE_SIDE_RIGHT, &sp, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "machine");
    assert_int_equal(crane_machine_validate(NULL, NULL), CRANE_E_NULL);
    assert_string_equal(crane_limit_name(CRANE_LIMIT_ALL_COUNT), "unknown_limit");
    assert_string_equal(crane_limit_name(CRANE_LIMIT_COUNT), "drive_force_rate");
    assert_false(crane_limit_applies(CRANE_MACHINE_HARBOUR, CRANE_LIMIT_DRIVE_FORCE));
    assert_false(crane_limit_applies(CRANE_MACHINE_BRIDGE, CRANE_LIMIT_JIB_TORQUE));
    assert_int_equal(crane_default_machine(CRANE_MACHINE_BRIDGE, NULL, &lim, &rq), CRANE_E_NULL);
    assert_int_equal(crane_default_machine((crane_machine_kind_t)5, &m, &lim, &rq), CRANE_E_RANGE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shortest_bridge), cmocka_unit_test(test_shortest_harbour),
        cmocka_unit_test(test_binding_follows_the_limits), cmocka_unit_test(test_infeasible),
        cmocka_unit_test(test_invalid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
