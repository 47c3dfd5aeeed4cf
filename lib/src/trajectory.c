/*
 * Phase I: the optimal payload path (see craneopt/trajectory.h and docs/MATH.md).
 */
#include <math.h>
#include <stddef.h>

#include "craneopt/trajectory.h"
#include "internal.h"

#define HALF_SQRT3 CRANE_R(0.86602540378443864676) /* a = sqrt(3)/2, the decay rate of the roots */
/* Largest |z''| of the quintic min-jerk lift is (10/sqrt(3)) |zk| / tau^2 (at sigma = 1/2 +- sqrt(3)/6). */
#define QUINTIC_PEAK_ACCEL CRANE_R(5.7735026918962576451)
/* Largest |z''| of the septic min-snap lift: (84 sqrt(5)/25) |zk| / tau^2, at u = 1/2 +- sqrt(5)/10
 * (docs/MATH.md). */
#define SEPTIC_PEAK_ACCEL CRANE_R(7.5131884043992933799)
/* Largest |z''| of the nonic min-crackle lift 126u^5 - 420u^6 + 540u^7 - 315u^8 + 70u^9: 8505/(343 sqrt 7)
 * |zk| / tau^2, where u(1 - u) = 3/14 (docs/MATH.md). */
#define NONIC_PEAK_ACCEL CRANE_R(9.3719762184941036952)
#define DIM 4
#define LIFT_TERMS 10 /* u^0 .. u^9 */

/* sinh(r s)/cosh(a T) and cosh(r s)/cosh(a T) as complex numbers, for |s| <= T. */
typedef struct {
    crane_real_t sh_re;
    crane_real_t sh_im;
    crane_real_t ch_re;
    crane_real_t ch_im;
} hyper_t;

static hyper_t hyper_eval(crane_real_t s, crane_real_t half, crane_real_t e2aT)
{
    /* e^{a s}/cosh(aT) = 2 e^{a(s-T)}/(1 + e^{-2aT}); both exponents <= 0 for |s| <= T: no overflow. */
    const crane_real_t ep = CRANE_EXP(HALF_SQRT3 * (s - half));
    const crane_real_t em = e2aT / ep;
    const crane_real_t k = CRANE_R(1.0) / (CRANE_R(1.0) + e2aT);
    const crane_real_t sh = (ep - em) * k; /* sinh(a s)/cosh(a T) */
    const crane_real_t ch = (ep + em) * k; /* cosh(a s)/cosh(a T) */
    const crane_real_t c = CRANE_COS(CRANE_R(0.5) * s);
    const crane_real_t sn = CRANE_SIN(CRANE_R(0.5) * s);
    hyper_t h;
    h.sh_re = sh * c;
    h.sh_im = ch * sn;
    h.ch_re = ch * c;
    h.ch_im = sh * sn;
    return h;
}

/* Re[w r^k Z] split into the factors of wr and wi: returns the pair (Re(r^k Z), -Im(r^k Z)). */
static void rotated(int32_t k, crane_real_t z_re, crane_real_t z_im, crane_real_t *coef_wr, crane_real_t *coef_wi)
{
    /* r^k = e^{i k pi/6} for k = 0..4: the derivatives of sinh(r s) rotate by 30 degrees each. */
    static const crane_real_t ROT_RE[5] = {CRANE_R(1.0), HALF_SQRT3, CRANE_R(0.5), CRANE_R(0.0), -CRANE_R(0.5)};
    static const crane_real_t ROT_IM[5] = {CRANE_R(0.0), CRANE_R(0.5), HALF_SQRT3, CRANE_R(1.0), HALF_SQRT3};
    const crane_real_t re = (ROT_RE[k] * z_re) - (ROT_IM[k] * z_im);
    const crane_real_t im = (ROT_RE[k] * z_im) + (ROT_IM[k] * z_re);
    *coef_wr = re;
    *coef_wi = -im;
}

/* The one pivoted solver of lib/ (internal.h): the 4x4 of the paper's programme and the 5x5 of the
 * smooth one. */
crane_status_t crane_solve_pivoted(int32_t n, crane_real_t a[CRANE_SOLVE_MAX][CRANE_SOLVE_MAX],
                                   crane_real_t b[CRANE_SOLVE_MAX], crane_real_t x[CRANE_SOLVE_MAX])
{
    crane_real_t scale[CRANE_SOLVE_MAX];
    int32_t perm[CRANE_SOLVE_MAX];
    crane_status_t status = CRANE_OK;
    for (int32_t i = 0; i < n; i++) {
        crane_real_t m = CRANE_R(0.0);
        for (int32_t j = 0; j < n; j++) {
            /* fmax without the libm call (a fifth of the solve's instructions): the same value for
             * every input, NaN included (a NaN entry leaves m as fmax does) */
            const crane_real_t v = CRANE_FABS(a[i][j]);
            m = (v > m) ? v : m;
        }
        scale[i] = m;
        perm[i] = i;
        if (m <= CRANE_R(0.0)) {
            status = CRANE_E_SINGULAR_SYSTEM;
        }
    }
    for (int32_t col = 0; (col < n) && (status == CRANE_OK); col++) {
        int32_t best = col;
        crane_real_t best_ratio = -CRANE_R(1.0);
        for (int32_t i = col; i < n; i++) {
            const crane_real_t ratio = CRANE_FABS(a[perm[i]][col]) / scale[perm[i]];
            if (ratio > best_ratio) {
                best_ratio = ratio;
                best = i;
            }
        }
        if (best_ratio < CRANE_REAL_PIVOT_MIN) {
            status = CRANE_E_SINGULAR_SYSTEM;
        } else {
            const int32_t tmp = perm[col];
            perm[col] = perm[best];
            perm[best] = tmp;
            const int32_t p = perm[col];
            for (int32_t i = col + 1; i < n; i++) {
                const int32_t r = perm[i];
                const crane_real_t f = a[r][col] / a[p][col];
                /* column col of the eliminated rows is never read again (pivot search and back
                 * substitution look right of it), so it is not written */
                for (int32_t j = col + 1; j < n; j++) {
                    a[r][j] -= f * a[p][j];
                }
                b[r] -= f * b[p];
            }
        }
    }
    for (int32_t col = n - 1; (col >= 0) && (status == CRANE_OK); col--) {
        const int32_t p = perm[col];
        crane_real_t acc = b[p];
        for (int32_t j = col + 1; j < n; j++) {
            acc -= a[p][j] * x[j];
        }
        x[col] = acc / a[p][col];
    }
    return status;
}

static crane_status_t validate_request(const crane_trajectory_request_t *rq, crane_real_t tc_min,
                                       crane_real_t lift_peak_accel, crane_real_t lift_fraction, crane_diag_t *diag)
{
    crane_status_t st = crane_check_range("tc", rq->tc, tc_min, CRANE_TC_MAX, diag);
    if (st == CRANE_OK) {
        st = crane_check_range("xk", rq->xk, -CRANE_XK_MAX, CRANE_XK_MAX, diag);
    }
    if (st == CRANE_OK) {
        st = crane_check_range("zk", rq->zk, -CRANE_ZK_MAX, CRANE_ZK_MAX, diag);
    }
    if (st == CRANE_OK) {
        st = crane_check_range("x0", rq->x0, -CRANE_START_MAX, CRANE_START_MAX, diag);
    }
    if (st == CRANE_OK) {
        st = crane_check_range("z0", rq->z0, -CRANE_START_MAX, CRANE_START_MAX, diag);
    }
    if (st == CRANE_OK) {
        st = crane_check_range("g", rq->g, CRANE_G_MIN, CRANE_G_MAX, diag);
    }
    if ((st == CRANE_OK) && (rq->direction != CRANE_DIRECTION_TO_HOPPER) &&
        (rq->direction != CRANE_DIRECTION_TO_VESSEL)) {
        st = crane_fail(CRANE_E_RANGE, diag, "direction", (crane_real_t)rq->direction, CRANE_R(0.0), CRANE_R(1.0));
    }
    if (st == CRANE_OK) {
        /* The lift must never accelerate the payload downwards faster than g: the rope would go
         * slack. The quintic's peak |z''| is known in closed form, so this is exact. */
        const crane_real_t tau = lift_fraction * rq->tc;
        const crane_real_t zk_max = rq->g * tau * tau / lift_peak_accel;
        if (CRANE_FABS(rq->zk) >= zk_max) {
            st = crane_fail(CRANE_E_DOMAIN, diag, "zk", rq->zk, -zk_max, zk_max);
        }
    }
    return st;
}

/* The paper programme's coefficients for a validated request; the lift is the paper's. */
static crane_status_t paper_solve(const crane_trajectory_request_t *request, crane_trajectory_t *trajectory,
                                  crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    {
        const crane_real_t half = CRANE_R(0.5) * request->tc;
        const crane_real_t e2aT = CRANE_EXP(-CRANE_R(2.0) * HALF_SQRT3 * half);
        const hyper_t h = hyper_eval(half, half, e2aT);
        /* Rows: T^k d^k/ds^k of the normalised odd part at s = T, k = 0..3 (derivatives in sigma). */
        crane_real_t a[CRANE_SOLVE_MAX][CRANE_SOLVE_MAX];
        crane_real_t b[CRANE_SOLVE_MAX] = {CRANE_R(0.5), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)};
        crane_real_t c[CRANE_SOLVE_MAX] = {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)};
        crane_real_t tk = CRANE_R(1.0);
        for (int32_t k = 0; k < DIM; k++) {
            const bool even = ((k % 2) == 0);
            crane_real_t cw_r = CRANE_R(0.0);
            crane_real_t cw_i = CRANE_R(0.0);
            rotated(k, even ? h.sh_re : h.ch_re, even ? h.sh_im : h.ch_im, &cw_r, &cw_i);
            static const crane_real_t POLY1[DIM] = {CRANE_R(1.0), CRANE_R(1.0), CRANE_R(0.0), CRANE_R(0.0)}; /* d^k sigma / d sigma^k at 1 */
            static const crane_real_t POLY3[DIM] = {CRANE_R(1.0), CRANE_R(3.0), CRANE_R(6.0), CRANE_R(6.0)}; /* d^k sigma^3 at 1 */
            a[k][0] = POLY1[k];
            a[k][1] = POLY3[k];
            a[k][2] = tk * cw_r;
            a[k][3] = tk * cw_i;
            tk *= half;
        }
        st = crane_solve_pivoted(DIM, a, b, c);
        if (st == CRANE_OK) {
            trajectory->request = *request;
            trajectory->half = half;
            trajectory->c1 = c[0];
            trajectory->c3 = c[1];
            trajectory->wr = c[2];
            trajectory->wi = c[3];
            trajectory->e2aT = e2aT;
            trajectory->programme = CRANE_PROGRAMME_PAPER;
            trajectory->d = CRANE_R(0.0);
            trajectory->e2T = CRANE_R(0.0);
            trajectory->lift = CRANE_LIFT_PAPER;
            trajectory->lift_end = half;
            trajectory->unit_inv = CRANE_R(1.0);
            trajectory->half_unit = half;
            trajectory->blend = CRANE_R(0.0);
            trajectory->cruise_speed = CRANE_R(0.0);
        } else {
            st = crane_fail(st, diag, "tc", request->tc, CRANE_TC_MIN, CRANE_TC_MAX);
        }
    }
    return st;
}

crane_status_t crane_trajectory_solve(const crane_trajectory_request_t *request,
                                      crane_trajectory_t *trajectory, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((request == NULL) || (trajectory == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        st = validate_request(request, CRANE_TC_MIN, QUINTIC_PEAK_ACCEL, CRANE_R(0.5), diag);
    }
    if (st == CRANE_OK) {
        st = paper_solve(request, trajectory, diag);
    }
    return st;
}

crane_status_t crane_trajectory_solve_programme(const crane_trajectory_request_t *request,
                                                crane_programme_t programme, crane_trajectory_t *trajectory,
                                                crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if (programme == CRANE_PROGRAMME_PAPER) {
        st = crane_trajectory_solve(request, trajectory, diag);
    } else if (programme != CRANE_PROGRAMME_SMOOTH) {
        st = crane_fail(CRANE_E_RANGE, diag, "programme", (crane_real_t)programme, CRANE_R(0.0), CRANE_R(1.0));
    } else if ((request == NULL) || (trajectory == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        st = validate_request(request, CRANE_SMOOTH_TC_MIN, SEPTIC_PEAK_ACCEL, CRANE_R(0.5), diag);
        if (st == CRANE_OK) {
            st = crane_smooth_solve(request, trajectory);
            if (st != CRANE_OK) {
                st = crane_fail(st, diag, "tc", request->tc, CRANE_TC_MIN, CRANE_TC_MAX);
            }
        }
    }
    return st;
}

crane_status_t crane_trajectory_solve_lift(const crane_trajectory_request_t *request, crane_programme_t programme,
                                           crane_lift_t lift, crane_real_t lift_fraction,
                                           crane_trajectory_t *trajectory, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if (lift == CRANE_LIFT_PAPER) {
        st = crane_trajectory_solve_programme(request, programme, trajectory, diag);
    } else if (lift != CRANE_LIFT_OVERLAP) {
        st = crane_fail(CRANE_E_RANGE, diag, "lift", (crane_real_t)lift, CRANE_R(0.0), CRANE_R(1.0));
    } else if ((programme != CRANE_PROGRAMME_PAPER) && (programme != CRANE_PROGRAMME_SMOOTH)) {
        st = crane_fail(CRANE_E_RANGE, diag, "programme", (crane_real_t)programme, CRANE_R(0.0), CRANE_R(1.0));
    } else if ((request == NULL) || (trajectory == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        const bool smooth = (programme == CRANE_PROGRAMME_SMOOTH);
        st = crane_check_range("lift_fraction", lift_fraction, CRANE_LIFT_FRACTION_MIN, CRANE_LIFT_FRACTION_MAX, diag);
        if (st == CRANE_OK) {
            /* the overlap's lift ends with one more zero derivative than the programme's own (docs/MATH.md):
             * septic for the paper programme, nonic for the smooth one */
            st = validate_request(request, smooth ? CRANE_SMOOTH_TC_MIN : CRANE_TC_MIN,
                                  smooth ? NONIC_PEAK_ACCEL : SEPTIC_PEAK_ACCEL, lift_fraction, diag);
        }
        if (st == CRANE_OK) {
            /* the horizontal coefficients do not depend on the lift: the cost separates */
            if (smooth) {
                st = crane_smooth_solve(request, trajectory);
                if (st != CRANE_OK) {
                    st = crane_fail(st, diag, "tc", request->tc, CRANE_TC_MIN, CRANE_TC_MAX);
                }
            } else {
                st = paper_solve(request, trajectory, diag);
            }
        }
        if (st == CRANE_OK) {
            trajectory->lift = CRANE_LIFT_OVERLAP;
            trajectory->lift_end = lift_fraction * request->tc;
        }
    }
    return st;
}

crane_status_t crane_trajectory_solve_shape(const crane_trajectory_request_t *request, crane_programme_t programme,
                                            crane_lift_t lift, crane_real_t lift_fraction, const crane_shape_t *shape,
                                            crane_trajectory_t *trajectory, crane_diag_t *diag)
{
    const crane_real_t theta = (shape != NULL) ? shape->time_unit : CRANE_R(0.0);
    const crane_real_t beta = (shape != NULL) ? shape->cruise_blend : CRANE_R(0.0);
    crane_status_t st = CRANE_OK;
    if ((lift != CRANE_LIFT_PAPER) && (lift != CRANE_LIFT_OVERLAP) && (lift != CRANE_LIFT_CRUISE)) {
        st = crane_fail(CRANE_E_RANGE, diag, "lift", (crane_real_t)lift, CRANE_R(0.0), CRANE_R(2.0));
    } else if ((theta == CRANE_R(0.0)) && (lift != CRANE_LIFT_CRUISE)) {
        /* no shape option: today's path */
        st = crane_trajectory_solve_lift(request, programme, lift, lift_fraction, trajectory, diag);
    } else if ((programme != CRANE_PROGRAMME_PAPER) && (programme != CRANE_PROGRAMME_SMOOTH)) {
        st = crane_fail(CRANE_E_RANGE, diag, "programme", (crane_real_t)programme, CRANE_R(0.0), CRANE_R(1.0));
    } else if ((request == NULL) || (trajectory == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        const bool smooth = (programme == CRANE_PROGRAMME_SMOOTH);
        const crane_real_t unit = (theta == CRANE_R(0.0)) ? CRANE_R(1.0) : theta;
        if (theta != CRANE_R(0.0)) {
            /* the unit-weight solve at tc / theta: its conditioning range applies to tc / theta */
            const crane_real_t lo = smooth ? CRANE_TIME_UNIT_MIN : CRANE_R(0.0);
            const crane_real_t hi = smooth ? CRANE_FMIN(CRANE_TIME_UNIT_MAX, request->tc / CRANE_SMOOTH_TC_MIN) : CRANE_R(0.0);
            st = crane_check_range("time_unit", theta, lo, hi, diag);
        }
        if ((st == CRANE_OK) && (lift == CRANE_LIFT_CRUISE)) {
            st = crane_check_range("cruise_blend", beta, CRANE_CRUISE_BLEND_MIN, CRANE_CRUISE_BLEND_MAX, diag);
        }
        if ((st == CRANE_OK) && (lift != CRANE_LIFT_PAPER)) {
            st = crane_check_range("lift_fraction", lift_fraction, CRANE_LIFT_FRACTION_MIN, CRANE_LIFT_FRACTION_MAX, diag);
        }
        crane_real_t window = CRANE_R(0.5);
        crane_real_t peak = smooth ? SEPTIC_PEAK_ACCEL : QUINTIC_PEAK_ACCEL;
        if (lift == CRANE_LIFT_OVERLAP) {
            window = lift_fraction;
            peak = smooth ? NONIC_PEAK_ACCEL : SEPTIC_PEAK_ACCEL;
        } else if (lift == CRANE_LIFT_CRUISE) {
            /* peak |z''| = k |v_c| / t_a = k |zk| / (beta (1 - beta) t_b^2): the blends' speed smoothsteps
             * peak at 15/8 (quintic) and 35/16 (septic) */
            window = lift_fraction;
            peak = (smooth ? CRANE_R(2.1875) : CRANE_R(1.875)) / (beta * (CRANE_R(1.0) - beta));
        } else {
            /* the programme's own lift */
        }
        if (st == CRANE_OK) {
            st = validate_request(request, smooth ? CRANE_SMOOTH_TC_MIN : CRANE_TC_MIN, peak, window, diag);
        }
        if (st == CRANE_OK) {
            if (smooth) {
                st = crane_smooth_solve_unit(request, unit, trajectory);
                if (st != CRANE_OK) {
                    st = crane_fail(st, diag, "tc", request->tc, CRANE_TC_MIN, CRANE_TC_MAX);
                }
            } else {
                st = paper_solve(request, trajectory, diag);
            }
        }
        if ((st == CRANE_OK) && (lift != CRANE_LIFT_PAPER)) {
            const crane_real_t tb = lift_fraction * request->tc;
            trajectory->lift = lift;
            trajectory->lift_end = tb;
            if (lift == CRANE_LIFT_CRUISE) {
                trajectory->blend = beta * tb;
                trajectory->cruise_speed = request->zk / (tb - trajectory->blend);
            }
        }
    }
    return st;
}

/* Forward (TO_HOPPER) paper solution for displacement (dx, dz) from the origin, derivatives 0..4. */
static void paper_forward(const crane_trajectory_t *tr, crane_real_t dx, crane_real_t dz, crane_real_t t,
                          crane_side_t side, crane_real_t x[5], crane_real_t z[5])
{
    const crane_real_t tc = tr->request.tc;
    const crane_real_t half = tr->half;
    const bool before = (t < CRANE_R(0.0)) || ((t <= CRANE_R(0.0)) && (side == CRANE_SIDE_LEFT));
    for (int32_t k = 0; k < 5; k++) {
        x[k] = CRANE_R(0.0);
        z[k] = CRANE_R(0.0);
    }
    /* Horizontal: analytic on (0, tc), rest outside. */
    if (before) {
        /* at rest at the start */
    } else if ((t > tc) || ((t >= tc) && (side == CRANE_SIDE_RIGHT))) {
        x[0] = dx;
    } else {
        const crane_real_t s = t - half;
        const crane_real_t sig = s / half;
        const crane_real_t ih = CRANE_R(1.0) / half;
        const hyper_t h = hyper_eval(s, half, tr->e2aT);
        crane_real_t poly[5];
        poly[0] = CRANE_R(0.5) + (tr->c1 * sig) + (tr->c3 * sig * sig * sig);
        poly[1] = (tr->c1 + (CRANE_R(3.0) * tr->c3 * sig * sig)) * ih;
        poly[2] = CRANE_R(6.0) * tr->c3 * sig * ih * ih;
        poly[3] = CRANE_R(6.0) * tr->c3 * ih * ih * ih;
        poly[4] = CRANE_R(0.0);
        for (int32_t k = 0; k < 5; k++) {
            const bool even = ((k % 2) == 0);
            crane_real_t cw_r = CRANE_R(0.0);
            crane_real_t cw_i = CRANE_R(0.0);
            rotated(k, even ? h.sh_re : h.ch_re, even ? h.sh_im : h.ch_im, &cw_r, &cw_i);
            x[k] = dx * (poly[k] + (tr->wr * cw_r) + (tr->wi * cw_i));
        }
    }
    /* Vertical: quintic on [0, tau], tau = T (the paper's lift), then flat; the overlap's own lift. */
    const crane_real_t tau = tr->lift_end;
    if (tr->lift != CRANE_LIFT_PAPER) {
        crane_overlap_lift(tr, dz, t, side, z, NULL);
    } else if (before) {
        /* at rest at the start */
    } else if ((t > tau) || ((t >= tau) && (side == CRANE_SIDE_RIGHT))) {
        z[0] = dz;
    } else {
        const crane_real_t sg = t / tau;
        const crane_real_t it = CRANE_R(1.0) / tau;
        z[0] = dz * sg * sg * sg * (CRANE_R(10.0) + (sg * (-CRANE_R(15.0) + (CRANE_R(6.0) * sg))));
        z[1] = dz * sg * sg * (CRANE_R(30.0) + (sg * (-CRANE_R(60.0) + (CRANE_R(30.0) * sg)))) * it;
        z[2] = dz * sg * (CRANE_R(60.0) + (sg * (-CRANE_R(180.0) + (CRANE_R(120.0) * sg)))) * it * it;
        z[3] = dz * (CRANE_R(60.0) + (sg * (-CRANE_R(360.0) + (CRANE_R(360.0) * sg)))) * it * it * it;
        z[4] = dz * (-CRANE_R(360.0) + (CRANE_R(720.0) * sg)) * it * it * it * it;
    }
}

/* The cruise lift (docs/MATH.md): z' = v_c P(t / t_a) on [0, t_a], v_c on the cruise arc, v_c P((t_b - t) / t_a)
 * on [t_b - t_a, t_b], P the speed smoothstep of the programme's order (quintic 10u^3 - 15u^4 + 6u^5 for the
 * paper programme, septic 35u^4 - 84u^5 + 70u^6 - 20u^7 for the smooth one). Row k of a table: the
 * coefficients of I^(k), I(u) = int_0^u P, so z^(k) = v_c t_a^(1-k) I^(k)(u) on the first blend. */
static void cruise_lift(const crane_trajectory_t *tr, crane_real_t dz, crane_real_t t, crane_side_t side,
                        crane_real_t z[5], crane_real_t *z5)
{
    static const crane_real_t SEXTIC[6][9] = {
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(2.5), -CRANE_R(3.0), CRANE_R(1.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(10.0), -CRANE_R(15.0), CRANE_R(6.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(30.0), -CRANE_R(60.0), CRANE_R(30.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(0.0), CRANE_R(60.0), -CRANE_R(180.0), CRANE_R(120.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(60.0), -CRANE_R(360.0), CRANE_R(360.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)},
        {-CRANE_R(360.0), CRANE_R(720.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)},
    };
    static const crane_real_t OCTIC[6][9] = {
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(7.0), -CRANE_R(14.0), CRANE_R(10.0), -CRANE_R(2.5)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(35.0), -CRANE_R(84.0), CRANE_R(70.0), -CRANE_R(20.0), CRANE_R(0.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(140.0), -CRANE_R(420.0), CRANE_R(420.0), -CRANE_R(140.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(420.0), -CRANE_R(1680.0), CRANE_R(2100.0), -CRANE_R(840.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(0.0), CRANE_R(840.0), -CRANE_R(5040.0), CRANE_R(8400.0), -CRANE_R(4200.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(840.0), -CRANE_R(10080.0), CRANE_R(25200.0), -CRANE_R(16800.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)},
    };
    const bool smooth = (tr->programme == CRANE_PROGRAMME_SMOOTH);
    const crane_real_t(*c)[9] = smooth ? OCTIC : SEXTIC;
    int32_t top = 6; /* the degree */
    if (smooth) {
        top = 8;
    }
    const crane_real_t tb = tr->lift_end;
    const crane_real_t ta = tr->blend;
    /* the forward lift of dz (the time reversal passes -zk): v_c scales with it */
    const crane_real_t vc = dz / (tb - ta);
    const bool before = (t < CRANE_R(0.0)) || ((t <= CRANE_R(0.0)) && (side == CRANE_SIDE_LEFT));
    const bool after = (t > tb) || ((t >= tb) && (side == CRANE_SIDE_RIGHT));
    const bool first = (t < ta) || ((t <= ta) && (side == CRANE_SIDE_LEFT));
    const bool last = (t > (tb - ta)) || ((t >= (tb - ta)) && (side == CRANE_SIDE_RIGHT));
    crane_real_t d[6] = {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)};
    if (after) {
        d[0] = dz;
    } else if (before) {
        /* at rest at the start */
    } else if (first || last) {
        /* the deceleration is the acceleration mirrored: z(t) = dz - v_c t_a I(w), w = (t_b - t) / t_a,
         * z^(k)(t) = (-1)^(k+1) v_c t_a^(1-k) I^(k)(w) */
        const crane_real_t from = first ? t : (tb - t);
        const crane_real_t u = from / ta;
        /* P(1 - v) = 1 - P(v): evaluated at v = min(u, 1 - u) <= 1/2, as the window lift is, so that
         * the monomials (their coefficients sum to ~1.8e4 times the value at u = 1) do not cancel;
         * then I(u) = I(v) + 1/2 - v, I'(u) = 1 - I'(v), I^(k)(u) = (-1)^k I^(k)(v) for k >= 2 */
        const bool mirrored = (u > CRANE_R(0.5));
        const crane_real_t v = mirrored ? (CRANE_R(1.0) - u) : u;
        const crane_real_t it = CRANE_R(1.0) / ta;
        crane_real_t scale = vc * ta;
        for (int32_t k = 0; k < 6; k++) {
            crane_real_t acc = CRANE_R(0.0);
            for (int32_t p = top; p >= 0; p--) {
                acc = (acc * v) + c[k][p];
            }
            if (mirrored) {
                if (k == 0) {
                    acc = acc + (CRANE_R(0.5) - v);
                } else if (k == 1) {
                    acc = CRANE_R(1.0) - acc;
                } else if ((k % 2) == 1) {
                    acc = -acc;
                } else {
                    /* even k >= 2: unchanged */
                }
            }
            d[k] = scale * acc;
            if (!first) {
                d[k] = (k == 0) ? (dz - d[k]) : (((k % 2) == 0) ? -d[k] : d[k]);
            }
            scale *= it;
        }
    } else {
        d[0] = vc * ((CRANE_R(0.5) * ta) + (t - ta));
        d[1] = vc;
    }
    for (int32_t k = 0; k < 5; k++) {
        z[k] = d[k];
    }
    if (z5 != NULL) {
        *z5 = d[5];
    }
}

/* The window lift: the polynomial of the programme's order over [0, t_b]. */
static void window_lift(const crane_trajectory_t *tr, crane_real_t dz, crane_real_t t, crane_side_t side,
                        crane_real_t z[5], crane_real_t *z5)
{
    /* P(u) with P(0) = 0, P(1) = 1 and P' .. P^(m-1) = 0 at both ends: the minimiser of
     * int (P^(m))^2 du, m = 4 (septic) or 5 (nonic). Row k: the coefficients of P^(k), p!/(p-k)! c_p. */
    static const crane_real_t SEPTIC[6][LIFT_TERMS] = {
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(35.0), -CRANE_R(84.0), CRANE_R(70.0), -CRANE_R(20.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(140.0), -CRANE_R(420.0), CRANE_R(420.0), -CRANE_R(140.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(420.0), -CRANE_R(1680.0), CRANE_R(2100.0), -CRANE_R(840.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(840.0), -CRANE_R(5040.0), CRANE_R(8400.0), -CRANE_R(4200.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(840.0), -CRANE_R(10080.0), CRANE_R(25200.0), -CRANE_R(16800.0), CRANE_R(0.0), CRANE_R(0.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), -CRANE_R(10080.0), CRANE_R(50400.0), -CRANE_R(50400.0), CRANE_R(0.0), CRANE_R(0.0)},
    };
    static const crane_real_t NONIC[6][LIFT_TERMS] = {
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(126.0), -CRANE_R(420.0), CRANE_R(540.0), -CRANE_R(315.0), CRANE_R(70.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(630.0), -CRANE_R(2520.0), CRANE_R(3780.0), -CRANE_R(2520.0), CRANE_R(630.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(2520.0), -CRANE_R(12600.0), CRANE_R(22680.0), -CRANE_R(17640.0), CRANE_R(5040.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(7560.0), -CRANE_R(50400.0), CRANE_R(113400.0), -CRANE_R(105840.0), CRANE_R(35280.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(15120.0), -CRANE_R(151200.0), CRANE_R(453600.0), -CRANE_R(529200.0), CRANE_R(211680.0)},
        {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(15120.0), -CRANE_R(302400.0), CRANE_R(1360800.0), -CRANE_R(2116800.0), CRANE_R(1058400.0)},
    };
    const crane_real_t(*c)[LIFT_TERMS] = (tr->programme == CRANE_PROGRAMME_SMOOTH) ? NONIC : SEPTIC;
    int32_t top = 7; /* the degree */
    if (tr->programme == CRANE_PROGRAMME_SMOOTH) {
        top = 9;
    }
    const crane_real_t tau = tr->lift_end;
    const bool before = (t < CRANE_R(0.0)) || ((t <= CRANE_R(0.0)) && (side == CRANE_SIDE_LEFT));
    const bool after = (t > tau) || ((t >= tau) && (side == CRANE_SIDE_RIGHT));
    crane_real_t d[6] = {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)};
    if (after) {
        d[0] = dz;
    } else if (!before) {
        /* P(1 - u) = 1 - P(u): evaluating at v = min(u, 1 - u) <= 1/2 keeps the monomials' cancellation
         * to ~5 bits (at u = 1 the septic's coefficients sum to 209 times the value, the nonic's to
         * 1471); P^(k)(u) = (-1)^(k+1) P^(k)(1 - u) for k >= 1. 1 - u is exact for u >= 1/2. */
        const crane_real_t u = t / tau;
        const bool mirrored = (u > CRANE_R(0.5));
        const crane_real_t v = mirrored ? (CRANE_R(1.0) - u) : u;
        const crane_real_t it = CRANE_R(1.0) / tau;
        crane_real_t scale = dz;
        for (int32_t k = 0; k < 6; k++) {
            crane_real_t acc = CRANE_R(0.0);
            for (int32_t p = top; p >= k; p--) {
                acc = (acc * v) + c[k][p];
            }
            d[k] = scale * acc;
            if (mirrored && ((k % 2) == 0)) {
                d[k] = (k == 0) ? (dz - d[k]) : -d[k];
            }
            scale *= it;
        }
    } else {
        /* at rest at the start */
    }
    for (int32_t k = 0; k < 5; k++) {
        z[k] = d[k];
    }
    if (z5 != NULL) {
        *z5 = d[5];
    }
}

void crane_overlap_lift(const crane_trajectory_t *tr, crane_real_t dz, crane_real_t t, crane_side_t side,
                        crane_real_t z[5], crane_real_t *z5)
{
    if (tr->lift == CRANE_LIFT_CRUISE) {
        cruise_lift(tr, dz, t, side, z, z5);
    } else {
        window_lift(tr, dz, t, side, z, z5);
    }
}

/* The forward path of the trajectory's programme. */
static void forward_eval(const crane_trajectory_t *tr, crane_real_t dx, crane_real_t dz, crane_real_t t,
                         crane_side_t side, crane_real_t x[5], crane_real_t z[5])
{
    if (tr->programme == CRANE_PROGRAMME_SMOOTH) {
        crane_real_t x6[CRANE_SMOOTH_DERIVS];
        crane_smooth_forward(tr, dx, dz, t, side, x6, z);
        for (int32_t k = 0; k < 5; k++) {
            x[k] = x6[k];
        }
    } else {
        paper_forward(tr, dx, dz, t, side, x, z);
    }
}

crane_status_t crane_trajectory_eval(const crane_trajectory_t *trajectory, crane_real_t t,
                                     crane_side_t side, crane_payload_state_t *state,
                                     crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((trajectory == NULL) || (state == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else if (!crane_is_finite(t)) {
        st = crane_fail(CRANE_E_NOT_FINITE, diag, "t", t, -INFINITY, INFINITY);
    } else if ((side != CRANE_SIDE_RIGHT) && (side != CRANE_SIDE_LEFT)) {
        st = crane_fail(CRANE_E_RANGE, diag, "side", (crane_real_t)side, CRANE_R(0.0), CRANE_R(1.0));
    } else {
        const crane_trajectory_request_t *rq = &trajectory->request;
        crane_real_t x[5];
        crane_real_t z[5];
        if (rq->direction == CRANE_DIRECTION_TO_HOPPER) {
            forward_eval(trajectory, rq->xk, rq->zk, t, side, x, z);
        } else {
            /* Time reversal: r(t) = end + f(tc - t), f the forward path of the mirrored
             * displacement; d^k r/dt^k = (-1)^k f^(k)(tc - t), and the sides swap. */
            const crane_side_t mirrored = (side == CRANE_SIDE_RIGHT) ? CRANE_SIDE_LEFT : CRANE_SIDE_RIGHT;
            forward_eval(trajectory, -rq->xk, -rq->zk, rq->tc - t, mirrored, x, z);
            x[0] += rq->xk;
            z[0] += rq->zk;
            for (int32_t k = 1; k < 5; k += 2) {
                x[k] = -x[k];
                z[k] = -z[k];
            }
        }
        /* Rope angle and force from the payload's acceleration (eq. 2). */
        const crane_real_t X = x[2];
        const crane_real_t Z = z[2] + rq->g;
        const crane_real_t dX = x[3];
        const crane_real_t dZ = z[3];
        const crane_real_t s2 = (X * X) + (Z * Z);
        const crane_real_t num = (dX * Z) - (X * dZ);
        const crane_real_t dnum = (x[4] * Z) - (X * z[4]);
        const crane_real_t dots = (X * dX) + (Z * dZ);
        for (int32_t k = 0; k < 5; k++) {
            state->x[k] = x[k];
            state->z[k] = z[k];
        }
        state->x[0] += rq->x0;
        state->z[0] += rq->z0;
        state->psi[0] = CRANE_ATAN2(X, Z);
        state->psi[1] = num / s2;
        state->psi[2] = (dnum / s2) - ((CRANE_R(2.0) * num * dots) / (s2 * s2));
        state->S[0] = CRANE_SQRT(s2);
        state->S[1] = dots / state->S[0];
        state->g = rq->g;
    }
    return st;
}

crane_status_t crane_trajectory_tau(const crane_trajectory_t *trajectory, crane_real_t *tau)
{
    crane_status_t st = CRANE_OK;
    if ((trajectory == NULL) || (tau == NULL)) {
        st = CRANE_E_NULL;
    } else {
        /* the end of the forward lift, or the start of the reversed lowering (tc/2 for the paper's
         * lift either way: tc - tc/2 is exact) */
        *tau = (trajectory->request.direction == CRANE_DIRECTION_TO_HOPPER)
                   ? trajectory->lift_end
                   : (trajectory->request.tc - trajectory->lift_end);
    }
    return st;
}

crane_status_t crane_trajectory_cost(const crane_trajectory_t *trajectory, crane_real_t *cost)
{
    /* Gauss-Legendre, 8 points on [-1, 1]: nodes and weights (symmetric halves). */
    static const crane_real_t GL_NODE[4] = {CRANE_R(0.18343464249564980), CRANE_R(0.52553240991632899), CRANE_R(0.79666647741362674),
                                      CRANE_R(0.96028985649753623)};
    static const crane_real_t GL_WEIGHT[4] = {CRANE_R(0.36268378337836198), CRANE_R(0.31370664587788729),
                                        CRANE_R(0.22238103445337447), CRANE_R(0.10122853629037626)};
    crane_status_t st = CRANE_OK;
    if ((trajectory == NULL) || (cost == NULL)) {
        st = CRANE_E_NULL;
    } else if ((trajectory->lift != CRANE_LIFT_PAPER) || (trajectory->unit_inv != CRANE_R(1.0))) {
        /* The x and z terms separately, each on panels whose ends are its own joints (x: 0, tc; z: 0,
         * t_b), so that no panel straddles a jump; sums of squares are invariant under reversal. The
         * cost's time unit theta weighs x''' by theta^2, x'''' by theta^4, x''''' by theta^6 (all 1 by
         * default, exact) and shrinks the panels with the modes' scale. The cruise lift's z term is
         * closed-form: its blends are polynomials, its cruise arc costs nothing. */
        const bool smooth = (trajectory->programme == CRANE_PROGRAMME_SMOOTH);
        const crane_real_t th2 = CRANE_R(1.0) / (trajectory->unit_inv * trajectory->unit_inv);
        const crane_real_t w3 = th2;
        const crane_real_t w4 = th2 * th2;
        const crane_real_t w5 = th2 * th2 * th2;
        crane_real_t sum = CRANE_R(0.0);
        int32_t parts = 2;
        if (trajectory->lift == CRANE_LIFT_CRUISE) {
            parts = 1;
            /* 2 x 1/2 int_0^ta (v_c t_a^-m I^(m+1)(t / t_a))^2 dt, int_0^1 (I^(m+1))^2 = 720 (m = 3), 100800 (m = 4) */
            const crane_real_t vc = trajectory->cruise_speed;
            const crane_real_t ta = trajectory->blend;
            const crane_real_t ta2 = ta * ta;
            sum = smooth ? (CRANE_R(100800.0) * vc * vc / (ta2 * ta2 * ta2 * ta))
                         : (CRANE_R(720.0) * vc * vc / (ta2 * ta2 * ta));
        }
        for (int32_t part = 0; part < parts; part++) {
            const crane_real_t span = (part == 0) ? trajectory->request.tc : trajectory->lift_end;
            const int32_t panels = 2 * (int32_t)CRANE_CEIL(span * ((part == 0) ? trajectory->unit_inv : CRANE_R(1.0)));
            const crane_real_t width = span / (crane_real_t)panels;
            for (int32_t p = 0; p < panels; p++) {
                const crane_real_t mid = ((crane_real_t)p + CRANE_R(0.5)) * width;
                for (int32_t n = 0; n < 8; n++) {
                    const crane_real_t node = (n < 4) ? -GL_NODE[n] : GL_NODE[n - 4];
                    const crane_real_t weight = GL_WEIGHT[(n < 4) ? n : (n - 4)];
                    const crane_real_t tn = mid + (CRANE_R(0.5) * width * node);
                    crane_real_t x[CRANE_SMOOTH_DERIVS] = {CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)};
                    crane_real_t z[5];
                    if (smooth) {
                        crane_smooth_forward(trajectory, trajectory->request.xk, trajectory->request.zk, tn,
                                             CRANE_SIDE_RIGHT, x, z);
                    } else {
                        paper_forward(trajectory, trajectory->request.xk, trajectory->request.zk, tn,
                                      CRANE_SIDE_RIGHT, x, z);
                    }
                    crane_real_t f = CRANE_R(0.0);
                    if (part == 0) {
                        f = (x[2] * x[2]) + (w3 * (x[3] * x[3])) + (w4 * (x[4] * x[4])) +
                            (smooth ? (w5 * (x[5] * x[5])) : CRANE_R(0.0));
                    } else if (trajectory->lift == CRANE_LIFT_PAPER) {
                        /* a time unit with the smooth programme's own septic: z''''^2 */
                        f = z[4] * z[4];
                    } else {
                        /* the overlap's lift minimises z''''^2 (septic) or z'''''^2 (nonic) */
                        crane_real_t z5 = CRANE_R(0.0);
                        crane_overlap_lift(trajectory, trajectory->request.zk, tn, CRANE_SIDE_RIGHT, z, &z5);
                        if (smooth) {
                            f = z5 * z5;
                        } else {
                            f = z[4] * z[4];
                        }
                    }
                    sum += CRANE_R(0.5) * f * weight * CRANE_R(0.5) * width;
                }
            }
        }
        *cost = sum;
    } else {
        /* Panels of at most 0.5 s resolve the e^{+-a t} cos(t/2) modes; an even count puts tau on
         * a panel boundary, where z''' jumps. */
        const crane_real_t tc = trajectory->request.tc;
        const int32_t panels = 2 * (int32_t)CRANE_CEIL(tc);
        const crane_real_t width = tc / (crane_real_t)panels;
        crane_real_t sum = CRANE_R(0.0);
        for (int32_t p = 0; (p < panels) && (st == CRANE_OK); p++) {
            const crane_real_t mid = ((crane_real_t)p + CRANE_R(0.5)) * width;
            for (int32_t n = 0; (n < 8) && (st == CRANE_OK); n++) {
                const crane_real_t node = (n < 4) ? -GL_NODE[n] : GL_NODE[n - 4];
                const crane_real_t weight = GL_WEIGHT[(n < 4) ? n : (n - 4)];
                const crane_real_t tn = mid + (CRANE_R(0.5) * width * node);
                crane_real_t f = CRANE_R(0.0);
                if (trajectory->programme == CRANE_PROGRAMME_SMOOTH) {
                    /* sums of squares: the forward path costs what its time reversal costs */
                    crane_real_t x[CRANE_SMOOTH_DERIVS];
                    crane_real_t z[5];
                    crane_smooth_forward(trajectory, trajectory->request.xk, trajectory->request.zk, tn,
                                         CRANE_SIDE_RIGHT, x, z);
                    f = (x[2] * x[2]) + (x[3] * x[3]) + (x[4] * x[4]) + (x[5] * x[5]) + (z[4] * z[4]);
                } else {
                    crane_payload_state_t s;
                    st = crane_trajectory_eval(trajectory, tn, CRANE_SIDE_RIGHT, &s, NULL);
                    f = (s.x[2] * s.x[2]) + (s.x[3] * s.x[3]) + (s.x[4] * s.x[4]) + (s.z[3] * s.z[3]);
                }
                sum += CRANE_R(0.5) * f * weight * CRANE_R(0.5) * width;
            }
        }
        *cost = sum;
    }
    return st;
}
