/*
 * Phase I: boundary conditions, one-sided limits, the tau = tc/2 symmetry, the Euler-Lagrange ODE,
 * optimality, analytic derivatives and input validation.
 */
#include "test_support.h"

#define N_CASES 8

/* The cases; a tc above the real type's cap (120 s in float) is run at CRANE_TC_MAX instead. */
static crane_trajectory_request_t case_request(int32_t i)
{
    static const double TC[N_CASES] = {20.0, 5.0, 37.3, 60.0, 12.0, 120.0, 20.0, 8.5};
    static const double XK[N_CASES] = {9.0, -3.5, 33.0, -60.0, 1.0, 250.0, 0.0, 17.0};
    static const double ZK[N_CASES] = {8.0, 2.0, -12.0, 30.0, 0.0, -40.0, 6.0, -9.0};
    static const double X0[N_CASES] = {0.0, 1.25, -40.0, 3.0, 0.0, 7.0, -2.0, 0.5};
    static const double Z0[N_CASES] = {0.0, -0.5, 11.0, -8.0, 2.0, 0.0, 0.0, 1.0};
    crane_trajectory_request_t r = {R(X0[i]), R(Z0[i]), R(XK[i]), R(ZK[i]), R(fmin(TC[i], (double)CRANE_TC_MAX)), CRANE_R(9.81),
                                    ((i % 2) == 0) ? CRANE_DIRECTION_TO_HOPPER : CRANE_DIRECTION_TO_VESSEL};
    return r;
}

static void test_boundary_conditions(void **state)
{
    (void)state;
    for (int32_t c = 0; c < (2 * N_CASES); c++) {
        crane_trajectory_request_t rq = case_request(c % N_CASES);
        rq.direction = (c < N_CASES) ? CRANE_DIRECTION_TO_HOPPER : CRANE_DIRECTION_TO_VESSEL;
        const crane_trajectory_t tr = solve_ok(&rq);
        const double sx = fabs(rq.xk);
        const crane_payload_state_t s0 = eval_ok(&tr, 0.0, CRANE_SIDE_RIGHT);
        const crane_payload_state_t s1 = eval_ok(&tr, rq.tc, CRANE_SIDE_LEFT);
        /* eqs. (3), (4), (8): rest at both ends, x''' included */
        assert_close(s0.x[0], rq.x0, TOL(1e-12, VALUE_ULPS), sx);
        assert_close(s1.x[0], rq.x0 + rq.xk, TOL(1e-12, VALUE_ULPS), sx);
        for (int32_t k = 1; k < 4; k++) {
            assert_close(s0.x[k], 0.0, TOL(1e-12, VALUE_ULPS), sx);
            assert_close(s1.x[k], 0.0, TOL(1e-12, VALUE_ULPS), sx);
        }
        assert_close(s0.z[0], rq.z0, TOL(1e-12, VALUE_ULPS), rq.zk);
        assert_close(s1.z[0], rq.z0 + rq.zk, TOL(1e-12, VALUE_ULPS), rq.zk);
        for (int32_t k = 1; k < 3; k++) {
            assert_close(s0.z[k], 0.0, TOL(1e-12, VALUE_ULPS), rq.zk);
            assert_close(s1.z[k], 0.0, TOL(1e-12, VALUE_ULPS), rq.zk);
        }
        /* eq. (6): vertical rope, no swing rate, S = g at both ends */
        assert_close(s0.psi[0], 0.0, TOL(1e-12, VALUE_ULPS), 1.0);
        assert_close(s0.psi[1], 0.0, TOL(1e-12, VALUE_ULPS), 1.0);
        assert_close(s0.S[0], rq.g, TOL(1e-12, VALUE_ULPS), 1.0);
        assert_close(s1.psi[0], 0.0, TOL(1e-12, VALUE_ULPS), 1.0);
        assert_close(s1.psi[1], 0.0, TOL(1e-12, VALUE_ULPS), 1.0);
        assert_close(s1.S[0], rq.g, TOL(1e-12, VALUE_ULPS), 1.0);
        /* the vertical joint at tau: reached (transfer) or left (return) at rest */
        const crane_payload_state_t st = eval_ok(&tr, 0.5 * rq.tc,
                                                 (rq.direction == CRANE_DIRECTION_TO_HOPPER) ? CRANE_SIDE_LEFT : CRANE_SIDE_RIGHT);
        assert_close(st.z[0], (rq.direction == CRANE_DIRECTION_TO_HOPPER) ? (rq.z0 + rq.zk) : rq.z0, TOL(1e-12, VALUE_ULPS), rq.zk);
        assert_close(st.z[1], 0.0, TOL(1e-12, VALUE_ULPS), rq.zk);
        assert_close(st.z[2], 0.0, TOL(1e-12, VALUE_ULPS), rq.zk);
    }
}

static void test_flat_at_height(void **state)
{
    (void)state;
    crane_trajectory_request_t rq = case_request(0);
    for (int32_t d = 0; d < 2; d++) {
        rq.direction = (d == 0) ? CRANE_DIRECTION_TO_HOPPER : CRANE_DIRECTION_TO_VESSEL;
        const crane_trajectory_t tr = solve_ok(&rq);
        for (int32_t k = 1; k < 50; k++) {
            const double t = (rq.tc * 0.5) * ((double)k / 50.0);
            /* transfer: at height after tau; return: at height before tc - tau */
            const double tf = (d == 0) ? (rq.tc - t) : t;
            const crane_payload_state_t s = eval_ok(&tr, tf, CRANE_SIDE_RIGHT);
            assert_close(s.z[0], (d == 0) ? (rq.z0 + rq.zk) : rq.z0, 0.0, 1.0);
            for (int32_t j = 1; j < 5; j++) {
                assert_close(s.z[j], 0.0, 0.0, 1.0);
            }
        }
    }
}

static void test_one_sided_limits(void **state)
{
    (void)state;
    crane_trajectory_request_t rq = case_request(0);
    const double tau = 0.5 * rq.tc;
    const crane_trajectory_t tr = solve_ok(&rq);
    const crane_payload_state_t l0 = eval_ok(&tr, 0.0, CRANE_SIDE_LEFT);
    const crane_payload_state_t r0 = eval_ok(&tr, 0.0, CRANE_SIDE_RIGHT);
    /* before the start everything rests; right after it the controls jump */
    assert_true(l0.x[4] == 0.0);
    assert_true(l0.z[3] == 0.0);
    assert_true(r0.x[4] > 0.0);
    /* min-jerk quintic: z'''(0+) = 60 zk / tau^3, z'''(tau-) = 60 zk / tau^3, z'''(tau+) = 0 */
    assert_close(r0.z[3], 60.0 * rq.zk / (tau * tau * tau), TOL(1e-12, VALUE_ULPS), 1.0);
    assert_close(eval_ok(&tr, tau, CRANE_SIDE_LEFT).z[3], 60.0 * rq.zk / (tau * tau * tau), TOL(1e-12, VALUE_ULPS), 1.0);
    assert_true(eval_ok(&tr, tau, CRANE_SIDE_RIGHT).z[3] == 0.0);
    /* at tc the control steps back to zero; the motion is antisymmetric, so x''''(tc-) = -x''''(0+) */
    const crane_payload_state_t lt = eval_ok(&tr, rq.tc, CRANE_SIDE_LEFT);
    const crane_payload_state_t rt = eval_ok(&tr, rq.tc, CRANE_SIDE_RIGHT);
    assert_close(lt.x[4], -r0.x[4], TOL(1e-12, VALUE_ULPS), r0.x[4]);
    assert_true(rt.x[4] == 0.0);
    assert_true(rt.x[0] == (rq.x0 + rq.xk));
    /* the tick convention: psi'' (hence F_d) jumps at 0 by x''''(0+)/g */
    assert_close(r0.psi[2], r0.x[4] / rq.g, TOL(1e-12, VALUE_ULPS), 1.0);
    assert_true(l0.psi[2] == 0.0);
    /* outside [0, tc]: rest */
    const crane_payload_state_t before = eval_ok(&tr, -3.0, CRANE_SIDE_RIGHT);
    const crane_payload_state_t after = eval_ok(&tr, rq.tc + 3.0, CRANE_SIDE_LEFT);
    assert_true((before.x[0] == rq.x0) && (before.x[1] == 0.0) && (before.S[0] == rq.g));
    assert_true((after.x[0] == rq.x0 + rq.xk) && (after.z[0] == rq.z0 + rq.zk) && (after.x[1] == 0.0));
}

static void test_return_mirrors_transfer(void **state)
{
    (void)state;
    /* The return trip is the transfer run backwards: the return from B to A at time t is where the
     * transfer from A to B is at tc - t, with the rates reversed. */
    for (int32_t c = 0; c < N_CASES; c++) {
        crane_trajectory_request_t fw = case_request(c);
        fw.direction = CRANE_DIRECTION_TO_VESSEL; /* its transfer twin below goes the other way */
        crane_trajectory_request_t tw = fw;
        tw.direction = CRANE_DIRECTION_TO_HOPPER;
        tw.x0 = fw.x0 + fw.xk;
        tw.z0 = fw.z0 + fw.zk;
        tw.xk = -fw.xk;
        tw.zk = -fw.zk;
        const crane_trajectory_t ret = solve_ok(&fw);
        const crane_trajectory_t tra = solve_ok(&tw);
        for (int32_t k = 1; k < 40; k++) {
            const double t = fw.tc * (double)k / 40.0;
            const crane_payload_state_t a = eval_ok(&ret, t, CRANE_SIDE_RIGHT);
            const crane_payload_state_t b = eval_ok(&tra, fw.tc - t, CRANE_SIDE_LEFT);
            const double sign[5] = {1.0, -1.0, 1.0, -1.0, 1.0};
            for (int32_t j = 0; j < 5; j++) {
                assert_close(a.x[j], sign[j] * b.x[j], TOL(1e-11, VALUE_ULPS), fabs(fw.xk) + fabs(fw.x0));
                assert_close(a.z[j], sign[j] * b.z[j], TOL(1e-11, VALUE_ULPS), fabs(fw.zk) + fabs(fw.z0));
            }
            assert_close(a.psi[0], b.psi[0], TOL(1e-12, VALUE_ULPS), 1.0);
            assert_close(a.psi[1], -b.psi[1], TOL(1e-12, VALUE_ULPS), 1.0);
        }
    }
}

static void test_tau_symmetry(void **state)
{
    (void)state;
    for (int32_t c = 0; c < N_CASES; c++) {
        const crane_trajectory_request_t rq = case_request(c);
        const crane_trajectory_t tr = solve_ok(&rq);
        crane_real_t tau = CRANE_R(0.0);
        assert_int_equal(crane_trajectory_tau(&tr, &tau), CRANE_OK);
        assert_true(tau == (0.5 * rq.tc));
        /* tau = x^{-1}(xk/2): half the distance at half the time */
        assert_close(eval_ok(&tr, tau, CRANE_SIDE_RIGHT).x[0], rq.x0 + (0.5 * rq.xk), TOL(1e-12, VALUE_ULPS), rq.xk);
        for (int32_t k = 0; k <= 20; k++) {
            const double t = rq.tc * (double)k / 20.0;
            const double a = eval_ok(&tr, t, CRANE_SIDE_RIGHT).x[0] - rq.x0;
            const double b = eval_ok(&tr, rq.tc - t, CRANE_SIDE_LEFT).x[0] - rq.x0;
            assert_close(a + b, rq.xk, TOL(1e-12, VALUE_ULPS), rq.xk);
        }
    }
}

/* x^(8) - x^(6) + x^(4) = 0 integrates to x'''' - x'' + x = cubic(t): check that q = x'''' - x'' + x
 * is exactly a cubic, by interpolating it through 4 points and comparing at 20 others. */
static void test_ode_residual(void **state)
{
    (void)state;
    for (int32_t c = 0; c < N_CASES; c++) {
        const crane_trajectory_request_t rq = case_request(c);
        if (rq.xk == 0.0) { continue; }
        const crane_trajectory_t tr = solve_ok(&rq);
        double tn[4];
        double qn[4];
        for (int32_t i = 0; i < 4; i++) {
            tn[i] = rq.tc * (0.1 + (0.8 * (double)i / 3.0));
            const crane_payload_state_t s = eval_ok(&tr, tn[i], CRANE_SIDE_RIGHT);
            qn[i] = s.x[4] - s.x[2] + (s.x[0] - rq.x0);
        }
        double qmax = 0.0;
        for (int32_t i = 0; i < 4; i++) { qmax = fmax(qmax, fabs(qn[i])); }
        for (int32_t k = 0; k < 20; k++) {
            const double t = rq.tc * (0.02 + (0.96 * (double)k / 19.0));
            double lag = 0.0;
            for (int32_t i = 0; i < 4; i++) {
                double w = 1.0;
                for (int32_t j = 0; j < 4; j++) {
                    if (j != i) { w *= (t - tn[j]) / (tn[i] - tn[j]); }
                }
                lag += w * qn[i];
            }
            const crane_payload_state_t s = eval_ok(&tr, t, CRANE_SIDE_RIGHT);
            assert_close(s.x[4] - s.x[2] + (s.x[0] - rq.x0), lag, TOL(1e-9, VALUE_ULPS), fmax(qmax, fabs(rq.xk)));
        }
    }
}

/* Analytic derivatives against fourth-order finite differences of the next-lower one. */
static void test_derivatives_consistent(void **state)
{
    (void)state;
    const double h = FD_STEP;
    for (int32_t c = 0; c < N_CASES; c++) {
        const crane_trajectory_request_t rq = case_request(c);
        const crane_trajectory_t tr = solve_ok(&rq);
        for (int32_t k = 1; k < 12; k++) {
            double t = rq.tc * (double)k / 12.0;
            if (fabs(t - (0.5 * rq.tc)) < (3.0 * h)) { t += fmax(0.01 * rq.tc, 3.0 * h); } /* keep the stencil off the joint at tau */
            crane_payload_state_t s[5];
            for (int32_t j = 0; j < 5; j++) { s[j] = eval_ok(&tr, t + ((double)(j - 2) * h), CRANE_SIDE_RIGHT); }
            for (int32_t d = 0; d < 4; d++) {
                double fx[5];
                double fz[5];
                for (int32_t j = 0; j < 5; j++) { fx[j] = s[j].x[d]; fz[j] = s[j].z[d]; }
                assert_close(central_diff(fx, h), s[2].x[d + 1], FD_TOL(1e-7), fabs(rq.xk));
                assert_close(central_diff(fz, h), s[2].z[d + 1], FD_TOL(1e-7), fabs(rq.zk));
            }
            double fp[5];
            double fq[5];
            double fs[5];
            for (int32_t j = 0; j < 5; j++) { fp[j] = s[j].psi[0]; fq[j] = s[j].psi[1]; fs[j] = s[j].S[0]; }
            assert_close(central_diff(fp, h), s[2].psi[1], FD_TOL(1e-8), 1.0);
            assert_close(central_diff(fq, h), s[2].psi[2], FD_TOL(1e-8), 1.0);
            assert_close(central_diff(fs, h), s[2].S[1], FD_TOL(1e-8), 1.0);
            /* eq. (2): x'' = S sin psi, z'' = S cos psi - g */
            assert_close(s[2].S[0] * sin(s[2].psi[0]), s[2].x[2], TOL(1e-13, VALUE_ULPS), 1.0);
            assert_close((s[2].S[0] * cos(s[2].psi[0])) - rq.g, s[2].z[2], TOL(1e-13, VALUE_ULPS), 1.0);
        }
    }
}

/* Perturbations that keep every boundary condition: eta_x = u^4 v^4 (u = t/tc, v = 1 - u) has a zero
 * of order 4 at both ends, eta_z = a^3 b^3 (a = t/tau, b = 1 - a) on [0, tau] one of order 3. */
static void eta_x(double t, double tc, double d[5])
{
    const double u = t / tc;
    const double v = 1.0 - u;
    d[2] = ((12.0 * u * u * v * v * v * v) - (32.0 * u * u * u * v * v * v) + (12.0 * u * u * u * u * v * v)) / (tc * tc);
    d[3] = ((24.0 * u * v * v * v * v) - (144.0 * u * u * v * v * v) + (144.0 * u * u * u * v * v) - (24.0 * u * u * u * u * v)) / (tc * tc * tc);
    d[4] = ((24.0 * v * v * v * v) - (384.0 * u * v * v * v) + (864.0 * u * u * v * v) - (384.0 * u * u * u * v) + (24.0 * u * u * u * u)) / (tc * tc * tc * tc);
}

static double eta_z3(double t, double tau)
{
    const double a = t / tau;
    const double b = 1.0 - a;
    return (t < tau) ? (((6.0 * b * b * b) - (54.0 * a * b * b) + (54.0 * a * a * b) - (6.0 * a * a * a)) / (tau * tau * tau)) : 0.0;
}

/* Test-side quadrature of the cost of path + ex eta_x + ez eta_z, and of the first variations
 * dJ/dex, dJ/dez with their absolute-value normalisers. */
typedef struct {
    double cost, dx, dz, nx, nz;
} variation_t;

static variation_t perturbed(const crane_trajectory_t *tr, double ex, double ez)
{
    const double tc = tr->request.tc;
    const double tau = 0.5 * tc;
    const int32_t panels = 160;
    const double w = tc / (double)panels;
    variation_t r = {0.0, 0.0, 0.0, 0.0, 0.0};
    for (int32_t p = 0; p < panels; p++) {
        for (int32_t n = 0; n < 8; n++) {
            const double t = (((double)p + 0.5) + (0.5 * TGL_X[n])) * w;
            const double q = TGL_W[n] * 0.5 * w;
            const crane_payload_state_t s = eval_ok(tr, t, CRANE_SIDE_RIGHT);
            double e[5];
            eta_x(t, tc, e);
            const double ez3 = eta_z3(t, tau);
            const double x2 = s.x[2] + (ex * e[2]);
            const double x3 = s.x[3] + (ex * e[3]);
            const double x4 = s.x[4] + (ex * e[4]);
            const double z3 = s.z[3] + (ez * ez3);
            r.cost += 0.5 * ((x2 * x2) + (x3 * x3) + (x4 * x4) + (z3 * z3)) * q;
            r.dx += ((s.x[2] * e[2]) + (s.x[3] * e[3]) + (s.x[4] * e[4])) * q;
            r.nx += (fabs(s.x[2] * e[2]) + fabs(s.x[3] * e[3]) + fabs(s.x[4] * e[4])) * q;
            r.dz += s.z[3] * ez3 * q;
            r.nz += fabs(s.z[3] * ez3) * q;
        }
    }
    return r;
}

static void test_optimality(void **state)
{
    (void)state;
    for (int32_t c = 0; c < 5; c++) {
        crane_trajectory_request_t rq = case_request(c);
        rq.direction = CRANE_DIRECTION_TO_HOPPER;
        const crane_trajectory_t tr = solve_ok(&rq);
        const variation_t v0 = perturbed(&tr, 0.0, 0.0);
        crane_real_t jl = CRANE_R(0.0);
        assert_int_equal(crane_trajectory_cost(&tr, &jl), CRANE_OK);
        assert_close(jl, v0.cost, TOL(1e-10, VALUE_ULPS), v0.cost);
        /* stationary: the first variation vanishes against the size of its integrand */
        assert_true(fabs(v0.dx) <= (TOL(1e-9, VALUE_ULPS) * v0.nx));
        assert_true(fabs(v0.dz) <= (TOL(1e-9, VALUE_ULPS) * fmax(v0.nz, 1e-300)));
        const double scale = fmax(fabs(rq.xk), 1.0);
        for (int32_t s = -1; s <= 1; s += 2) {
            const double e = (double)s * 1e-2 * scale;
            /* and a minimum: J grows under every admissible perturbation */
            assert_true(perturbed(&tr, e, 0.0).cost > v0.cost);
            assert_true(perturbed(&tr, 0.0, e).cost > v0.cost);
        }
    }
}

static void test_cost_closed_form_lift(void **state)
{
    (void)state;
    /* xk = 0: a pure min-jerk lift, J = 1/2 int z'''^2 = 360 zk^2 / tau^5 */
    crane_trajectory_request_t rq = case_request(6);
    const crane_trajectory_t tr = solve_ok(&rq);
    const double tau = 0.5 * rq.tc;
    crane_real_t j = CRANE_R(0.0);
    assert_int_equal(crane_trajectory_cost(&tr, &j), CRANE_OK);
    assert_close(j, 360.0 * rq.zk * rq.zk / pow(tau, 5.0), TOL(1e-12, VALUE_ULPS), 1.0);
}

static void expect_request_error(crane_trajectory_request_t rq, crane_status_t want, const char *field)
{
    crane_trajectory_t tr;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_trajectory_solve(&rq, &tr, &d), want);
    assert_non_null(d.field);
    assert_string_equal(d.field, field);
}

static void test_invalid_request(void **state)
{
    (void)state;
    const crane_trajectory_request_t ok = case_request(0);
    const char *names[6] = {"x0", "z0", "xk", "zk", "tc", "g"};
    const double too_big[6] = {2e4, -2e4, 1001.0, 201.0, 601.0, 10.5};
    for (int32_t f = 0; f < 6; f++) {
        crane_trajectory_request_t a = ok;
        crane_trajectory_request_t b = ok;
        crane_trajectory_request_t c = ok;
        crane_real_t *fa = &a.x0 + f;
        crane_real_t *fb = &b.x0 + f;
        crane_real_t *fc = &c.x0 + f;
        *fa = NAN;
        *fb = INFINITY;
        *fc = R(too_big[f]);
        expect_request_error(a, CRANE_E_NOT_FINITE, names[f]);
        expect_request_error(b, CRANE_E_NOT_FINITE, names[f]);
        if ((f == 3)) {
            c.tc = CRANE_TC_MAX; /* zk = 201 with a long tc: a range error, not the slack-rope one */
        }
        expect_request_error(c, CRANE_E_RANGE, names[f]);
    }
    crane_trajectory_request_t r = ok;
    r.tc = 0.5;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    crane_trajectory_t tr;
    assert_int_equal(crane_trajectory_solve(&r, &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "tc");
    assert_true((d.min == CRANE_TC_MIN) && (d.max == CRANE_TC_MAX) && (d.value == 0.5));
    r = ok;
    /* the cap of the real type: accepted at CRANE_TC_MAX, a range error naming tc just above it
     * (60 s in float, where 120 s would underflow the basis' scaling; 600 s in double) */
    r = ok;
    r.tc = CRANE_TC_MAX;
    assert_int_equal(crane_trajectory_solve(&r, &tr, &d), CRANE_OK);
    r.tc = CRANE_TC_MAX * CRANE_R(1.01);
    assert_int_equal(crane_trajectory_solve(&r, &tr, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "tc");
    assert_true((d.value == r.tc) && (d.min == CRANE_TC_MIN) && (d.max == CRANE_TC_MAX));
    r = ok;
    r.direction = (crane_direction_t)7;
    expect_request_error(r, CRANE_E_RANGE, "direction");
    /* a lift so fast that the payload would fall faster than g: the rope goes slack */
    r = ok;
    r.tc = 2.0;
    r.zk = 3.0;
    expect_request_error(r, CRANE_E_DOMAIN, "zk");
    assert_int_equal(crane_trajectory_solve(NULL, &tr, NULL), CRANE_E_NULL);
    assert_int_equal(crane_trajectory_solve(&ok, NULL, NULL), CRANE_E_NULL);
}

static void test_invalid_eval(void **state)
{
    (void)state;
    const crane_trajectory_request_t rq = case_request(0);
    const crane_trajectory_t tr = solve_ok(&rq);
    crane_payload_state_t s;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_trajectory_eval(&tr, NAN, CRANE_SIDE_RIGHT, &s, &d), CRANE_E_NOT_FINITE);
    assert_string_equal(d.field, "t");
    assert_int_equal(crane_trajectory_eval(&tr, -INFINITY, CRANE_SIDE_RIGHT, &s, &d), CRANE_E_NOT_FINITE);
    assert_int_equal(crane_trajectory_eval(&tr, 1.0, (crane_side_t)3, &s, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "side");
    assert_int_equal(crane_trajectory_eval(NULL, 1.0, CRANE_SIDE_RIGHT, &s, NULL), CRANE_E_NULL);
    assert_int_equal(crane_trajectory_eval(&tr, 1.0, CRANE_SIDE_RIGHT, NULL, NULL), CRANE_E_NULL);
    crane_real_t v = CRANE_R(0.0);
    assert_int_equal(crane_trajectory_cost(NULL, &v), CRANE_E_NULL);
    assert_int_equal(crane_trajectory_tau(&tr, NULL), CRANE_E_NULL);
    assert_string_equal(crane_status_name(CRANE_E_DOMAIN), "CRANE_E_DOMAIN");
    assert_string_equal(crane_status_name(-99), "CRANE_E_UNKNOWN");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_boundary_conditions),  cmocka_unit_test(test_flat_at_height),
        cmocka_unit_test(test_one_sided_limits),     cmocka_unit_test(test_return_mirrors_transfer),
        cmocka_unit_test(test_tau_symmetry),         cmocka_unit_test(test_ode_residual),
        cmocka_unit_test(test_derivatives_consistent), cmocka_unit_test(test_optimality),
        cmocka_unit_test(test_cost_closed_form_lift), cmocka_unit_test(test_invalid_request),
        cmocka_unit_test(test_invalid_eval),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
