/*
 * craneopt/planner.h - one machine, one cycle phase: the phase-entry planning step and the
 * per-tick setpoint, for either machine behind one interface.
 *
 *   phase entry:  crane_plan_shortest_tc (optional) -> crane_trajectory_solve -> crane_plan_check
 *   every tick:   crane_machine_eval
 *
 * A planned value beyond a drive limit is a planning error at phase entry (crane_plan_check
 * fails with CRANE_E_INFEASIBLE naming the limit), never a silent clamp at run time.
 *
 * Limits are checked on a uniform grid of `intervals` steps plus both one-sided limits at the
 * joints 0, tau and tc, where the drive force and torques step (paper programme).
 *
 * Setpoint rates (crane_rate_limits_t) are the differences between consecutive ticks of that grid
 * over its step dt = tc / intervals, including the step from the rest value before 0 to the first
 * tick and from the last tick before tc to the rest value at tc: what a drive fed at the period dt
 * sees. So a setpoint that steps (the paper's F_d at 0) has rate |step| / dt, and a check meant for
 * a scan period P should use intervals = tc / P. A continuous setpoint (the smooth programme) can
 * have its largest |rate| at a joint, where the quotient over dt misses it by O(dt): there the
 * one-sided derivative (Richardson-extrapolated over dt/16) is taken as well, so the bound holds
 * for every tick period, not only the check's. A rate limit of 0 is no limit: the paper
 * programme's plans keep today's verdicts unless a rate limit is set. With 2000 intervals the sampled peak
 * of these smooth profiles is within ~1e-6 of the true one; crane_plan_shortest_tc keeps a relative
 * margin of CRANE_LIMIT_MARGIN on every limit to cover it. Cost: O(intervals) evaluations per check,
 * O(intervals * log2((tc_max - tc_min)/tolerance)) for the search; for the scan cycle use only
 * crane_machine_eval (O(1)).
 */
#ifndef CRANEOPT_PLANNER_H
#define CRANEOPT_PLANNER_H

#include <stdbool.h>

#include "craneopt/bridge.h"
#include "craneopt/harbour.h"
#include "craneopt/obstacles.h"
#include "craneopt/status.h"
#include "craneopt/trajectory.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_LIMIT_MARGIN CRANE_R(1e-4)                   /**< relative margin kept by the tc search */
#define CRANE_TC_TOLERANCE_MIN CRANE_REAL_TC_TOLERANCE_MIN /**< [s] finest tc search tolerance: 1e-6 (double), 1e-4 (float) */
#define CRANE_CHECK_INTERVALS_MIN 16
#define CRANE_CHECK_INTERVALS_MAX 1000000

typedef enum {
    CRANE_MACHINE_BRIDGE = 0, /**< unloading bridge: trolley force F_d and hoist */
    CRANE_MACHINE_HARBOUR = 1 /**< harbour crane: jib torque M_A, lever torque M_B and hoist */
} crane_machine_kind_t;

typedef struct {
    crane_machine_kind_t kind;
    crane_bridge_params_t bridge;   /**< used when kind == CRANE_MACHINE_BRIDGE */
    crane_harbour_params_t harbour; /**< used when kind == CRANE_MACHINE_HARBOUR */
} crane_machine_t;

/** The limited quantities. The suspension point is the trolley (bridge) or the sheave C (harbour). */
typedef enum {
    CRANE_LIMIT_SUSPENSION_SPEED = 0, /**< |xi'| [m/s] */
    CRANE_LIMIT_SUSPENSION_ACCEL = 1, /**< |xi''| [m/s^2] */
    CRANE_LIMIT_DRIVE_FORCE = 2,      /**< |F_d| [N], bridge only */
    CRANE_LIMIT_JIB_TORQUE = 3,       /**< |M_A| [N m], harbour only */
    CRANE_LIMIT_LEVER_TORQUE = 4,     /**< |M_B| [N m], harbour only */
    CRANE_LIMIT_ROPE_ANGLE = 5,       /**< |psi| [rad] */
    CRANE_LIMIT_HOIST_SPEED = 6,      /**< |l'| [m/s] */
    CRANE_LIMIT_COUNT = 7,            /**< the amplitude limits above: crane_limits_t.max */
    /* The setpoint-rate limits (crane_rate_limits_t) follow, so that one enum names every limit a
     * plan can bind on; CRANE_LIMIT_RATE_FIRST + CRANE_RATE_x is crane_rate_limits_t.max[x]. */
    CRANE_LIMIT_RATE_FIRST = 7,
    CRANE_LIMIT_DRIVE_FORCE_RATE = 7,  /**< |F_d'| [N/s], bridge only */
    CRANE_LIMIT_JIB_TORQUE_RATE = 8,   /**< |M_A'| [N m/s], harbour only */
    CRANE_LIMIT_LEVER_TORQUE_RATE = 9, /**< |M_B'| [N m/s], harbour only */
    CRANE_LIMIT_ALL_COUNT = 10
} crane_limit_t;

/** The drive setpoints whose rate can be limited. */
typedef enum {
    CRANE_RATE_DRIVE_FORCE = 0, /**< F_d [N/s], bridge */
    CRANE_RATE_JIB_TORQUE = 1,  /**< M_A [N m/s], harbour */
    CRANE_RATE_LEVER_TORQUE = 2, /**< M_B [N m/s], harbour */
    CRANE_RATE_COUNT = 3
} crane_rate_t;

#define CRANE_RATE_LIMIT_MAX CRANE_R(1e15) /**< [N/s, N m/s] largest finite rate limit accepted */

/** Maximum of each limited quantity; the entries that do not apply to the machine are ignored. */
typedef struct {
    crane_real_t max[CRANE_LIMIT_COUNT];
} crane_limits_t;

/**
 * Maximum setpoint rate of each drive [N/s, N m/s], indexed by crane_rate_t; 0 = not limited.
 * A struct of its own, not fields of crane_limits_t, so that every existing limit table (filled
 * field by field, e.g. by crane_default_machine) keeps its meaning: all-zero = today's checks.
 */
typedef struct {
    crane_real_t max[CRANE_RATE_COUNT];
} crane_rate_limits_t;

/** Peak absolute value of each quantity over a transfer, and when it occurs. */
typedef struct {
    crane_real_t value[CRANE_LIMIT_COUNT];
    crane_real_t time[CRANE_LIMIT_COUNT];
    crane_real_t rate[CRANE_RATE_COUNT];      /**< peak |setpoint rate| on the grid (0 where not applicable) */
    crane_real_t rate_time[CRANE_RATE_COUNT]; /**< the tick at the end of that step [s] */
} crane_peaks_t;

/** Everything one tick produces. */
typedef struct {
    crane_payload_state_t payload;
    crane_bridge_setpoint_t bridge;   /**< valid for the bridge */
    crane_harbour_setpoint_t harbour; /**< valid for the harbour crane */
} crane_setpoint_t;

typedef struct {
    crane_real_t tc;           /**< shortest feasible transfer time found [s] */
    crane_limit_t binding;     /**< the limit with the highest utilisation at tc (amplitude or rate) */
    crane_real_t utilisation;  /**< peak / limit of the binding limit (<= 1 - CRANE_LIMIT_MARGIN) */
    crane_peaks_t peaks;       /**< peaks at tc */
} crane_tc_result_t;

/** Name of a limit (amplitude or rate) as used in diagnostics, "drive_force_rate" style. */
const char *crane_limit_name(crane_limit_t limit);

/** The limit naming a drive's setpoint rate (CRANE_LIMIT_ALL_COUNT for an unknown rate). */
crane_limit_t crane_rate_limit(crane_rate_t rate);

/** True when the limit applies to the machine kind. */
bool crane_limit_applies(crane_machine_kind_t kind, crane_limit_t limit);

crane_status_t crane_machine_validate(const crane_machine_t *machine, crane_diag_t *diag);

/** Validates the limits that apply to the machine: each finite and > 0. */
crane_status_t crane_limits_validate(const crane_machine_t *machine, const crane_limits_t *limits,
                                     crane_diag_t *diag);

/** Validates rate limits: each finite, in [0, CRANE_RATE_LIMIT_MAX]; diag names "drive_force_rate" etc. */
crane_status_t crane_rate_limits_validate(const crane_rate_limits_t *rates, crane_diag_t *diag);

/** One tick: payload state and the machine's drive setpoint at time t (one-sided at joints). */
crane_status_t crane_machine_eval(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                  crane_real_t t, crane_side_t side, crane_setpoint_t *out, crane_diag_t *diag);

/** Peaks of every limited quantity over the transfer (see the header comment for the grid). */
crane_status_t crane_plan_peaks(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                int32_t intervals, crane_peaks_t *peaks, crane_diag_t *diag);

/**
 * Checks the planned transfer against the limits. CRANE_E_INFEASIBLE when a peak exceeds its
 * limit: diag names the limit (field), the peak (value) and the allowed range [0, limit]; *binding
 * (optional) is the most utilised limit either way.
 */
crane_status_t crane_plan_check(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                const crane_limits_t *limits, int32_t intervals, crane_limit_t *binding,
                                crane_diag_t *diag);

/** crane_plan_check with setpoint-rate limits as well (rates NULL or all 0: crane_plan_check). */
crane_status_t crane_plan_check_rates(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                      const crane_limits_t *limits, const crane_rate_limits_t *rates,
                                      int32_t intervals, crane_limit_t *binding, crane_diag_t *diag);

/**
 * The shortest tc in [tc_min, tc_max] (to `tolerance` seconds) for which the transfer described by
 * request (its tc is ignored) respects every limit with the margin CRANE_LIMIT_MARGIN.
 * Feasibility is found by a geometric scan upwards from tc_min followed by bisection, so the
 * result is the first feasible tc of the scan's bracket. CRANE_E_INFEASIBLE when even tc_max
 * violates a limit (diag names it) - e.g. a static torque beyond its limit.
 */
crane_status_t crane_plan_shortest_tc(const crane_machine_t *machine,
                                      const crane_trajectory_request_t *request,
                                      const crane_limits_t *limits, crane_real_t tc_min, crane_real_t tc_max,
                                      crane_real_t tolerance, int32_t intervals, crane_tc_result_t *result,
                                      crane_diag_t *diag);

/**
 * crane_plan_shortest_tc for a programme and with setpoint-rate limits (rates NULL: none). The
 * paper programme without rate limits is crane_plan_shortest_tc. Rate limits are kept with the
 * margin CRANE_LIMIT_MARGIN too. The paper programme meets a rate limit only where its steps at 0
 * and tc stay below max_rate * tc / intervals, i.e. hardly ever: its setpoints step.
 */
crane_status_t crane_plan_shortest_tc_programme(const crane_machine_t *machine,
                                                const crane_trajectory_request_t *request,
                                                crane_programme_t programme, const crane_limits_t *limits,
                                                const crane_rate_limits_t *rates, crane_real_t tc_min,
                                                crane_real_t tc_max, crane_real_t tolerance, int32_t intervals,
                                                crane_tc_result_t *result, crane_diag_t *diag);

/** The shortest cycle with its lift window (crane_plan_shortest_lift). */
typedef struct {
    crane_tc_result_t result;   /**< tc, most utilised limit, peaks at tc */
    crane_lift_t lift;          /**< the lift chosen: the paper's one may win an overlap search */
    crane_real_t lift_fraction; /**< t_b / tc of the chosen window (1/2 for the paper's lift) */
    crane_real_t lift_start;    /**< [s] the window in time: [0, t_b] (transfer), [tc - t_b, tc] (return) */
    crane_real_t lift_end;      /**< [s] */
    crane_real_t tau;           /**< [s] crane_trajectory_tau of the plan */
    const char *binding;        /**< the limit the same window breaks one tolerance sooner, e.g. "hoist_speed",
                                     "obstacle_clearance" (the most utilised one if none) */
    crane_clearance_t clearance; /**< smallest clearance at the check grid's ticks (+1e30 without obstacles) */
    crane_real_t time_unit;      /**< crane_plan_shortest_shape: the cost's time unit theta chosen [s] (0 = 1 s) */
    crane_real_t cruise_blend;   /**< CRANE_LIFT_CRUISE: t_a / t_b of the chosen lift (0 otherwise) */
    crane_real_t cruise_speed;   /**< CRANE_LIFT_CRUISE: the cruise arc's z' [m/s] (0 otherwise) */
} crane_lift_result_t;

#define CRANE_TIME_UNIT_CHOICES 4 /**< time units a crane_shape_options_t search may try */

/**
 * What crane_plan_shortest_shape may choose besides tc and the lift window. All zero: the search of
 * crane_plan_shortest_lift, bit for bit.
 */
typedef struct {
    /** SMOOTH only: the cost's time units theta [s] to try (docs/MATH.md, "A free time unit"), in this
     *  order; entries 0 are unused, all 0 = the unit weights (theta = 1 s). Each non-zero entry in
     *  [CRANE_TIME_UNIT_MIN, CRANE_TIME_UNIT_MAX]. */
    crane_real_t time_unit[CRANE_TIME_UNIT_CHOICES];
    /** lift = CRANE_LIFT_CRUISE: the cruise arc's speed as a share of the hoist speed limit, (0, 1]
     *  (0 with CRANE_LIFT_CRUISE: 0.95). */
    crane_real_t cruise_speed;
} crane_shape_options_t;

/**
 * crane_plan_check_rates, then the obstacles (validated for the trajectory's request): CRANE_E_INFEASIBLE
 * naming "obstacle_clearance" when the guaranteed clearance of the path (crane_path_clearance's
 * bound) is negative. *clearance receives the smallest clearance at the ticks.
 */
crane_status_t crane_plan_check_obstacles(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                          const crane_limits_t *limits, const crane_rate_limits_t *rates,
                                          const crane_obstacles_t *obstacles, int32_t intervals,
                                          crane_clearance_t *clearance, crane_diag_t *diag);

/**
 * At the request's tc: the paper's window, or the first feasible window of the overlap search's grid
 * (crane_plan_shortest_lift). CRANE_E_INFEASIBLE (diag: the last window's failing limit) when none is.
 */
crane_status_t crane_plan_lift_at(const crane_machine_t *machine, const crane_trajectory_request_t *request,
                                 crane_programme_t programme, crane_lift_t lift, const crane_limits_t *limits,
                                 const crane_rate_limits_t *rates, const crane_obstacles_t *obstacles, int32_t intervals,
                                 crane_lift_result_t *result, crane_diag_t *diag);

/**
 * The shortest cycle within every limit: amplitudes, setpoint rates (rates NULL: none), the obstacles'
 * clearance (obstacles NULL or count 0: none) - choosing the lift window and tc together.
 * CRANE_LIFT_PAPER: crane_plan_shortest_tc_programme plus the obstacles (bit for bit the same
 * result without them). CRANE_LIFT_OVERLAP: at each tc of the same scan-and-bisect search, the
 * programme's own (paper) lift is tried first, then the overlap's windows t_b/tc = 1/2, 1/2 + 1/32,
 * ..., 1 in that order; the first feasible one is kept (fixed counts: at most
 * (SCAN + 1 + BISECT) x 18 checks, no recursion). The paper's lift is among them, so the overlap's
 * tc is never longer than the paper's; result->lift says which won. Phase entry only: each
 * check is O(intervals) evaluations (docs/BENCHMARKS.md gives the instruction count).
 * Errors: as crane_plan_shortest_tc_programme; the obstacles' validation errors; "lift".
 */
crane_status_t crane_plan_shortest_lift(const crane_machine_t *machine, const crane_trajectory_request_t *request,
                                        crane_programme_t programme, crane_lift_t lift, const crane_limits_t *limits,
                                        const crane_rate_limits_t *rates, const crane_obstacles_t *obstacles,
                                        crane_real_t tc_min, crane_real_t tc_max, crane_real_t tolerance,
                                        int32_t intervals, crane_lift_result_t *result, crane_diag_t *diag);

/**
 * crane_plan_shortest_lift (options NULL or all zero: the same result bit for bit), choosing also the
 * shape options: the smooth programme's cost time unit among options->time_unit (the shortest cycle
 * wins; the first listed on a tie) and, with lift = CRANE_LIFT_CRUISE, the cruise lift: at each tc the
 * programme's own lift first, then cruise lifts at options->cruise_speed times the hoist limit with
 * blends t_a / t_b = 0.05, 0.05 + 0.45/16, ..., 0.5 (window t_b = zk / (v_c (1 - t_a / t_b)), at most tc;
 * the first feasible is kept; docs/MATH.md "The cruise lift"). Cost: one crane_plan_shortest_lift-sized
 * search per time unit tried. Errors: as crane_plan_shortest_lift; "time_unit", "cruise_speed", "lift".
 */
crane_status_t crane_plan_shortest_shape(const crane_machine_t *machine, const crane_trajectory_request_t *request,
                                         crane_programme_t programme, crane_lift_t lift, const crane_limits_t *limits,
                                         const crane_rate_limits_t *rates, const crane_obstacles_t *obstacles,
                                         const crane_shape_options_t *options, crane_real_t tc_min, crane_real_t tc_max,
                                         crane_real_t tolerance, int32_t intervals, crane_lift_result_t *result,
                                         crane_diag_t *diag);

#ifdef __cplusplus
}
#endif

#endif /* CRANEOPT_PLANNER_H */
