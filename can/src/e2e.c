/* E2E protection (see cranecan/e2e.h for the frame layout and the why). */
#include "cranecan/e2e.h"

/* Crc_CalculateCRC8 of the AUTOSAR CRC library (first call). */
#define CRC8_INIT   (0xFFU)
#define CRC8_XOROUT (0xFFU)
/* Profile 11 chains Crc_CalculateCRC8 with start value 0xFF on a non-first call,
 * which the library XORs with its 0xFF: the register starts at 0x00. The profile
 * XORs the library's final 0xFF away again: no final XOR. */
#define E2E_CRC_START (0x00U)
#define E2E_COUNTER_MASK (0x0FU)

static uint8_t crc8_update(uint8_t crc, const uint8_t *data, size_t len)
{
    /* CRC-8 SAE J1850 (polynomial 0x1D, MSB first) lookup table: entry i is the CRC
     * register after shifting byte i through it with a zero register. Generated once
     * with the bitwise definition; tests/can/test_e2e.c recomputes all 256 entries
     * bitwise, and the result is checked against the AUTOSAR check value 0x4B and an
     * independent Python implementation. A table because it costs one lookup per
     * byte in the 1 kHz receive path, against eight shift/xor steps. */
    static const uint8_t crc8_j1850_table[256] = {
        0x00U, 0x1DU, 0x3AU, 0x27U, 0x74U, 0x69U, 0x4EU, 0x53U,
        0xE8U, 0xF5U, 0xD2U, 0xCFU, 0x9CU, 0x81U, 0xA6U, 0xBBU,
        0xCDU, 0xD0U, 0xF7U, 0xEAU, 0xB9U, 0xA4U, 0x83U, 0x9EU,
        0x25U, 0x38U, 0x1FU, 0x02U, 0x51U, 0x4CU, 0x6BU, 0x76U,
        0x87U, 0x9AU, 0xBDU, 0xA0U, 0xF3U, 0xEEU, 0xC9U, 0xD4U,
        0x6FU, 0x72U, 0x55U, 0x48U, 0x1BU, 0x06U, 0x21U, 0x3CU,
        0x4AU, 0x57U, 0x70U, 0x6DU, 0x3EU, 0x23U, 0x04U, 0x19U,
        0xA2U, 0xBFU, 0x98U, 0x85U, 0xD6U, 0xCBU, 0xECU, 0xF1U,
        0x13U, 0x0EU, 0x29U, 0x34U, 0x67U, 0x7AU, 0x5DU, 0x40U,
        0xFBU, 0xE6U, 0xC1U, 0xDCU, 0x8FU, 0x92U, 0xB5U, 0xA8U,
        0xDEU, 0xC3U, 0xE4U, 0xF9U, 0xAAU, 0xB7U, 0x90U, 0x8DU,
        0x36U, 0x2BU, 0x0CU, 0x11U, 0x42U, 0x5FU, 0x78U, 0x65U,
        0x94U, 0x89U, 0xAEU, 0xB3U, 0xE0U, 0xFDU, 0xDAU, 0xC7U,
        0x7CU, 0x61U, 0x46U, 0x5BU, 0x08U, 0x15U, 0x32U, 0x2FU,
        0x59U, 0x44U, 0x63U, 0x7EU, 0x2DU, 0x30U, 0x17U, 0x0AU,
        0xB1U, 0xACU, 0x8BU, 0x96U, 0xC5U, 0xD8U, 0xFFU, 0xE2U,
        0x26U, 0x3BU, 0x1CU, 0x01U, 0x52U, 0x4FU, 0x68U, 0x75U,
        0xCEU, 0xD3U, 0xF4U, 0xE9U, 0xBAU, 0xA7U, 0x80U, 0x9DU,
        0xEBU, 0xF6U, 0xD1U, 0xCCU, 0x9FU, 0x82U, 0xA5U, 0xB8U,
        0x03U, 0x1EU, 0x39U, 0x24U, 0x77U, 0x6AU, 0x4DU, 0x50U,
        0xA1U, 0xBCU, 0x9BU, 0x86U, 0xD5U, 0xC8U, 0xEFU, 0xF2U,
        0x49U, 0x54U, 0x73U, 0x6EU, 0x3DU, 0x20U, 0x07U, 0x1AU,
        0x6CU, 0x71U, 0x56U, 0x4BU, 0x18U, 0x05U, 0x22U, 0x3FU,
        0x84U, 0x99U, 0xBEU, 0xA3U, 0xF0U, 0xEDU, 0xCAU, 0xD7U,
        0x35U, 0x28U, 0x0FU, 0x12U, 0x41U, 0x5CU, 0x7BU, 0x66U,
        0xDDU, 0xC0U, 0xE7U, 0xFAU, 0xA9U, 0xB4U, 0x93U, 0x8EU,
        0xF8U, 0xE5U, 0xC2U, 0xDFU, 0x8CU, 0x91U, 0xB6U, 0xABU,
        0x10U, 0x0DU, 0x2AU, 0x37U, 0x64U, 0x79U, 0x5EU, 0x43U,
        0xB2U, 0xAFU, 0x88U, 0x95U, 0xC6U, 0xDBU, 0xFCU, 0xE1U,
        0x5AU, 0x47U, 0x60U, 0x7DU, 0x2EU, 0x33U, 0x14U, 0x09U,
        0x7FU, 0x62U, 0x45U, 0x58U, 0x0BU, 0x16U, 0x31U, 0x2CU,
        0x97U, 0x8AU, 0xADU, 0xB0U, 0xE3U, 0xFEU, 0xD9U, 0xC4U,
    };
    uint8_t c = crc;
    for (size_t i = 0U; i < len; i++) {
        c = crc8_j1850_table[(uint8_t)(c ^ data[i])];
    }
    return c;
}

int32_t crane_crc8_sae_j1850(const uint8_t *data, size_t len, uint8_t *crc)
{
    if ((crc == NULL) || ((data == NULL) && (len > 0U))) {
        return CRANE_CAN_ERR_NULL;
    }
    uint8_t c = CRC8_INIT;
    if (len > 0U) {
        c = crc8_update(c, data, len);
    }
    *crc = (uint8_t)(c ^ CRC8_XOROUT);
    return CRANE_CAN_OK;
}

int32_t crane_e2e_crc(uint16_t data_id, const uint8_t *frame, uint8_t dlc, uint8_t *crc)
{
    if ((frame == NULL) || (crc == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    if ((dlc < 2U) || (dlc > CRANE_CAN_MAX_DLC)) {
        return CRANE_CAN_ERR_DLC;
    }
    /* Data ID low byte first, then high byte: Profile 11 E2E_P11_DATAID_BOTH. */
    const uint8_t id_bytes[2] = { (uint8_t)(data_id & 0xFFU), (uint8_t)(data_id >> 8U) };
    uint8_t c = crc8_update(E2E_CRC_START, id_bytes, 2U);
    c = crc8_update(c, &frame[1], (size_t)dlc - 1U);
    *crc = c;
    return CRANE_CAN_OK;
}

int32_t crane_e2e_tx_init(crane_e2e_tx_state_t *tx)
{
    if (tx == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    tx->counter = 0U;
    return CRANE_CAN_OK;
}

int32_t crane_e2e_rx_init(crane_e2e_rx_state_t *rx)
{
    if (rx == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    /* E2E_P11CheckInit: the reference is the last counter value, so that a sender
     * starting at 0 (E2E_P11ProtectInit) is in sequence from its first frame. */
    rx->last_counter = CRANE_E2E_MAX_COUNTER;
    rx->no_new_data = 0U;
    rx->lost = 0U;
    return CRANE_CAN_OK;
}

int32_t crane_e2e_protect(crane_e2e_tx_state_t *tx, uint16_t data_id, uint8_t *frame, uint8_t dlc)
{
    if ((tx == NULL) || (frame == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    if ((dlc < 2U) || (dlc > CRANE_CAN_MAX_DLC)) {
        return CRANE_CAN_ERR_DLC;
    }
    if (tx->counter > CRANE_E2E_MAX_COUNTER) {
        return CRANE_CAN_ERR_ARG;
    }
    const uint8_t counter = tx->counter;
    frame[1] = (uint8_t)((frame[1] & (uint8_t)~E2E_COUNTER_MASK) | counter);
    uint8_t crc = 0U;
    (void)crane_e2e_crc(data_id, frame, dlc, &crc); /* arguments validated above */
    frame[0] = crc;
    tx->counter = (uint8_t)((counter + 1U) % CRANE_E2E_COUNTER_MODULO);
    return CRANE_CAN_OK;
}

/* Counts a NO_NEW_DATA or REPEATED cycle; past the limit the receiver is
 * re-initialised as by E2E_P11CheckInit, so that a sender that restarted (counter
 * back at 0) is in sequence at once instead of costing a WRONG_SEQUENCE frame. */
static void note_stale(crane_e2e_rx_state_t *rx, const crane_e2e_config_t *cfg)
{
    if (rx->no_new_data < UINT8_MAX) {
        rx->no_new_data++;
    }
    if (rx->no_new_data > cfg->max_no_new_data) {
        rx->last_counter = CRANE_E2E_MAX_COUNTER;
    }
}

int32_t crane_e2e_check(crane_e2e_rx_state_t *rx, const crane_e2e_config_t *cfg, uint16_t data_id,
                        const uint8_t *frame, uint8_t dlc, crane_e2e_status_t *status)
{
    if ((rx == NULL) || (cfg == NULL) || (status == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    if ((cfg->max_delta < 1U) || (cfg->max_delta >= CRANE_E2E_COUNTER_MODULO) ||
        (rx->last_counter > CRANE_E2E_MAX_COUNTER)) {
        return CRANE_CAN_ERR_ARG;
    }
    if (frame == NULL) {
        note_stale(rx, cfg);
        *status = CRANE_E2E_NO_NEW_DATA;
        return CRANE_CAN_OK;
    }
    if ((dlc < 2U) || (dlc > CRANE_CAN_MAX_DLC)) {
        return CRANE_CAN_ERR_DLC;
    }
    const uint8_t counter = (uint8_t)(frame[1] & E2E_COUNTER_MASK);
    uint8_t crc = 0U;
    (void)crane_e2e_crc(data_id, frame, dlc, &crc); /* arguments validated above */
    if ((counter > CRANE_E2E_MAX_COUNTER) || (crc != frame[0])) {
        /* Profile 11 rejects counter 15 before the CRC; both mean "not trusted". */
        *status = CRANE_E2E_WRONG_CRC; /* nothing in the frame is trusted, state kept */
        return CRANE_CAN_OK;
    }
    /* Both values are 0..14, so adding the modulus keeps the difference positive. */
    const uint8_t delta =
        (uint8_t)(((uint8_t)(counter + CRANE_E2E_COUNTER_MODULO) - rx->last_counter) % CRANE_E2E_COUNTER_MODULO);
    /* Every CRC-valid frame becomes the reference (E2E_P11Check): after a jump the
     * next consecutive frame is OK again, so a single jump costs exactly one frame. */
    rx->last_counter = counter;
    if (delta == 0U) {
        note_stale(rx, cfg);
        *status = CRANE_E2E_REPEATED;
    } else if (delta <= cfg->max_delta) {
        rx->no_new_data = 0U;
        rx->lost = (uint8_t)(delta - 1U);
        *status = CRANE_E2E_OK;
    } else {
        rx->no_new_data = 0U;
        rx->lost = 0U;
        *status = CRANE_E2E_WRONG_SEQUENCE;
    }
    return CRANE_CAN_OK;
}

const char *crane_e2e_status_name(crane_e2e_status_t status)
{
    const char *name;
    switch (status) {
    case CRANE_E2E_OK: name = "OK"; break;
    case CRANE_E2E_NO_NEW_DATA: name = "NO_NEW_DATA"; break;
    case CRANE_E2E_WRONG_CRC: name = "WRONG_CRC"; break;
    case CRANE_E2E_REPEATED: name = "REPEATED"; break;
    case CRANE_E2E_WRONG_SEQUENCE: name = "WRONG_SEQUENCE"; break;
    default: name = "INVALID"; break;
    }
    return name;
}
