/**
 * @file cia402.h
 * The cia402 bus profile's drive PDOs (can/crane_cia402.dbc; docs/CAN.md "Profile cia402"):
 * bit placement, scaling and ranges are cantools' code generated from that DBC; this is the checked
 * wrapper. No E2E: the PDOs map plain CiA 402 objects, as a standard drive expects them.
 *
 *  RPDO1 0x200+n  controlword 0x6040, modes of operation 0x6060, target torque 0x6071 (trolley, jib,
 *                 lever: per-mille of the rated torque 0x6076) or target position 0x607A (hoist, m)
 *  RPDO2 0x305    hoist velocity offset 0x60B1 (m/s)
 *  TPDO1 0x180+n  position actual 0x6064, velocity actual 0x606C (m, m/s or rad, rad/s)
 *  TPDO2 0x280+n  statusword 0x6041, modes display 0x6061, torque actual 0x6077, error code 0x603F
 */
#ifndef CRANECAN_CIA402_H
#define CRANECAN_CIA402_H

#include <stdbool.h>
#include <stdint.h>

#include "cranecan/can_port.h"
#include "cranecan/status.h"

#define CRANE_CIA402_MODE_CSP ((int8_t)8)  /**< cyclic synchronous position */
#define CRANE_CIA402_MODE_CST ((int8_t)10) /**< cyclic synchronous torque */

/** RPDO1 of a torque drive (node CRANE_NODE_TROLLEY, _SLEW or _LUFF). */
typedef struct {
    uint16_t controlword;
    int8_t mode;
    int16_t target_torque; /**< per-mille of the rated torque 0x6076 */
} crane_cia402_torque_control_t;

/** RPDO1 of the hoist. */
typedef struct {
    uint16_t controlword;
    int8_t mode;
    double target_position; /**< rope length [m], 1 um position unit */
} crane_cia402_position_control_t;

typedef enum {
    CRANE_CIA402_RX_NONE = 0, /**< not a cia402 drive PDO */
    CRANE_CIA402_RX_MOTION,   /**< TPDO1 */
    CRANE_CIA402_RX_STATUS    /**< TPDO2 */
} crane_cia402_rx_kind_t;

/** A decoded drive TPDO. */
typedef struct {
    crane_cia402_rx_kind_t kind;
    uint32_t node;         /**< CANopen node ID of the sender */
    double position;       /**< MOTION: 0x6064 [m or rad] */
    double velocity;       /**< MOTION: 0x606C [m/s or rad/s] */
    uint16_t statusword;   /**< STATUS: 0x6041 */
    int8_t mode_display;   /**< STATUS: 0x6061 */
    int16_t torque_actual; /**< STATUS: 0x6077 [per-mille] */
    uint16_t error_code;   /**< STATUS: 0x603F */
} crane_cia402_rx_t;

/** Encodes RPDO1 of torque drive `node`. CRANE_CAN_ERR_ARG: not a torque drive's node. */
int32_t crane_cia402_encode_torque_control(uint32_t node, const crane_cia402_torque_control_t *v,
                                           crane_can_frame_t *out);

/** Encodes the hoist's RPDO1. CRANE_CAN_ERR_RANGE: target position outside the DBC range (or NaN). */
int32_t crane_cia402_encode_position_control(const crane_cia402_position_control_t *v, crane_can_frame_t *out);

/** Encodes the hoist's RPDO2 (velocity offset, m/s). CRANE_CAN_ERR_RANGE: outside the DBC range. */
int32_t crane_cia402_encode_velocity_offset(double velocity, crane_can_frame_t *out);

/**
 * Decodes a drive TPDO of the profile. Returns CRANE_CAN_OK with out->kind set; CRANE_CAN_ERR_UNKNOWN_ID
 * (out->kind NONE) for any other frame; CRANE_CAN_ERR_DLC / CRANE_CAN_ERR_RANGE for a profile frame
 * with a wrong length or a value outside its DBC range (out->kind and out->node name the frame).
 */
int32_t crane_cia402_decode(const crane_can_frame_t *f, crane_cia402_rx_t *out);

#endif
