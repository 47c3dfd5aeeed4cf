/*
 * craneopt/trajectory.h - phase I: the optimal path of the suspended payload (grab + cargo).
 *
 * The seed paper (Bugaric et al., FME Transactions 2013) minimises
 *     J = int_0^tc 1/2 (x''^2 + x'''^2 + x''''^2 + z'''^2) dt
 * subject to rest at both ends. Pontryagin's principle gives x^(8) - x^(6) + x^(4) = 0 for the
 * horizontal motion and a quintic up to tau = tc/2 (then flat) for the vertical one.
 *
 * Basis. With s = t - tc/2 the horizontal solution minus its midpoint value is odd in s, so it is
 * spanned by s, s^3 and Re/Im of sinh(r s), r = e^{i pi/6} = sqrt(3)/2 + i/2 (see docs/MATH.md).
 * The solver writes them as sigma = s/T, sigma^3 and sinh(r s)/cosh(a T) with T = tc/2,
 * a = sqrt(3)/2, so every coefficient is O(1) and the 4x4 system is solved with partial pivoting.
 * The condition number is ~1e3 at tc = 20 s where the paper's 8x8 exponential basis has ~1e8.
 *
 * Directions. CRANE_DIRECTION_TO_HOPPER lifts during the first half and travels at height after;
 * CRANE_DIRECTION_TO_VESSEL travels at height first and lowers during the second half. The latter is
 * the time reversal of the former (mirrored displacement, t -> tc - t), evaluated by the same code.
 *
 * Joints. x'''' jumps at t = 0 and t = tc (x''''(tc-) = -x''''(0+)), z''' and z'''' at 0 and tau
 * (transfer) or tau and tc (return); psi'', and with it F_d, M_A and M_B, step at all three. The
 * smooth programme (crane_programme_t) has x'''' = 0 at 0 and tc and z''' = 0 at 0 and tau; only
 * z'''' still jumps there, where x'' = 0 keeps it out of psi'' (docs/MATH.md). The caller picks the one-sided limit explicitly: a zero-order-hold runtime that applies the value
 * on [t, t + dt) uses CRANE_SIDE_RIGHT. Outside [0, tc] the payload
 * rests at the start or end point.
 *
 * Time and memory: crane_trajectory_solve is O(1) (one exp, sin, cos pair and a 4x4 elimination,
 * no loops over time); crane_trajectory_eval is O(1) (one exp, one sin/cos pair, one atan2, one
 * sqrt). The smooth programme needs two exps in each and a 5x5 elimination (docs/BENCHMARKS.md:
 * ~1950 and ~1270 instructions). Both use only the caller's memory and a few hundred bytes of stack.
 */
#ifndef CRANEOPT_TRAJECTORY_H
#define CRANEOPT_TRAJECTORY_H

#include "craneopt/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Allowed input ranges (closed). Outside them the solve fails with CRANE_E_RANGE. */
#define CRANE_TC_MIN CRANE_R(1.0)        /**< [s] shorter transfers are not grab-crane motions */
#define CRANE_TC_MAX CRANE_REAL_TC_MAX   /**< [s] 600 (double), 60 (float): e^{-a tc} must stay far above the underflow (craneopt/real.h) */
#define CRANE_SMOOTH_TC_MIN CRANE_REAL_SMOOTH_TC_MIN /**< [s] 2 (double), 8 (float): the smooth programme's 5x5 conditioning (craneopt/real.h) */
#define CRANE_XK_MAX CRANE_R(1000.0)     /**< [m] |xk| */
#define CRANE_ZK_MAX CRANE_R(200.0)      /**< [m] |zk| */
#define CRANE_START_MAX CRANE_R(10000.0) /**< [m] |x0|, |z0| */
#define CRANE_G_MIN CRANE_R(9.7)         /**< [m/s^2] gravity on the Earth's surface is 9.78 .. 9.84 */
#define CRANE_G_MAX CRANE_R(10.0)

typedef enum {
    CRANE_DIRECTION_TO_HOPPER = 0, /**< vessel -> hopper: lift in the first half, then travel */
    CRANE_DIRECTION_TO_VESSEL = 1  /**< hopper -> vessel: travel, then lower in the second half */
} crane_direction_t;

/**
 * The optimal-control programme the path minimises (docs/MATH.md, "The smooth programme").
 * PAPER: the seed paper's cost; x'''' and psi'' (hence F_d, M_A, M_B) step at 0 and tc, z''' at tau.
 * SMOOTH: one more derivative in the cost, J = int 1/2 (x''^2 + x'''^2 + x''''^2 + x'''''^2 +
 * z''''^2) dt; x'''' = 0 at both ends and a septic lift with z', z'', z''' = 0 at 0 and tau, so the
 * drive force and torques are continuous at 0, tau and tc (a drive can follow them).
 */
typedef enum {
    CRANE_PROGRAMME_PAPER = 0, /**< the paper's (the default: crane_trajectory_solve) */
    CRANE_PROGRAMME_SMOOTH = 1 /**< continuous setpoints */
} crane_programme_t;

/**
 * The lift programme (docs/MATH.md, "The lift that overlaps the travel"). The vertical motion is the
 * programme's closed-form lift (quintic for PAPER, septic for SMOOTH) over a lift window:
 * PAPER: the paper's window [0, tc/2] (transfer), the time reversal [tc/2, tc] (return).
 * OVERLAP: the window [0, t_b], t_b = lift_fraction * tc in [CRANE_LIFT_FRACTION_MIN, 1] * tc
 * (transfer; the return lowers over [tc - t_b, tc]), so the lift can go on while the payload
 * travels and the hoist's peak speed 15/8 zk/t_b (quintic) falls with a longer window. The
 * horizontal motion does not depend on it: the cost separates.
 */
typedef enum {
    CRANE_LIFT_PAPER = 0,  /**< the paper's window (the default) */
    CRANE_LIFT_OVERLAP = 1, /**< a window [0, lift_fraction * tc] that overlaps the travel */
    CRANE_LIFT_CRUISE = 2   /**< the same window, with a constant-speed arc between two speed blends
                                 (crane_shape_t.cruise_blend; crane_trajectory_solve_shape only) */
} crane_lift_t;

#define CRANE_CRUISE_BLEND_MIN CRANE_R(0.02) /**< shortest speed blend of the cruise lift, as a share of its window */
#define CRANE_CRUISE_BLEND_MAX CRANE_R(0.5)  /**< two blends and no cruise arc */
#define CRANE_TIME_UNIT_MIN CRANE_R(0.25)    /**< [s] the smooth programme's cost time unit theta (crane_shape_t) */
#define CRANE_TIME_UNIT_MAX CRANE_R(4.0)     /**< [s] */

/**
 * Shape options beyond the programme and the lift window (docs/MATH.md, "A free time unit" and
 * "The cruise lift"). All-zero: today's paths bit for bit.
 */
typedef struct {
    /** SMOOTH only: the time unit theta [s] of the cost, J = int 1/2 (x''^2 + theta^2 x'''^2 +
     *  theta^4 x''''^2 + theta^6 x'''''^2) dt (the paper's unit weights are theta = 1 s); 0 = 1 s.
     *  In [CRANE_TIME_UNIT_MIN, CRANE_TIME_UNIT_MAX], with tc / theta >= CRANE_SMOOTH_TC_MIN. */
    crane_real_t time_unit;
    /** CRANE_LIFT_CRUISE only: each speed blend lasts cruise_blend * t_b, in
     *  [CRANE_CRUISE_BLEND_MIN, CRANE_CRUISE_BLEND_MAX]; the cruise speed is zk / (t_b (1 - cruise_blend)). */
    crane_real_t cruise_blend;
} crane_shape_t;

#define CRANE_LIFT_FRACTION_MIN CRANE_R(0.25) /**< shortest lift window, as a share of tc */
#define CRANE_LIFT_FRACTION_MAX CRANE_R(1.0)  /**< the lift may last the whole transfer */

typedef enum {
    CRANE_SIDE_RIGHT = 0, /**< limit from above: the value that holds on [t, t + dt) */
    CRANE_SIDE_LEFT = 1   /**< limit from below: the value that held on (t - dt, t] */
} crane_side_t;

/** One transfer of one cycle phase, in the crane frame (x towards the hopper, z up). */
typedef struct {
    crane_real_t x0;  /**< measured start point, horizontal [m] */
    crane_real_t z0;  /**< measured start point, vertical [m] */
    crane_real_t xk;  /**< horizontal displacement to the end point [m], signed */
    crane_real_t zk;  /**< vertical displacement to the end point [m], signed (positive = up) */
    crane_real_t tc;  /**< duration of the transfer [s] */
    crane_real_t g;   /**< gravity [m/s^2] */
    crane_direction_t direction;
} crane_trajectory_request_t;

/**
 * Solved coefficients. Plain data: copy freely; fill only with crane_trajectory_solve or
 * crane_trajectory_solve_programme. r and a depend on the programme: r = e^{i pi/6}, a = sqrt(3)/2
 * (PAPER); r = e^{i pi/4}, a = 1/sqrt(2) (SMOOTH, which adds the real mode sinh(s)/cosh(T)).
 */
typedef struct {
    crane_trajectory_request_t request; /**< the validated request it was solved for */
    crane_real_t half;  /**< T = tc / 2 [s] */
    crane_real_t c1;    /**< coefficient of sigma = (t - T)/T (normalised by xk) */
    crane_real_t c3;    /**< coefficient of sigma^3 */
    crane_real_t wr;    /**< Re w: x contains Re[w sinh(r s)] / cosh(a T) */
    crane_real_t wi;    /**< Im w */
    crane_real_t e2aT;  /**< e^{-2 a T}, used to evaluate sinh/cosh(a s)/cosh(a T) without overflow */
    crane_programme_t programme; /**< the programme it was solved for */
    crane_real_t d;     /**< SMOOTH: coefficient of sinh(s)/cosh(T); 0 for PAPER */
    crane_real_t e2T;   /**< SMOOTH: e^{-2 T}; 0 for PAPER */
    crane_lift_t lift;  /**< the lift programme it was solved for */
    crane_real_t lift_end; /**< end t_b of the forward lift window [s]: T for CRANE_LIFT_PAPER */
    crane_real_t unit_inv; /**< 1 / theta [1/s] of the smooth programme's cost (1 unless crane_shape_t sets it) */
    crane_real_t half_unit; /**< T / theta: the smooth modes' argument at s = T (= half unless theta is set) */
    crane_real_t blend;    /**< CRANE_LIFT_CRUISE: duration t_a of each speed blend [s]; 0 otherwise */
    crane_real_t cruise_speed; /**< CRANE_LIFT_CRUISE: the cruise arc's z' [m/s], signed as zk; 0 otherwise */
} crane_trajectory_t;

/** The payload's state at one instant: derivatives 0..4 of x and z, rope angle and rope force. */
typedef struct {
    crane_real_t x[5];   /**< x, x', x'', x''', x'''' [m, m/s, ...] */
    crane_real_t z[5];   /**< z, z', z'', z''', z'''' */
    crane_real_t psi[3]; /**< rope angle psi = atan2(x'', z'' + g) and its first two derivatives [rad ...] */
    crane_real_t S[2];   /**< rope force per unit payload mass S = F/m and S' [m/s^2, m/s^3] */
    crane_real_t g;      /**< gravity the state was computed with [m/s^2] */
} crane_payload_state_t;

/**
 * Validates the request and solves the coefficients of the optimal path once per cycle phase.
 * Errors: CRANE_E_NULL, CRANE_E_NOT_FINITE / CRANE_E_RANGE (diag names the field),
 * CRANE_E_SINGULAR_SYSTEM (cannot happen for valid inputs; kept as a guard).
 */
crane_status_t crane_trajectory_solve(const crane_trajectory_request_t *request,
                                      crane_trajectory_t *trajectory, crane_diag_t *diag);

/**
 * As crane_trajectory_solve (which is this with CRANE_PROGRAMME_PAPER), for the programme given.
 * SMOOTH solves a 5x5 system in the same scaled odd basis; its range of tc is CRANE_SMOOTH_TC_MIN ..
 * CRANE_TC_MAX (docs/NUMERICS.md: the scaled system's condition grows fast below), and its lift's
 * slack-rope bound on zk is 7.51 |zk| / tau^2 < g instead of the quintic's 5.77.
 * Errors: as crane_trajectory_solve; CRANE_E_RANGE with field "programme" for an unknown programme.
 */
crane_status_t crane_trajectory_solve_programme(const crane_trajectory_request_t *request,
                                                crane_programme_t programme, crane_trajectory_t *trajectory,
                                                crane_diag_t *diag);

/**
 * As crane_trajectory_solve_programme, with the lift programme: CRANE_LIFT_PAPER (lift_fraction is
 * ignored; the result equals crane_trajectory_solve_programme's bit for bit) or CRANE_LIFT_OVERLAP,
 * whose window ends at t_b = lift_fraction * tc. The slack-rope bound on zk becomes
 * peak |z''| = k |zk| / t_b^2 < g (k = 5.77 quintic, 7.51 septic).
 * Errors: as crane_trajectory_solve_programme; CRANE_E_RANGE naming "lift" (unknown programme) or
 * "lift_fraction" (outside [CRANE_LIFT_FRACTION_MIN, CRANE_LIFT_FRACTION_MAX]).
 */
crane_status_t crane_trajectory_solve_lift(const crane_trajectory_request_t *request, crane_programme_t programme,
                                           crane_lift_t lift, crane_real_t lift_fraction,
                                           crane_trajectory_t *trajectory, crane_diag_t *diag);

/**
 * As crane_trajectory_solve_lift (shape NULL or all zero: the same result bit for bit), with the shape
 * options: the smooth programme's cost time unit, and the cruise lift (lift = CRANE_LIFT_CRUISE:
 * window [0, lift_fraction * tc], blends of the programme's order, docs/MATH.md). The cruise lift's
 * slack-rope bound is k |v_c| / t_a < g (k = 15/8 for the paper programme's quintic speed blend,
 * 35/16 for the smooth programme's septic one).
 * Errors: as crane_trajectory_solve_lift; CRANE_E_RANGE naming "lift" (0..2), "time_unit" (outside
 * its range, or set for the paper programme, or tc / time_unit below CRANE_SMOOTH_TC_MIN) or
 * "cruise_blend".
 */
crane_status_t crane_trajectory_solve_shape(const crane_trajectory_request_t *request, crane_programme_t programme,
                                            crane_lift_t lift, crane_real_t lift_fraction, const crane_shape_t *shape,
                                            crane_trajectory_t *trajectory, crane_diag_t *diag);

/**
 * Evaluates the payload state at time t [s] since the start of the transfer, taking the one-sided
 * limit `side` at the joints 0, tau and tc. Any finite t is allowed (rest outside [0, tc]).
 * Errors: CRANE_E_NULL, CRANE_E_NOT_FINITE (t), CRANE_E_RANGE (side).
 */
crane_status_t crane_trajectory_eval(const crane_trajectory_t *trajectory, crane_real_t t,
                                     crane_side_t side, crane_payload_state_t *state,
                                     crane_diag_t *diag);

/** The instant tau [s] at which the vertical motion starts (TO_VESSEL) or ends (TO_HOPPER): tc/2 for
 * the paper's lift, t_b (transfer) or tc - t_b (return) for the overlapping one. */
crane_status_t crane_trajectory_tau(const crane_trajectory_t *trajectory, crane_real_t *tau);

/**
 * The cost the path's programme minimises: the paper's J = int 1/2 (x''^2 + x'''^2 + x''''^2 +
 * z'''^2) dt (PAPER) or J = int 1/2 (x''^2 + x'''^2 + x''''^2 + x'''''^2 + z''''^2) dt (SMOOTH), by
 * composite Gauss-Legendre quadrature (exact for the polynomial lift, ~1e-13 relative for x).
 * O(1) but ~1000 evaluations: a reporting function, not for the scan cycle.
 */
crane_status_t crane_trajectory_cost(const crane_trajectory_t *trajectory, crane_real_t *cost);

#ifdef __cplusplus
}
#endif

#endif /* CRANEOPT_TRAJECTORY_H */
