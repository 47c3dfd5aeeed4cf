/*
 * The smooth programme (craneopt/trajectory.h, CRANE_PROGRAMME_SMOOTH) and the setpoint-rate limits
 * (craneopt/planner.h): boundary conditions, continuity of the drive setpoints at 0, tau and tc,
 * the lift's slack-rope bound, the rate check and the search, and the paper path left as it was.
 */
#include <string.h>

#include "test_support.h"

#define INTERVALS 2000
/* Boundary conditions and joint continuity: 1e-9 of the quantity's scale (double). In float the
 * scaled 5x5 system's error (Skeel condition ~160 at 20 s, ~300 at 60 s: docs/NUMERICS.md) times
 * the evaluation's ~40 ulp: 2^14 ulp = 2e-3 covers it with margin. */
#define BC_TOL TOL(1e-9, 16384.0)

static crane_trajectory_t smooth_ok(const crane_trajectory_request_t *rq)
{
    crane_trajectory_t tr;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_trajectory_solve_programme(rq, CRANE_PROGRAMME_SMOOTH, &tr, &d), CRANE_OK);
    assert_int_equal(tr.programme, CRANE_PROGRAMME_SMOOTH);
    return tr;
}

static crane_trajectory_request_t request(double xk, double zk, double tc, crane_direction_t dir)
{
    crane_trajectory_request_t rq;
    (void)memset(&rq, 0, sizeof rq);
    rq.x0 = R(3.0);
    rq.z0 = R(-2.0);
    rq.xk = R(xk);
    rq.zk = R(zk);
    rq.tc = R(tc);
    rq.g = R(9.81);
    rq.direction = dir;
    return rq;
}

/* x .. x'''' at 0 and tc and z .. z''' at 0 and tau (the moving window's ends), normalised by the
 * displacement over the half time to the power k, so every term is O(1). */
static void boundary_conditions_hold(double xk, double zk, double tc, crane_direction_t dir)
{
    const crane_trajectory_request_t rq = request(xk, zk, tc, dir);
    const crane_trajectory_t tr = smooth_ok(&rq);
    const double T = 0.5 * tc;
    const bool lift_first = (dir == CRANE_DIRECTION_TO_HOPPER);
    /* z moves on [0, T] (transfer) or [T, tc] (return) */
    const double z_start = lift_first ? 0.0 : T;
    const double z_end = lift_first ? T : tc;
    const crane_payload_state_t a = eval_ok(&tr, 0.0, CRANE_SIDE_RIGHT);
    const crane_payload_state_t b = eval_ok(&tr, tc, CRANE_SIDE_LEFT);
    const crane_payload_state_t za = eval_ok(&tr, z_start, CRANE_SIDE_RIGHT);
    const crane_payload_state_t zb = eval_ok(&tr, z_end, CRANE_SIDE_LEFT);
    double tk = 1.0;
    for (int32_t k = 0; k < 5; k++) {
        const double want0 = (k == 0) ? 3.0 : 0.0;
        const double want1 = (k == 0) ? (3.0 + xk) : 0.0;
        assert_close(((double)a.x[k] - want0) * tk / fabs(xk), 0.0, BC_TOL, 1.0);
        assert_close(((double)b.x[k] - want1) * tk / fabs(xk), 0.0, BC_TOL, 1.0);
        if (k < 4) {
            const double wz0 = (k == 0) ? -2.0 : 0.0;
            const double wz1 = (k == 0) ? (-2.0 + zk) : 0.0;
            assert_close(((double)za.z[k] - wz0) * tk / fabs(zk), 0.0, BC_TOL, 1.0);
            assert_close(((double)zb.z[k] - wz1) * tk / fabs(zk), 0.0, BC_TOL, 1.0);
        }
        tk *= T;
    }
    /* odd symmetry about T of the horizontal motion: x(tc - t) - x0 = xk - (x(t) - x0) */
    for (int32_t i = 1; i < 10; i++) {
        const double t = tc * (double)i / 20.0;
        const crane_payload_state_t p = eval_ok(&tr, t, CRANE_SIDE_RIGHT);
        const crane_payload_state_t q = eval_ok(&tr, tc - t, CRANE_SIDE_RIGHT);
        assert_close(((double)q.x[0] - 3.0) + ((double)p.x[0] - 3.0), xk, BC_TOL, xk);
    }
}

static void test_boundary_conditions(void **state)
{
    (void)state;
    boundary_conditions_hold(9.0, 8.0, 20.0, CRANE_DIRECTION_TO_HOPPER);
    boundary_conditions_hold(-23.0, -6.0, 31.0, CRANE_DIRECTION_TO_VESSEL);
    boundary_conditions_hold(40.0, 3.0, 8.0, CRANE_DIRECTION_TO_HOPPER);
    boundary_conditions_hold(2.0, -1.0, 55.0, CRANE_DIRECTION_TO_VESSEL);
}

/* The largest |left - right| step of F_d (bridge) or M_A, M_B (harbour) over the joints 0, tau, tc,
 * relative to the setpoint's peak. */
static double worst_joint_step(const crane_machine_t *m, const crane_trajectory_t *tr)
{
    crane_peaks_t pk;
    assert_int_equal(crane_plan_peaks(m, tr, INTERVALS, &pk, NULL), CRANE_OK);
    const double tc = (double)tr->request.tc;
    const double joints[3] = {0.0, 0.5 * tc, tc};
    double worst = 0.0;
    for (int32_t j = 0; j < 3; j++) {
        crane_setpoint_t l;
        crane_setpoint_t r;
        assert_int_equal(crane_machine_eval(m, tr, R(joints[j]), CRANE_SIDE_LEFT, &l, NULL), CRANE_OK);
        assert_int_equal(crane_machine_eval(m, tr, R(joints[j]), CRANE_SIDE_RIGHT, &r, NULL), CRANE_OK);
        if (m->kind == CRANE_MACHINE_BRIDGE) {
            worst = fmax(worst, fabs((double)l.bridge.Fd - (double)r.bridge.Fd) / (double)pk.value[CRANE_LIMIT_DRIVE_FORCE]);
        } else {
            worst = fmax(worst, fabs((double)l.harbour.M_A - (double)r.harbour.M_A) / (double)pk.value[CRANE_LIMIT_JIB_TORQUE]);
            worst = fmax(worst, fabs((double)l.harbour.M_B - (double)r.harbour.M_B) / (double)pk.value[CRANE_LIMIT_LEVER_TORQUE]);
        }
    }
    return worst;
}

static void test_setpoints_continuous(void **state)
{
    (void)state;
    for (int32_t k = 0; k < 2; k++) {
        const crane_machine_kind_t kind = (k == 0) ? CRANE_MACHINE_BRIDGE : CRANE_MACHINE_HARBOUR;
        crane_trajectory_request_t rq;
        const crane_machine_t m = default_machine(kind, NULL, &rq);
        for (int32_t dir = 0; dir < 2; dir++) {
            crane_trajectory_request_t r = rq;
            if (dir == 1) {
                r.direction = CRANE_DIRECTION_TO_VESSEL;
                r.x0 = rq.xk;
                r.z0 = rq.zk;
                r.xk = -rq.xk;
                r.zk = -rq.zk;
            }
            const crane_trajectory_t smooth = smooth_ok(&r);
            assert_true(worst_joint_step(&m, &smooth) <= BC_TOL);
            /* the same measure sees the paper programme's steps (issue 13: F_d 5.1 kN of a 5.1 kN peak,
             * M_A 0.93 MN m of 11.5) */
            const crane_trajectory_t paper = solve_ok(&r);
            assert_true(worst_joint_step(&m, &paper) > 0.05);
        }
    }
}

static void test_paper_path_unchanged(void **state)
{
    (void)state;
    /* The paper programme through the new entry points is the old one, bit for bit (the mpmath
     * reference, tests/python/planner, checks the old one's values). */
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(CRANE_MACHINE_BRIDGE, &lim, &rq);
    crane_trajectory_t a;
    crane_trajectory_t b;
    (void)memset(&a, 0, sizeof a);
    (void)memset(&b, 0, sizeof b);
    assert_int_equal(crane_trajectory_solve(&rq, &a, NULL), CRANE_OK);
    assert_int_equal(crane_trajectory_solve_programme(&rq, CRANE_PROGRAMME_PAPER, &b, NULL), CRANE_OK);
    assert_memory_equal(&a, &b, sizeof a);
    assert_int_equal(a.programme, CRANE_PROGRAMME_PAPER);
    const crane_rate_limits_t none = {{R(0.0), R(0.0), R(0.0)}};
    crane_tc_result_t r0;
    crane_tc_result_t r1;
    (void)memset(&r0, 0, sizeof r0);
    (void)memset(&r1, 0, sizeof r1);
    assert_int_equal(crane_plan_shortest_tc(&m, &rq, &lim, R(2.0), R(60.0), R(1e-3), INTERVALS, &r0, NULL), CRANE_OK);
    assert_int_equal(crane_plan_shortest_tc_programme(&m, &rq, CRANE_PROGRAMME_PAPER, &lim, &none, R(2.0), R(60.0),
                                                      R(1e-3), INTERVALS, &r1, NULL), CRANE_OK);
    /* field by field: the struct's padding is not part of the result */
    assert_memory_equal(&r0.tc, &r1.tc, sizeof r0.tc);
    assert_memory_equal(&r0.utilisation, &r1.utilisation, sizeof r0.utilisation);
    assert_int_equal(r0.binding, r1.binding);
    assert_memory_equal(&r0.peaks, &r1.peaks, sizeof r0.peaks);
    crane_limit_t b0 = CRANE_LIMIT_ALL_COUNT;
    crane_limit_t b1 = CRANE_LIMIT_ALL_COUNT;
    assert_int_equal(crane_plan_check(&m, &a, &lim, INTERVALS, &b0, NULL), CRANE_OK);
    assert_int_equal(crane_plan_check_rates(&m, &a, &lim, &none, INTERVALS, &b1, NULL), CRANE_OK);
    assert_int_equal(b0, b1);
}

/* Rates on the tick grid: an independent recomputation from crane_machine_eval. */
static double grid_rate(const crane_machine_t *m, const crane_trajectory_t *tr, int32_t drive, int32_t intervals)
{
    const double tc = (double)tr->request.tc;
    const double dt = tc / (double)intervals;
    double prev = 0.0;
    double worst = 0.0;
    for (int32_t k = -1; k <= intervals; k++) {
        crane_setpoint_t sp;
        const double t = (k < 0) ? 0.0 : (tc * (double)k / (double)intervals);
        assert_int_equal(crane_machine_eval(m, tr, R(t), (k < 0) ? CRANE_SIDE_LEFT : CRANE_SIDE_RIGHT, &sp, NULL), CRANE_OK);
        const double v = (m->kind == CRANE_MACHINE_BRIDGE) ? (double)sp.bridge.Fd
                         : ((drive == CRANE_RATE_JIB_TORQUE) ? (double)sp.harbour.M_A : (double)sp.harbour.M_B);
        if (k >= 0) {
            worst = fmax(worst, fabs(v - prev) / dt);
        }
        prev = v;
    }
    return worst;
}

/* Test-side one-sided |dF_d/dt| at the joints 0+, tau-, tau+, tc-: a plain quotient over a step h,
 * error O(h |F''| / |F'|) ~ 1e-6 (double, h = 1e-6 s); float needs h = 1/64 s against its rounding. */
#if defined(CRANE_REAL_FLOAT)
#define JOINT_STEP 0.015625
#define JOINT_RATE_TOL 2e-2
#else
#define JOINT_STEP 1e-6
#define JOINT_RATE_TOL 1e-5
#endif
static double joint_rate(const crane_machine_t *m, const crane_trajectory_t *tr)
{
    const double tc = (double)tr->request.tc;
    const double where[4] = {0.0, 0.5 * tc, 0.5 * tc, tc};
    const double way[4] = {1.0, -1.0, 1.0, -1.0};
    double worst = 0.0;
    for (int32_t j = 0; j < 4; j++) {
        crane_setpoint_t a;
        crane_setpoint_t b;
        assert_int_equal(crane_machine_eval(m, tr, R(where[j]), (way[j] > 0.0) ? CRANE_SIDE_RIGHT : CRANE_SIDE_LEFT, &a, NULL), CRANE_OK);
        assert_int_equal(crane_machine_eval(m, tr, R(where[j] + (way[j] * JOINT_STEP)), CRANE_SIDE_RIGHT, &b, NULL), CRANE_OK);
        worst = fmax(worst, fabs((double)b.bridge.Fd - (double)a.bridge.Fd) / JOINT_STEP);
    }
    return worst;
}

static void test_rate_check(void **state)

{
    (void)state;
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(CRANE_MACHINE_BRIDGE, &lim, &rq);
    const crane_trajectory_t smooth = smooth_ok(&rq);
    const crane_trajectory_t paper = solve_ok(&rq);
    crane_peaks_t ps;
    crane_peaks_t pp;
    assert_int_equal(crane_plan_peaks(&m, &smooth, INTERVALS, &ps, NULL), CRANE_OK);
    assert_int_equal(crane_plan_peaks(&m, &paper, INTERVALS, &pp, NULL), CRANE_OK);
    const double rs = (double)ps.rate[CRANE_RATE_DRIVE_FORCE];
    /* a continuous setpoint's |rate| peaks here at a joint (t = 0): the library's one-sided
     * derivative there against a test-side quotient over a short step, and never below the grid's */
    const double grid = grid_rate(&m, &smooth, CRANE_RATE_DRIVE_FORCE, INTERVALS);
    assert_true(rs >= grid * (1.0 - TOL(1e-12, VALUE_ULPS)));
    assert_close(rs, fmax(grid, joint_rate(&m, &smooth)), JOINT_RATE_TOL, rs);
    /* the paper's first tick steps from 0 to F_d(0+): the rate is that step over the grid step */
    crane_setpoint_t first;
    assert_int_equal(crane_machine_eval(&m, &paper, R(0.0), CRANE_SIDE_RIGHT, &first, NULL), CRANE_OK);
    assert_close(pp.rate[CRANE_RATE_DRIVE_FORCE], fabs((double)first.bridge.Fd) * INTERVALS / (double)rq.tc,
                 TOL(1e-12, VALUE_ULPS), pp.rate[CRANE_RATE_DRIVE_FORCE]);
    assert_true(pp.rate_time[CRANE_RATE_DRIVE_FORCE] == R(0.0));
    /* the smooth rate is grid-independent (a derivative, not a step): 4x finer changes it < 0.1 % */
    crane_peaks_t fine;
    assert_int_equal(crane_plan_peaks(&m, &smooth, 4 * INTERVALS, &fine, NULL), CRANE_OK);
    /* float: the one-sided quotient over dt/32 divides the setpoint's rounding error (the 5x5's
     * condition ~160 times 40 ulp of F_d's scale) by 0.3 ms: ~1 % of the rate; 2^18 ulp = 1.6 % */
    assert_close(rs, fine.rate[CRANE_RATE_DRIVE_FORCE], TOL(1e-3, 262144.0), rs);
    assert_true(rs < 0.05 * (double)pp.rate[CRANE_RATE_DRIVE_FORCE]);

    crane_rate_limits_t rates = {{R(1.01 * rs), R(0.0), R(0.0)}};
    crane_limit_t b = CRANE_LIMIT_SUSPENSION_SPEED;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_plan_check_rates(&m, &smooth, &lim, &rates, INTERVALS, &b, &d), CRANE_OK);
    assert_int_equal(crane_plan_check_rates(&m, &paper, &lim, &rates, INTERVALS, &b, &d), CRANE_E_INFEASIBLE);
    assert_int_equal(b, CRANE_LIMIT_DRIVE_FORCE_RATE);
    assert_string_equal(d.field, "drive_force_rate");
    rates.max[CRANE_RATE_DRIVE_FORCE] = R(0.99 * rs);
    assert_int_equal(crane_plan_check_rates(&m, &smooth, &lim, &rates, INTERVALS, &b, &d), CRANE_E_INFEASIBLE);
    assert_string_equal(d.field, "drive_force_rate");
    assert_true(d.value == ps.rate[CRANE_RATE_DRIVE_FORCE]);
    /* torque rates do not apply to the bridge: any value is ignored */
    rates.max[CRANE_RATE_DRIVE_FORCE] = R(0.0);
    rates.max[CRANE_RATE_JIB_TORQUE] = R(1e-3);
    assert_int_equal(crane_plan_check_rates(&m, &smooth, &lim, &rates, INTERVALS, &b, &d), CRANE_OK);
}

static void test_shortest_with_rates(void **state)
{
    (void)state;
    for (int32_t k = 0; k < 2; k++) {
        const crane_machine_kind_t kind = (k == 0) ? CRANE_MACHINE_BRIDGE : CRANE_MACHINE_HARBOUR;
        crane_limits_t lim;
        crane_trajectory_request_t rq;
        const crane_machine_t m = default_machine(kind, &lim, &rq);
        /* a rate limit at half the smooth plan's rate at the example tc must lengthen the cycle */
        const crane_trajectory_t tr = smooth_ok(&rq);
        crane_peaks_t pk;
        assert_int_equal(crane_plan_peaks(&m, &tr, INTERVALS, &pk, NULL), CRANE_OK);
        crane_rate_limits_t rates = {{R(0.0), R(0.0), R(0.0)}};
        const int32_t drive = (kind == CRANE_MACHINE_BRIDGE) ? CRANE_RATE_DRIVE_FORCE : CRANE_RATE_JIB_TORQUE;
        rates.max[drive] = R(0.5) * pk.rate[drive];
        crane_tc_result_t free_r;
        crane_tc_result_t lim_r;
        crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
        assert_int_equal(crane_plan_shortest_tc_programme(&m, &rq, CRANE_PROGRAMME_SMOOTH, &lim, NULL, CRANE_SMOOTH_TC_MIN, R(60.0),
                                                          R(1e-3), INTERVALS, &free_r, &d), CRANE_OK);
        assert_int_equal(crane_plan_shortest_tc_programme(&m, &rq, CRANE_PROGRAMME_SMOOTH, &lim, &rates, CRANE_SMOOTH_TC_MIN, R(60.0),
                                                          R(1e-3), INTERVALS, &lim_r, &d), CRANE_OK);
        assert_true(lim_r.tc > free_r.tc);
        assert_int_equal(lim_r.binding, (crane_limit_t)((int32_t)CRANE_LIMIT_RATE_FIRST + drive));
        assert_true(lim_r.peaks.rate[drive] <= rates.max[drive] * (R(1.0) - CRANE_LIMIT_MARGIN));
        /* and the plan at the found tc passes the check that the runtime would make */
        crane_trajectory_request_t at = rq;
        at.tc = lim_r.tc;
        const crane_trajectory_t found = smooth_ok(&at);
        assert_int_equal(crane_plan_check_rates(&m, &found, &lim, &rates, INTERVALS, NULL, &d), CRANE_OK);
        /* the paper programme cannot meet that limit at any tc of the search: its first tick steps */
        assert_int_equal(crane_plan_shortest_tc_programme(&m, &rq, CRANE_PROGRAMME_PAPER, &lim, &rates, R(2.0), R(60.0),
                                                          R(1e-3), INTERVALS, &lim_r, &d), CRANE_E_INFEASIBLE);
        assert_string_equal(d.field, crane_limit_name((crane_limit_t)((int32_t)CRANE_LIMIT_RATE_FIRST + drive)));
    }
}

static void test_invalid(void **state)
{
    (void)state;
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(CRANE_MACHINE_BRIDGE, &lim, &rq);
    crane_trajectory_t tr;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_trajectory_solve_programme(&rq, (crane_programme_t)2, &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "programme");
    assert_true((d.min == R(0.0)) && (d.max == R(1.0)));
    assert_int_equal(crane_trajectory_solve_programme(NULL, CRANE_PROGRAMME_SMOOTH, &tr, &d), CRANE_E_NULL);
    assert_int_equal(crane_trajectory_solve_programme(&rq, CRANE_PROGRAMME_SMOOTH, NULL, &d), CRANE_E_NULL);
    crane_trajectory_request_t bad = rq;
    bad.tc = R(0.5);
    assert_int_equal(crane_trajectory_solve_programme(&bad, CRANE_PROGRAMME_SMOOTH, &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "tc");
    /* the smooth programme's own lower bound (its 5x5's conditioning), where the paper's still solves */
    bad.tc = R(0.99) * CRANE_SMOOTH_TC_MIN;
    bad.zk = R(0.0);
    assert_int_equal(crane_trajectory_solve_programme(&bad, CRANE_PROGRAMME_SMOOTH, &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "tc");
    assert_true((d.min == CRANE_SMOOTH_TC_MIN) && (d.max == CRANE_TC_MAX));
    assert_int_equal(crane_trajectory_solve(&bad, &tr, &d), CRANE_OK);
    crane_tc_result_t early;
    assert_int_equal(crane_plan_shortest_tc_programme(&m, &rq, CRANE_PROGRAMME_SMOOTH, &lim, NULL,
                                                      R(0.99) * CRANE_SMOOTH_TC_MIN, R(60.0), R(1e-3), INTERVALS,
                                                      &early, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "tc_min");
    bad = rq;
    bad.xk = R(NAN);
    assert_int_equal(crane_trajectory_solve_programme(&bad, CRANE_PROGRAMME_SMOOTH, &tr, &d), CRANE_E_NOT_FINITE);
    assert_string_equal(d.field, "xk");
    /* the septic lift's peak |z''| is 7.51 zk/tau^2 against the quintic's 5.77: a lift the paper's
     * quintic can make with a taut rope is refused for the septic, naming zk and its bound */
    bad = rq;
    bad.tc = R(10.0);
    bad.zk = R(-32.0); /* 7.51 * 32 / 25 = 9.6 < g: still fine */
    assert_int_equal(crane_trajectory_solve_programme(&bad, CRANE_PROGRAMME_SMOOTH, &tr, &d), CRANE_OK);
    bad.zk = R(-33.0); /* 7.51 * 33 / 25 = 9.9 > g > 5.77 * 33 / 25 = 7.6 */
    assert_int_equal(crane_trajectory_solve(&bad, &tr, &d), CRANE_OK);
    assert_int_equal(crane_trajectory_solve_programme(&bad, CRANE_PROGRAMME_SMOOTH, &tr, &d), CRANE_E_DOMAIN);
    assert_string_equal(d.field, "zk");
    assert_close(d.max, 9.81 * 25.0 / (84.0 * sqrt(5.0) / 25.0), TOL(1e-15, 4.0), d.max);

    static const char *const NAMES[CRANE_RATE_COUNT] = {"drive_force_rate", "jib_torque_rate", "lever_torque_rate"};
    for (int32_t i = 0; i < (int32_t)CRANE_RATE_COUNT; i++) {
        crane_rate_limits_t rates = {{R(0.0), R(0.0), R(0.0)}};
        assert_int_equal(crane_rate_limits_validate(&rates, &d), CRANE_OK);
        rates.max[i] = R(-1.0);
        assert_int_equal(crane_rate_limits_validate(&rates, &d), CRANE_E_RANGE);
        assert_string_equal(d.field, NAMES[i]);
        assert_true((d.min == R(0.0)) && (d.max == CRANE_RATE_LIMIT_MAX) && (d.value == R(-1.0)));
        rates.max[i] = R(INFINITY);
        assert_int_equal(crane_rate_limits_validate(&rates, &d), CRANE_E_NOT_FINITE);
        assert_string_equal(d.field, NAMES[i]);
        const crane_trajectory_t ok = smooth_ok(&rq);
        assert_int_equal(crane_plan_check_rates(&m, &ok, &lim, &rates, INTERVALS, NULL, &d), CRANE_E_NOT_FINITE);
        assert_string_equal(d.field, NAMES[i]);
        crane_tc_result_t r;
        assert_int_equal(crane_plan_shortest_tc_programme(&m, &rq, CRANE_PROGRAMME_SMOOTH, &lim, &rates, CRANE_SMOOTH_TC_MIN, R(60.0),
                                                          R(1e-3), INTERVALS, &r, &d), CRANE_E_NOT_FINITE);
        assert_string_equal(d.field, NAMES[i]);
        assert_string_equal(crane_limit_name((crane_limit_t)((int32_t)CRANE_LIMIT_RATE_FIRST + i)), NAMES[i]);
    }
    assert_int_equal(crane_rate_limits_validate(NULL, &d), CRANE_E_NULL);
    crane_tc_result_t r;
    assert_int_equal(crane_plan_shortest_tc_programme(&m, &rq, (crane_programme_t)7, &lim, NULL, R(2.0), R(60.0),
                                                      R(1e-3), INTERVALS, &r, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "programme");
    assert_int_equal(crane_rate_limit(CRANE_RATE_LEVER_TORQUE), CRANE_LIMIT_LEVER_TORQUE_RATE);
    assert_int_equal(crane_rate_limit((crane_rate_t)3), CRANE_LIMIT_ALL_COUNT);
    assert_true(crane_limit_applies(CRANE_MACHINE_BRIDGE, CRANE_LIMIT_DRIVE_FORCE_RATE));
    assert_false(crane_limit_applies(CRANE_MACHINE_BRIDGE, CRANE_LIMIT_JIB_TORQUE_RATE));
    assert_false(crane_limit_applies(CRANE_MACHINE_HARBOUR, CRANE_LIMIT_DRIVE_FORCE_RATE));
    assert_true(crane_limit_applies(CRANE_MACHINE_HARBOUR, CRANE_LIMIT_LEVER_TORQUE_RATE));
}

static void test_cost(void **state)
{
    (void)state;
    /* The library's smooth J against a test-side one: the septic's snap integral in closed form,
     * int_0^1 (d^4/du^4 (35u^4 - 84u^5 + 70u^6 - 20u^7))^2 du = 100800, plus the x-part by this
     * file's own Gauss-Legendre panels over x'', x''', x'''' and a central difference of x''''. */
    crane_trajectory_request_t rq;
    (void)default_machine(CRANE_MACHINE_BRIDGE, NULL, &rq);
    const crane_trajectory_t paper = solve_ok(&rq);
    const crane_trajectory_t smooth = smooth_ok(&rq);
    crane_real_t jp = R(0.0);
    crane_real_t js = R(0.0);
    assert_int_equal(crane_trajectory_cost(&paper, &jp), CRANE_OK);
    assert_int_equal(crane_trajectory_cost(&smooth, &js), CRANE_OK);
    const double tc = (double)rq.tc;
    const double tau = 0.5 * tc;
    const double jz = 0.5 * 100800.0 * (double)rq.zk * (double)rq.zk / pow(tau, 7.0);
    const int32_t panels = 80;
    const double w = tc / (double)panels;
    double jx = 0.0;
    for (int32_t p = 0; p < panels; p++) {
        for (int32_t n = 0; n < 8; n++) {
            const double t = (((double)p + 0.5) * w) + (0.5 * w * TGL_X[n]);
            const crane_payload_state_t s = eval_ok(&smooth, t, CRANE_SIDE_RIGHT);
            double f4[5];
            for (int32_t j = 0; j < 5; j++) {
                f4[j] = (double)eval_ok(&smooth, t + ((double)(j - 2) * FD_STEP), CRANE_SIDE_RIGHT).x[4];
            }
            const double x5 = central_diff(f4, FD_STEP);
            const double f = ((double)s.x[2] * (double)s.x[2]) + ((double)s.x[3] * (double)s.x[3]) +
                             ((double)s.x[4] * (double)s.x[4]) + (x5 * x5);
            jx += 0.5 * f * TGL_W[n] * 0.5 * w;
        }
    }
    /* float: the difference quotient of a float x'''' (64 ulp over a 1/32 s step, FD_TOL) is ~2e-4 of
     * x''''' and enters J squared, doubled: 2^15 ulp = 2e-3 bounds it */
    assert_close(js, jx + jz, TOL(1e-6, 32768.0), js);
    /* the smooth path pays for its continuity: it costs more than the paper's optimum costs under
     * the paper's J, which lacks the x''''' term and weighs jerk instead of snap */
    assert_true(jx > 0.0);
    assert_true(js > jp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_boundary_conditions), cmocka_unit_test(test_setpoints_continuous),
        cmocka_unit_test(test_paper_path_unchanged), cmocka_unit_test(test_rate_check),
        cmocka_unit_test(test_shortest_with_rates), cmocka_unit_test(test_invalid),
        cmocka_unit_test(test_cost),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
