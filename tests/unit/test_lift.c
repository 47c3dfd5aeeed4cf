/*
 * The lift that overlaps the travel (CRANE_LIFT_OVERLAP), the obstacles and the planner that
 * chooses the lift window with tc (docs/MATH.md, "The lift that overlaps the travel").
 */
#include <string.h>

#include "test_support.h"

/* The searched tc range: what every programme accepts in both real types (craneopt/real.h). */
#define TC_LO R(fmax(2.0, (double)CRANE_SMOOTH_TC_MIN))
#define TC_HI R(fmin(120.0, (double)CRANE_TC_MAX))

/* Boundary values of the lift window, both programmes and both directions: rest of z to the
 * programme's order at both ends of the window, the horizontal motion unchanged. */
static void test_window_boundary_conditions(void **state)
{
    (void)state;
    static const double FRACTIONS[4] = {0.5, 0.625, 0.84375, 1.0};
    static const crane_programme_t PROGRAMMES[2] = {CRANE_PROGRAMME_PAPER, CRANE_PROGRAMME_SMOOTH};
    crane_trajectory_request_t rq;
    (void)default_machine(CRANE_MACHINE_BRIDGE, NULL, &rq);
    for (int p = 0; p < 2; p++) {
        for (int dir = 0; dir < 2; dir++) {
            for (int f = 0; f < 4; f++) {
                crane_trajectory_request_t r = rq;
                r.tc = R(12.0);
                if (dir == 1) {
                    r.direction = CRANE_DIRECTION_TO_VESSEL;
                    r.x0 = rq.xk;
                    r.z0 = rq.zk;
                    r.xk = -rq.xk;
                    r.zk = -rq.zk;
                }
                crane_trajectory_t tr;
                crane_trajectory_t ref;
                assert_int_equal(crane_trajectory_solve_lift(&r, PROGRAMMES[p], CRANE_LIFT_OVERLAP, R(FRACTIONS[f]), &tr, NULL),
                                 CRANE_OK);
                assert_int_equal(crane_trajectory_solve_programme(&r, PROGRAMMES[p], &ref, NULL), CRANE_OK);
                const double tc = (double)r.tc;
                const double tb = FRACTIONS[f] * tc;
                /* the window in time: [0, t_b] for the transfer, [tc - t_b, tc] for the return */
                const double ta = (dir == 0) ? 0.0 : (tc - tb);
                const double te = (dir == 0) ? tb : tc;
                double tau = 0.0;
                crane_real_t tau_r = R(0.0);
                assert_int_equal(crane_trajectory_tau(&tr, &tau_r), CRANE_OK);
                tau = (double)tau_r;
                assert_close(tau, (dir == 0) ? te : ta, TOL(1e-12, 8), tc);
                /* the overlap's lift rests to z'''' (nonic, smooth programme) or z''' (septic, paper programme) */
                const int order = (PROGRAMMES[p] == CRANE_PROGRAMME_SMOOTH) ? 5 : 4;
                const double zscale = fabs((double)r.zk);
                const double edges[2] = {ta, te};
                for (int e = 0; e < 2; e++) {
                    const double z_expected = (double)r.z0 + (((e == 0) ? 0.0 : 1.0) * (double)r.zk);
                    for (int side = 0; side < 2; side++) {
                        const crane_payload_state_t s = eval_ok(&tr, edges[e], side ? CRANE_SIDE_LEFT : CRANE_SIDE_RIGHT);
                        assert_close(s.z[0], z_expected, TOL(1e-9, VALUE_ULPS), zscale);
                        double tk = 1.0;
                        for (int k = 1; (k < order) && (k < 5); k++) {
                            tk *= tb; /* derivatives scaled by the window: z^(k) t_b^k / zk */
                            assert_close(s.z[k] * tk, 0.0, TOL(1e-9, VALUE_ULPS * 64.0), zscale);
                        }
                    }
                }
                /* the horizontal motion does not depend on the window (the cost separates) */
                for (int k = 0; k <= 20; k++) {
                    const double t = tc * (double)k / 20.0;
                    const crane_payload_state_t a = eval_ok(&tr, t, CRANE_SIDE_RIGHT);
                    const crane_payload_state_t b = eval_ok(&ref, t, CRANE_SIDE_RIGHT);
                    for (int d = 0; d < 5; d++) {
                        assert_true(a.x[d] == b.x[d]);
                    }
                }
                /* the lift is monotone and within [z0, z0 + zk] on a fine grid */
                double prev = (double)r.z0;
                for (int k = 0; k <= 400; k++) {
                    const crane_payload_state_t s = eval_ok(&tr, tc * (double)k / 400.0, CRANE_SIDE_RIGHT);
                    const double step = (s.z[0] - prev) * ((r.zk > 0) ? 1.0 : -1.0);
                    assert_true(step >= -TOL(1e-12, VALUE_ULPS) * zscale);
                    prev = s.z[0];
                }
            }
        }
    }
}

/* With the overlap option off the output is today's, bit for bit: against the unchanged path. */
static void test_paper_lift_unchanged(void **state)
{
    (void)state;
    for (int m = 0; m < 2; m++) {
        const crane_machine_kind_t kind = (m == 0) ? CRANE_MACHINE_BRIDGE : CRANE_MACHINE_HARBOUR;
        crane_limits_t lim;
        crane_trajectory_request_t rq;
        const crane_machine_t mc = default_machine(kind, &lim, &rq);
        for (int p = 0; p < 2; p++) {
            const crane_programme_t prog = (p == 0) ? CRANE_PROGRAMME_PAPER : CRANE_PROGRAMME_SMOOTH;
            crane_trajectory_t a;
            crane_trajectory_t b;
            assert_int_equal(crane_trajectory_solve_programme(&rq, prog, &a, NULL), CRANE_OK);
            assert_int_equal(crane_trajectory_solve_lift(&rq, prog, CRANE_LIFT_PAPER, R(0.9), &b, NULL), CRANE_OK);
            for (int k = 0; k <= 200; k++) {
                const double t = (double)rq.tc * (double)k / 200.0;
                for (int side = 0; side < 2; side++) {
                    crane_setpoint_t sa;
                    crane_setpoint_t sb;
                    assert_int_equal(crane_machine_eval(&mc, &a, R(t), side ? CRANE_SIDE_LEFT : CRANE_SIDE_RIGHT, &sa, NULL), CRANE_OK);
                    assert_int_equal(crane_machine_eval(&mc, &b, R(t), side ? CRANE_SIDE_LEFT : CRANE_SIDE_RIGHT, &sb, NULL), CRANE_OK);
                    assert_memory_equal(&sa.payload, &sb.payload, sizeof sa.payload);
                    if (kind == CRANE_MACHINE_BRIDGE) {
                        assert_true(sa.bridge.Fd == sb.bridge.Fd);
                    } else {
                        assert_true((sa.harbour.M_A == sb.harbour.M_A) && (sa.harbour.M_B == sb.harbour.M_B));
                    }
                }
            }
            /* the search: the paper's lift without obstacles is crane_plan_shortest_tc_programme */
            crane_tc_result_t r0;
            crane_lift_result_t r1;
            crane_obstacles_t none;
            memset(&none, 0, sizeof none);
            assert_int_equal(crane_plan_shortest_tc_programme(&mc, &rq, prog, &lim, NULL, TC_LO, TC_HI, R(1e-3), 500, &r0, NULL),
                             CRANE_OK);
            assert_int_equal(crane_plan_shortest_lift(&mc, &rq, prog, CRANE_LIFT_PAPER, &lim, NULL, &none, TC_LO, TC_HI,
                                                      R(1e-3), 500, &r1, NULL),
                             CRANE_OK);
            assert_true(r0.tc == r1.result.tc);
            assert_int_equal(r0.binding, r1.result.binding);
            assert_memory_equal(&r0.peaks, &r1.result.peaks, sizeof r0.peaks);
        }
    }
}

static crane_obstacles_t one_square(double x0, double z0, double side, double margin)
{
    crane_obstacles_t o;
    memset(&o, 0, sizeof o);
    o.count = 1;
    o.clearance = R(margin);
    const double xs[5] = {x0, x0 + side, x0 + side, x0, x0};
    const double zs[5] = {z0, z0, z0 + side, z0 + side, z0};
    o.polygon[0].count = 5;
    for (int i = 0; i < 5; i++) {
        o.polygon[0].x[i] = R(xs[i]);
        o.polygon[0].z[i] = R(zs[i]);
    }
    return o;
}

static void expect_field(const crane_obstacles_t *o, const crane_trajectory_request_t *rq, crane_status_t st,
                         const char *field)
{
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_obstacles_validate(o, rq, &d), st);
    assert_non_null(d.field);
    assert_string_equal(d.field, field);
}

static void test_obstacle_validation(void **state)
{
    (void)state;
    crane_trajectory_request_t rq;
    (void)default_machine(CRANE_MACHINE_BRIDGE, NULL, &rq);
    crane_obstacles_t o = one_square(3.0, -3.0, 1.0, 0.5);
    assert_int_equal(crane_obstacles_validate(&o, &rq, NULL), CRANE_OK);
    assert_int_equal(crane_obstacles_validate(NULL, &rq, NULL), CRANE_E_NULL);
    crane_obstacles_t b = o;
    b.polygon[0].x[4] = R(3.5); /* open ring */
    expect_field(&b, &rq, CRANE_E_RANGE, "obstacle[0].closed");
    b = o;
    b.count = 5;
    expect_field(&b, &rq, CRANE_E_RANGE, "obstacles.count");
    b = o;
    b.clearance = R(-0.1);
    expect_field(&b, &rq, CRANE_E_RANGE, "clearance");
    b = o;
    b.polygon[0].count = 3;
    expect_field(&b, &rq, CRANE_E_RANGE, "obstacle[0].count");
    b = o;
    b.polygon[0].z[2] = R(NAN);
    expect_field(&b, &rq, CRANE_E_NOT_FINITE, "obstacle[0].vertex");
    /* a bow tie: edges 0 and 2 cross */
    b = o;
    b.count = 2;
    b.polygon[1] = o.polygon[0];
    b.polygon[1].x[2] = R(3.0);
    b.polygon[1].x[3] = R(4.0);
    expect_field(&b, &rq, CRANE_E_RANGE, "obstacle[1].self_intersecting");
    /* an edge that folds back onto its predecessor */
    b = o;
    b.polygon[0].count = 6;
    const double fx[6] = {3.0, 4.0, 3.5, 3.5, 3.0, 3.0};
    const double fz[6] = {-3.0, -3.0, -3.0, -2.0, -2.0, -3.0};
    for (int i = 0; i < 6; i++) {
        b.polygon[0].x[i] = R(fx[i]);
        b.polygon[0].z[i] = R(fz[i]);
    }
    expect_field(&b, &rq, CRANE_E_RANGE, "obstacle[0].self_intersecting");
    /* a repeated vertex */
    b = o;
    b.polygon[0].count = 6;
    b.polygon[0].x[5] = o.polygon[0].x[4];
    b.polygon[0].z[5] = o.polygon[0].z[4];
    expect_field(&b, &rq, CRANE_E_RANGE, "obstacle[0].edge");
    /* covering the start point (within the margin) and the end point */
    b = one_square(-0.2, -0.2, 0.4, 0.0);
    expect_field(&b, &rq, CRANE_E_RANGE, "obstacle[0].covers_start");
    b = one_square(0.3, -0.1, 0.5, 0.5);
    expect_field(&b, &rq, CRANE_E_RANGE, "obstacle[0].covers_start");
    b = one_square((double)rq.xk - 1.0, (double)rq.zk - 1.0, 0.5, 0.8); /* 0.71 m from the end point */
    expect_field(&b, &rq, CRANE_E_RANGE, "obstacle[0].covers_end");
    /* the defaults are valid for their example transfers */
    for (int m = 0; m < 2; m++) {
        const crane_machine_kind_t kind = (m == 0) ? CRANE_MACHINE_BRIDGE : CRANE_MACHINE_HARBOUR;
        crane_trajectory_request_t ex;
        crane_obstacles_t def;
        (void)default_machine(kind, NULL, &ex);
        assert_int_equal(crane_default_obstacles(kind, &def), CRANE_OK);
        assert_true(def.count > 0);
        assert_int_equal(crane_obstacles_validate(&def, &ex, NULL), CRANE_OK);
    }
}

/* Test-side geometry, independent of the library's: distance to a polygon's boundary and the
 * even-odd inside test. */
static double boundary_distance(const crane_polygon_t *p, double x, double z, int *inside)
{
    double best = 1e300;
    int in = 0;
    for (int i = 0; i + 1 < p->count; i++) {
        const double ax = (double)p->x[i];
        const double az = (double)p->z[i];
        const double bx = (double)p->x[i + 1];
        const double bz = (double)p->z[i + 1];
        const double ex = bx - ax;
        const double ez = bz - az;
        double u = (((x - ax) * ex) + ((z - az) * ez)) / ((ex * ex) + (ez * ez));
        u = fmin(1.0, fmax(0.0, u));
        best = fmin(best, hypot(x - (ax + (u * ex)), z - (az + (u * ez))));
        if (((az > z) != (bz > z)) && (x < (ax + (((z - az) / ez) * ex)))) {
            in = !in;
        }
    }
    *inside = in;
    return best;
}

/* Every plan the planner accepts keeps the payload, sway included, out of every obstacle by its
 * margin, on a grid 40 times finer than the check's. */
static void test_accepted_plans_clear_obstacles(void **state)
{
    (void)state;
    int accepted = 0;
    for (int m = 0; m < 2; m++) {
        const crane_machine_kind_t kind = (m == 0) ? CRANE_MACHINE_BRIDGE : CRANE_MACHINE_HARBOUR;
        crane_limits_t lim;
        crane_trajectory_request_t ex;
        const crane_machine_t mc = default_machine(kind, &lim, &ex);
        crane_obstacles_t ob;
        assert_int_equal(crane_default_obstacles(kind, &ob), CRANE_OK);
        for (int c = 0; c < 8; c++) {
            const crane_programme_t prog = ((c & 1) != 0) ? CRANE_PROGRAMME_SMOOTH : CRANE_PROGRAMME_PAPER;
            const crane_lift_t lift = ((c & 2) != 0) ? CRANE_LIFT_OVERLAP : CRANE_LIFT_PAPER;
            crane_trajectory_request_t rq = ex;
            if ((c & 4) != 0) {
                rq.direction = CRANE_DIRECTION_TO_VESSEL;
                rq.x0 = ex.xk;
                rq.z0 = ex.zk;
                rq.xk = -ex.xk;
                rq.zk = -ex.zk;
            }
            crane_lift_result_t res;
            const int32_t intervals = 500;
            crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
            const crane_status_t st = crane_plan_shortest_lift(&mc, &rq, prog, lift, &lim, NULL, &ob, TC_LO, TC_HI,
                                                               R(1e-2), intervals, &res, &d);
            if (st != CRANE_OK) {
                print_message("machine %d case %d not planned: %s %s\n", m, c, crane_status_name(st),
                              (d.field != NULL) ? d.field : "");
                continue;
            }
            accepted++;
            rq.tc = res.result.tc;
            crane_trajectory_t tr;
            assert_int_equal(crane_trajectory_solve_lift(&rq, prog, lift, res.lift_fraction, &tr, NULL), CRANE_OK);
            const int fine = 40 * intervals;
            double worst = 1e300;
            for (int k = 0; k <= fine; k++) {
                const crane_payload_state_t s = eval_ok(&tr, (double)rq.tc * (double)k / (double)fine, CRANE_SIDE_RIGHT);
                for (int j = 0; j < ob.count; j++) {
                    int inside = 0;
                    const double dist = boundary_distance(&ob.polygon[j], s.x[0], s.z[0], &inside);
                    assert_false(inside);
                    worst = fmin(worst, dist - (double)ob.clearance);
                }
            }
            assert_true(worst >= -TOL(1e-9, VALUE_ULPS) * 10.0);
            /* the reported minimum is the check grid's: never below the fine grid's */
            assert_true((double)res.clearance.value >= worst - TOL(1e-9, VALUE_ULPS) * 10.0);
        }
    }
    assert_int_equal(accepted, 16);
}

/* The overlap is never slower than the paper's lift, and an obstacle that the paper's path clears
 * but a late lift does not makes the search name it or stay short of it. */
static void test_overlap_search(void **state)
{
    (void)state;
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    const crane_machine_t mc = default_machine(CRANE_MACHINE_BRIDGE, &lim, &rq);
    crane_obstacles_t ob;
    assert_int_equal(crane_default_obstacles(CRANE_MACHINE_BRIDGE, &ob), CRANE_OK);
    crane_lift_result_t paper;
    crane_lift_result_t overlap;
    crane_lift_result_t free_;
    crane_obstacles_t none;
    memset(&none, 0, sizeof none);
    assert_int_equal(crane_plan_shortest_lift(&mc, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_PAPER, &lim, NULL, &ob, TC_LO,
                                              TC_HI, R(1e-3), 500, &paper, NULL),
                     CRANE_OK);
    assert_int_equal(crane_plan_shortest_lift(&mc, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_OVERLAP, &lim, NULL, &ob, TC_LO,
                                              TC_HI, R(1e-3), 500, &overlap, NULL),
                     CRANE_OK);
    assert_int_equal(crane_plan_shortest_lift(&mc, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_OVERLAP, &lim, NULL, &none, TC_LO,
                                              TC_HI, R(1e-3), 500, &free_, NULL),
                     CRANE_OK);
    assert_true(overlap.result.tc < paper.result.tc);
    assert_true(free_.result.tc <= overlap.result.tc);
    assert_true(overlap.lift_fraction > R(0.5));
    assert_true(overlap.clearance.value >= R(0.0));
    /* the window is a parameter of the search: a slightly shorter tc breaks a limit at that window */
    crane_trajectory_request_t r = rq;
    r.tc = overlap.result.tc - R(0.01);
    crane_trajectory_t tr;
    crane_clearance_t c;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    if (crane_trajectory_solve_lift(&r, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_OVERLAP, overlap.lift_fraction, &tr, NULL) == CRANE_OK) {
        assert_int_equal(crane_plan_check_obstacles(&mc, &tr, &lim, NULL, &ob, 500, &c, &d), CRANE_E_INFEASIBLE);
    }
    /* invalid lift inputs name their field */
    d.field = NULL;
    assert_int_equal(crane_trajectory_solve_lift(&rq, CRANE_PROGRAMME_PAPER, CRANE_LIFT_OVERLAP, R(0.2), &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "lift_fraction");
    assert_int_equal(crane_trajectory_solve_lift(&rq, CRANE_PROGRAMME_PAPER, (crane_lift_t)7, R(0.5), &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "lift");
    /* the slack-rope bound follows the window */
    r = rq;
    r.tc = R(4.0);
    r.zk = R(8.0);
    assert_int_equal(crane_trajectory_solve_lift(&r, CRANE_PROGRAMME_PAPER, CRANE_LIFT_OVERLAP, R(0.25), &tr, &d), CRANE_E_DOMAIN);
    assert_string_equal(d.field, "zk");
    assert_int_equal(crane_trajectory_solve_lift(&r, CRANE_PROGRAMME_PAPER, CRANE_LIFT_OVERLAP, R(1.0), &tr, &d), CRANE_OK);
}

/* With no shape option the new entry points are today's: the same trajectory (every derivative at
 * every sampled instant, bit for bit) and the same search result. */
static void test_shape_defaults_unchanged(void **state)
{
    (void)state;
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    const crane_machine_t mc = default_machine(CRANE_MACHINE_BRIDGE, &lim, &rq);
    static const crane_programme_t PROGRAMMES[2] = {CRANE_PROGRAMME_PAPER, CRANE_PROGRAMME_SMOOTH};
    static const crane_lift_t LIFTS[2] = {CRANE_LIFT_PAPER, CRANE_LIFT_OVERLAP};
    const crane_shape_t zero = {R(0.0), R(0.0)};
    rq.tc = R(12.0);
    for (int p = 0; p < 2; p++) {
        for (int l = 0; l < 2; l++) {
            crane_trajectory_t a;
            crane_trajectory_t b;
            crane_trajectory_t c;
            assert_int_equal(crane_trajectory_solve_lift(&rq, PROGRAMMES[p], LIFTS[l], R(0.8), &a, NULL), CRANE_OK);
            assert_int_equal(crane_trajectory_solve_shape(&rq, PROGRAMMES[p], LIFTS[l], R(0.8), NULL, &b, NULL), CRANE_OK);
            assert_int_equal(crane_trajectory_solve_shape(&rq, PROGRAMMES[p], LIFTS[l], R(0.8), &zero, &c, NULL), CRANE_OK);
            for (int i = 0; i <= 96; i++) {
                const double t = 12.0 * (double)i / 96.0;
                for (int side = 0; side < 2; side++) {
                    const crane_side_t sd = side ? CRANE_SIDE_LEFT : CRANE_SIDE_RIGHT;
                    const crane_payload_state_t sa = eval_ok(&a, t, sd);
                    const crane_payload_state_t sb = eval_ok(&b, t, sd);
                    const crane_payload_state_t sc = eval_ok(&c, t, sd);
                    for (int k = 0; k < 5; k++) {
                        assert_true((sa.x[k] == sb.x[k]) && (sa.z[k] == sb.z[k]));
                        assert_true((sa.x[k] == sc.x[k]) && (sa.z[k] == sc.z[k]));
                    }
                }
            }
        }
    }
    /* the search: options NULL and all zero give crane_plan_shortest_lift's answer exactly */
    crane_obstacles_t ob;
    assert_int_equal(crane_default_obstacles(CRANE_MACHINE_BRIDGE, &ob), CRANE_OK);
    crane_shape_options_t none;
    memset(&none, 0, sizeof none);
    crane_lift_result_t r0;
    crane_lift_result_t r1;
    crane_lift_result_t r2;
    assert_int_equal(crane_plan_shortest_lift(&mc, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_OVERLAP, &lim, NULL, &ob, TC_LO,
                                              TC_HI, R(1e-2), 200, &r0, NULL),
                     CRANE_OK);
    assert_int_equal(crane_plan_shortest_shape(&mc, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_OVERLAP, &lim, NULL, &ob, NULL,
                                               TC_LO, TC_HI, R(1e-2), 200, &r1, NULL),
                     CRANE_OK);
    assert_int_equal(crane_plan_shortest_shape(&mc, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_OVERLAP, &lim, NULL, &ob, &none,
                                               TC_LO, TC_HI, R(1e-2), 200, &r2, NULL),
                     CRANE_OK);
    assert_true((r0.result.tc == r1.result.tc) && (r0.result.tc == r2.result.tc));
    assert_true((r0.lift_fraction == r1.lift_fraction) && (r0.lift_fraction == r2.lift_fraction));
    assert_int_equal(r0.lift, r1.lift);
    assert_string_equal(r0.binding, r2.binding);
}

/* The cruise lift's joints: z continuous with z' = v_c on the arc, z'' .. z^(m) zero at t_a,
 * t_b - t_a and t_b from both sides (m = 3 paper, 4 smooth), z(t_b) = zk; for the smooth programme
 * the drive force is continuous there (left and right limits agree). */
static void test_cruise_joints(void **state)
{
    (void)state;
    crane_trajectory_request_t rq;
    const crane_machine_t mc = default_machine(CRANE_MACHINE_BRIDGE, NULL, &rq);
    static const crane_programme_t PROGRAMMES[2] = {CRANE_PROGRAMME_PAPER, CRANE_PROGRAMME_SMOOTH};
    for (int p = 0; p < 2; p++) {
        for (int dir = 0; dir < 2; dir++) {
            crane_trajectory_request_t r = rq;
            r.tc = R(10.0);
            if (dir == 1) {
                r.direction = CRANE_DIRECTION_TO_VESSEL;
                r.x0 = rq.xk;
                r.z0 = rq.zk;
                r.xk = -rq.xk;
                r.zk = -rq.zk;
            }
            const crane_shape_t shape = {(p == 1) ? R(0.8) : R(0.0), R(0.3)};
            crane_trajectory_t tr;
            assert_int_equal(crane_trajectory_solve_shape(&r, PROGRAMMES[p], CRANE_LIFT_CRUISE, R(0.7), &shape, &tr, NULL),
                             CRANE_OK);
            const double tc = 10.0;
            const double tb = 7.0;
            const double ta = 0.3 * tb;
            const double vc = (double)rq.zk / (tb - ta);
            /* the joints as the trajectory holds them (in float, 0.3 * 7 rounds differently) */
            const double j[3] = {(double)tr.blend, (double)(tr.lift_end - tr.blend), (double)tr.lift_end};
            const int order = (p == 1) ? 4 : 3;
            for (int e = 0; e < 3; e++) {
                const double t = (dir == 0) ? j[e] : (double)(R(tc) - R(j[e]));
                const crane_payload_state_t sl = eval_ok(&tr, t, CRANE_SIDE_LEFT);
                const crane_payload_state_t sr = eval_ok(&tr, t, CRANE_SIDE_RIGHT);
                assert_close(sl.z[0], sr.z[0], TOL(1e-12, VALUE_ULPS), (double)rq.zk);
                assert_close(fabs((double)sl.z[1]), (e < 2) ? fabs(vc) : 0.0, TOL(1e-12, VALUE_ULPS), fabs(vc));
                assert_close(sl.z[1], sr.z[1], TOL(1e-12, VALUE_ULPS), fabs(vc));
                /* float: the instant itself is only known to ~ulp(tc), and there z^(k) has the slope
                 * z^(k+1) ~ 840 v_c / t_a^k (the octic's I^(5)(0)): 2.5e-5 for k = 4, ~4e3 ulp */
                double scale = fabs(vc);
                for (int k = 2; k <= order; k++) {
                    scale /= ta;
                    assert_close(sl.z[k], 0.0, TOL(1e-9, 65536.0), scale);
                    assert_close(sr.z[k], 0.0, TOL(1e-9, 65536.0), scale);
                }
                if (p == 1) {
                    crane_setpoint_t a;
                    crane_setpoint_t b;
                    assert_int_equal(crane_machine_eval(&mc, &tr, R(t), CRANE_SIDE_LEFT, &a, NULL), CRANE_OK);
                    assert_int_equal(crane_machine_eval(&mc, &tr, R(t), CRANE_SIDE_RIGHT, &b, NULL), CRANE_OK);
                    assert_close(a.bridge.Fd, b.bridge.Fd, TOL(1e-9, 4096.0), 1e4);
                }
            }
            const crane_payload_state_t end = eval_ok(&tr, (dir == 0) ? tb : tc, CRANE_SIDE_RIGHT);
            assert_close(end.z[0], (double)(r.z0 + r.zk), TOL(1e-12, VALUE_ULPS), (double)rq.zk);
        }
    }
}

/* The time unit: x keeps its boundary values (rest to x'''' at 0 and tc, x(tc) = xk) for any theta,
 * theta = 1 is the unit-weight path bit for bit, and a shorter unit moves the path's inner layers
 * closer to the ends (peak |x''| falls towards the cubic's 6 xk / tc^2). */
static void test_time_unit(void **state)
{
    (void)state;
    crane_trajectory_request_t rq;
    (void)default_machine(CRANE_MACHINE_BRIDGE, NULL, &rq);
    rq.tc = R(12.0);
    static const double UNITS[4] = {0.5, 0.8, 1.0, 1.5}; /* tc / theta >= CRANE_SMOOTH_TC_MIN in float too */
    double peak_prev = 1e30;
    for (int u = 0; u < 4; u++) {
        const crane_shape_t shape = {R(UNITS[u]), R(0.0)};
        crane_trajectory_t tr;
        assert_int_equal(crane_trajectory_solve_shape(&rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_PAPER, R(0.5), &shape, &tr, NULL),
                         CRANE_OK);
        const crane_payload_state_t s0 = eval_ok(&tr, 0.0, CRANE_SIDE_RIGHT);
        const crane_payload_state_t s1 = eval_ok(&tr, 12.0, CRANE_SIDE_LEFT);
        assert_close(s1.x[0], (double)rq.xk, TOL(1e-9, VALUE_ULPS), (double)rq.xk);
        double scale = (double)rq.xk;
        for (int k = 1; k < 5; k++) {
            scale /= 12.0;
            assert_close(s0.x[k], 0.0, TOL(1e-9, 4096.0), scale);
            assert_close(s1.x[k], 0.0, TOL(1e-9, 4096.0), scale);
        }
        double peak = 0.0;
        for (int i = 0; i <= 400; i++) {
            peak = fmax(peak, fabs((double)eval_ok(&tr, 12.0 * (double)i / 400.0, CRANE_SIDE_RIGHT).x[2]));
        }
        if (u > 0) {
            assert_true(peak > peak_prev); /* a longer unit weighs the higher derivatives more */
        }
        peak_prev = peak;
        if (UNITS[u] == 1.0) {
            crane_trajectory_t ref;
            assert_int_equal(crane_trajectory_solve_programme(&rq, CRANE_PROGRAMME_SMOOTH, &ref, NULL), CRANE_OK);
            for (int i = 0; i <= 48; i++) {
                const crane_payload_state_t a = eval_ok(&tr, 12.0 * (double)i / 48.0, CRANE_SIDE_RIGHT);
                const crane_payload_state_t b = eval_ok(&ref, 12.0 * (double)i / 48.0, CRANE_SIDE_RIGHT);
                for (int k = 0; k < 5; k++) {
                    assert_true((a.x[k] == b.x[k]) && (a.z[k] == b.z[k]));
                }
            }
        }
    }
    assert_true(peak_prev > 4.0 * (double)rq.xk / 144.0); /* no rest-to-rest path beats bang-bang */
}

/* Bad shape inputs name their field; the shaped search keeps every limit and clears the obstacles,
 * and is never slower than the overlap's. */
static void test_shape_errors_and_search(void **state)
{
    (void)state;
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    const crane_machine_t mc = default_machine(CRANE_MACHINE_BRIDGE, &lim, &rq);
    crane_trajectory_t tr;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    rq.tc = R(12.0);
    crane_shape_t sh = {R(0.8), R(0.0)};
    assert_int_equal(crane_trajectory_solve_shape(&rq, CRANE_PROGRAMME_PAPER, CRANE_LIFT_PAPER, R(0.5), &sh, &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "time_unit");
    sh.time_unit = R(5.0);
    assert_int_equal(crane_trajectory_solve_shape(&rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_PAPER, R(0.5), &sh, &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "time_unit");
    sh.time_unit = R(0.0);
    sh.cruise_blend = R(0.6);
    assert_int_equal(crane_trajectory_solve_shape(&rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_CRUISE, R(0.5), &sh, &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "cruise_blend");
    sh.cruise_blend = R(0.3);
    assert_int_equal(crane_trajectory_solve_shape(&rq, CRANE_PROGRAMME_SMOOTH, (crane_lift_t)3, R(0.5), &sh, &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "lift");
    /* the cruise lift's slack-rope bound: k |v_c| / t_a < g */
    sh.cruise_blend = R(0.02);
    assert_int_equal(crane_trajectory_solve_shape(&rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_CRUISE, R(0.5), &sh, &tr, &d), CRANE_E_DOMAIN);
    assert_string_equal(d.field, "zk");
    /* the old entry point still refuses the new lift */
    assert_int_equal(crane_trajectory_solve_lift(&rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_CRUISE, R(0.5), &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "lift");
    crane_obstacles_t ob;
    assert_int_equal(crane_default_obstacles(CRANE_MACHINE_BRIDGE, &ob), CRANE_OK);
    crane_shape_options_t so;
    memset(&so, 0, sizeof so);
    so.cruise_speed = R(1.5);
    crane_lift_result_t res;
    assert_int_equal(crane_plan_shortest_shape(&mc, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_CRUISE, &lim, NULL, &ob, &so,
                                               TC_LO, TC_HI, R(1e-2), 200, &res, &d),
                     CRANE_E_RANGE);
    assert_string_equal(d.field, "cruise_speed");
    so.cruise_speed = R(0.0);
    so.time_unit[0] = R(0.8);
    assert_int_equal(crane_plan_shortest_shape(&mc, &rq, CRANE_PROGRAMME_PAPER, CRANE_LIFT_CRUISE, &lim, NULL, &ob, &so,
                                               TC_LO, TC_HI, R(1e-2), 200, &res, &d),
                     CRANE_E_RANGE);
    assert_string_equal(d.field, "time_unit");
    assert_int_equal(crane_plan_shortest_lift(&mc, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_CRUISE, &lim, NULL, &ob, TC_LO,
                                              TC_HI, R(1e-2), 200, &res, &d),
                     CRANE_E_RANGE);
    assert_string_equal(d.field, "lift");
    /* the shaped search: feasible, clear of the obstacles, not slower than the overlap's */
    so.time_unit[1] = R(1.0);
    crane_lift_result_t overlap;
    assert_int_equal(crane_plan_shortest_lift(&mc, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_OVERLAP, &lim, NULL, &ob, TC_LO,
                                              TC_HI, R(1e-2), 400, &overlap, NULL),
                     CRANE_OK);
    assert_int_equal(crane_plan_shortest_shape(&mc, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_CRUISE, &lim, NULL, &ob, &so,
                                               TC_LO, TC_HI, R(1e-2), 400, &res, NULL),
                     CRANE_OK);
    assert_true(res.result.tc <= overlap.result.tc);
    assert_true((res.time_unit == R(0.8)) || (res.time_unit == R(1.0)));
    crane_trajectory_request_t r = rq;
    r.tc = res.result.tc;
    const crane_shape_t chosen = {res.time_unit, res.cruise_blend};
    assert_int_equal(crane_trajectory_solve_shape(&r, CRANE_PROGRAMME_SMOOTH, res.lift, res.lift_fraction, &chosen, &tr, NULL),
                     CRANE_OK);
    crane_clearance_t c;
    assert_int_equal(crane_plan_check_obstacles(&mc, &tr, &lim, NULL, &ob, 400, &c, NULL), CRANE_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_window_boundary_conditions), cmocka_unit_test(test_paper_lift_unchanged),
        cmocka_unit_test(test_obstacle_validation), cmocka_unit_test(test_accepted_plans_clear_obstacles),
        cmocka_unit_test(test_overlap_search), cmocka_unit_test(test_shape_defaults_unchanged),
        cmocka_unit_test(test_cruise_joints), cmocka_unit_test(test_time_unit),
        cmocka_unit_test(test_shape_errors_and_search),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
