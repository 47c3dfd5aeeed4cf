/*
 * Internal helpers shared by the craneopt modules. Not installed, not part of the API.
 */
#ifndef CRANEOPT_INTERNAL_H
#define CRANEOPT_INTERNAL_H

#include <stdbool.h>

#include "craneopt/status.h"
#include "craneopt/trajectory.h"

/* Fills diag (when given) and returns status; the one place that writes diagnostics. */
crane_status_t crane_fail(crane_status_t status, crane_diag_t *diag, const char *field,
                          crane_real_t value, crane_real_t min, crane_real_t max);

/* CRANE_OK when value is finite and within [min, max]; otherwise the error with diag filled in. */
crane_status_t crane_check_range(const char *field, crane_real_t value, crane_real_t min, crane_real_t max,
                                 crane_diag_t *diag);

/* True when value is neither NaN nor infinite. */
bool crane_is_finite(crane_real_t value);

/* The smooth programme (trajectory_smooth.c): derivatives 0..5 of x, for the cost's x'''''. */
#define CRANE_SMOOTH_DERIVS 6

/* Solves the smooth programme's coefficients for a validated request (the caller validates). */
crane_status_t crane_smooth_solve(const crane_trajectory_request_t *request, crane_trajectory_t *trajectory);

/* As crane_smooth_solve, with the cost's time unit theta [s] (1: crane_smooth_solve bit for bit). */
crane_status_t crane_smooth_solve_unit(const crane_trajectory_request_t *request, crane_real_t time_unit,
                                       crane_trajectory_t *trajectory);

/* Forward (TO_HOPPER) smooth path for displacement (dx, dz): x .. x''''', z .. z''''. */
void crane_smooth_forward(const crane_trajectory_t *tr, crane_real_t dx, crane_real_t dz, crane_real_t t,
                          crane_side_t side, crane_real_t x[CRANE_SMOOTH_DERIVS], crane_real_t z[5]);

/* The overlapping lift (trajectory.c): z, z' .. z'''' of the forward lift of displacement dz over the
 * window [0, tr->lift_end] (septic for the paper programme, nonic for the smooth one; the cruise lift
 * for CRANE_LIFT_CRUISE) and, when z5 is not NULL, z^(5). Rest before and after. */
void crane_overlap_lift(const crane_trajectory_t *tr, crane_real_t dz, crane_real_t t, crane_side_t side,
                        crane_real_t z[5], crane_real_t *z5);

/* The largest linear system lib/ solves (the smooth programme's 5x5). */
#define CRANE_SOLVE_MAX 5

/* Solves the leading n x n block of a x = b (a, b overwritten) by Gaussian elimination with scaled
 * partial pivoting, n <= CRANE_SOLVE_MAX; CRANE_E_SINGULAR_SYSTEM below CRANE_REAL_PIVOT_MIN. */
crane_status_t crane_solve_pivoted(int32_t n, crane_real_t a[CRANE_SOLVE_MAX][CRANE_SOLVE_MAX],
                                   crane_real_t b[CRANE_SOLVE_MAX], crane_real_t x[CRANE_SOLVE_MAX]);

#endif /* CRANEOPT_INTERNAL_H */
