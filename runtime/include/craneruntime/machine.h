/*
 * craneruntime/machine.h - the machine descriptor: everything the scan program knows about one
 * kind of crane, as one const struct chosen once at start-up (crane_program_init, from the
 * configured machine kind). The sequencer (program.c), the supervision and the planner only ever
 * read a descriptor; none of them asks which machine it drives. docs/EXTENDING.md walks through
 * adding one.
 *
 * A descriptor holds
 *   axes        which axes the machine has (required: feedback, status and heartbeat supervised and
 *               their frames expected on the bus; drive: a setpoint frame, status word and EMCY;
 *               effort: the setpoint is effort[axis], with its limit, wire range and rate limit);
 *   kinematics  the payload from the measured axes, and the planned setpoint of one tick mapped to
 *               the outputs and to the control law's reference (eval);
 *   control law phase entry (prepare: before the tick-grid check; finish: after it, with the
 *               phase's rope range, e.g. the gain table), the per-tick correction, and whether the
 *               law closes a position loop by itself (then the return starts from the held
 *               reference and HANDBACK starts with an active hold);
 *   CAN         its frame set follows from the axes: the CAN mapping (canmap.c) expects the frames
 *               of the required axes and sends one setpoint frame per drive.
 * Pure data and pure functions: no I/O, no heap.
 */
#ifndef CRANERUNTIME_MACHINE_H
#define CRANERUNTIME_MACHINE_H

#include <stdbool.h>
#include <stdint.h>

#include "craneruntime/program_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Which configured rate limit applies to an effort setpoint. */
typedef enum {
    CRANE_RT_RATE_FORCE = 0,  /**< safety.force_rate [N/s] */
    CRANE_RT_RATE_TORQUE = 1  /**< safety.torque_rate [N m/s] */
} crane_rt_rate_t;

typedef struct {
    bool required;       /**< feedback, status (drives) and heartbeat supervised; frames expected */
    bool drive;          /**< a drive: setpoint frame, status word, EMCY */
    bool effort;         /**< its setpoint is effort[axis] (force or torque) */
    bool static_load;    /**< the effort carries a static load at rest: its rate is not checked on
                              the first tick after the manual handover (bumpless is the drive's job) */
    crane_limit_t limit; /**< its effort limit in crane_limits_t (effort axes only) */
    double wire_max;     /**< wire range of the effort setpoint, +- (effort axes only) */
    crane_rt_rate_t rate;
} crane_rt_axis_desc_t;

/** What a phase entry solves; committed to the program only when all of it succeeded. */
typedef struct {
    crane_trajectory_t traj;
    crane_shaped_move_t move; /**< the phase's classic reference (reference != optimal) */
} crane_rt_plan_t;

/** The control law's state across ticks. */
typedef struct {
    crane_feedback_t fb;  /**< tracking feedback: gain table and loop state */
    crane_fb_ref_t ref;   /**< reference of the current tick */
    double hold_weight;   /**< 0..1: the friction-aware DISCHARGE hold's fade of the correction */
} crane_rt_law_t;

typedef struct crane_rt_machine crane_rt_machine_t;

struct crane_rt_machine {
    const char *name;                            /**< "bridge", "harbour", ... (logs) */
    crane_rt_axis_desc_t axis[CRANE_AXIS_COUNT];
    uint32_t payload_needs;  /**< bit per axis: seen once before the payload is computed */
    bool closed_loop;        /**< the law closes a position loop whatever [control] feedback says */
    bool sway_feedback;      /**< [control] feedback = on is offered */
    bool classic_references; /**< [control] reference = trapezoid | zv | zvd is offered */
    const char *feedback_refusal; /**< diag field when feedback is configured but not offered */
    /** Cross-field checks of this machine's own configuration (NULL: none). */
    crane_rt_status_t (*config_check)(const crane_program_config_t *cfg, crane_diag_t *diag);
    /** Payload from the measured axes and the rope angle psi. */
    crane_rt_status_t (*payload)(const crane_program_config_t *cfg, const crane_axis_input_t *axes, double psi,
                                 double *x, double *z);
    /** Phase entry, before the tick-grid check: plan->traj is solved; fills the rest of plan
     *  (NULL: nothing to do). meas/seen: the last valid measurement per axis. */
    crane_rt_status_t (*prepare)(const crane_program_config_t *cfg, const crane_machine_t *params,
                                 const crane_axis_input_t *meas, const bool *seen, crane_rt_plan_t *plan,
                                 crane_diag_t *diag);
    /** One tick of the planned phase at t: effort[], hoist and reference outputs; the control law's
     *  reference when ref != NULL. Returns lib's status (CRANE_OK). */
    crane_status_t (*eval)(const crane_program_config_t *cfg, const crane_machine_t *params,
                           const crane_rt_plan_t *plan, double t, crane_program_outputs_t *out,
                           crane_fb_ref_t *ref);
    /** Phase entry, after the tick-grid check, with the planned rope range (NULL: nothing). */
    crane_rt_status_t (*finish)(const crane_program_config_t *cfg, const crane_machine_t *params,
                                const crane_rt_plan_t *plan, double lmin, double lmax, crane_rt_law_t *law);
    /** Per tick: the law's correction added to the evaluated outputs (law->ref is this tick's). */
    void (*correct)(const crane_program_config_t *cfg, const crane_machine_t *params, crane_rt_law_t *law,
                    const crane_axis_input_t *meas, crane_program_outputs_t *out);
};

/** The two machines of lib/ (machine_bridge.c, machine_harbour.c). */
extern const crane_rt_machine_t crane_rt_machine_bridge;
extern const crane_rt_machine_t crane_rt_machine_harbour;

/** The effort limit of an effort axis: the configured drive limit or the wire range, the smaller. */
double crane_rt_effort_limit(const crane_program_config_t *cfg, const crane_rt_axis_desc_t *axis);

/** The configured rate limit of an effort axis [N/s or N m/s]. */
double crane_rt_effort_rate(const crane_program_config_t *cfg, const crane_rt_axis_desc_t *axis);

/** The reference and hoist outputs every machine takes from lib's setpoint of one tick. The hoist
 *  speed setpoint is the planned rope speed, led by [control] hoist_lag times the planned rope
 *  acceleration (v = l' + hoist_lag l'', docs/CONTROL.md "Hoist lag"); hoist_lag = 0: l' exactly. */
void crane_rt_payload_outputs(const crane_program_config_t *cfg, const crane_setpoint_t *sp,
                              const crane_rope_state_t *rope, crane_program_outputs_t *out);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_MACHINE_H */
