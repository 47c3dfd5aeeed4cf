/**
 * @file catalogue.h
 * @brief The message catalogue, generated from can/crane.dbc at build time.
 *
 * crane_msg_t (the message index enum), the CRANE_E2E_DATA_ID_* and the
 * CRANE_NODE_* (CANopen node IDs, the DBC's BU_ attribute NodeId) macros come from
 * the generated catalogue_gen.h; the tables from catalogue_gen.c. Nothing in here
 * is written by hand except the types and the lookup, so the C side cannot drift
 * from the DBC.
 */
#ifndef CRANECAN_CATALOGUE_H
#define CRANECAN_CATALOGUE_H

#include "cranecan/catalogue_gen.h"
#include "cranecan/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** One row of the catalogue. */
typedef struct {
    uint32_t id;          /**< 11-bit CAN identifier */
    uint8_t dlc;          /**< fixed data length */
    bool e2e;             /**< CRC + alive counter in bytes 0..1 */
    uint16_t data_id;     /**< E2E data ID (0 when not protected) */
    bool freshness;       /**< DBC E2EFreshness: the alive counter echoes the SYNC answered */
    uint16_t cycle_ms;    /**< nominal period; 0 = event-driven */
    const char *name;     /**< DBC message name */
    const char *sender;   /**< DBC transmitting node */
    uint16_t first_signal; /**< its value signals: crane_catalogue_signals[first_signal ..] */
    uint8_t n_signals;     /**< how many (the E2E bytes not counted) */
} crane_msg_info_t;

extern const crane_msg_info_t crane_catalogue[CRANE_MSG_COUNT];

/** One value signal of the catalogue (the E2E bytes left out), for tools and help texts. */
typedef struct {
    crane_msg_t msg;      /**< message it belongs to */
    const char *name;     /**< DBC signal name */
    const char *unit;     /**< DBC unit, "" when none */
    double minimum;       /**< DBC range */
    double maximum;
} crane_signal_info_t;

/** Every value signal, by message in catalogue order, each message's in DBC order. */
extern const crane_signal_info_t crane_catalogue_signals[CRANE_CATALOGUE_SIGNAL_COUNT];

/**
 * Finds a message by identifier (binary search; the table is sorted).
 * @param id   11-bit identifier
 * @param msg  out: message index
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_UNKNOWN_ID
 */
int32_t crane_catalogue_find(uint32_t id, crane_msg_t *msg);

/** Row for a message index, or NULL when msg is out of range. */
const crane_msg_info_t *crane_catalogue_info(crane_msg_t msg);

#ifdef __cplusplus
}
#endif
#endif
