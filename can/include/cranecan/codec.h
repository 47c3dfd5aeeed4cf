/**
 * @file codec.h
 * @brief Physical values <-> CAN frames for the crane catalogue, with E2E.
 *
 * All values are SI (m, m/s, rad, rad/s, N, N m). Bit placement and scaling are
 * the cantools-generated code from can/crane.dbc; this layer adds E2E protection,
 * range enforcement and per-reason accounting. The functions below are generated
 * from the DBC too (can/gen/gen_can.py, one pair per CodecGroup; docs/CAN.md,
 * "Generated code"); this header states their types by hand, so a DBC change that
 * would change the API fails to compile instead of drifting.
 *
 * Encoding never clamps: a value outside the DBC range (or NaN/inf) fails with
 * CRANE_CAN_ERR_RANGE and tx->bad_signal names the signal ("HoistSetpoint.Speed").
 * Decoding rejects, with a reason that is also counted in rx->counters: unknown
 * identifier, extended/remote frame, wrong DLC, E2E failures, raw value outside
 * the DBC range. A rejected frame's values are never written to the output.
 *
 * No heap, no I/O, no clock: contexts are plain structs owned by the caller.
 */
#ifndef CRANECAN_CODEC_H
#define CRANECAN_CODEC_H

#include <stdbool.h>
#include <stdint.h>

#include "cranecan/catalogue.h"
#include "cranecan/e2e.h"
#include "cranecan/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- physical values ------------------------------------------------------- */

/** Command.Mode */
#define CRANE_MODE_DISABLED   (0U)
#define CRANE_MODE_MANUAL     (1U)
#define CRANE_MODE_AUTOMATIC  (2U)
#define CRANE_MODE_QUICK_STOP (3U)

/** HoistSetpoint.Mode */
#define CRANE_HOIST_HOLD   (0U)
#define CRANE_HOIST_LENGTH (1U)
#define CRANE_HOIST_SPEED  (2U)

typedef struct {
    uint8_t mode;         /**< CRANE_MODE_* */
    bool enable;
    bool fault_reset;
    bool brake_release;
    uint8_t phase;        /**< runtime cycle phase, opaque to the drives */
    uint16_t tick;        /**< controller cycle number mod 65536 */
} crane_command_t;

typedef struct {
    double force_n;       /**< TrolleySetpoint.Force, +-200 kN */
} crane_trolley_setpoint_t;

/** SlewSetpoint (jib torque M_A) or LuffSetpoint (M_B). */
typedef struct {
    double torque_nm;     /**< +-20 MN m */
} crane_torque_setpoint_t;

typedef struct {
    uint8_t mode;         /**< CRANE_HOIST_* */
    double length_m;      /**< 0..60 m, used in CRANE_HOIST_LENGTH */
    double speed_mps;     /**< +-5 m/s, positive pays out; used in CRANE_HOIST_SPEED */
} crane_hoist_setpoint_t;

/** TrolleyFeedback (m, m/s), SlewFeedback and LuffFeedback (rad, rad/s),
 *  HoistFeedback (rope length m, rope speed m/s). */
typedef struct {
    double position;
    double velocity;
} crane_axis_feedback_t;

typedef struct {
    bool valid;
    double angle_x_rad;   /**< +-0.5 rad, trolley-travel / jib-radial plane */
    double angle_y_rad;   /**< +-0.5 rad, perpendicular plane */
} crane_rope_angle_t;

/** RopeLoad: the load cell on the rope sensor (node 6 TPDO2). */
typedef struct {
    bool valid;
    double force_n;       /**< rope force 0..600 kN, 10 N resolution */
} crane_rope_load_t;

/** TrolleyStatus, SlewStatus, LuffStatus, HoistStatus. */
typedef struct {
    uint16_t status_word; /**< CiA 402 0x6041 */
    int8_t mode_display;  /**< CiA 402 0x6061 (10 = cyclic synchronous torque) */
    uint16_t error_code;  /**< CiA 402 0x603F */
} crane_drive_status_t;

typedef struct {
    uint16_t error_code;     /**< CiA 301 emergency error code */
    uint8_t error_register;  /**< CiA 301 0x1001 */
    uint16_t crane_fault;
    uint32_t detail;         /**< 24 bits */
} crane_emcy_t;

/** OperatorCommand.Kind (the runtime's crane_cmd_kind_t) */
#define CRANE_OPERATOR_START (1U)
#define CRANE_OPERATOR_RESET (2U)
#define CRANE_OPERATOR_STOP  (3U)

/** OperatorCommand 0x187 (operator panel, node 7): event-triggered, one frame per command. */
typedef struct {          /* in the DBC's signal order (crane_encode_values initialises it so) */
    uint8_t kind;         /**< CRANE_OPERATOR_* */
    double x0;            /**< start: declared start point [m], +-1000 m, 1 mm steps */
    uint8_t end_point;    /**< start: return end point index 0..2 */
    double z0;            /**< [m], +-200 m */
} crane_operator_command_t;

/* ---- contexts ---------------------------------------------------------------- */

/** Transmit side: one alive counter per message. */
typedef struct {
    crane_e2e_tx_state_t e2e[CRANE_MSG_COUNT];
    const char *bad_signal;  /**< set when an encode fails with CRANE_CAN_ERR_RANGE */
} crane_tx_t;

/** Rejected (and accepted) frames by reason. */
typedef struct {
    uint32_t accepted;
    uint32_t unknown_id;
    uint32_t wrong_format;   /**< extended or remote frames */
    uint32_t wrong_dlc;
    uint32_t wrong_crc;
    uint32_t repeated;
    uint32_t wrong_sequence;
    uint32_t out_of_range;
    uint32_t wrong_message;  /**< caller passed a frame to the wrong decoder */
    uint32_t no_new_data;    /**< cycles without a frame (crane_rx_no_new_data) */
    uint32_t lost;           /**< frames missing inside accepted counter gaps */
} crane_rx_counters_t;

/** Receive side: E2E state per message plus the counters. */
typedef struct {
    crane_e2e_config_t cfg;
    crane_e2e_rx_state_t e2e[CRANE_MSG_COUNT];
    crane_rx_counters_t counters;
    crane_e2e_status_t last_e2e;  /**< E2E result of the last protected frame */
    const char *bad_signal;       /**< set when a decode fails with CRANE_CAN_ERR_RANGE */
} crane_rx_t;

/** Defaults: max_delta 2 (one lost frame tolerated), max_no_new_data 10. */
int32_t crane_tx_init(crane_tx_t *tx);
int32_t crane_rx_init(crane_rx_t *rx, const crane_e2e_config_t *cfg /* NULL = defaults */);

/* ---- encode: values in, complete frame (id, dlc, counter, CRC) out -------------- */
/* Every encoder returns CRANE_CAN_OK, CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_RANGE or
 * CRANE_CAN_ERR_WRONG_MESSAGE (msg is not of this layout). The frame is written only
 * on success, and the alive counter advances only on success. */

int32_t crane_encode_command(crane_tx_t *tx, const crane_command_t *v, crane_can_frame_t *out);
int32_t crane_encode_trolley_setpoint(crane_tx_t *tx, const crane_trolley_setpoint_t *v,
                                      crane_can_frame_t *out);
/** msg: CRANE_MSG_SLEW_SETPOINT or CRANE_MSG_LUFF_SETPOINT */
int32_t crane_encode_torque_setpoint(crane_tx_t *tx, crane_msg_t msg, const crane_torque_setpoint_t *v,
                                     crane_can_frame_t *out);
int32_t crane_encode_hoist_setpoint(crane_tx_t *tx, const crane_hoist_setpoint_t *v, crane_can_frame_t *out);
/** msg: CRANE_MSG_{TROLLEY,SLEW,LUFF,HOIST}_FEEDBACK */
int32_t crane_encode_axis_feedback(crane_tx_t *tx, crane_msg_t msg, const crane_axis_feedback_t *v,
                                   crane_can_frame_t *out);
int32_t crane_encode_rope_angle(crane_tx_t *tx, const crane_rope_angle_t *v, crane_can_frame_t *out);
int32_t crane_encode_rope_load(crane_tx_t *tx, const crane_rope_load_t *v, crane_can_frame_t *out);
/** msg: CRANE_MSG_{TROLLEY,SLEW,LUFF,HOIST}_STATUS */
int32_t crane_encode_drive_status(crane_tx_t *tx, crane_msg_t msg, const crane_drive_status_t *v,
                                  crane_can_frame_t *out);
/** counter: 1..240 (CiA 301) */
int32_t crane_encode_sync(uint8_t counter, crane_can_frame_t *out);
/** msg: CRANE_MSG_HEARTBEAT_*; nmt_state 0..127 */
int32_t crane_encode_heartbeat(crane_msg_t msg, uint8_t nmt_state, crane_can_frame_t *out);
/** msg: CRANE_MSG_EMCY_* */
int32_t crane_encode_emcy(crane_msg_t msg, const crane_emcy_t *v, crane_can_frame_t *out);
int32_t crane_encode_operator_command(crane_tx_t *tx, const crane_operator_command_t *v, crane_can_frame_t *out);

/* ---- decode: frame in, checked values out --------------------------------------- */
/* Every decoder validates format, DLC, E2E (updating the message's E2E state),
 * then the DBC range of every signal, and counts the outcome. Returns CRANE_CAN_OK
 * or the first failing reason: CRANE_CAN_ERR_NULL, _UNKNOWN_ID, _WRONG_MESSAGE,
 * _FORMAT, _DLC, _E2E_CRC, _E2E_REPEATED, _E2E_SEQUENCE, _RANGE. *msg (optional,
 * may be NULL) receives the message index once the identifier is known. */

int32_t crane_decode_command(crane_rx_t *rx, const crane_can_frame_t *f, crane_command_t *v);
int32_t crane_decode_trolley_setpoint(crane_rx_t *rx, const crane_can_frame_t *f,
                                      crane_trolley_setpoint_t *v);
int32_t crane_decode_torque_setpoint(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t *msg,
                                     crane_torque_setpoint_t *v);
int32_t crane_decode_hoist_setpoint(crane_rx_t *rx, const crane_can_frame_t *f, crane_hoist_setpoint_t *v);
int32_t crane_decode_axis_feedback(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t *msg,
                                   crane_axis_feedback_t *v);
int32_t crane_decode_rope_angle(crane_rx_t *rx, const crane_can_frame_t *f, crane_rope_angle_t *v);
int32_t crane_decode_rope_load(crane_rx_t *rx, const crane_can_frame_t *f, crane_rope_load_t *v);
int32_t crane_decode_drive_status(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t *msg,
                                  crane_drive_status_t *v);
int32_t crane_decode_sync(crane_rx_t *rx, const crane_can_frame_t *f, uint8_t *counter);
int32_t crane_decode_heartbeat(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t *msg,
                               uint8_t *nmt_state);
int32_t crane_decode_emcy(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t *msg, crane_emcy_t *v);
int32_t crane_decode_operator_command(crane_rx_t *rx, const crane_can_frame_t *f, crane_operator_command_t *v);

/** Any catalogue message, decoded into the member that matches `msg`. */
typedef struct {
    crane_msg_t msg;
    crane_command_t command;
    crane_trolley_setpoint_t trolley_setpoint;
    crane_torque_setpoint_t torque_setpoint;
    crane_hoist_setpoint_t hoist_setpoint;
    crane_axis_feedback_t axis_feedback;
    crane_rope_angle_t rope_angle;
    crane_rope_load_t rope_load;
    crane_drive_status_t drive_status;
    crane_emcy_t emcy;
    crane_operator_command_t operator_command;
    uint8_t sync_counter;
    uint8_t nmt_state;
} crane_decoded_t;

/** Looks the identifier up and dispatches to the matching decoder. */
int32_t crane_decode_any(crane_rx_t *rx, const crane_can_frame_t *f, crane_decoded_t *out);

/* ---- by signal list: physical values as doubles, in the DBC's signal order ------------- */

/**
 * Encodes any catalogue message from values[0 .. count) in the order of its value signals
 * (crane_catalogue_signals[info->first_signal ..]); a 1-bit signal is true when non-zero, an
 * integer signal is truncated. For tools that take a message by name.
 * @return CRANE_CAN_ERR_ARG when count differs from the message's n_signals,
 *         CRANE_CAN_ERR_RANGE (tx->bad_signal set) for a value outside the signal's integer type,
 *         else the message's encoder's result
 */
int32_t crane_encode_values(crane_tx_t *tx, crane_msg_t msg, const double *values, uint32_t count,
                            crane_can_frame_t *out);

/** The decoded values of d->msg into values[0 .. count), in its signal order (see above).
 *  @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_ARG (count or d->msg wrong) */
int32_t crane_decoded_values(const crane_decoded_t *d, double *values, uint32_t count);

/* ---- freshness (docs/CAN.md "Freshness") ------------------------------------------ */
/* The messages with the DBC attribute E2EFreshness = Yes (the feedback sent on SYNC:
 * crane_catalogue[].freshness) carry as their Profile 11 alive counter the SYNC counter they
 * answer, modulo 15: the freshness value, inside the CRC-protected bytes and invisible to a
 * standard Profile 11 checker (a node answering every SYNC counts +1 mod 15 per frame; 240 =
 * 16 x 15, so the SYNC counter's wrap 240 -> 1 is the counter's 0 -> 1). The receiver compares
 * it with the last SYNC it sent: a replayed run of old frames, in sequence among themselves,
 * answers other SYNCs and is rejected, unless its SYNCs are 0..2 modulo 15 away (the window
 * below). */

/** Largest CiA 301 SYNC counter (1..240). */
#define CRANE_SYNC_COUNTER_MAX (240U)

/** How many SYNCs a fresh frame's echo may be behind the last SYNC sent: 0 in lock-step; 1 when a
 *  free-running node answered the SYNC before the last one (its cycle fell before that SYNC and its
 *  frames are read after it); 2 for one cycle of transport delay on top (a frame held for one SYNC
 *  arrives behind the node's answer latency: two SYNCs old in the VM's lock-step, docs/RELIABILITY.md). */
#define CRANE_FRESHNESS_WINDOW (2U)

/**
 * The next frame of every E2EFreshness message answers SYNC sync_counter: sets each one's next
 * alive counter to sync_counter mod 15. Call once per SYNC received, before encoding the answer.
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_ARG (sync_counter outside 1..240; tx unchanged)
 */
int32_t crane_tx_answer_sync(crane_tx_t *tx, uint8_t sync_counter);

/**
 * The age of a received frame of an E2EFreshness message, in SYNCs modulo 15: (last_sync mod 15 -
 * its alive counter) mod 15, where last_sync is the last SYNC counter the receiver sent. The
 * frame is fresh when *age <= CRANE_FRESHNESS_WINDOW. Takes only the counter nibble: run the E2E
 * check (a decoder) first.
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_ARG (last_sync outside 1..240, a message
 *         without E2EFreshness, a DLC below 2 or the invalid counter 15)
 */
int32_t crane_freshness_age(const crane_can_frame_t *f, uint8_t last_sync, uint8_t *age);

/**
 * Reports that no frame of `msg` arrived in this control cycle: runs the E2E
 * NO_NEW_DATA path (which after cfg.max_no_new_data cycles forgets the counter)
 * and counts it. Call once per cycle for each expected message that did not come.
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_ARG (msg not E2E protected)
 */
int32_t crane_rx_no_new_data(crane_rx_t *rx, crane_msg_t msg);

#ifdef __cplusplus
}
#endif
#endif
