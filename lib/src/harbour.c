/*
 * Phase II for the harbour crane (see craneopt/harbour.h).
 */
#include <math.h>
#include <stddef.h>

#include "craneopt/harbour.h"
#include "internal.h"

#define PI CRANE_R(3.14159265358979323846)

crane_status_t crane_harbour_params_validate(const crane_harbour_params_t *p, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if (p == NULL) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        st = crane_check_range("l1", p->l1, CRANE_LINK_MIN, CRANE_LINK_MAX, diag);
        if (st == CRANE_OK) { st = crane_check_range("l2", p->l2, CRANE_LINK_MIN, CRANE_LINK_MAX, diag); }
        if (st == CRANE_OK) { st = crane_check_range("lc1", p->lc1, CRANE_R(0.0), p->l1, diag); }
        if (st == CRANE_OK) { st = crane_check_range("lc2", p->lc2, CRANE_R(0.0), p->l2, diag); }
        if (st == CRANE_OK) { st = crane_check_range("m1", p->m1, CRANE_MASS_MIN, CRANE_MASS_MAX, diag); }
        if (st == CRANE_OK) { st = crane_check_range("m2", p->m2, CRANE_MASS_MIN, CRANE_MASS_MAX, diag); }
        if (st == CRANE_OK) { st = crane_check_range("J_A", p->J_A, CRANE_INERTIA_MIN, CRANE_INERTIA_MAX, diag); }
        if (st == CRANE_OK) { st = crane_check_range("J_c2", p->J_c2, CRANE_INERTIA_MIN, CRANE_INERTIA_MAX, diag); }
        if (st == CRANE_OK) { st = crane_check_range("x_A", p->x_A, -CRANE_PIVOT_MAX, CRANE_PIVOT_MAX, diag); }
        if (st == CRANE_OK) { st = crane_check_range("z_A", p->z_A, -CRANE_PIVOT_MAX, CRANE_PIVOT_MAX, diag); }
        if (st == CRANE_OK) {
            st = crane_check_range("tip_height", p->tip_height, -(p->l1 + p->l2), p->l1 + p->l2, diag);
        }
        if (st == CRANE_OK) { st = crane_check_range("m", p->m, CRANE_MASS_MIN, CRANE_MASS_MAX, diag); }
        if (st == CRANE_OK) { st = crane_check_range("g", p->g, CRANE_G_MIN, CRANE_G_MAX, diag); }
        if (st == CRANE_OK) { st = crane_check_range("phi_min", p->phi_min, CRANE_R(0.0), CRANE_R(0.5) * PI, diag); }
        if (st == CRANE_OK) { st = crane_check_range("phi_max", p->phi_max, p->phi_min, CRANE_R(0.5) * PI, diag); }
        if (st == CRANE_OK) { st = crane_check_range("min_cos_gamma", p->min_cos_gamma, CRANE_MIN_COS_GAMMA_MIN, CRANE_MIN_COS_GAMMA_MAX, diag); }
        if (st == CRANE_OK) { st = crane_check_range("m_cw", p->m_cw, CRANE_R(0.0), CRANE_COUNTERWEIGHT_MAX, diag); }
        if (st == CRANE_OK) { st = crane_check_range("l_cw", p->l_cw, CRANE_R(0.0), p->l1, diag); }
        if ((st == CRANE_OK) && (p->jib_inertia != CRANE_JIB_INERTIA_GIVEN) && (p->jib_inertia != CRANE_JIB_INERTIA_TAPER)) {
            st = crane_fail(CRANE_E_RANGE, diag, "jib_inertia", (crane_real_t)p->jib_inertia,
                            (crane_real_t)CRANE_JIB_INERTIA_GIVEN, (crane_real_t)CRANE_JIB_INERTIA_TAPER);
        }
        if ((st == CRANE_OK) && (p->jib_inertia == CRANE_JIB_INERTIA_TAPER)) {
            /* a linear mass per metre stays non-negative over the jib only for lc1 in [l1/3, 2 l1/3] */
            st = crane_check_range("lc1", p->lc1, p->l1 / CRANE_R(3.0), (CRANE_R(2.0) * p->l1) / CRANE_R(3.0), diag);
        }
    }
    return st;
}

/* The jib's own inertia about A, without the validation (callers have validated). */
static crane_real_t jib_own_inertia(const crane_harbour_params_t *p)
{
    /* linear density rho(s) = a + b s on [0, l1] with mass m1 and centre of gravity lc1 gives
       int rho s^2 ds = m1 l1 (lc1 - l1/6); a uniform jib (lc1 = l1/2) gets m1 l1^2/3 */
    return (p->jib_inertia == CRANE_JIB_INERTIA_TAPER) ? (p->m1 * p->l1 * (p->lc1 - (p->l1 / CRANE_R(6.0)))) : p->J_A;
}

crane_status_t crane_harbour_jib_inertia(const crane_harbour_params_t *params, crane_real_t *J, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((params == NULL) || (J == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        st = crane_harbour_params_validate(params, diag);
    }
    if (st == CRANE_OK) {
        *J = jib_own_inertia(params) + (params->m_cw * params->l_cw * params->l_cw);
    }
    return st;
}

crane_status_t crane_harbour_rope_level(const crane_harbour_params_t *params,
                                        const crane_payload_state_t *payload,
                                        crane_rope_state_t *rope, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((params == NULL) || (payload == NULL) || (rope == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        st = crane_harbour_params_validate(params, diag);
    }
    if (st == CRANE_OK) {
        st = crane_rope_from_height(params->z_A + params->tip_height, payload, rope, diag);
        if ((st == CRANE_E_DOMAIN) && (diag != NULL)) {
            diag->field = "tip_height";
            diag->value = params->tip_height;
            diag->min -= params->z_A;
        }
    }
    return st;
}

/* Two-link inverse kinematics for the sheave at (px, pz) relative to A, branch cos(phi-theta) > 0. */
static crane_status_t solve_pose(const crane_harbour_params_t *p, crane_real_t px, crane_real_t pz,
                                 crane_real_t *phi, crane_real_t *theta, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    const crane_real_t d = CRANE_HYPOT(px, pz);
    const crane_real_t reach_min = CRANE_FABS(p->l1 - p->l2);
    const crane_real_t reach_max = p->l1 + p->l2;
    if (!((d > reach_min) && (d < reach_max))) {
        st = crane_fail(CRANE_E_UNREACHABLE, diag, "sheave_distance", d, reach_min, reach_max);
    } else {
        const crane_real_t c = ((p->l1 * p->l1) + (d * d) - (p->l2 * p->l2)) / (CRANE_R(2.0) * p->l1 * d);
        /* jib direction (cos alpha, sin alpha) = (-cos phi, sin phi) */
        const crane_real_t alpha = CRANE_ATAN2(pz, px) - CRANE_ACOS(CRANE_FMIN(CRANE_R(1.0), CRANE_FMAX(-CRANE_R(1.0), c)));
        const crane_real_t ph = PI - alpha;
        const crane_real_t vx = px + (p->l1 * CRANE_COS(ph));
        const crane_real_t vz = pz - (p->l1 * CRANE_SIN(ph));
        const crane_real_t th = CRANE_ATAN2(-vx, -vz);
        const crane_real_t cg = CRANE_COS(ph - th);
        if ((ph < p->phi_min) || (ph > p->phi_max)) {
            st = crane_fail(CRANE_E_UNREACHABLE, diag, "phi", ph, p->phi_min, p->phi_max);
        } else if (CRANE_FABS(cg) < p->min_cos_gamma) {
            st = crane_fail(CRANE_E_SINGULAR_POSE, diag, "cos_gamma", cg, p->min_cos_gamma, CRANE_R(1.0));
        } else {
            *phi = ph;
            *theta = th;
        }
    }
    return st;
}

crane_status_t crane_harbour_eval(const crane_harbour_params_t *params,
                                  const crane_payload_state_t *payload,
                                  const crane_rope_state_t *rope,
                                  crane_harbour_setpoint_t *sp, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((params == NULL) || (payload == NULL) || (rope == NULL) || (sp == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        st = crane_harbour_params_validate(params, diag);
    }
    if ((st == CRANE_OK) && (payload->g != params->g)) {
        /* one gravity for phase I and phase II, or the torques would not match the path */
        st = crane_fail(CRANE_E_RANGE, diag, "g", payload->g, params->g, params->g);
    }
    if (st == CRANE_OK) {
        st = crane_check_range("rope_length", rope->l[0], CRANE_ROPE_MIN, params->l1 + params->l2 + CRANE_R(200.0), diag);
    }
    if (st == CRANE_OK) {
        st = crane_check_range("rope_speed", rope->l[1], -CRANE_R(1e3), CRANE_R(1e3), diag);
    }
    if (st == CRANE_OK) {
        st = crane_check_range("rope_accel", rope->l[2], -CRANE_R(1e4), CRANE_R(1e4), diag);
    }
    crane_real_t phi = CRANE_R(0.0);
    crane_real_t theta = CRANE_R(0.0);
    crane_real_t C[3][2] = {{CRANE_R(0.0), CRANE_R(0.0)}, {CRANE_R(0.0), CRANE_R(0.0)}, {CRANE_R(0.0), CRANE_R(0.0)}}; /* sheave position, velocity, acceleration */
    if (st == CRANE_OK) {
        const crane_real_t sp0 = CRANE_SIN(payload->psi[0]);
        const crane_real_t cp0 = CRANE_COS(payload->psi[0]);
        const crane_real_t w = payload->psi[1];
        const crane_real_t l0 = rope->l[0];
        const crane_real_t l1d = rope->l[1];
        const crane_real_t l2d = rope->l[2];
        /* C = P + l (sin psi, cos psi), differentiated twice */
        C[0][0] = payload->x[0] + (l0 * sp0);
        C[0][1] = payload->z[0] + (l0 * cp0);
        C[1][0] = payload->x[1] + (l1d * sp0) + (l0 * w * cp0);
        C[1][1] = payload->z[1] + (l1d * cp0) - (l0 * w * sp0);
        C[2][0] = payload->x[2] + (l2d * sp0) + (((CRANE_R(2.0) * l1d * w) + (l0 * payload->psi[2])) * cp0) - (l0 * w * w * sp0);
        C[2][1] = payload->z[2] + (l2d * cp0) - (((CRANE_R(2.0) * l1d * w) + (l0 * payload->psi[2])) * sp0) - (l0 * w * w * cp0);
        st = solve_pose(params, C[0][0] - params->x_A, C[0][1] - params->z_A, &phi, &theta, diag);
    }
    if (st == CRANE_OK) {
        const crane_real_t l1 = params->l1;
        const crane_real_t l2 = params->l2;
        const crane_real_t sf = CRANE_SIN(phi);
        const crane_real_t cf = CRANE_COS(phi);
        const crane_real_t st_ = CRANE_SIN(theta);
        const crane_real_t ct = CRANE_COS(theta);
        /* Jacobian of C - A = (-l1 cos phi - l2 sin theta, l1 sin phi - l2 cos theta) */
        const crane_real_t j11 = l1 * sf;
        const crane_real_t j12 = -l2 * ct;
        const crane_real_t j21 = l1 * cf;
        const crane_real_t j22 = l2 * st_;
        const crane_real_t det = (j11 * j22) - (j12 * j21); /* = l1 l2 cos(phi - theta) */
        const crane_real_t dphi = ((j22 * C[1][0]) - (j12 * C[1][1])) / det;
        const crane_real_t dth = ((j11 * C[1][1]) - (j21 * C[1][0])) / det;
        /* J q'' = C'' - J' q' */
        const crane_real_t bx = C[2][0] - ((l1 * cf * dphi * dphi) + (l2 * st_ * dth * dth));
        const crane_real_t bz = C[2][1] - ((-l1 * sf * dphi * dphi) + (l2 * ct * dth * dth));
        const crane_real_t ddphi = ((j22 * bx) - (j12 * bz)) / det;
        const crane_real_t ddth = ((j11 * bz) - (j21 * bx)) / det;
        /* eq. (1a), Lagrangian form */
        const crane_real_t g = params->g;
        const crane_real_t F = params->m * payload->S[0];
        const crane_real_t psi = payload->psi[0];
        const crane_real_t k12 = params->m2 * l1 * params->lc2;
        const crane_real_t sg = CRANE_SIN(phi - theta);
        const crane_real_t cg = CRANE_COS(phi - theta);
        /* the counterweight turns with the jib about A: inertia m_cw l_cw^2, moment -m_cw g l_cw cos phi;
           with m_cw = 0 both add an exact zero (the paper's form, bit for bit) */
        const crane_real_t J_jib = jib_own_inertia(params) + (params->m_cw * params->l_cw * params->l_cw);
        const crane_real_t m11 = J_jib + (params->m2 * l1 * l1);
        const crane_real_t m22 = params->J_c2 + (params->m2 * params->lc2 * params->lc2);
        sp->M_A = (m11 * ddphi) - (k12 * sg * ddth) + (k12 * cg * dth * dth) +
                  ((params->m1 * g * params->lc1 * cf) - (params->m_cw * g * params->l_cw * cf)) +
                  (params->m2 * g * l1 * cf) + (F * l1 * CRANE_COS(psi - phi));
        sp->M_B = (-k12 * sg * ddphi) + (m22 * ddth) - (k12 * cg * dphi * dphi) +
                  (params->m2 * g * params->lc2 * st_) - (F * l2 * CRANE_SIN(psi - theta));
        sp->F = F;
        sp->cos_gamma = cg;
        sp->phi[0] = phi;
        sp->phi[1] = dphi;
        sp->phi[2] = ddphi;
        sp->theta[0] = theta;
        sp->theta[1] = dth;
        sp->theta[2] = ddth;
        for (int32_t k = 0; k < 3; k++) {
            sp->rope.xi[k] = C[k][0];
            sp->sheave_z[k] = C[k][1];
            sp->rope.l[k] = rope->l[k];
        }
    }
    return st;
}
