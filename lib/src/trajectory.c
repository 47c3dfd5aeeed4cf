/*
 * Phase I: the optimal payload path (see craneopt/trajectory.h and docs/MATH.md).
 */
#include <math.h>
#include <stddef.h>

#include "craneopt/trajectory.h"
#include "internal.h"

#define HALF_SQRT3 0.86602540378443864676 /* a = sqrt(3)/2, the decay rate of the roots */
/* Largest |z''| of the quintic min-jerk lift is (10/sqrt(3)) |zk| / tau^2 (at sigma = 1/2 +- sqrt(3)/6). */
#define QUINTIC_PEAK_ACCEL 5.7735026918962576451
#define DIM 4

/* sinh(r s)/cosh(a T) and cosh(r s)/cosh(a T) as complex numbers, for |s| <= T. */
typedef struct {
    double sh_re;
    double sh_im;
    double ch_re;
    double ch_im;
} hyper_t;

static hyper_t hyper_eval(double s, double half, double e2aT)
{
    /* e^{a s}/cosh(aT) = 2 e^{a(s-T)}/(1 + e^{-2aT}); both exponents <= 0 for |s| <= T: no overflow. */
    const double ep = exp(HALF_SQRT3 * (s - half));
    const double em = e2aT / ep;
    const double k = 1.0 / (1.0 + e2aT);
    const double sh = (ep - em) * k; /* sinh(a s)/cosh(a T) */
    const double ch = (ep + em) * k; /* cosh(a s)/cosh(a T) */
    const double c = cos(0.5 * s);
    const double sn = sin(0.5 * s);
    hyper_t h;
    h.sh_re = sh * c;
    h.sh_im = ch * sn;
    h.ch_re = ch * c;
    h.ch_im = sh * sn;
    return h;
}

/* Re[w r^k Z] split into the factors of wr and wi: returns the pair (Re(r^k Z), -Im(r^k Z)). */
static void rotated(int32_t k, double z_re, double z_im, double *coef_wr, double *coef_wi)
{
    /* r^k = e^{i k pi/6} for k = 0..4: the derivatives of sinh(r s) rotate by 30 degrees each. */
    static const double ROT_RE[5] = {1.0, HALF_SQRT3, 0.5, 0.0, -0.5};
    static const double ROT_IM[5] = {0.0, 0.5, HALF_SQRT3, 1.0, HALF_SQRT3};
    const double re = (ROT_RE[k] * z_re) - (ROT_IM[k] * z_im);
    const double im = (ROT_RE[k] * z_im) + (ROT_IM[k] * z_re);
    *coef_wr = re;
    *coef_wi = -im;
}

/* Solves a x = b in place (a is overwritten) by Gaussian elimination with scaled partial pivoting. */
static crane_status_t solve4(double a[DIM][DIM], double b[DIM], double x[DIM])
{
    double scale[DIM];
    int32_t perm[DIM];
    crane_status_t status = CRANE_OK;
    for (int32_t i = 0; i < DIM; i++) {
        double m = 0.0;
        for (int32_t j = 0; j < DIM; j++) {
            m = fmax(m, fabs(a[i][j]));
        }
        scale[i] = m;
        perm[i] = i;
        if (m <= 0.0) {
            status = CRANE_E_SINGULAR_SYSTEM;
        }
    }
    for (int32_t col = 0; (col < DIM) && (status == CRANE_OK); col++) {
        int32_t best = col;
        double best_ratio = -1.0;
        for (int32_t i = col; i < DIM; i++) {
            const double ratio = fabs(a[perm[i]][col]) / scale[perm[i]];
            if (ratio > best_ratio) {
                best_ratio = ratio;
                best = i;
            }
        }
        if (best_ratio < 1e-14) {
            status = CRANE_E_SINGULAR_SYSTEM;
        } else {
            const int32_t tmp = perm[col];
            perm[col] = perm[best];
            perm[best] = tmp;
            const int32_t p = perm[col];
            for (int32_t i = col + 1; i < DIM; i++) {
                const int32_t r = perm[i];
                const double f = a[r][col] / a[p][col];
                for (int32_t j = col; j < DIM; j++) {
                    a[r][j] -= f * a[p][j];
                }
                b[r] -= f * b[p];
            }
        }
    }
    for (int32_t col = DIM - 1; (col >= 0) && (status == CRANE_OK); col--) {
        const int32_t p = perm[col];
        double acc = b[p];
        for (int32_t j = col + 1; j < DIM; j++) {
            acc -= a[p][j] * x[j];
        }
        x[col] = acc / a[p][col];
    }
    return status;
}

static crane_status_t validate_request(const crane_trajectory_request_t *rq, crane_diag_t *diag)
{
    crane_status_t st = crane_check_range("tc", rq->tc, CRANE_TC_MIN, CRANE_TC_MAX, diag);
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
        st = crane_fail(CRANE_E_RANGE, diag, "direction", (double)rq->direction, 0.0, 1.0);
    }
    if (st == CRANE_OK) {
        /* The lift must never accelerate the payload downwards faster than g: the rope would go
         * slack. The quintic's peak |z''| is known in closed form, so this is exact. */
        const double tau = 0.5 * rq->tc;
        const double zk_max = rq->g * tau * tau / QUINTIC_PEAK_ACCEL;
        if (fabs(rq->zk) >= zk_max) {
            st = crane_fail(CRANE_E_DOMAIN, diag, "zk", rq->zk, -zk_max, zk_max);
        }
    }
    return st;
}

crane_status_t crane_trajectory_solve(const crane_trajectory_request_t *request,
                                      crane_trajectory_t *trajectory, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((request == NULL) || (trajectory == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, 0.0, 0.0, 0.0);
    } else {
        st = validate_request(request, diag);
    }
    if (st == CRANE_OK) {
        const double half = 0.5 * request->tc;
        const double e2aT = exp(-2.0 * HALF_SQRT3 * half);
        const hyper_t h = hyper_eval(half, half, e2aT);
        /* Rows: T^k d^k/ds^k of the normalised odd part at s = T, k = 0..3 (derivatives in sigma). */
        double a[DIM][DIM];
        double b[DIM] = {0.5, 0.0, 0.0, 0.0};
        double c[DIM] = {0.0, 0.0, 0.0, 0.0};
        double tk = 1.0;
        for (int32_t k = 0; k < DIM; k++) {
            const bool even = ((k % 2) == 0);
            double cw_r = 0.0;
            double cw_i = 0.0;
            rotated(k, even ? h.sh_re : h.ch_re, even ? h.sh_im : h.ch_im, &cw_r, &cw_i);
            static const double POLY1[DIM] = {1.0, 1.0, 0.0, 0.0}; /* d^k sigma / d sigma^k at 1 */
            static const double POLY3[DIM] = {1.0, 3.0, 6.0, 6.0}; /* d^k sigma^3 at 1 */
            a[k][0] = POLY1[k];
            a[k][1] = POLY3[k];
            a[k][2] = tk * cw_r;
            a[k][3] = tk * cw_i;
            tk *= half;
        }
        st = solve4(a, b, c);
        if (st == CRANE_OK) {
            trajectory->request = *request;
            trajectory->half = half;
            trajectory->c1 = c[0];
            trajectory->c3 = c[1];
            trajectory->wr = c[2];
            trajectory->wi = c[3];
            trajectory->e2aT = e2aT;
        } else {
            st = crane_fail(st, diag, "tc", request->tc, CRANE_TC_MIN, CRANE_TC_MAX);
        }
    }
    return st;
}

/* Forward (TO_HOPPER) solution for displacement (dx, dz) from the origin, derivatives 0..4. */
static void forward_eval(const crane_trajectory_t *tr, double dx, double dz, double t,
                         crane_side_t side, double x[5], double z[5])
{
    const double tc = tr->request.tc;
    const double half = tr->half;
    const bool before = (t < 0.0) || ((t <= 0.0) && (side == CRANE_SIDE_LEFT));
    for (int32_t k = 0; k < 5; k++) {
        x[k] = 0.0;
        z[k] = 0.0;
    }
    /* Horizontal: analytic on (0, tc), rest outside. */
    if (before) {
        /* at rest at the start */
    } else if ((t > tc) || ((t >= tc) && (side == CRANE_SIDE_RIGHT))) {
        x[0] = dx;
    } else {
        const double s = t - half;
        const double sig = s / half;
        const double ih = 1.0 / half;
        const hyper_t h = hyper_eval(s, half, tr->e2aT);
        double poly[5];
        poly[0] = 0.5 + (tr->c1 * sig) + (tr->c3 * sig * sig * sig);
        poly[1] = (tr->c1 + (3.0 * tr->c3 * sig * sig)) * ih;
        poly[2] = 6.0 * tr->c3 * sig * ih * ih;
        poly[3] = 6.0 * tr->c3 * ih * ih * ih;
        poly[4] = 0.0;
        for (int32_t k = 0; k < 5; k++) {
            const bool even = ((k % 2) == 0);
            double cw_r = 0.0;
            double cw_i = 0.0;
            rotated(k, even ? h.sh_re : h.ch_re, even ? h.sh_im : h.ch_im, &cw_r, &cw_i);
            x[k] = dx * (poly[k] + (tr->wr * cw_r) + (tr->wi * cw_i));
        }
    }
    /* Vertical: quintic on [0, tau], tau = T, then flat. */
    if (before) {
        /* at rest at the start */
    } else if ((t > half) || ((t >= half) && (side == CRANE_SIDE_RIGHT))) {
        z[0] = dz;
    } else {
        const double sg = t / half;
        const double it = 1.0 / half;
        z[0] = dz * sg * sg * sg * (10.0 + (sg * (-15.0 + (6.0 * sg))));
        z[1] = dz * sg * sg * (30.0 + (sg * (-60.0 + (30.0 * sg)))) * it;
        z[2] = dz * sg * (60.0 + (sg * (-180.0 + (120.0 * sg)))) * it * it;
        z[3] = dz * (60.0 + (sg * (-360.0 + (360.0 * sg)))) * it * it * it;
        z[4] = dz * (-360.0 + (720.0 * sg)) * it * it * it * it;
    }
}

crane_status_t crane_trajectory_eval(const crane_trajectory_t *trajectory, double t,
                                     crane_side_t side, crane_payload_state_t *state,
                                     crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((trajectory == NULL) || (state == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, 0.0, 0.0, 0.0);
    } else if (!crane_is_finite(t)) {
        st = crane_fail(CRANE_E_NOT_FINITE, diag, "t", t, -INFINITY, INFINITY);
    } else if ((side != CRANE_SIDE_RIGHT) && (side != CRANE_SIDE_LEFT)) {
        st = crane_fail(CRANE_E_RANGE, diag, "side", (double)side, 0.0, 1.0);
    } else {
        const crane_trajectory_request_t *rq = &trajectory->request;
        double x[5];
        double z[5];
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
        const double X = x[2];
        const double Z = z[2] + rq->g;
        const double dX = x[3];
        const double dZ = z[3];
        const double s2 = (X * X) + (Z * Z);
        const double num = (dX * Z) - (X * dZ);
        const double dnum = (x[4] * Z) - (X * z[4]);
        const double dots = (X * dX) + (Z * dZ);
        for (int32_t k = 0; k < 5; k++) {
            state->x[k] = x[k];
            state->z[k] = z[k];
        }
        state->x[0] += rq->x0;
        state->z[0] += rq->z0;
        state->psi[0] = atan2(X, Z);
        state->psi[1] = num / s2;
        state->psi[2] = (dnum / s2) - ((2.0 * num * dots) / (s2 * s2));
        state->S[0] = sqrt(s2);
        state->S[1] = dots / state->S[0];
        state->g = rq->g;
    }
    return st;
}

crane_status_t crane_trajectory_tau(const crane_trajectory_t *trajectory, double *tau)
{
    crane_status_t st = CRANE_OK;
    if ((trajectory == NULL) || (tau == NULL)) {
        st = CRANE_E_NULL;
    } else {
        /* tc/2 for both directions: the end of the lift, or the start of the lowering. */
        *tau = trajectory->half;
    }
    return st;
}

crane_status_t crane_trajectory_cost(const crane_trajectory_t *trajectory, double *cost)
{
    /* Gauss-Legendre, 8 points on [-1, 1]: nodes and weights (symmetric halves). */
    static const double GL_NODE[4] = {0.18343464249564980, 0.52553240991632899, 0.79666647741362674,
                                      0.96028985649753623};
    static const double GL_WEIGHT[4] = {0.36268378337836198, 0.31370664587788729,
                                        0.22238103445337447, 0.10122853629037626};
    crane_status_t st = CRANE_OK;
    if ((trajectory == NULL) || (cost == NULL)) {
        st = CRANE_E_NULL;
    } else {
        /* Panels of at most 0.5 s resolve the e^{+-a t} cos(t/2) modes; an even count puts tau on
         * a panel boundary, where z''' jumps. */
        const double tc = trajectory->request.tc;
        const int32_t panels = 2 * (int32_t)ceil(tc);
        const double width = tc / (double)panels;
        double sum = 0.0;
        for (int32_t p = 0; (p < panels) && (st == CRANE_OK); p++) {
            const double mid = ((double)p + 0.5) * width;
            for (int32_t n = 0; (n < 8) && (st == CRANE_OK); n++) {
                const double node = (n < 4) ? -GL_NODE[n] : GL_NODE[n - 4];
                const double weight = GL_WEIGHT[(n < 4) ? n : (n - 4)];
                crane_payload_state_t s;
                st = crane_trajectory_eval(trajectory, mid + (0.5 * width * node), CRANE_SIDE_RIGHT, &s, NULL);
                const double f = (s.x[2] * s.x[2]) + (s.x[3] * s.x[3]) + (s.x[4] * s.x[4]) + (s.z[3] * s.z[3]);
                sum += 0.5 * f * weight * 0.5 * width;
            }
        }
        *cost = sum;
    }
    return st;
}
