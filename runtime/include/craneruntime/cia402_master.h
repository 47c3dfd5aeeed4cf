/**
 * @file cia402_master.h
 * The runtime as the CiA 402 master of its drives ([can] profile = cia402, docs/CAN.md "Profile
 * cia402"): per drive, the controlword that moves it from the state its statusword shows towards
 * the state the program's outputs ask for, the supervision of that wait, and the one conversion
 * between the program's force / torque and the drive's target torque 0x6071 in per-mille of its
 * rated torque 0x6076 (crane.ini [bridge.trolley_drive], [harbour.jib_drive], [harbour.lever_drive]).
 *
 * Pure C11, no OS, no heap.
 */
#ifndef CRANERUNTIME_CIA402_MASTER_H
#define CRANERUNTIME_CIA402_MASTER_H

#include <stdbool.h>
#include <stdint.h>

#include "craneruntime/program_types.h"

/** The drive states of CiA 402, decoded from the statusword 0x6041. */
typedef enum {
    CRANE_CIA402_NOT_READY = 0,
    CRANE_CIA402_SWITCH_ON_DISABLED,
    CRANE_CIA402_READY,
    CRANE_CIA402_SWITCHED_ON,
    CRANE_CIA402_OPERATION_ENABLED,
    CRANE_CIA402_QUICK_STOP_ACTIVE,
    CRANE_CIA402_FAULT_REACTION,
    CRANE_CIA402_FAULT
} crane_cia402_state_t;

/** What the program asks of a drive this scan. */
typedef enum {
    CRANE_CIA402_WANT_READY = 0,   /**< ready to switch on: program disabled (power stage off, brake) */
    CRANE_CIA402_WANT_SWITCHED_ON, /**< switched on: brake applied, no torque, ready for one command */
    CRANE_CIA402_WANT_ENABLED,     /**< operation enabled: brake released, the target followed */
    CRANE_CIA402_WANT_QUICK_STOP   /**< quick stop active: the drive's own stop ramp (the hoist's SAFE_STOP ramp) */
} crane_cia402_want_t;

/* Controlword 0x6040 commands (CiA 402 "device control commands"). */
#define CRANE_CIA402_CW_DISABLE_VOLTAGE ((uint16_t)0x0000U)
#define CRANE_CIA402_CW_QUICK_STOP ((uint16_t)0x0002U)
#define CRANE_CIA402_CW_SHUTDOWN ((uint16_t)0x0006U)
#define CRANE_CIA402_CW_SWITCH_ON ((uint16_t)0x0007U)
#define CRANE_CIA402_CW_ENABLE_OPERATION ((uint16_t)0x000FU)
#define CRANE_CIA402_CW_FAULT_RESET ((uint16_t)0x0080U)

/** The master's view of one drive. */
typedef struct {
    uint16_t statusword;  /**< the last one received */
    bool seen;            /**< a statusword has been received */
    uint16_t controlword; /**< the one sent last */
    crane_cia402_want_t want;
    uint32_t waiting;     /**< scans since `want` was set and not yet shown by the statusword */
    bool timed_out;       /**< waiting reached the bound: the drive refused (supervision's drive fault) */
} crane_cia402_drive_t;

/** A torque drive's conversion: effort = per-mille / 1000 * rated_torque * ratio. */
typedef struct {
    double ratio;         /**< gear_ratio / radius (a force, trolley) or gear_ratio (a torque, jib and lever) */
    double rated_torque;  /**< [N m] 0x6076 */
    uint32_t max_torque;  /**< [per-mille] 0x6072, <= 32767 */
} crane_cia402_scale_t;

/** The state a statusword shows (CiA 402's mask / value table). */
crane_cia402_state_t crane_cia402_state_of(uint16_t statusword);

/** "switch on disabled", ...; "?" for a value outside the enumeration. Never NULL. */
const char *crane_cia402_state_name(crane_cia402_state_t state);

/**
 * The controlword for a drive in `state` when the program wants `want`: one CiA 402 transition at a
 * time towards it (shutdown, switch on, enable operation, disable operation, quick stop, disable
 * voltage to leave quick stop). In fault: the fault reset (bit 7) when `fault_reset` and the last
 * controlword had bit 7 clear (a rising edge), otherwise 0 (disable voltage: stays in fault).
 */
uint16_t crane_cia402_controlword(crane_cia402_state_t state, crane_cia402_want_t want, bool fault_reset,
                                  uint16_t last_controlword);

/** What the program's outputs ask of a drive (hoist: the hoist's mode decides). */
crane_cia402_want_t crane_cia402_want_of(const crane_program_outputs_t *out, bool hoist);

/** True when `state` is the state `want` asks for. */
bool crane_cia402_reached(crane_cia402_state_t state, crane_cia402_want_t want);

/**
 * One scan of one drive: the controlword to send (into *controlword, and d->controlword), the wait's
 * supervision: d->timed_out once `want` has not shown for `bound` scans (counted from the scan it was
 * first asked; a statusword not yet seen counts as not shown). CRANE_RT_E_NULL / CRANE_RT_E_CONFIG
 * (bound 0).
 */
int32_t crane_cia402_drive_step(crane_cia402_drive_t *d, crane_cia402_want_t want, bool fault_reset, uint32_t bound,
                                uint16_t *controlword);

/** A statusword received for the drive. CRANE_RT_E_NULL. */
int32_t crane_cia402_drive_status(crane_cia402_drive_t *d, uint16_t statusword);

/**
 * Checks and sets a scale. CRANE_RT_E_CONFIG: ratio or rated torque not finite and > 0, max torque
 * 0 or above INT16's 32767.
 */
int32_t crane_cia402_scale_init(crane_cia402_scale_t *s, double ratio, double rated_torque, uint32_t max_torque);

/**
 * The target torque of an effort (force [N] / torque [N m]), rounded to the per-mille step.
 * CRANE_RT_E_RANGE: not finite, or beyond +-max_torque (never clamped). CRANE_RT_E_NULL.
 */
int32_t crane_cia402_per_mille(const crane_cia402_scale_t *s, double effort, int16_t *per_mille);

/** The effort of a torque in per-mille (the plant's and a monitor's inverse). 0 for a NULL scale. */
double crane_cia402_effort(const crane_cia402_scale_t *s, int32_t per_mille);

#endif
