/*
 * Tracking feedback: model, exact discretisation, discrete LQR by doubling, the gain table over the
 * rope length and the per-tick law (craneruntime/feedback.h, docs/CONTROL.md).
 * Fixed sizes (5 x 5), bounded loops, no heap, no recursion.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "craneruntime/feedback.h"
#include "fb_linalg.h"

#define NZ CRANE_FB_NZ
#define NX CRANE_FB_NX

static bool finite_pos(double v)
{
    return (isfinite(v) != 0) && (v > 0.0);
}

crane_rt_status_t crane_fb_config_check(const crane_feedback_config_t *cfg, crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if (cfg == NULL) {
        st = CRANE_RT_E_NULL;
    } else if (!crane_rt_in_range(cfg->q_position, 1e-6, 1e9)) {
        st = crane_rt_fail(diag, "control.q_position", cfg->q_position, 1e-6, 1e9);
    } else if (!crane_rt_in_range(cfg->q_velocity, 0.0, 1e9)) {
        st = crane_rt_fail(diag, "control.q_velocity", cfg->q_velocity, 0.0, 1e9);
    } else if (!crane_rt_in_range(cfg->q_angle, 0.0, 1e12)) {
        st = crane_rt_fail(diag, "control.q_angle", cfg->q_angle, 0.0, 1e12);
    } else if (!crane_rt_in_range(cfg->q_rate, 0.0, 1e12)) {
        st = crane_rt_fail(diag, "control.q_rate", cfg->q_rate, 0.0, 1e12);
    } else if (!crane_rt_in_range(cfg->r_force, 1e-15, 1.0)) {
        st = crane_rt_fail(diag, "control.r_force", cfg->r_force, 1e-15, 1.0);
    } else if (!crane_rt_in_range(cfg->angle_noise, 1e-6, 0.1)) {
        st = crane_rt_fail(diag, "control.angle_noise", cfg->angle_noise, 1e-6, 0.1);
    } else if (!crane_rt_in_range(cfg->force_noise, 1.0, 1e7)) {
        st = crane_rt_fail(diag, "control.force_noise", cfg->force_noise, 1.0, 1e7);
    } else if (cfg->hold_cycles > 100000U) {
        st = crane_rt_fail(diag, "control.hold_time", (double)cfg->hold_cycles, 0.0, 100000.0);
    } else {
        st = CRANE_RT_OK;
    }
    return st;
}

/* ---- model ------------------------------------------------------------------------------ */

static bool model_ok(const crane_fb_model_t *mdl)
{
    return (mdl != NULL) && finite_pos(mdl->m1) && finite_pos(mdl->m) && finite_pos(mdl->g) &&
           finite_pos(mdl->l) && finite_pos(mdl->period) && finite_pos(mdl->f_scale);
}

crane_rt_status_t crane_fb_continuous(const crane_fb_model_t *mdl, double a[CRANE_FB_NX][CRANE_FB_NX],
                                      double b[CRANE_FB_NX])
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((a == NULL) || (b == NULL) || (mdl == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if (!model_ok(mdl)) {
        st = CRANE_RT_E_PLAN;
    } else {
        (void)memset(a, 0, sizeof(double) * NX * NX);
        a[0][1] = 1.0;
        a[1][2] = -(mdl->m * mdl->g) / mdl->m1;
        a[2][3] = 1.0;
        a[3][2] = -(mdl->g * (mdl->m1 + mdl->m)) / (mdl->m1 * mdl->l);
        b[0] = 0.0;
        b[1] = 1.0 / mdl->m1;
        b[2] = 0.0;
        b[3] = 1.0 / (mdl->m1 * mdl->l);
    }
    return st;
}

/* Exact ZOH of (A, bc) at the period: exp([A bc; 0 0] T) = [Ad bd; 0 1]. */
static crane_rt_status_t zoh_col(const crane_fb_model_t *mdl, const double bc[NX], double ad[NX][NX], double bd[NX])
{
    double a[NX][NX];
    double b[NX];
    crane_rt_status_t st = crane_fb_continuous(mdl, a, b);
    if (st == CRANE_RT_OK) {
        crane_rt_mat_t m;
        crane_rt_mat_t e;
        uint32_t i;
        uint32_t j;
        (void)memset(&m, 0, sizeof(m));
        (void)memset(&e, 0, sizeof(e));
        for (i = 0U; i < NX; i++) {
            for (j = 0U; j < NX; j++) {
                m.a[i][j] = a[i][j] * mdl->period;
            }
            m.a[i][NX] = bc[i] * mdl->period;
        }
        if (!crane_rt_mat_expm(&m, &e)) {
            st = CRANE_RT_E_PLAN;
        } else {
            for (i = 0U; i < NX; i++) {
                for (j = 0U; j < NX; j++) {
                    ad[i][j] = e.a[i][j];
                }
                bd[i] = e.a[i][NX];
            }
        }
    }
    return st;
}

/* The input column B of the continuous model. */
static crane_rt_status_t input_col(const crane_fb_model_t *mdl, double b[NX])
{
    double a[NX][NX];
    return crane_fb_continuous(mdl, a, b);
}

crane_rt_status_t crane_fb_augmented(const crane_fb_model_t *mdl, double az[CRANE_FB_NZ][CRANE_FB_NZ],
                                     double bz[CRANE_FB_NZ])
{
    double b[NX];
    crane_rt_status_t st = CRANE_RT_OK;
    if ((az == NULL) || (bz == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        st = input_col(mdl, b);
    }
    if (st == CRANE_RT_OK) {
        double ad[NX][NX];
        double bd[NX];
        st = zoh_col(mdl, b, ad, bd);
        if (st == CRANE_RT_OK) {
            uint32_t i;
            uint32_t j;
            for (i = 0U; i < NZ; i++) {
                for (j = 0U; j < NZ; j++) {
                    az[i][j] = 0.0;
                }
                bz[i] = 0.0;
            }
            for (i = 0U; i < NX; i++) {
                for (j = 0U; j < NX; j++) {
                    az[i][j] = ad[i][j];
                }
                az[i][NX] = bd[i] * mdl->f_scale; /* the delayed input drives the plant */
            }
            bz[NX] = 1.0;                          /* u_prev+ = u */
        }
    }
    return st;
}

crane_rt_status_t crane_fb_weights(const crane_feedback_config_t *cfg, const crane_fb_model_t *mdl,
                                   double q[CRANE_FB_NZ][CRANE_FB_NZ], double *r)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((cfg == NULL) || (q == NULL) || (r == NULL) || (mdl == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if (!model_ok(mdl)) {
        st = CRANE_RT_E_PLAN;
    } else {
        /* Q = S^T D S, S: payload errors e_x = e_xi - l e_psi, e_x' = e_xi' - l e_psi' */
        crane_rt_mat_t s;
        double d[NZ] = {0.0, 0.0, 0.0, 0.0, 0.0};
        uint32_t i;
        uint32_t j;
        uint32_t k;
        crane_rt_mat_eye(&s);
        s.a[0][2] = -mdl->l;
        s.a[1][3] = -mdl->l;
        d[0] = cfg->q_position;
        d[1] = cfg->q_velocity;
        d[2] = cfg->q_angle;
        d[3] = cfg->q_rate;
        for (i = 0U; i < NZ; i++) {
            for (j = 0U; j < NZ; j++) {
                double acc = 0.0;
                for (k = 0U; k < NZ; k++) {
                    acc += s.a[k][i] * d[k] * s.a[k][j];
                }
                q[i][j] = acc;
            }
        }
        *r = cfg->r_force * mdl->f_scale * mdl->f_scale;
    }
    return st;
}


crane_rt_status_t crane_fb_design(const crane_feedback_config_t *cfg, const crane_fb_model_t *mdl,
                                  double k[CRANE_FB_NZ], double p[CRANE_FB_NZ][CRANE_FB_NZ])
{
    crane_rt_mat_t az;
    crane_rt_mat_t q;
    double bz[NZ];
    double r = 1.0;
    crane_rt_status_t st = CRANE_RT_OK;
    (void)memset(&az, 0, sizeof(az));
    (void)memset(&q, 0, sizeof(q));
    if ((cfg == NULL) || (mdl == NULL) || (k == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        st = crane_fb_augmented(mdl, az.a, bz);
    }
    if (st == CRANE_RT_OK) {
        st = crane_fb_weights(cfg, mdl, q.a, &r);
    }
    if (st == CRANE_RT_OK) {
        crane_rt_mat_t g;
        crane_rt_mat_t pk;
        uint32_t i;
        uint32_t j;
        for (i = 0U; i < NZ; i++) {
            for (j = 0U; j < NZ; j++) {
                g.a[i][j] = (bz[i] * bz[j]) / r;
            }
        }
        if (!crane_rt_dare_sda(&az, &g, &q, &pk)) {
            st = CRANE_RT_E_PLAN;
        } else {
            /* K = (R + B'PB)^-1 B'PA; B = e_NX, so B'P is row NX of P */
            const double den = r + pk.a[NX][NX];
            for (j = 0U; j < NZ; j++) {
                double acc = 0.0;
                for (i = 0U; i < NZ; i++) {
                    acc += pk.a[NX][i] * az.a[i][j];
                }
                k[j] = acc / den;
                if (isfinite(k[j]) == 0) {
                    st = CRANE_RT_E_PLAN;
                }
            }
            if (p != NULL) {
                (void)memcpy(p, pk.a, sizeof(pk.a));
            }
        }
    }
    return st;
}

/*
 * Kalman filter DARE (the dual): P = Ad P Ad' - Ad P C' (C P C' + V)^-1 C P Ad' + W, the a-priori
 * covariance, by the same doubling with A = Ad', G = C' V^-1 C, H = W (embedded in 5 x 5, the fifth
 * state zero); M = P C' (C P C' + V)^-1.
 */
crane_rt_status_t crane_fb_observer(const crane_feedback_config_t *cfg, const crane_fb_model_t *mdl,
                                    double m[CRANE_FB_NX][CRANE_FB_NY])
{
    crane_rt_status_t st = CRANE_RT_OK;
    double ad[NX][NX];
    double bd[NX];
    double bwd[NX];
    if ((cfg == NULL) || (mdl == NULL) || (m == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if (!model_ok(mdl)) {
        st = CRANE_RT_E_PLAN;
    } else {
        const double bw[NX] = {0.0, 0.0, 0.0, -1.0 / (mdl->m * mdl->l)}; /* a force on the payload */
        double b[NX];
        st = input_col(mdl, b);
        if (st == CRANE_RT_OK) {
            st = zoh_col(mdl, b, ad, bd);
        }
        if (st == CRANE_RT_OK) {
            st = zoh_col(mdl, bw, ad, bwd);
        }
    }
    if (st == CRANE_RT_OK) {
        const double v[CRANE_FB_NY] = {CRANE_FB_POS_NOISE * CRANE_FB_POS_NOISE, CRANE_FB_VEL_NOISE * CRANE_FB_VEL_NOISE,
                                       cfg->angle_noise * cfg->angle_noise};
        const double f2 = cfg->force_noise * cfg->force_noise;
        crane_rt_mat_t af;
        crane_rt_mat_t gf;
        crane_rt_mat_t hf;
        crane_rt_mat_t pf;
        uint32_t i;
        uint32_t j;
        (void)memset(&af, 0, sizeof(af));
        (void)memset(&gf, 0, sizeof(gf));
        (void)memset(&hf, 0, sizeof(hf));
        for (i = 0U; i < NX; i++) {
            for (j = 0U; j < NX; j++) {
                af.a[i][j] = ad[j][i];
                hf.a[i][j] = ((bd[i] * bd[j]) + (bwd[i] * bwd[j])) * f2;
            }
            hf.a[i][i] += CRANE_FB_W_FLOOR;
        }
        for (i = 0U; i < CRANE_FB_NY; i++) {
            gf.a[i][i] = 1.0 / v[i];
        }
        if (!crane_rt_dare_sda(&af, &gf, &hf, &pf)) {
            st = CRANE_RT_E_PLAN;
        } else {
            crane_rt_mat_t sm;
            crane_rt_mat_t si;
            crane_rt_mat_eye(&sm);
            for (i = 0U; i < CRANE_FB_NY; i++) {
                for (j = 0U; j < CRANE_FB_NY; j++) {
                    sm.a[i][j] = pf.a[i][j];
                }
                sm.a[i][i] += v[i];
            }
            if (!crane_rt_mat_inv(&sm, &si)) {
                st = CRANE_RT_E_PLAN;
            } else {
                uint32_t c;
                for (i = 0U; i < NX; i++) {
                    for (j = 0U; j < CRANE_FB_NY; j++) {
                        double acc = 0.0;
                        for (c = 0U; c < CRANE_FB_NY; c++) {
                            acc += pf.a[i][c] * si.a[c][j];
                        }
                        m[i][j] = acc;
                        if (isfinite(acc) == 0) {
                            st = CRANE_RT_E_PLAN;
                        }
                    }
                }
            }
        }
    }
    return st;
}

/* Observer data of one design point: M, Ad, Bd F_s. */
static crane_rt_status_t observer_point(const crane_feedback_config_t *cfg, const crane_fb_model_t *mdl,
                                        double obs[CRANE_FB_NOBS])
{
    double m[NX][CRANE_FB_NY];
    double b[NX];
    double ad[NX][NX];
    double bd[NX];
    crane_rt_status_t st = crane_fb_observer(cfg, mdl, m);
    if (st == CRANE_RT_OK) {
        st = input_col(mdl, b);
    }
    if (st == CRANE_RT_OK) {
        st = zoh_col(mdl, b, ad, bd);
    }
    if (st == CRANE_RT_OK) {
        uint32_t i;
        uint32_t j;
        for (i = 0U; i < NX; i++) {
            for (j = 0U; j < CRANE_FB_NY; j++) {
                obs[(i * CRANE_FB_NY) + j] = m[i][j];
            }
            for (j = 0U; j < NX; j++) {
                obs[12U + (i * NX) + j] = ad[i][j];
            }
            obs[28U + i] = bd[i] * mdl->f_scale;
        }
    }
    return st;
}

crane_rt_status_t crane_fb_table_build(const crane_feedback_config_t *cfg, const crane_fb_model_t *mdl,
                                       double lmin, double lmax, crane_fb_table_t *table)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((cfg == NULL) || (mdl == NULL) || (table == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if (!finite_pos(lmin) || !finite_pos(lmax) || (lmax < lmin)) {
        st = CRANE_RT_E_PLAN;
    } else {
        crane_fb_model_t pt;
        const uint32_t last = CRANE_FB_TABLE - 1U;
        uint32_t i;
        pt = *mdl;
        table->valid = false;
        table->f_scale = mdl->f_scale;
        for (i = 0U; (i < CRANE_FB_TABLE) && (st == CRANE_RT_OK); i++) {
            const double f = (double)i / (double)last;
            pt.l = lmin + (f * (lmax - lmin));
            table->l[i] = pt.l;
            st = crane_fb_design(cfg, &pt, table->k[i], NULL);
            if (st == CRANE_RT_OK) {
                st = observer_point(cfg, &pt, table->obs[i]);
            }
        }
        table->valid = (st == CRANE_RT_OK);
    }
    return st;
}

/* Table segment and weight for l: value = v[i] + f (v[i+1] - v[i]), clamped to the table. */
static void segment(const crane_fb_table_t *table, double l, uint32_t *seg, double *f)
{
    const uint32_t last = CRANE_FB_TABLE - 1U;
    *seg = 0U;
    *f = 0.0;
    if (!(l > table->l[0]) || !(table->l[last] > table->l[0])) {
        /* below the table (or a one-point table): the first point */
    } else if (l >= table->l[last]) {
        *seg = last - 1U;
        *f = 1.0;
    } else {
        uint32_t i = 0U;
        while (((i + 2U) < CRANE_FB_TABLE) && (l >= table->l[i + 1U])) {
            i++;
        }
        *seg = i;
        *f = (l - table->l[i]) / (table->l[i + 1U] - table->l[i]);
    }
}

/* out = lo + f (hi - lo), element by element: the linear interpolation between two table rows. */
static void lerp_rows(const double *lo, const double *hi, double f, double *out, uint32_t n)
{
    uint32_t j;
    for (j = 0U; j < n; j++) {
        out[j] = lo[j] + (f * (hi[j] - lo[j]));
    }
}

void crane_fb_gains(const crane_fb_table_t *table, double l, double k[CRANE_FB_NZ])
{
    if ((table != NULL) && (k != NULL)) {
        uint32_t i = 0U;
        double f = 0.0;
        segment(table, l, &i, &f);
        lerp_rows(table->k[i], table->k[i + 1U], f, k, NZ);
    }
}

void crane_fb_observer_data(const crane_fb_table_t *table, double l, double obs[CRANE_FB_NOBS])
{
    if ((table != NULL) && (obs != NULL)) {
        uint32_t i = 0U;
        double f = 0.0;
        segment(table, l, &i, &f);
        lerp_rows(table->obs[i], table->obs[i + 1U], f, obs, CRANE_FB_NOBS);
    }
}

void crane_fb_reset(crane_feedback_t *fb)
{
    if (fb != NULL) {
        uint32_t i;
        fb->u_prev = 0.0;
        fb->u_prev2 = 0.0;
        for (i = 0U; i < NX; i++) {
            fb->xh[i] = 0.0;
        }
        fb->primed = false;
        fb->i_pos = 0.0;
        {
            static const crane_harbour_loop_t harbour_rest = {0};
            fb->harbour = harbour_rest; /* the harbour cascade and integrators start at rest too */
        }
    }
}

double crane_fb_step(crane_feedback_t *fb, const crane_feedback_config_t *cfg, double period,
                     const crane_fb_ref_t *ref, double xi, double xi_dot, double psi, double l)
{
    double df = 0.0;
    if ((fb != NULL) && (cfg != NULL) && (ref != NULL) && fb->table.valid && finite_pos(period)) {
        double k[NZ];
        double obs[CRANE_FB_NOBS];
        double z[NZ];
        double y[CRANE_FB_NY];
        double u = 0.0;
        uint32_t i;
        uint32_t j;
        y[0] = xi - ref->xi;
        y[1] = xi_dot - ref->xi_dot;
        y[2] = psi - ref->psi;
        crane_fb_gains(&fb->table, l, k);
        crane_fb_observer_data(&fb->table, l, obs);
        if (!fb->primed) {
            /* start: the measured errors, the rope rate error 0 (the phases start at rest) */
            fb->xh[0] = y[0];
            fb->xh[1] = y[1];
            fb->xh[2] = y[2];
            fb->xh[3] = 0.0;
            fb->primed = true;
        } else {
            /* prediction with the input the plant applied during the last cycle (u_(k-2)) */
            double xp[NX];
            for (i = 0U; i < NX; i++) {
                double acc = obs[28U + i] * fb->u_prev2;
                for (j = 0U; j < NX; j++) {
                    acc += obs[12U + (i * NX) + j] * fb->xh[j];
                }
                xp[i] = acc;
            }
            for (i = 0U; i < NX; i++) {
                double acc = xp[i];
                for (j = 0U; j < CRANE_FB_NY; j++) {
                    acc += obs[(i * CRANE_FB_NY) + j] * (y[j] - xp[j]);
                }
                fb->xh[i] = acc;
            }
        }
        for (i = 0U; i < NX; i++) {
            z[i] = fb->xh[i];
        }
        z[NX] = fb->u_prev;
        for (j = 0U; j < NZ; j++) {
            u -= k[j] * z[j];
        }
        if (isfinite(u) == 0) {
            u = NAN; /* reported by the program's output checks, never clamped here */
        }
        fb->u_prev2 = fb->u_prev;
        fb->u_prev = u;
        df = u * fb->table.f_scale;
    }
    return df;
}
