/**
 * @file status.h
 * @brief Status codes and the CAN frame type shared by every cranecan module.
 *
 * Convention of the project: every public function returns an int32_t status;
 * zero is success, negative values are errors, each with a name. A function that
 * fails leaves its outputs in a defined, harmless state and never produces a
 * setpoint frame.
 */
#ifndef CRANECAN_STATUS_H
#define CRANECAN_STATUS_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* can/ has its own status space, -100..-199, apart from lib/ (craneopt/status.h) and the
 * runtime, so that a code that crosses a layer still says where it came from. Compare codes
 * only with these names, never with numbers. */
#define CRANE_CAN_STATUS_FIRST       (-100) /**< highest (least negative) code of can/ */
#define CRANE_CAN_STATUS_LAST        (-199) /**< lowest code reserved for can/ */

#define CRANE_CAN_OK                 (0)
#define CRANE_CAN_ERR_NULL           (-100) /**< a required pointer argument is NULL */
#define CRANE_CAN_ERR_ARG            (-101) /**< an argument is outside its documented domain */
#define CRANE_CAN_ERR_UNKNOWN_ID     (-102) /**< identifier not in the catalogue */
#define CRANE_CAN_ERR_DLC            (-103) /**< data length differs from the catalogue's */
#define CRANE_CAN_ERR_FORMAT         (-104) /**< extended identifier or remote frame */
#define CRANE_CAN_ERR_RANGE          (-105) /**< a signal is outside its DBC range (see bad_signal) */
#define CRANE_CAN_ERR_E2E_CRC        (-106) /**< E2E: CRC mismatch */
#define CRANE_CAN_ERR_E2E_REPEATED   (-107) /**< E2E: alive counter did not advance */
#define CRANE_CAN_ERR_E2E_SEQUENCE   (-108) /**< E2E: counter jumped by more than allowed */
#define CRANE_CAN_ERR_WRONG_MESSAGE  (-109) /**< known identifier, but not one this decoder handles */
#define CRANE_CAN_ERR_SYS            (-120) /**< operating-system call failed (see port's last_errno) */
#define CRANE_CAN_ERR_AGAIN          (-121) /**< nothing to receive now / would block */
#define CRANE_CAN_ERR_TX_FULL        (-122) /**< transmit queue full, frame not queued */
#define CRANE_CAN_ERR_BUS_OFF        (-123) /**< controller is bus-off, frame not sent */
#define CRANE_CAN_ERR_CLOSED         (-124) /**< port is not open */
#define CRANE_CAN_ERR_IFNAME         (-125) /**< no such CAN interface */

#define CRANE_CAN_MAX_DLC (8U)

/** A classic CAN 2.0A data frame: what the codec consumes and produces. */
typedef struct {
    uint32_t id;                      /**< 11-bit identifier (CAN_SFF), no flag bits */
    uint8_t dlc;                      /**< 0..8 */
    bool extended;                    /**< 29-bit identifier (never valid in this catalogue) */
    bool remote;                      /**< remote transmission request (never valid) */
    uint8_t data[CRANE_CAN_MAX_DLC];
} crane_can_frame_t;

/** Name of a status code ("CRANE_CAN_ERR_DLC"), "unknown" for others. Never NULL. */
const char *crane_can_strerror(int32_t status);

#ifdef __cplusplus
}
#endif
#endif
