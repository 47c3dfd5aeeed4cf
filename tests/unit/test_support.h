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
    assert_int_equal(crane_trajectory_eval(tr, t, side, &s, NULL), CRANE_OK);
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
