/*
 * Helpers shared by the cmocka unit tests: default machines and test-side numerics
 * (finite differences, Gauss-Legendre quadrature) that are independent of the library's own.
 */
#ifndef CRANE_TEST_SUPPORT_H
#define CRANE_TEST_SUPPORT_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "craneopt/defaults.h"
#include "craneopt/planner.h"

/* The tests compute their references in double whatever the library's real type; values go into
 * the library's structs through R() (a no-op in the double build). */
#define R(x) ((crane_real_t)(x))

/* Unit roundoff of the library's real type. */
#define TEST_EPS ((double)CRANE_REAL_EPSILON)

/* Tolerance for a result of the library: the double build's bound d (unchanged), or k ulp of the
 * real type where that is larger (the float build). k is each check's error budget in ulp: the
 * float build's measured errors (docs/DEPLOYMENT.md section 3) are <= ~40 ulp of the quantity's
 * scale up to tc = 60 s; a test's k covers its own error chain and is justified where it is used. */
#define TOL(d, k) fmax((d), (double)(k) * TEST_EPS)

/* Error budget of a value the library computes directly (no finite difference): 64 ulp, above the
 * sweep's worst measured 40 ulp (docs/DEPLOYMENT.md section 3); the unit tests' own cases measure
 * <= 8 ulp in the float build. */
#define VALUE_ULPS 64.0

/* Finite-difference step [s] of the fourth-order central differences: near eps^(1/5), where the
 * truncation error ~h^4 meets the rounding error ~eps/h. A power of two in float, so that the five
 * samples t + k h stay exactly h apart after rounding t. */
#if defined(CRANE_REAL_FLOAT)
#define FD_STEP 0.03125
#else
#define FD_STEP 1e-3
#endif

/* Tolerance of a finite difference of a library value: the double build's bound d, or in float the
 * library's own error (FD_ULPS ulp of the scale) amplified by the difference quotient, whose
 * weights (1, 8, 8, 1)/12 sum to 1.5, divided by the step, plus its truncation error. */
#define FD_ULPS 64.0
#define FD_TOL(d) fmax((d), (1.5 * FD_ULPS * TEST_EPS / FD_STEP) + (FD_STEP * FD_STEP * FD_STEP * FD_STEP))

/* Relative-or-absolute closeness: |a - b| <= tol * max(1, scale). */
#define assert_close(a, b, tol, scale)                                                          \
    do {                                                                                        \
        const double a_ = (a);                                                                  \
        const double b_ = (b);                                                                  \
        const double s_ = fmax(1.0, fabs(scale));                                               \
        if (!(fabs(a_ - b_) <= (tol) * s_)) {                                                   \
            fail_msg("%s = %.17g, expected %.17g (tol %.3g, scale %.3g)", #a, a_, b_, (double)(tol), s_); \
        }                                                                                       \
    } while (0)

static inline crane_machine_t default_machine(crane_machine_kind_t kind, crane_limits_t *limits,
                                              crane_trajectory_request_t *example)
{
    crane_machine_t m;
    crane_limits_t l;
    crane_trajectory_request_t r;
    assert_int_equal(crane_default_machine(kind, &m, &l, &r), CRANE_OK);
    if (limits != NULL) { *limits = l; }
    if (example != NULL) { *example = r; }
    return m;
}

static inline crane_trajectory_t solve_ok(const crane_trajectory_request_t *rq)
{
    crane_trajectory_t tr;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_trajectory_solve(rq, &tr, &d), CRANE_OK);
    return tr;
}

static inline crane_payload_state_t eval_ok(const crane_trajectory_t *tr, double t, crane_side_t side)
{
    crane_payload_state_t s;
    assert_int_equal(crane_trajectory_eval(tr, R(t), side, &s, NULL), CRANE_OK);
    return s;
}

/* Fourth-order central difference of f at t with step h, from five samples f(t + k h), k = -2..2. */
static inline double central_diff(const double f[5], double h)
{
    return (f[0] - (8.0 * f[1]) + (8.0 * f[3]) - f[4]) / (12.0 * h);
}

/* 8-point Gauss-Legendre nodes/weights on [-1, 1] (test-side copy, independent of the library). */
static const double TGL_X[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                                0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
static const double TGL_W[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                                0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};

#endif
