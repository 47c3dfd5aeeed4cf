/*
 * Fixed-size (5 x 5) matrix helpers and the structure-preserving doubling for the discrete
 * algebraic Riccati equation, used by the tracking feedback's design (feedback.c). Bounded loops,
 * no heap, no recursion. Internal to runtime/src (fb_linalg.h).
 */
#include <math.h>
#include <string.h>

#include "fb_linalg.h"

#define NZ CRANE_FB_NZ
#define EXPM_ORDER 18U        /* Taylor terms after scaling to norm <= 0.5: error < 0.5^19 / 19! */
#define EXPM_SQUARINGS_MAX 40U
#define SDA_STEPS_MAX 60U     /* doubling: quadratic convergence, 2^60 Riccati steps */
#define SDA_TOL 1e-15         /* relative change of H between two doubling steps */
#define PIVOT_MIN 1e-300


void crane_rt_mat_eye(crane_rt_mat_t *c)
{
    uint32_t i;
    uint32_t j;
    for (i = 0U; i < NZ; i++) {
        for (j = 0U; j < NZ; j++) {
            c->a[i][j] = (i == j) ? 1.0 : 0.0;
        }
    }
}

/* c = a b (c may alias a or b) */
void crane_rt_mat_mul(const crane_rt_mat_t *a, const crane_rt_mat_t *b, crane_rt_mat_t *c)
{
    crane_rt_mat_t t;
    uint32_t i;
    uint32_t j;
    uint32_t k;
    for (i = 0U; i < NZ; i++) {
        for (j = 0U; j < NZ; j++) {
            double s = 0.0;
            for (k = 0U; k < NZ; k++) {
                s += a->a[i][k] * b->a[k][j];
            }
            t.a[i][j] = s;
        }
    }
    *c = t;
}

void crane_rt_mat_transpose(const crane_rt_mat_t *a, crane_rt_mat_t *c)
{
    crane_rt_mat_t t;
    uint32_t i;
    uint32_t j;
    for (i = 0U; i < NZ; i++) {
        for (j = 0U; j < NZ; j++) {
            t.a[i][j] = a->a[j][i];
        }
    }
    *c = t;
}

double crane_rt_mat_norm1(const crane_rt_mat_t *a)
{
    double n = 0.0;
    uint32_t i;
    uint32_t j;
    for (j = 0U; j < NZ; j++) {
        double s = 0.0;
        for (i = 0U; i < NZ; i++) {
            s += fabs(a->a[i][j]);
        }
        n = fmax(n, s);
    }
    return n;
}

bool crane_rt_mat_finite(const crane_rt_mat_t *a)
{
    bool ok = true;
    uint32_t i;
    uint32_t j;
    for (i = 0U; i < NZ; i++) {
        for (j = 0U; j < NZ; j++) {
            if (isfinite(a->a[i][j]) == 0) {
                ok = false;
            }
        }
    }
    return ok;
}

/* Gauss-Jordan inverse with partial pivoting; false when singular. */
bool crane_rt_mat_inv(const crane_rt_mat_t *a, crane_rt_mat_t *inv)
{
    crane_rt_mat_t w;
    bool ok = true;
    uint32_t col;
    w = *a;
    crane_rt_mat_eye(inv);
    for (col = 0U; (col < NZ) && ok; col++) {
        uint32_t piv = col;
        uint32_t r;
        for (r = col + 1U; r < NZ; r++) {
            if (fabs(w.a[r][col]) > fabs(w.a[piv][col])) {
                piv = r;
            }
        }
        if (!(fabs(w.a[piv][col]) > PIVOT_MIN)) {
            ok = false;
        } else {
            uint32_t j;
            const double d = w.a[piv][col];
            for (j = 0U; j < NZ; j++) {
                const double t1 = w.a[col][j];
                const double t2 = inv->a[col][j];
                w.a[col][j] = w.a[piv][j] / d;
                inv->a[col][j] = inv->a[piv][j] / d;
                if (piv != col) {
                    w.a[piv][j] = t1;
                    inv->a[piv][j] = t2;
                }
            }
            for (r = 0U; r < NZ; r++) {
                if (r != col) {
                    const double f = w.a[r][col];
                    for (j = 0U; j < NZ; j++) {
                        w.a[r][j] -= f * w.a[col][j];
                        inv->a[r][j] -= f * inv->a[col][j];
                    }
                }
            }
        }
    }
    return ok;
}

/* e = exp(m): scaling and squaring with a truncated Taylor series (fixed order). */
bool crane_rt_mat_expm(const crane_rt_mat_t *m, crane_rt_mat_t *e)
{
    crane_rt_mat_t s;
    crane_rt_mat_t term;
    const double nrm = crane_rt_mat_norm1(m);
    uint32_t sq = 0U;
    double scale = 1.0;
    bool ok = (isfinite(nrm) != 0);
    if (ok && (nrm > 0.5)) {
        /* nrm = f 2^e, f in [0.5, 1): 2^-(e+1) nrm < 0.5 */
        int e2 = 0;
        (void)frexp(nrm, &e2);
        if ((e2 < 0) || (e2 >= (int)EXPM_SQUARINGS_MAX)) {
            ok = false;
        } else {
            sq = (uint32_t)e2 + 1U;
            scale = ldexp(1.0, -(int)sq);
        }
    }
    if (ok) {
        uint32_t i;
        uint32_t j;
        uint32_t k;
        for (i = 0U; i < NZ; i++) {
            for (j = 0U; j < NZ; j++) {
                s.a[i][j] = m->a[i][j] * scale;
            }
        }
        crane_rt_mat_eye(e);
        crane_rt_mat_eye(&term);
        for (k = 1U; k <= EXPM_ORDER; k++) {
            crane_rt_mat_mul(&term, &s, &term);
            for (i = 0U; i < NZ; i++) {
                for (j = 0U; j < NZ; j++) {
                    term.a[i][j] /= (double)k;
                    e->a[i][j] += term.a[i][j];
                }
            }
        }
        for (k = 0U; k < sq; k++) {
            crane_rt_mat_mul(e, e, e);
        }
        ok = crane_rt_mat_finite(e);
    }
    return ok;
}

/*
 * DARE  P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q  by the structure-preserving doubling algorithm:
 *   A_{k+1} = A_k W^-1 A_k,  G_{k+1} = G_k + A_k W^-1 G_k A_k',  H_{k+1} = H_k + A_k' H_k W^-1 A_k,
 *   W = I + G_k H_k,  A_0 = A, G_0 = B R^-1 B', H_0 = Q;  H_k -> P.  At most SDA_STEPS_MAX steps.
 */
bool crane_rt_dare_sda(const crane_rt_mat_t *a0, const crane_rt_mat_t *g0, const crane_rt_mat_t *h0, crane_rt_mat_t *p)
{
    crane_rt_mat_t ak;
    crane_rt_mat_t gk;
    crane_rt_mat_t hk;
    crane_rt_mat_t w;
    crane_rt_mat_t wi;
    crane_rt_mat_t t1;
    crane_rt_mat_t t2;
    crane_rt_mat_t at;
    bool conv = false;
    bool ok = true;
    uint32_t it;
    ak = *a0;
    gk = *g0;
    hk = *h0;
    for (it = 0U; (it < SDA_STEPS_MAX) && !conv && ok; it++) {
        uint32_t i;
        crane_rt_mat_mul(&gk, &hk, &w);
        for (i = 0U; i < NZ; i++) {
            w.a[i][i] += 1.0;
        }
        ok = crane_rt_mat_inv(&w, &wi);
        if (ok) {
            double dn = 0.0;
            uint32_t j;
            crane_rt_mat_transpose(&ak, &at);
            /* H+ = H + A' H W^-1 A */
            crane_rt_mat_mul(&at, &hk, &t1);
            crane_rt_mat_mul(&t1, &wi, &t1);
            crane_rt_mat_mul(&t1, &ak, &t1);
            /* G+ = G + A W^-1 G A' */
            crane_rt_mat_mul(&ak, &wi, &t2);
            crane_rt_mat_mul(&t2, &gk, &w);
            crane_rt_mat_mul(&w, &at, &w);
            /* A+ = A W^-1 A */
            crane_rt_mat_mul(&t2, &ak, &ak);
            for (i = 0U; i < NZ; i++) {
                for (j = i; j < NZ; j++) {
                    const double dh = 0.5 * (t1.a[i][j] + t1.a[j][i]);
                    const double dg = 0.5 * (w.a[i][j] + w.a[j][i]);
                    hk.a[i][j] += dh;
                    gk.a[i][j] += dg;
                    if (j != i) {
                        hk.a[j][i] = hk.a[i][j];
                        gk.a[j][i] = gk.a[i][j];
                    }
                    dn = fmax(dn, fabs(dh));
                }
            }
            ok = crane_rt_mat_finite(&hk) && crane_rt_mat_finite(&gk) && crane_rt_mat_finite(&ak);
            conv = ok && (dn <= (SDA_TOL * crane_rt_mat_norm1(&hk)));
        }
    }
    *p = hk;
    return ok && conv;
}
