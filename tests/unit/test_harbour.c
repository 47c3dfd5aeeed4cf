/*
 * Phase II, harbour crane: the constraints of section 4.1, the rates against finite differences,
 * the drive torques against first principles (power balance, static equilibrium) and the errors
 * for unreachable and singular poses; all of it also for the balanced crane (a counterweight on the
 * jib's tail and the tapered jib's inertia, docs/MATH.md "Counterweight").
 */
#include "test_support.h"

/* Error budget of the power balance in ulp of its scale. In float it is a finite difference of the
 * total energy, whose potential part (jib and lever lifted by tens of metres) is far larger than the
 * power scale times the step, so the FD_TOL budget (3.1e3 ulp) is not enough: measured 3.8e3 ulp,
 * bound twice that. Negligible against the double build's 1e-5. */
#define POWER_ULPS 8192.0

typedef struct {
    crane_payload_state_t p;
    crane_harbour_setpoint_t s;
} sample_t;

static sample_t harbour_at(const crane_harbour_params_t *hp, const crane_trajectory_t *tr, double t)
{
    sample_t r;
    crane_rope_state_t rope;
    r.p = eval_ok(tr, t, CRANE_SIDE_RIGHT);
    assert_int_equal(crane_harbour_rope_level(hp, &r.p, &rope, NULL), CRANE_OK);
    assert_int_equal(crane_harbour_eval(hp, &r.p, &rope, &r.s, NULL), CRANE_OK);
    return r;
}

/* Mechanical energy of jib + lever from first principles (positions of the centres of gravity). */
static void cg_positions(const crane_harbour_params_t *h, double phi, double theta, double cg1[2], double cg2[2])
{
    cg1[0] = h->x_A - (h->lc1 * cos(phi));
    cg1[1] = h->z_A + (h->lc1 * sin(phi));
    cg2[0] = h->x_A - (h->l1 * cos(phi)) - (h->lc2 * sin(theta));
    cg2[1] = h->z_A + (h->l1 * sin(phi)) - (h->lc2 * cos(theta));
}

/* The counterweight: beyond A on the jib line, A + l_cw (cos phi, -sin phi). */
static double cw_height(const crane_harbour_params_t *h, double phi)
{
    return h->z_A - (h->l_cw * sin(phi));
}

/* The jib's own inertia about A from its mass distribution: for TAPER the linear mass per metre
 * rho(s) = a + b s with int rho = m1 and int rho s = m1 lc1, integrated by Simpson's rule (exact for
 * the cubic rho s^2); not the closed form of lib/. */
static double jib_inertia_ref(const crane_harbour_params_t *h)
{
    double J = h->J_A;
    if (h->jib_inertia == CRANE_JIB_INERTIA_TAPER) {
        const double l = h->l1;
        /* [l, l^2/2; l^2/2, l^3/3] (a, b) = (m1, m1 lc1) */
        const double det = (l * l * l * l / 3.0) - (l * l * l * l / 4.0);
        const double a = ((h->m1 * l * l * l / 3.0) - (h->m1 * h->lc1 * l * l / 2.0)) / det;
        const double b = ((l * h->m1 * h->lc1) - (l * l * h->m1 / 2.0)) / det;
        const double mid = 0.5 * l;
        J = (l / 6.0) * (0.0 + (4.0 * (a + (b * mid)) * mid * mid) + ((a + (b * l)) * l * l));
    }
    return J;
}

/* The shipped crane with a counterweight that balances jib, lever and the mean of the full and a
 * 5 t empty grab at an 8 m tail (config/crane-balanced.ini's sizing), and the tapered jib. */
static crane_harbour_params_t balanced(const crane_harbour_params_t *h)
{
    crane_harbour_params_t b = *h;
    b.l_cw = R(8.0);
    b.m_cw = R(((h->m1 * h->lc1) + (h->m2 * h->l1) + (0.5 * (h->m + 5000.0) * h->l1)) / 8.0);
    b.jib_inertia = CRANE_JIB_INERTIA_TAPER;
    return b;
}

static void check_direction(crane_direction_t dir, int balance)
{
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(CRANE_MACHINE_HARBOUR, NULL, &rq);
    const crane_harbour_params_t hb = (balance != 0) ? balanced(&m.harbour) : m.harbour;
    const crane_harbour_params_t *h = &hb;
    const double J_jib = jib_inertia_ref(h);
    rq.direction = dir;
    const crane_trajectory_t tr = solve_ok(&rq);
    const double dt = FD_STEP;
    for (int32_t i = 1; i < 20; i++) {
        const double t = rq.tc * (double)i / 20.0 + 0.013;
        sample_t s[5];
        for (int32_t j = 0; j < 5; j++) { s[j] = harbour_at(h, &tr, t + ((double)(j - 2) * dt)); }
        const crane_harbour_setpoint_t *c = &s[2].s;
        const crane_payload_state_t *p = &s[2].p;
        /* section 4.1: both constraints hold with the solved angles */
        const double e1 = (h->l1 * cos(c->phi[0])) + (h->l2 * sin(c->theta[0])) + (c->rope.l[0] * sin(p->psi[0])) + p->x[0] - h->x_A;
        const double e2 = (h->l1 * sin(c->phi[0])) - (h->l2 * cos(c->theta[0])) - (c->rope.l[0] * cos(p->psi[0])) - p->z[0] + h->z_A;
        assert_close(e1, 0.0, TOL(1e-12, VALUE_ULPS), 30.0);
        assert_close(e2, 0.0, TOL(1e-12, VALUE_ULPS), 30.0);
        assert_true(c->cos_gamma > h->min_cos_gamma);
        /* level luffing: the sheave stays at its height */
        assert_close(c->sheave_z[0], h->z_A + h->tip_height, TOL(1e-12, VALUE_ULPS), 30.0);
        assert_close(c->sheave_z[1], 0.0, TOL(1e-12, VALUE_ULPS), 1.0);
        double f[4][5];
        for (int32_t j = 0; j < 5; j++) {
            f[0][j] = s[j].s.phi[0];
            f[1][j] = s[j].s.phi[1];
            f[2][j] = s[j].s.theta[0];
            f[3][j] = s[j].s.theta[1];
        }
        assert_close(central_diff(f[0], dt), c->phi[1], FD_TOL(1e-9), 1.0);
        assert_close(central_diff(f[1], dt), c->phi[2], FD_TOL(1e-8), 1.0);
        assert_close(central_diff(f[2], dt), c->theta[1], FD_TOL(1e-9), 1.0);
        assert_close(central_diff(f[3], dt), c->theta[2], FD_TOL(1e-8), 1.0);
        /* power balance: M_A phi' + M_B theta' + (rope force on C) . v_C = d/dt (T + V) */
        double energy[5];
        for (int32_t j = 0; j < 5; j++) {
            const crane_harbour_setpoint_t *q = &s[j].s;
            double a1[2];
            double a2[2];
            double b1[2];
            double b2[2];
            cg_positions(h, q->phi[0] - (1e-6 * q->phi[1]), q->theta[0] - (1e-6 * q->theta[1]), a1, a2);
            cg_positions(h, q->phi[0] + (1e-6 * q->phi[1]), q->theta[0] + (1e-6 * q->theta[1]), b1, b2);
            const double vx = (b2[0] - a2[0]) / 2e-6;
            const double vz = (b2[1] - a2[1]) / 2e-6;
            double c1[2];
            double c2[2];
            cg_positions(h, q->phi[0], q->theta[0], c1, c2);
            /* the counterweight's speed is l_cw phi' (a point turning about A) */
            const double v_cw = h->l_cw * q->phi[1];
            energy[j] = (0.5 * J_jib * q->phi[1] * q->phi[1]) + (0.5 * h->m_cw * v_cw * v_cw) +
                        (0.5 * h->m2 * ((vx * vx) + (vz * vz))) + (0.5 * h->J_c2 * q->theta[1] * q->theta[1]) +
                        (h->g * ((h->m1 * c1[1]) + (h->m_cw * cw_height(h, q->phi[0])) + (h->m2 * c2[1])));
        }
        const double rope_power = c->F * ((-sin(p->psi[0]) * c->rope.xi[1]) - (cos(p->psi[0]) * c->sheave_z[1]));
        const double drive_power = (c->M_A * c->phi[1]) + (c->M_B * c->theta[1]);
        const double scale = fabs(c->M_A * c->phi[1]) + fabs(c->M_B * c->theta[1]) + fabs(rope_power);
        assert_close(drive_power + rope_power, central_diff(energy, dt), TOL(1e-5, POWER_ULPS), scale);
    }
}

static void test_harbour_transfer(void **state)
{
    (void)state;
    check_direction(CRANE_DIRECTION_TO_HOPPER, 0);
    check_direction(CRANE_DIRECTION_TO_HOPPER, 1);
}

static void test_harbour_return(void **state)
{
    (void)state;
    check_direction(CRANE_DIRECTION_TO_VESSEL, 0);
    check_direction(CRANE_DIRECTION_TO_VESSEL, 1);
}

static void check_static(int balance)
{
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(CRANE_MACHINE_HARBOUR, NULL, &rq);
    const crane_harbour_params_t hb = (balance != 0) ? balanced(&m.harbour) : m.harbour;
    const crane_harbour_params_t *h = &hb;
    const crane_trajectory_t tr = solve_ok(&rq);
    /* at rest the drives hold the gradient of the potential of jib, lever and hanging payload */
    const sample_t s = harbour_at(h, &tr, -1.0);
    const double e = 1e-6;
    double v[2][2];
    for (int32_t k = 0; k < 2; k++) {
        for (int32_t j = 0; j < 2; j++) {
            const double sgn = (j == 0) ? -1.0 : 1.0;
            const double ph = s.s.phi[0] + ((k == 0) ? (sgn * e) : 0.0);
            const double th = s.s.theta[0] + ((k == 1) ? (sgn * e) : 0.0);
            double c1[2];
            double c2[2];
            cg_positions(h, ph, th, c1, c2);
            const double zc = h->z_A + (h->l1 * sin(ph)) - (h->l2 * cos(th));
            v[k][j] = h->g * ((h->m1 * c1[1]) + (h->m_cw * cw_height(h, ph)) + (h->m2 * c2[1]) + (h->m * zc));
        }
    }
    /* the scale: the unbalanced crane's moment (the balanced one holds a small difference of it) */
    const double scale = fabs((v[0][1] - v[0][0]) / (2.0 * e)) +
                         (h->g * cos(s.s.phi[0]) * ((h->m1 * h->lc1) + (h->m_cw * h->l_cw)));
    assert_close(s.s.M_A, (v[0][1] - v[0][0]) / (2.0 * e), TOL(1e-6, VALUE_ULPS), scale);
    assert_close(s.s.M_B, (v[1][1] - v[1][0]) / (2.0 * e), TOL(1e-6, VALUE_ULPS), s.s.M_B);
    assert_true((s.s.phi[1] == 0.0) || (fabs(s.s.phi[1]) < 1e-15));
}

static void test_harbour_static(void **state)
{
    (void)state;
    check_static(0);
    check_static(1);
}

static void test_harbour_counterweight(void **state)
{
    (void)state;
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(CRANE_MACHINE_HARBOUR, NULL, &rq);
    const crane_trajectory_t tr = solve_ok(&rq);
    /* the shipped defaults: no counterweight, J_A as configured (the paper's model) */
    assert_true((m.harbour.m_cw == 0.0) && (m.harbour.l_cw == 0.0) && (m.harbour.jib_inertia == CRANE_JIB_INERTIA_GIVEN));
    crane_real_t J = CRANE_R(0.0);
    assert_int_equal(crane_harbour_jib_inertia(&m.harbour, &J, NULL), CRANE_OK);
    assert_true(J == m.harbour.J_A);
    /* taper: the integral of the tapered jib, plus the counterweight's m_cw l_cw^2 */
    const crane_harbour_params_t b = balanced(&m.harbour);
    assert_int_equal(crane_harbour_jib_inertia(&b, &J, NULL), CRANE_OK);
    assert_close(J, jib_inertia_ref(&b) + (b.m_cw * b.l_cw * b.l_cw), TOL(1e-13, VALUE_ULPS), J);
    /* a uniform jib (lc1 = l1/2) tapers by nothing: m1 l1^2/3, the shipped J_A */
    crane_harbour_params_t u = m.harbour;
    u.jib_inertia = CRANE_JIB_INERTIA_TAPER;
    u.lc1 = CRANE_R(0.5) * u.l1;
    assert_int_equal(crane_harbour_jib_inertia(&u, &J, NULL), CRANE_OK);
    assert_close(J, m.harbour.J_A, TOL(1e-13, VALUE_ULPS), J);
    /* TAPER is the GIVEN form with J_A set to the tapered value */
    crane_harbour_params_t g = b;
    g.jib_inertia = CRANE_JIB_INERTIA_GIVEN;
    g.J_A = R(jib_inertia_ref(&b));
    const sample_t st = harbour_at(&b, &tr, 7.3);
    const sample_t sg = harbour_at(&g, &tr, 7.3);
    assert_close(st.s.M_A, sg.s.M_A, TOL(1e-12, VALUE_ULPS), fabs(sg.s.M_A) + 1e6);
    assert_true(st.s.M_B == sg.s.M_B);
    /* errors name the field and the range */
    const crane_payload_state_t p = eval_ok(&tr, 2.0, CRANE_SIDE_RIGHT);
    crane_rope_state_t rope;
    crane_harbour_setpoint_t sp;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_harbour_rope_level(&b, &p, &rope, NULL), CRANE_OK);
    crane_harbour_params_t bad = b;
    bad.lc1 = R(0.3) * bad.l1; /* a linear taper cannot put the centre of gravity below l1/3 */
    assert_int_equal(crane_harbour_eval(&bad, &p, &rope, &sp, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "lc1");
    assert_true((d.min == bad.l1 / CRANE_R(3.0)) && (d.max == (CRANE_R(2.0) * bad.l1) / CRANE_R(3.0)));
    bad = b;
    bad.jib_inertia = (crane_jib_inertia_t)7;
    assert_int_equal(crane_harbour_eval(&bad, &p, &rope, &sp, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "jib_inertia");
    assert_true(d.value == 7.0);
    bad = b;
    bad.l_cw = bad.l1 + CRANE_R(1.0);
    assert_int_equal(crane_harbour_jib_inertia(&bad, &J, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "l_cw");
    assert_true(d.max == bad.l1);
    assert_int_equal(crane_harbour_jib_inertia(NULL, &J, NULL), CRANE_E_NULL);
    assert_int_equal(crane_harbour_jib_inertia(&b, NULL, NULL), CRANE_E_NULL);
}

static void test_harbour_poses(void **state)
{
    (void)state;
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(CRANE_MACHINE_HARBOUR, NULL, &rq);
    const crane_trajectory_t tr = solve_ok(&rq);
    const crane_payload_state_t p = eval_ok(&tr, 0.0, CRANE_SIDE_RIGHT);
    crane_harbour_setpoint_t sp;
    crane_rope_state_t rope;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    /* sheave beyond the links' reach */
    crane_harbour_params_t far = m.harbour;
    far.x_A += CRANE_R(20.0);
    assert_int_equal(crane_harbour_rope_level(&far, &p, &rope, NULL), CRANE_OK);
    assert_int_equal(crane_harbour_eval(&far, &p, &rope, &sp, &d), CRANE_E_UNREACHABLE);
    assert_string_equal(d.field, "sheave_distance");
    assert_true((d.min == fabs(far.l1 - far.l2)) && (d.max == (far.l1 + far.l2)) && (d.value > d.max));
    /* jib steeper than its end stop */
    crane_harbour_params_t steep = m.harbour;
    steep.phi_max = CRANE_R(0.5);
    assert_int_equal(crane_harbour_rope_level(&steep, &p, &rope, NULL), CRANE_OK);
    assert_int_equal(crane_harbour_eval(&steep, &p, &rope, &sp, &d), CRANE_E_UNREACHABLE);
    assert_string_equal(d.field, "phi");
    /* near-aligned links: the sheave just inside full reach */
    crane_harbour_params_t aligned = m.harbour;
    aligned.phi_min = CRANE_R(0.01);
    aligned.min_cos_gamma = CRANE_R(0.3);
    aligned.x_A = p.x[0] + R(sqrt(pow(0.999 * (aligned.l1 + aligned.l2), 2.0) - pow(aligned.tip_height, 2.0)));
    assert_int_equal(crane_harbour_rope_level(&aligned, &p, &rope, NULL), CRANE_OK);
    assert_int_equal(crane_harbour_eval(&aligned, &p, &rope, &sp, &d), CRANE_E_SINGULAR_POSE);
    assert_string_equal(d.field, "cos_gamma");
    assert_true(fabs(d.value) < 0.3);
}

static void test_harbour_invalid(void **state)
{
    (void)state;
    crane_trajectory_request_t rq;
    const crane_machine_t m = default_machine(CRANE_MACHINE_HARBOUR, NULL, &rq);
    const crane_trajectory_t tr = solve_ok(&rq);
    const crane_payload_state_t p = eval_ok(&tr, 2.0, CRANE_SIDE_RIGHT);
    crane_rope_state_t rope;
    crane_harbour_setpoint_t sp;
    assert_int_equal(crane_harbour_rope_level(&m.harbour, &p, &rope, NULL), CRANE_OK);
    const char *names[18] = {"l1", "l2", "lc1", "lc2", "m1", "m2", "J_A", "J_c2", "x_A", "z_A",
                             "tip_height", "m", "g", "phi_min", "phi_max", "min_cos_gamma", "m_cw", "l_cw"};
    const double bad[18] = {0.5, 101.0, 31.0, -1.0, 0.0, 2e6, 0.5, 2e10, 2e3, -2e3, 50.0, 0.1, 11.0, -0.1, 2.0, 0.9, -1.0, 31.0};
    for (int32_t f = 0; f < 18; f++) {
        crane_harbour_params_t a = m.harbour;
        crane_harbour_params_t b = m.harbour;
        *(&a.l1 + f) = NAN;
        *(&b.l1 + f) = R(bad[f]);
        crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
        assert_int_equal(crane_harbour_eval(&a, &p, &rope, &sp, &d), CRANE_E_NOT_FINITE);
        assert_string_equal(d.field, names[f]);
        assert_int_equal(crane_harbour_eval(&b, &p, &rope, &sp, &d), CRANE_E_RANGE);
        assert_string_equal(d.field, names[f]);
        assert_true(d.value == R(bad[f]));
    }
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    crane_rope_state_t bad_rope = rope;
    bad_rope.l[0] = CRANE_R(0.1);
    assert_int_equal(crane_harbour_eval(&m.harbour, &p, &bad_rope, &sp, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "rope_length");
    bad_rope = rope;
    bad_rope.l[2] = INFINITY;
    assert_int_equal(crane_harbour_eval(&m.harbour, &p, &bad_rope, &sp, &d), CRANE_E_NOT_FINITE);
    assert_string_equal(d.field, "rope_accel");
    /* phase I and phase II must use one gravity */
    crane_harbour_params_t g2 = m.harbour;
    g2.g = CRANE_R(9.80);
    assert_int_equal(crane_harbour_eval(&g2, &p, &rope, &sp, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "g");
    /* the singularity guard cannot be set below what the real type resolves (1e-6 double, 1e-3 float) */
    crane_harbour_params_t guard = m.harbour;
    guard.min_cos_gamma = CRANE_R(0.5) * CRANE_MIN_COS_GAMMA_MIN;
    assert_int_equal(crane_harbour_eval(&guard, &p, &rope, &sp, &d), CRANE_E_RANGE);
    assert_string_equal(d.field, "min_cos_gamma");
    assert_true((d.min == CRANE_MIN_COS_GAMMA_MIN) && (d.max == CRANE_MIN_COS_GAMMA_MAX));
    guard.min_cos_gamma = CRANE_MIN_COS_GAMMA_MIN;
    assert_int_equal(crane_harbour_params_validate(&guard, &d), CRANE_OK);
    assert_int_equal(crane_harbour_eval(NULL, &p, &rope, &sp, NULL), CRANE_E_NULL);
    assert_int_equal(crane_harbour_rope_level(&m.harbour, NULL, &rope, NULL), CRANE_E_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_harbour_transfer), cmocka_unit_test(test_harbour_return),
        cmocka_unit_test(test_harbour_static),   cmocka_unit_test(test_harbour_poses),
        cmocka_unit_test(test_harbour_invalid),  cmocka_unit_test(test_harbour_counterweight),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
