/*
 * craneruntime/program_types.h - the data the scan program reads and writes each cycle: phases,
 * causes, axes, the program configuration, the inputs and the outputs. Types only, no function:
 * every layer of the scan program (docs/RUNTIME.md "Layers") includes it.
 */
#ifndef CRANERUNTIME_PROGRAM_TYPES_H
#define CRANERUNTIME_PROGRAM_TYPES_H

#include <stdbool.h>
#include <stdint.h>

#include "craneopt/planner.h"
#include "craneruntime/feedback.h"
#include "craneruntime/shaper.h"
#include "craneruntime/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    CRANE_PHASE_WAIT_HANDOVER = 0,
    CRANE_PHASE_TRANSFER_TO_HOPPER = 1,
    CRANE_PHASE_DISCHARGE = 2,
    CRANE_PHASE_RETURN_TO_VESSEL = 3,
    CRANE_PHASE_HANDBACK = 4,
    CRANE_PHASE_SAFE_STOP = 5,
    CRANE_PHASE_FAULT = 6,
    CRANE_PHASE_COUNT = 7
} crane_phase_t;

/** Why the program left the automatic cycle (latched until the reset). */
typedef enum {
    CRANE_CAUSE_NONE = 0,
    CRANE_CAUSE_FEEDBACK_MISSING = 1, /**< a required feedback frame missing / E2E-invalid N cycles */
    CRANE_CAUSE_DRIVE_FAULT = 2,      /**< statusword Fault bit, error code != 0, or EMCY */
    CRANE_CAUSE_HEARTBEAT_LOST = 3,   /**< no heartbeat of a node for N cycles, or not operational */
    CRANE_CAUSE_SETPOINT_LIMIT = 4,   /**< a setpoint would leave its limit */
    CRANE_CAUSE_SETPOINT_RATE = 5,    /**< a setpoint would leave its rate limit */
    CRANE_CAUSE_STATUS_MISSING = 6,   /**< a drive status frame missing N cycles */
    CRANE_CAUSE_BUS_OFF = 7,          /**< the CAN controller is bus-off */
    CRANE_CAUSE_OPERATOR_STOP = 8,    /**< explicit stop command */
    CRANE_CAUSE_PLAN_ERROR = 9,       /**< the return trip could not be planned */
    CRANE_CAUSE_OVERRUN = 10,         /**< N consecutive overruns (executive) -> FAULT */
    CRANE_CAUSE_INTERNAL = 11,        /**< evaluation failed / non-finite value -> FAULT */
    CRANE_CAUSE_LOAD_CHANGE = 12,     /**< the payload mass changed during the transfer (load.h) */
    CRANE_CAUSE_LOAD_CELL = 13,       /**< the required load cell silent or stuck N cycles (load.h) */
    CRANE_CAUSE_COUNT = 14
} crane_cause_t;

/** Axes / CAN nodes the program talks to. */
typedef enum {
    CRANE_AXIS_TROLLEY = 0,
    CRANE_AXIS_SLEW = 1,
    CRANE_AXIS_LUFF = 2,
    CRANE_AXIS_HOIST = 3,
    CRANE_AXIS_ROPESENS = 4, /**< no drive: feedback and heartbeat only */
    CRANE_AXIS_COUNT = 5
} crane_axis_t;

typedef enum {
    CRANE_HOLD_ZERO = 0,  /**< force / torque ramps to zero at once */
    CRANE_HOLD_BRAKE = 1  /**< torque kept until the brake has closed, then ramped to zero */
} crane_hold_t;

typedef enum {
    CRANE_CMD_NONE = 0,
    CRANE_CMD_START = 1, /**< operator handover: declared start point and return point index */
    CRANE_CMD_RESET = 2, /**< explicit restart after SAFE_STOP / FAULT */
    CRANE_CMD_STOP = 3   /**< operator stop -> SAFE_STOP */
} crane_cmd_kind_t;

typedef struct {
    crane_cmd_kind_t kind;
    double x0;          /**< START: declared start point [m] (checked against the measured one) */
    double z0;
    uint32_t end_point; /**< START: return end point 0..CRANE_END_POINTS-1 */
} crane_operator_cmd_t;

#define CRANE_END_POINTS 3U

/** Load supervision and the measured mass (load.h, docs/RUNTIME.md "Load supervision"). All zero:
 *  no load cell, the configured masses (the default). */
typedef struct {
    bool supervise;            /**< [can] load_cell = required: RopeLoad expected, load supervised */
    bool measured;             /**< [cycle] mass_source = measured: plans with the estimated mass */
    double overload_factor;    /**< a start above this x the rated mass (crane.ini m) is refused */
    double change_tolerance;   /**< |mass in transfer - at the handover| above this x m: SAFE_STOP */
    uint32_t window_cycles;    /**< N: the estimate averages the last N scans, all at rest */
    uint32_t stuck_cycles;     /**< a reading unchanged this many scans while the rope moves */
    uint32_t wait_cycles;      /**< [cycle] load_wait: a start waits this long for the estimate */
} crane_load_config_t;

/** A phase time of CRANE_RT_TC_AUTO: plan.c searches the shortest tc that passes every check. */
#define CRANE_RT_TC_AUTO 0.0
/** [cycle] time_unit = auto: plan.c tries each of CRANE_RT_TIME_UNITS (plan.h). */
#define CRANE_RT_TIME_UNIT_AUTO (-1.0)

typedef struct {
    crane_machine_kind_t kind;
    crane_machine_t transfer_machine;  /**< full grab (mass m) */
    crane_machine_t return_machine;    /**< empty grab (mass empty_grab_mass) */
    crane_limits_t limits;
    double period;                     /**< [s] 0.001 .. 0.020 */
    double g;
    double hopper_x;                   /**< discharge point in the crane frame [m] */
    double hopper_z;
    double end_x[CRANE_END_POINTS];    /**< the three vessel end points [m] */
    double end_z[CRANE_END_POINTS];
    double transfer_tc;                /**< [s]; CRANE_RT_TC_AUTO: the shortest safe tc (plan.h) */
    double return_tc;                  /**< [s]; CRANE_RT_TC_AUTO as transfer_tc */
    crane_programme_t programme;       /**< [cycle] programme: the path's (paper = the default) */
    double utilisation_margin;         /**< tc = auto: fraction of every limit the plan may use */
    crane_lift_t lift;                 /**< [cycle] lift: the paper's (the default), overlap or cruise (plan.h) */
    double time_unit;                  /**< [cycle] time_unit [s], smooth only: 0 = the unit weights (1 s);
                                            CRANE_RT_TIME_UNIT_AUTO: each of CRANE_RT_TIME_UNITS */
    crane_obstacles_t obstacles;       /**< crane.ini [MACHINE.obstacles]; used with lift = overlap, cruise */
    double start_tolerance;            /**< |declared - measured| start point [m] */
    double rest_speed;                 /**< axis speeds below this count as rest at phase entry */
    uint32_t dwell_cycles;             /**< DISCHARGE */
    uint32_t handback_cycles;          /**< HANDBACK */
    uint32_t feedback_timeout_cycles;  /**< N: missing feedback -> SAFE_STOP */
    uint32_t status_timeout_cycles;
    uint32_t heartbeat_timeout_cycles;
    uint32_t ramp_cycles;              /**< R: ramp to the holding action */
    uint32_t brake_delay_cycles;       /**< B: brake closing time */
    uint32_t reset_timeout_cycles;     /**< drives must report fault-free within this after reset */
    double force_rate;                 /**< [N/s] trolley force rate limit */
    double torque_rate;                /**< [N m/s] jib and lever torque rate limit */
    double hoist_accel;                /**< [m/s^2] rope speed rate limit */
    crane_hold_t hold[CRANE_AXIS_COUNT];
    crane_feedback_config_t feedback;  /**< [control]: tracking feedback (docs/CONTROL.md) */
    crane_reference_t reference;       /**< [control] reference: the paper's path or a classic one */
    double friction_coeff;             /**< trolley travel resistance / wheel load [-] (feedforward) */
    double friction_viscous;           /**< trolley viscous resistance [N s/m] (feedforward) */
    double hoist_lag;                  /**< hoist speed loop's time constant [s]: the speed setpoint leads by it x l'' */
    double servo_bandwidth;            /**< trolley servo of the classic references [rad/s] */
    crane_load_config_t load;          /**< load cell, load supervision, mass source */
    uint32_t start_window_cycles;      /**< [cycle] start_window in scans (0: the last sample) */
    bool discharge_friction_aware;     /**< [control] discharge_hold = friction_aware */
} crane_program_config_t;

typedef struct {
    bool valid;        /**< a frame arrived this cycle and passed E2E + range checks */
    double position;   /**< m or rad */
    double velocity;   /**< m/s or rad/s */
} crane_axis_input_t;

typedef struct {
    bool received;          /**< status frame this cycle (valid) */
    uint16_t status_word;
    uint16_t error_code;
    bool emcy;              /**< an EMCY frame with error code != 0 arrived */
    bool heartbeat;         /**< heartbeat frame this cycle */
    uint8_t nmt_state;
    bool cia402_timeout;    /**< profile cia402: the drive has not reached the state asked of it in its bound */
} crane_node_input_t;

/** Everything the program reads in one cycle. */
typedef struct {
    crane_axis_input_t axis[CRANE_AXIS_COUNT]; /**< ROPESENS: position = angle_x [rad] */
    bool rope_angle_valid;                     /**< the sensor's own Valid bit */
    crane_node_input_t node[CRANE_AXIS_COUNT];
    crane_operator_cmd_t cmd;
    bool bus_off;
    bool overrun_fault;                        /**< executive: N consecutive overruns */
    bool load_valid;                           /**< RopeLoad arrived this cycle, E2E and range ok, Valid */
    double load_force;                         /**< its rope force [N] */
} crane_program_inputs_t;

/** Event of one cycle (phase change or fault), for the events channel. */
typedef struct {
    bool phase_changed;
    crane_phase_t from;
    crane_phase_t to;
    crane_cause_t cause;
    int32_t detail;            /**< axis index, status code or limit index (cause dependent) */
    bool rejected;             /**< a command was rejected (see text) */
    bool planning;             /**< the next phase's planning state began this scan (text says which;
                                    outputs.planning while it runs, plan.h) */
    bool waiting;              /**< a start began to wait for the load cell's estimate this scan
                                    ([cycle] load_wait, program_start.c) */
    const char *text;          /**< static string */
    crane_diag_t why;          /**< what failed: field, value and allowed range (field NULL: none);
                                    the executive and telemetry append it to the text */
} crane_program_event_t;

/** Everything the program writes in one cycle (the CAN mapping encodes it). */
typedef struct {
    uint8_t mode;              /**< CRANE_MODE_* of cranecan/codec.h */
    bool enable;
    bool fault_reset;
    bool brake_release;
    uint8_t phase;
    uint16_t tick;
    double effort[CRANE_AXIS_COUNT]; /**< force [N] or torque [N m] per axis: TROLLEY F_d, SLEW M_A,
                                          LUFF M_B; 0 for an axis without an effort setpoint */
    uint8_t hoist_mode;        /**< CRANE_HOIST_* */
    double hoist_length;       /**< [m] */
    double hoist_speed;        /**< [m/s] */
    /* reference and measurement, for telemetry */
    double t_phase;            /**< time since phase entry [s] */
    double ref_x;              /**< payload reference [m] */
    double ref_z;
    double ref_psi;            /**< rope angle reference [rad] */
    double meas_x;             /**< payload from feedback [m] */
    double meas_z;
    double fb_correction;      /**< feedback: horizontal force correction at the suspension [N] */
    double load_mass;          /**< the load cell's payload mass, moving mean over the window [kg]
                                    (0 without a required load cell) */
    bool load_mass_valid;      /**< load_mass is an estimate a start or the return's plan would take
                                    (load.h crane_load_estimate: a full window at rest, the cell live) */
    bool planning;             /**< the next phase is being planned (plan.h, the planning state): the
                                    phase waits, the machine holds */
    crane_program_event_t event;
} crane_program_outputs_t;

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_PROGRAM_TYPES_H */
