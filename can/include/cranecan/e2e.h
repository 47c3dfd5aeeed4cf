/**
 * @file e2e.h
 * @brief End-to-end protection of CAN frames, in the style of AUTOSAR E2E Profile 1.
 *
 * Layout of a protected frame (always DLC 8 in this catalogue):
 *   byte 0        CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xorout 0xFF; check value
 *                 over "123456789" = 0x4B) over: data ID low byte, data ID high
 *                 byte, bytes 1..DLC-1 of the frame.
 *   byte 1 [3:0]  alive counter, incremented by one (mod 16) per transmission.
 *
 * Why: the CAN CRC protects one hop against bit errors; it does not detect a
 * frame that a faulty node, gateway or software layer repeats, delays, drops or
 * sends under the wrong identifier. The data ID is never transmitted but enters
 * the CRC, so a frame delivered under another message's identifier fails the
 * check (masquerade), and the counter exposes repetition and loss.
 *
 * The receiver calls crane_e2e_check() once per received frame and once per
 * control cycle in which no frame arrived (frame == NULL).
 */
#ifndef CRANECAN_E2E_H
#define CRANECAN_E2E_H

#include <stddef.h>
#include <stdint.h>

#include "cranecan/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_E2E_COUNTER_MODULO (16U)

/** Result of checking one cycle's worth of received data. */
typedef enum {
    CRANE_E2E_OK = 0,             /**< fresh, intact, in sequence (gap <= max_delta) */
    CRANE_E2E_NO_NEW_DATA = 1,    /**< nothing arrived since the previous check */
    CRANE_E2E_WRONG_CRC = 2,      /**< corrupted or sent under the wrong identifier */
    CRANE_E2E_REPEATED = 3,       /**< same counter as the last accepted frame */
    CRANE_E2E_WRONG_SEQUENCE = 4  /**< counter jumped by more than max_delta */
} crane_e2e_status_t;

/** Receiver configuration. */
typedef struct {
    /** Largest accepted counter increment: 1 = no frame may be lost; k = up to k-1
     * consecutive frames may be lost. 1..15. */
    uint8_t max_delta;
    /** After more than this many consecutive NO_NEW_DATA/REPEATED results the
     * receiver forgets the counter and accepts the next intact frame as a restart
     * (the sender rebooted, or the link was down). 0..255. */
    uint8_t max_no_new_data;
} crane_e2e_config_t;

/** Sender state: the next counter value. Zero-initialise or use crane_e2e_tx_init(). */
typedef struct {
    uint8_t counter;
} crane_e2e_tx_state_t;

/** Receiver state per message. Use crane_e2e_rx_init(). */
typedef struct {
    uint8_t last_counter;
    uint8_t no_new_data;  /**< consecutive NO_NEW_DATA/REPEATED results */
    bool synced;          /**< a reference counter is known */
    uint8_t lost;         /**< frames lost before the last OK (delta - 1) */
} crane_e2e_rx_state_t;

/**
 * CRC-8 SAE J1850 (init 0xFF, xorout 0xFF) of a byte string, table driven.
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL (crc or data with len > 0)
 */
int32_t crane_crc8_sae_j1850(const uint8_t *data, size_t len, uint8_t *crc);

/**
 * The E2E CRC of a frame: over data ID (lo, hi) and frame[1..dlc-1].
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_DLC (dlc < 2 or > 8)
 */
int32_t crane_e2e_crc(uint16_t data_id, const uint8_t *frame, uint8_t dlc, uint8_t *crc);

int32_t crane_e2e_tx_init(crane_e2e_tx_state_t *tx);
int32_t crane_e2e_rx_init(crane_e2e_rx_state_t *rx);

/**
 * Protects a frame in place: writes the counter into byte 1 bits 0..3 (bits 4..7
 * keep their signal content), then the CRC into byte 0, then advances the counter.
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_DLC
 */
int32_t crane_e2e_protect(crane_e2e_tx_state_t *tx, uint16_t data_id, uint8_t *frame, uint8_t dlc);

/**
 * Checks a received frame (or the absence of one: frame == NULL).
 * WRONG_CRC leaves the state untouched (the frame is not trusted at all);
 * WRONG_SEQUENCE adopts the new counter, so one jump costs one frame.
 * @return CRANE_CAN_OK (see *status), CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_ARG
 *         (config out of domain), CRANE_CAN_ERR_DLC
 */
int32_t crane_e2e_check(crane_e2e_rx_state_t *rx, const crane_e2e_config_t *cfg, uint16_t data_id,
                        const uint8_t *frame, uint8_t dlc, crane_e2e_status_t *status);

/** Name of an E2E status ("WRONG_CRC"); "INVALID" for others. Never NULL. */
const char *crane_e2e_status_name(crane_e2e_status_t status);

#ifdef __cplusplus
}
#endif
#endif
