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
 * joints 0, tau and tc, where the drive force and torques step. With 2000 intervals the sampled peak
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
    CRANE_LIMIT_COUNT = 7
} crane_limit_t;

/** Maximum of each limited quantity; the entries that do not apply to the machine are ignored. */
typedef struct {
    crane_real_t max[CRANE_LIMIT_COUNT];
} crane_limits_t;

/** Peak absolute value of each quantity over a transfer, and when it occurs. */
typedef struct {
    crane_real_t value[CRANE_LIMIT_COUNT];
    crane_real_t time[CRANE_LIMIT_COUNT];
} crane_peaks_t;

/** Everything one tick produces. */
typedef struct {
    crane_payload_state_t payload;
    crane_bridge_setpoint_t bridge;   /**< valid for the bridge */
    crane_harbour_setpoint_t harbour; /**< valid for the harbour crane */
} crane_setpoint_t;

typedef struct {
    crane_real_t tc;           /**< shortest feasible transfer time found [s] */
    crane_limit_t binding;     /**< the limit with the highest utilisation at tc */
    crane_real_t utilisation;  /**< peak / limit of the binding limit (<= 1 - CRANE_LIMIT_MARGIN) */
    crane_peaks_t peaks;       /**< peaks at tc */
} crane_tc_result_t;

/** Name of a limit as used in diagnostics and the CLI ("trolley_speed" style, machine-neutral). */
const char *crane_limit_name(crane_limit_t limit);

/** True when the limit applies to the machine kind. */
bool crane_limit_applies(crane_machine_kind_t kind, crane_limit_t limit);

crane_status_t crane_machine_validate(const crane_machine_t *machine, crane_diag_t *diag);

/** Validates the limits that apply to the machine: each finite and > 0. */
crane_status_t crane_limits_validate(const crane_machine_t *machine, const crane_limits_t *limits,
                                     crane_diag_t *diag);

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

#ifdef __cplusplus
}
#endif

#endif /* CRANEOPT_PLANNER_H */
