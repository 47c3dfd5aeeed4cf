/*
 * craneruntime/shaper.h - the classic reference generators the runtime offers beside the paper's
 * optimal path, so that a crane engineer (and bench/bench_control.py) can compare them on the
 * same crane, bus and plant (docs/CONTROL.md "Reference generators").
 *
 *   trapezoid  trolley velocity trapezoid over the phase time tc, with equal acceleration,
 *              cruise and deceleration times (tc/3 each);
 *   zv, zvd    the same trapezoid, shortened so that the shaped move still ends at tc, convolved
 *              with the zero-vibration (ZV: 1/2, 1/2 at 0, T/2) or zero-vibration-derivative
 *              (ZVD: 1/4, 1/2, 1/4 at 0, T/2, T) impulse sequence of the undamped pendulum,
 *              T = 2 pi sqrt(l / g), l the design rope length (the mean of the phase's start and
 *              end rope lengths: "tuned at mid rope length").
 * The shaped position is sum_i A_i x_trap(t - t_i), evaluated in closed form per tick: no
 * buffer, no heap, constant time. Bridge only (the harbour crane's suspension point is not a
 * linear axis). Pure: no I/O.
 */
#ifndef CRANERUNTIME_SHAPER_H
#define CRANERUNTIME_SHAPER_H

#include <stdint.h>

#include "craneopt/status.h"
#include "craneruntime/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    CRANE_REF_OPTIMAL = 0,   /**< the paper's path (lib/ planner), the default */
    CRANE_REF_TRAPEZOID = 1,
    CRANE_REF_ZV = 2,
    CRANE_REF_ZVD = 3
} crane_reference_t;

#define CRANE_SHAPER_IMPULSES 3U

typedef struct {
    double x0;          /**< start [m] */
    double distance;    /**< signed travel [m] */
    double t_move;      /**< trapezoid duration [s] (tc minus the shaper's length) */
    double t_acc;       /**< acceleration time = t_move / 3 [s] */
    double v_peak;      /**< [m/s] */
    double accel;       /**< [m/s^2] */
    uint32_t n;         /**< impulses (1 for the plain trapezoid) */
    double amp[CRANE_SHAPER_IMPULSES];
    double delay[CRANE_SHAPER_IMPULSES];
} crane_shaped_move_t;

/**
 * Designs a move from x0 to x1 ending at duration (the phase's tc) for the design rope length l.
 * CRANE_RT_E_NULL for a NULL move; CRANE_RT_E_CONFIG (diag names the input: "control.reference",
 * "shaper.x0", "shaper.duration", ...) when the kind is CRANE_REF_OPTIMAL, a value is not finite
 * or out of range, or the shaper alone takes more than 2/3 of the duration.
 */
crane_rt_status_t crane_shaped_move_init(crane_shaped_move_t *mv, crane_reference_t kind, double x0, double x1,
                                      double duration, double rope_length, double g, crane_diag_t *diag);

/** Position, velocity and acceleration at t (t < 0: the start, past the end: x1). CRANE_RT_E_NULL,
 * CRANE_RT_E_CONFIG for a non-finite t. */
crane_rt_status_t crane_shaped_move_eval(const crane_shaped_move_t *mv, double t, double *x, double *v, double *a);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_SHAPER_H */
