/**
 * @file e2e.h
 * @brief End-to-end protection of CAN frames: AUTOSAR E2E Profile 11, Data ID mode BOTH.
 *
 * Layout of a protected frame (always DLC 8 in this catalogue), the Profile 11
 * defaults (CRCOffset 0, CounterOffset 8):
 *   byte 0        CRC-8 SAE J1850 (poly 0x1D) over: data ID low byte, data ID high
 *                 byte, bytes 1..DLC-1 of the frame. Profile 11 computes it with
 *                 Crc_CalculateCRC8(start value 0xFF, not the first call), which
 *                 makes the effective CRC register start at 0x00 and end with no
 *                 final XOR (E2E_P11_CRC_INITVALUE / XORVALUE cancel the library's
 *                 own 0xFF).
 *   byte 1 [3:0]  alive counter 0..14, +1 mod 15 per transmission; 15 is invalid
 *                 and rejected. Bits 4..7 carry signals (no Data ID nibble).
 * With this layout Profile 1 in its DATAID_BOTH mode gives the same bytes, so a
 * Profile 1 checker configured that way accepts the frames too (docs/CAN.md).
 *
 * Why: the CAN CRC protects one hop against bit errors; it does not detect a
 * frame that a faulty node, gateway or software layer repeats, delays, drops or
 * sends under the wrong identifier. The data ID is never transmitted but enters
 * the CRC, so a frame delivered under another message's identifier fails the
 * check (masquerade), and the counter exposes repetition and loss.
 *
 * The receiver calls crane_e2e_check() once per received frame and once per
 * control cycle in which no frame arrived (frame == NULL), as E2E_P11Check with
 * no new data.
 */
#ifndef CRANECAN_E2E_H
#define CRANECAN_E2E_H

#include <stddef.h>
#include <stdint.h>

#include "cranecan/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Number of alive counter values (0..14): Profile 11 counts modulo 15. */
#define CRANE_E2E_COUNTER_MODULO (15U)
/** Largest valid counter value; a received 15 is an error. */
#define CRANE_E2E_MAX_COUNTER (14U)

/** Result of checking one cycle's worth of received data; the Profile 11 status
 * (E2E_P11CheckStatusType) each one stands for is given. */
typedef enum {
    CRANE_E2E_OK = 0,             /**< OK (lost == 0) or OKSOMELOST (lost > 0): delta 1..max_delta */
    CRANE_E2E_NO_NEW_DATA = 1,    /**< NONEWDATA: nothing arrived since the previous check */
    CRANE_E2E_WRONG_CRC = 2,      /**< ERROR: CRC mismatch (corrupted, or another message's
                                       identifier) or the invalid counter value 15 */
    CRANE_E2E_REPEATED = 3,       /**< REPEATED: delta 0, same counter as the previous frame */
    CRANE_E2E_WRONG_SEQUENCE = 4  /**< WRONGSEQUENCE: delta > max_delta */
} crane_e2e_status_t;

/** Receiver configuration. */
typedef struct {
    /** Profile 11 MaxDeltaCounter, the window of accepted counter increments:
     * 1 = no frame may be lost; k = up to k-1 consecutive frames may be lost. 1..14. */
    uint8_t max_delta;
    /** After more than this many consecutive NO_NEW_DATA/REPEATED results the
     * receiver re-initialises its state as E2E_P11CheckInit does (reference counter
     * 14), so that a sender that restarted at counter 0 is accepted at once
     * (the sender rebooted, or the link was down). 0..255. */
    uint8_t max_no_new_data;
} crane_e2e_config_t;

/** Sender state: the next counter value, 0..14 (E2E_P11ProtectInit: 0). Zero-initialise
 * or use crane_e2e_tx_init(). */
typedef struct {
    uint8_t counter;
} crane_e2e_tx_state_t;

/** Receiver state per message (E2E_P11CheckStateType plus the loss count and the
 * re-initialisation policy). Use crane_e2e_rx_init(). */
typedef struct {
    uint8_t last_counter; /**< counter of the last CRC-valid frame, 0..14; 14 after init */
    uint8_t no_new_data;  /**< consecutive NO_NEW_DATA/REPEATED results */
    uint8_t lost;         /**< frames lost before the last OK (delta - 1) */
} crane_e2e_rx_state_t;

/**
 * CRC-8 SAE J1850 as the AUTOSAR CRC library's Crc_CalculateCRC8 on a first call
 * (start value 0xFF, final XOR 0xFF; check value over "123456789" = 0x4B), table
 * driven. The E2E CRC is the same polynomial with start 0x00 and no final XOR: see
 * crane_e2e_crc().
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL (crc or data with len > 0)
 */
int32_t crane_crc8_sae_j1850(const uint8_t *data, size_t len, uint8_t *crc);

/**
 * The Profile 11 (DATAID_BOTH) CRC of a frame: over data ID (lo, hi) and
 * frame[1..dlc-1], CRC register starting at 0x00, no final XOR.
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_DLC (dlc < 2 or > 8)
 */
int32_t crane_e2e_crc(uint16_t data_id, const uint8_t *frame, uint8_t dlc, uint8_t *crc);

int32_t crane_e2e_tx_init(crane_e2e_tx_state_t *tx);
int32_t crane_e2e_rx_init(crane_e2e_rx_state_t *rx);

/**
 * Protects a frame in place (E2E_P11Protect): writes the counter into byte 1 bits
 * 0..3 (bits 4..7 keep their signal content), then the CRC into byte 0, then
 * advances the counter modulo 15.
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_DLC, CRANE_CAN_ERR_ARG
 *         (tx->counter > 14: the state is corrupt; the frame is left untouched)
 */
int32_t crane_e2e_protect(crane_e2e_tx_state_t *tx, uint16_t data_id, uint8_t *frame, uint8_t dlc);

/**
 * Checks a received frame (or the absence of one: frame == NULL), as E2E_P11Check:
 * delta = (counter - last_counter) mod 15; 0 REPEATED, 1..max_delta OK (lost =
 * delta - 1), larger WRONG_SEQUENCE. Every CRC-valid frame becomes the new
 * reference (so one jump costs one frame); WRONG_CRC (also counter 15) leaves the
 * state untouched (the frame is not trusted at all).
 * @return CRANE_CAN_OK (see *status), CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_ARG
 *         (config out of domain, or rx->last_counter > 14), CRANE_CAN_ERR_DLC
 */
int32_t crane_e2e_check(crane_e2e_rx_state_t *rx, const crane_e2e_config_t *cfg, uint16_t data_id,
                        const uint8_t *frame, uint8_t dlc, crane_e2e_status_t *status);

/** Name of an E2E status ("WRONG_CRC"); "INVALID" for others. Never NULL. */
const char *crane_e2e_status_name(crane_e2e_status_t status);

#ifdef __cplusplus
}
#endif
#endif
