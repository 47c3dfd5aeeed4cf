/*
 * Phase I, the smooth programme (craneopt/trajectory.h, docs/MATH.md "The smooth programme").
 *
 * J = int 1/2 (x''^2 + x'''^2 + x''''^2 + x'''''^2) dt gives x^(10) - x^(8) + x^(6) - x^(4) = 0,
 * characteristic s^4 (s^2 - 1)(s^4 + 1): a cubic, sinh/cosh(s) and Re/Im of sinh/cosh(r s) with
 * r = e^{i pi/4}. The odd part about T = tc/2 is sigma, sigma^3, sinh(s)/cosh(T) and
 * Re/Im[w sinh(r s)]/cosh(a T), a = 1/sqrt(2): five unknowns for x = xk/2, x' = x'' = x''' = x'''' = 0
 * at s = T. The lift is the min-snap septic (z''''^2 in the cost) on [0, tau], tau = T.
 */
#include <math.h>
#include <stddef.h>

#include "craneopt/trajectory.h"
#include "internal.h"

#define INV_SQRT2 CRANE_R(0.70710678118654752440) /* a = 1/sqrt(2): decay rate and frequency of r */
#define DIM 5
#define DERIVS 6 /* x .. x''''': the cost needs the fifth */

/* sinh/cosh(s)/cosh(T) and sinh/cosh(r s)/cosh(a T), for |s| <= T (every exponent <= 0). */
typedef struct {
    crane_real_t sh1;
    crane_real_t ch1;
    crane_real_t sh_re;
    crane_real_t sh_im;
    crane_real_t ch_re;
    crane_real_t ch_im;
} smooth_modes_t;

static smooth_modes_t modes_eval(crane_real_t s, crane_real_t half, crane_real_t e2T, crane_real_t e2aT)
{
    const crane_real_t ep1 = CRANE_EXP(s - half);
    const crane_real_t em1 = e2T / ep1;
    const crane_real_t k1 = CRANE_R(1.0) / (CRANE_R(1.0) + e2T);
    const crane_real_t ep = CRANE_EXP(INV_SQRT2 * (s - half));
    const crane_real_t em = e2aT / ep;
    const crane_real_t k = CRANE_R(1.0) / (CRANE_R(1.0) + e2aT);
    const crane_real_t sh = (ep - em) * k; /* sinh(a s)/cosh(a T) */
    const crane_real_t ch = (ep + em) * k; /* cosh(a s)/cosh(a T) */
    const crane_real_t c = CRANE_COS(INV_SQRT2 * s);
    const crane_real_t sn = CRANE_SIN(INV_SQRT2 * s);
    smooth_modes_t m;
    m.sh1 = (ep1 - em1) * k1;
    m.ch1 = (ep1 + em1) * k1;
    m.sh_re = sh * c;
    m.sh_im = ch * sn;
    m.ch_re = ch * c;
    m.ch_im = sh * sn;
    return m;
}

/* k-th s-derivative (k = 0..5) of the modes: the real one and Re/Im factors of w (see rotated() in
 * trajectory.c): d^k sinh(r s) = r^k sinh or cosh(r s), r^k = e^{i k pi/4}. */
static void mode_derivative(int32_t k, const smooth_modes_t *m, crane_real_t *real_mode, crane_real_t *coef_wr,
                            crane_real_t *coef_wi)
{
    static const crane_real_t ROT_RE[DERIVS] = {CRANE_R(1.0), INV_SQRT2, CRANE_R(0.0), -INV_SQRT2, -CRANE_R(1.0), -INV_SQRT2};
    static const crane_real_t ROT_IM[DERIVS] = {CRANE_R(0.0), INV_SQRT2, CRANE_R(1.0), INV_SQRT2, CRANE_R(0.0), -INV_SQRT2};
    const bool even = ((k % 2) == 0);
    const crane_real_t z_re = even ? m->sh_re : m->ch_re;
    const crane_real_t z_im = even ? m->sh_im : m->ch_im;
    *real_mode = even ? m->sh1 : m->ch1;
    *coef_wr = (ROT_RE[k] * z_re) - (ROT_IM[k] * z_im);
    *coef_wi = -((ROT_RE[k] * z_im) + (ROT_IM[k] * z_re));
}

crane_status_t crane_smooth_solve(const crane_trajectory_request_t *request, crane_trajectory_t *trajectory)
{
    return crane_smooth_solve_unit(request, CRANE_R(1.0), trajectory);
}

crane_status_t crane_smooth_solve_unit(const crane_trajectory_request_t *request, crane_real_t time_unit,
                                       crane_trajectory_t *trajectory)
{
    const crane_real_t half = CRANE_R(0.5) * request->tc;
    /* With the cost's time unit theta, the solution is the unit-weight one in t / theta (docs/MATH.md):
     * the modes take s / theta, and their rows T^k d^k/ds^k become (T / theta)^k times the unit ones.
     * theta = 1 divides exactly: the unit-weight path bit for bit. */
    const crane_real_t half_u = half / time_unit;
    const crane_real_t e2T = CRANE_EXP(-CRANE_R(2.0) * half_u);
    const crane_real_t e2aT = CRANE_EXP(-CRANE_R(2.0) * INV_SQRT2 * half_u);
    /* the modes at s = T, where both growing exponentials are e^0 = 1 */
    const crane_real_t k1 = CRANE_R(1.0) / (CRANE_R(1.0) + e2T);
    const crane_real_t ka = CRANE_R(1.0) / (CRANE_R(1.0) + e2aT);
    const crane_real_t sh = (CRANE_R(1.0) - e2aT) * ka;
    const crane_real_t cs = CRANE_COS(INV_SQRT2 * half_u);
    const crane_real_t sn = CRANE_SIN(INV_SQRT2 * half_u);
    smooth_modes_t m;
    m.sh1 = (CRANE_R(1.0) - e2T) * k1;
    m.ch1 = (CRANE_R(1.0) + e2T) * k1;
    m.sh_re = sh * cs;
    m.sh_im = (CRANE_R(1.0) + e2aT) * ka * sn;
    m.ch_re = (CRANE_R(1.0) + e2aT) * ka * cs;
    m.ch_im = sh * sn;
    /* d^k/d sigma^k of sigma and sigma^3 at sigma = 1 */
    static const crane_real_t POLY1[DIM] = {CRANE_R(1.0), CRANE_R(1.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)};
    static const crane_real_t POLY3[DIM] = {CRANE_R(1.0), CRANE_R(3.0), CRANE_R(6.0), CRANE_R(6.0), CRANE_R(0.0)};
    /* Rows: T^k d^k/ds^k of the normalised odd part at s = T, k = 0..4 (derivatives in sigma). */
    crane_real_t a[DIM][DIM];
    crane_real_t b[DIM] = {CRANE_R(0.5), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)};
    crane_real_t c[DIM] = {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)};
    crane_real_t tk = CRANE_R(1.0);
    for (int32_t k = 0; k < DIM; k++) {
        crane_real_t real_mode = CRANE_R(0.0);
        crane_real_t cw_r = CRANE_R(0.0);
        crane_real_t cw_i = CRANE_R(0.0);
        mode_derivative(k, &m, &real_mode, &cw_r, &cw_i);
        a[k][0] = POLY1[k];
        a[k][1] = POLY3[k];
        a[k][2] = tk * real_mode;
        a[k][3] = tk * cw_r;
        a[k][4] = tk * cw_i;
        tk *= half_u;
    }
    const crane_status_t st = crane_solve_pivoted(DIM, a, b, c);
    if (st == CRANE_OK) {
        trajectory->request = *request;
        trajectory->half = half;
        trajectory->c1 = c[0];
        trajectory->c3 = c[1];
        trajectory->d = c[2];
        trajectory->wr = c[3];
        trajectory->wi = c[4];
        trajectory->e2aT = e2aT;
        trajectory->e2T = e2T;
        trajectory->programme = CRANE_PROGRAMME_SMOOTH;
        trajectory->lift = CRANE_LIFT_PAPER;
        trajectory->lift_end = half;
        trajectory->unit_inv = CRANE_R(1.0) / time_unit;
        trajectory->half_unit = half_u;
        trajectory->blend = CRANE_R(0.0);
        trajectory->cruise_speed = CRANE_R(0.0);
    }
    return st;
}

void crane_smooth_forward(const crane_trajectory_t *tr, crane_real_t dx, crane_real_t dz, crane_real_t t,
                          crane_side_t side, crane_real_t x[CRANE_SMOOTH_DERIVS], crane_real_t z[5])
{
    const crane_real_t tc = tr->request.tc;
    const crane_real_t half = tr->half;
    const bool before = (t < CRANE_R(0.0)) || ((t <= CRANE_R(0.0)) && (side == CRANE_SIDE_LEFT));
    for (int32_t k = 0; k < DERIVS; k++) {
        x[k] = CRANE_R(0.0);
    }
    for (int32_t k = 0; k < 5; k++) {
        z[k] = CRANE_R(0.0);
    }
    if (before) {
        /* at rest at the start */
    } else if ((t > tc) || ((t >= tc) && (side == CRANE_SIDE_RIGHT))) {
        x[0] = dx;
    } else {
        const crane_real_t s = t - half;
        const crane_real_t sig = s / half;
        const crane_real_t ih = CRANE_R(1.0) / half;
        /* the modes in t / theta (unit_inv = 1 and half_unit = half unless the time unit is set) */
        const smooth_modes_t m = modes_eval(s * tr->unit_inv, tr->half_unit, tr->e2T, tr->e2aT);
        crane_real_t poly[DERIVS];
        poly[0] = CRANE_R(0.5) + (tr->c1 * sig) + (tr->c3 * sig * sig * sig);
        poly[1] = (tr->c1 + (CRANE_R(3.0) * tr->c3 * sig * sig)) * ih;
        poly[2] = CRANE_R(6.0) * tr->c3 * sig * ih * ih;
        poly[3] = CRANE_R(6.0) * tr->c3 * ih * ih * ih;
        poly[4] = CRANE_R(0.0);
        poly[5] = CRANE_R(0.0);
        crane_real_t chain = CRANE_R(1.0); /* theta^-k: d^k/dt^k of a mode in t / theta */
        for (int32_t k = 0; k < DERIVS; k++) {
            crane_real_t real_mode = CRANE_R(0.0);
            crane_real_t cw_r = CRANE_R(0.0);
            crane_real_t cw_i = CRANE_R(0.0);
            mode_derivative(k, &m, &real_mode, &cw_r, &cw_i);
            real_mode *= chain;
            cw_r *= chain;
            cw_i *= chain;
            x[k] = dx * (poly[k] + (tr->d * real_mode) + (tr->wr * cw_r) + (tr->wi * cw_i));
            chain *= tr->unit_inv;
        }
    }
    /* Vertical: min-snap septic 35u^4 - 84u^5 + 70u^6 - 20u^7 on the lift window [0, tau],
     * tau = lift_end (T for the paper's lift), then flat. */
    const crane_real_t tau = tr->lift_end;
    if (tr->lift != CRANE_LIFT_PAPER) {
        crane_overlap_lift(tr, dz, t, side, z, NULL);
    } else if (before) {
        /* at rest at the start */
    } else if ((t > tau) || ((t >= tau) && (side == CRANE_SIDE_RIGHT))) {
        z[0] = dz;
    } else {
        const crane_real_t u = t / tau;
        const crane_real_t it = CRANE_R(1.0) / tau;
        const crane_real_t u2 = u * u;
        z[0] = dz * u2 * u2 * (CRANE_R(35.0) + (u * (-CRANE_R(84.0) + (u * (CRANE_R(70.0) - (CRANE_R(20.0) * u))))));
        z[1] = dz * u2 * u * (CRANE_R(140.0) + (u * (-CRANE_R(420.0) + (u * (CRANE_R(420.0) - (CRANE_R(140.0) * u)))))) * it;
        z[2] = dz * u2 * (CRANE_R(420.0) + (u * (-CRANE_R(1680.0) + (u * (CRANE_R(2100.0) - (CRANE_R(840.0) * u)))))) * it * it;
        z[3] = dz * u * (CRANE_R(840.0) + (u * (-CRANE_R(5040.0) + (u * (CRANE_R(8400.0) - (CRANE_R(4200.0) * u)))))) * it * it * it;
        z[4] = dz * (CRANE_R(840.0) + (u * (-CRANE_R(10080.0) + (u * (CRANE_R(25200.0) - (CRANE_R(16800.0) * u)))))) * it * it * it * it;
    }
}
