/*
 * craneruntime/program.h - the PLC program of crane-runtime: cycle-phase state machine, safety
 * reactions and setpoint generation. Pure: no I/O, no clock, no heap; one call per scan cycle.
 * The top layer of the scan program (docs/RUNTIME.md "Layers"): what it drives is a machine
 * descriptor (craneruntime/machine.h), chosen once by crane_program_init.
 *
 *   crane_program_init(program, config)          once, validates the configuration
 *   crane_program_step(program, inputs, outputs) every cycle: inputs in, setpoints + events out
 *
 * Time inside the program is cycle * period (virtual time), in both time bases of the executive,
 * so a run is reproducible bit for bit for the same input sequence.
 *
 * Phases (docs/RUNTIME.md has the diagram and the reaction-time table):
 *   WAIT_HANDOVER -> (start command, plan ok) -> TRANSFER_TO_HOPPER -> (t >= tc) -> DISCHARGE
 *   -> (dwell) -> RETURN_TO_VESSEL -> (t >= tc) -> HANDBACK -> (handback_cycles) -> WAIT_HANDOVER
 *   With [control] feedback = on (docs/CONTROL.md) the automatic phases add the tracking feedback's
 *   correction to the feedforward, and HANDBACK (entered from RETURN_TO_VESSEL) starts with
 *   hold_cycles of active position hold and sway damping about the end point (drives enabled, every
 *   supervision and output check active) before its handback_cycles of manual hold.
 *   any phase -> SAFE_STOP (feedback missing, drive fault, heartbeat lost, setpoint limit/rate,
 *   bus off, operator stop, return plan error) or FAULT (overrun fault, internal error);
 *   SAFE_STOP / FAULT -> (explicit reset command, communication healthy, drives fault free)
 *   -> HANDBACK.
 * Coefficients are solved once at each phase entry (crane_trajectory_solve + crane_plan_check +
 * a tick-grid check of the values that will actually be sent); per tick the program only
 * evaluates (crane_machine_eval, CRANE_SIDE_RIGHT). No NaN and no value beyond a limit is ever
 * written to the outputs: outputs are checked before they leave crane_program_step.
 */
#ifndef CRANERUNTIME_PROGRAM_H
#define CRANERUNTIME_PROGRAM_H

#include <stdbool.h>
#include <stdint.h>

#include "craneruntime/load.h"
#include "craneruntime/machine.h"
#include "craneruntime/plan.h"
#include "craneruntime/program_types.h"
#include "craneruntime/supervision.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Scans the handover window ([cycle] start_window) holds at most: 1.28 s at the 10 ms scan. */
#define CRANE_RT_START_WINDOW_MAX 128U

/** Program state. Treat as private. */
typedef struct {
    crane_program_config_t cfg;
    const crane_rt_machine_t *machine; /**< chosen once at init; the sequencer only reads it */
    crane_phase_t phase;
    crane_cause_t cause;
    uint64_t cycle;
    uint64_t entry_cycle;
    crane_rt_plan_t plan;              /**< the current phase's path and classic reference */
    crane_rt_plan_search_t search;     /**< the next phase's planning state (tc = auto, lift = overlap) */
    const crane_machine_t *active_machine; /**< the parameter set of the plan (full / empty grab) */
    uint32_t end_point;
    crane_rt_supervision_t sv;
    bool reset_pending;
    uint64_t reset_cycle;
    crane_program_outputs_t last;      /**< the last outputs sent */
    crane_program_outputs_t stop_from; /**< outputs at SAFE_STOP entry (ramp start) */
    double meas_x;
    double meas_z;
    crane_rt_law_t law;                /**< the control law's state */
    bool hold_active;                  /**< HANDBACK: active position hold + sway damping */
    double ff_prev[CRANE_AXIS_COUNT];  /**< the last automatic tick's feedforward effort */
    double ff_entry[CRANE_AXIS_COUNT]; /**< the return's last feedforward (HANDBACK's hold entry) */
    uint32_t hold_cycles_used;         /**< HANDBACK: cycles of active hold before the manual hold */
    crane_load_t load;                 /**< the load cell's mass estimate and supervision */
    crane_machine_t measured_transfer; /**< mass_source = measured: the transfer's parameters */
    crane_machine_t measured_return;   /**< ... and the return's, each with the estimated mass */
    double win_x[CRANE_RT_START_WINDOW_MAX]; /**< payload of the last scans at rest (ring) */
    double win_z[CRANE_RT_START_WINDOW_MAX];
    uint32_t win_count;                /**< samples in the ring, at most start_window_cycles */
    uint32_t win_next;                 /**< ring index of the next sample */
    bool start_wait;                   /**< a start waits for the load cell's estimate (load_wait) */
    uint64_t start_wait_cycle;         /**< the scan its wait began */
    crane_operator_cmd_t start_cmd;    /**< the waiting start's command */
} crane_program_t;

/** The start admission's verdict (crane_rt_start_admit). */
typedef enum {
    CRANE_RT_ADMIT_REFUSED = 0, /**< refused: out's event says why */
    CRANE_RT_ADMIT_WAIT = 1,    /**< waiting for the load cell's estimate ([cycle] load_wait) */
    CRANE_RT_ADMIT_OK = 2       /**< admitted: plan the transfer from (x0, z0) with mass */
} crane_rt_admit_t;

/** The descriptor of a configured machine kind; NULL for an unknown kind. The only place that
 *  maps the kind to a machine (program_check.c). */
const crane_rt_machine_t *crane_rt_machine_of(crane_machine_kind_t kind);

/** Axes whose feedback, status and heartbeat are required for the machine (its descriptor). */
bool crane_program_axis_required(crane_machine_kind_t kind, crane_axis_t axis);

/** Checks the configuration's cross-field consistency (the INI layer checks ranges first) for the
 *  machine of cfg->kind. */
crane_rt_status_t crane_program_config_check(const crane_program_config_t *cfg, crane_diag_t *diag);

/** The same for a given machine descriptor. */
crane_rt_status_t crane_rt_program_config_check(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                                crane_diag_t *diag);

/** Checks the configuration and starts in WAIT_HANDOVER, for the machine of cfg->kind. */
crane_rt_status_t crane_program_init(crane_program_t *program, const crane_program_config_t *cfg,
                                     crane_diag_t *diag);

/** The same for a given machine descriptor (a machine of the tests, docs/EXTENDING.md). */
crane_rt_status_t crane_rt_program_init_machine(crane_program_t *program, const crane_program_config_t *cfg,
                                                const crane_rt_machine_t *machine, crane_diag_t *diag);

/** One scan cycle. Always writes safe outputs, even when it returns an error. */
crane_rt_status_t crane_program_step(crane_program_t *program, const crane_program_inputs_t *in,
                                     crane_program_outputs_t *out);

/**
 * Payload position from the measured machine state (rope angle psi), by the kinematics of the
 * machine of cfg->kind: bridge from trolley position and rope length, harbour from jib and lever
 * angles and rope length.
 */
crane_rt_status_t crane_program_payload_from_feedback(const crane_program_config_t *cfg,
                                                      const crane_axis_input_t *axes, double psi,
                                                      double *x, double *z);

/** The handover window ([cycle] start_window), for the sequencer: one scan's payload in (emptied by
 *  any scan not at rest or without a payload); the mean over the full window (false while not full;
 *  the window off: the last sample). */
void crane_rt_window_update(crane_program_t *p, bool payload_ok);
bool crane_rt_payload_estimate(const crane_program_t *p, double *x, double *z);

/**
 * The start's admission in WAIT_HANDOVER (program_start.c, docs/RUNTIME.md "The start's wait for
 * the load cell"): health, rope angle, end point, rest, the handover window, the declared start
 * point, then the load cell. A start before the mass estimate is ready, the cell live, waits for
 * it up to [cycle] load_wait (the sequencer re-offers the remembered command every scan): then it
 * is admitted, or refused naming the load cell and the wait. ADMIT_OK: *x0, *z0 the start point,
 * *mass the estimate (0 without a load cell). Refusal: out->event rejected with text and why.
 */
crane_rt_admit_t crane_rt_start_admit(crane_program_t *p, const crane_operator_cmd_t *cmd, bool rope_angle_valid,
                                      crane_program_outputs_t *out, double *x0, double *z0, double *mass);

const char *crane_phase_name(crane_phase_t phase);
const char *crane_cause_name(crane_cause_t cause);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_PROGRAM_H */
