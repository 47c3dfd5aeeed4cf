/* Codec: the generic half (see cranecan/codec.h).
 *
 * The checked encode/decode wrappers, one pair per message group, are generated at build
 * time from crane.dbc by can/gen/gen_can.py (codec_gen.c); signal placement, scaling,
 * rounding and DBC ranges come from the cantools-generated crane_dbc.[ch] (built with
 * --use-round, so encoding rounds to the nearest step instead of truncating, which would
 * bias every setpoint by up to one LSB towards zero). This file holds what every message
 * shares: the contexts, frame completion with E2E, the receive prechecks and the counting. */
#include <string.h>

#include "codec_internal.h"

#define DEFAULT_MAX_DELTA        (2U)
#define DEFAULT_MAX_NO_NEW_DATA  (10U)

int32_t crane_tx_init(crane_tx_t *tx)
{
    if (tx == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    for (uint32_t i = 0U; i < (uint32_t)CRANE_MSG_COUNT; i++) {
        (void)crane_e2e_tx_init(&tx->e2e[i]);
    }
    tx->bad_signal = NULL;
    return CRANE_CAN_OK;
}

int32_t crane_rx_init(crane_rx_t *rx, const crane_e2e_config_t *cfg)
{
    if (rx == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_e2e_config_t c = { DEFAULT_MAX_DELTA, DEFAULT_MAX_NO_NEW_DATA };
    if (cfg != NULL) {
        if ((cfg->max_delta < 1U) || (cfg->max_delta >= CRANE_E2E_COUNTER_MODULO)) {
            return CRANE_CAN_ERR_ARG;
        }
        c = *cfg;
    }
    rx->cfg = c;
    for (uint32_t i = 0U; i < (uint32_t)CRANE_MSG_COUNT; i++) {
        (void)crane_e2e_rx_init(&rx->e2e[i]);
    }
    (void)memset(&rx->counters, 0, sizeof(rx->counters));
    rx->last_e2e = CRANE_E2E_NO_NEW_DATA;
    rx->bad_signal = NULL;
    return CRANE_CAN_OK;
}

/* ---- transmit ------------------------------------------------------------------- */

int32_t crane_codec_tx_range_error(crane_tx_t *tx, const char *signal)
{
    tx->bad_signal = signal;
    return CRANE_CAN_ERR_RANGE;
}

int32_t crane_codec_tx_finish(crane_tx_t *tx, crane_msg_t msg, int pack_rc, const uint8_t *buf,
                              crane_can_frame_t *out)
{
    const crane_msg_info_t *info = &crane_catalogue[msg];
    if (pack_rc != (int)info->dlc) {
        return CRANE_CAN_ERR_ARG; /* unreachable with a consistent DBC */
    }
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = info->id;
    f.dlc = info->dlc;
    (void)memcpy(f.data, buf, info->dlc);
    if (info->e2e) {
        if (tx == NULL) {
            return CRANE_CAN_ERR_NULL;
        }
        (void)crane_e2e_protect(&tx->e2e[msg], info->data_id, f.data, f.dlc);
        tx->bad_signal = NULL;
    }
    *out = f;
    return CRANE_CAN_OK;
}

/* ---- receive -------------------------------------------------------------------- */

static int32_t rx_reject(crane_rx_t *rx, int32_t reason)
{
    crane_rx_counters_t *c = &rx->counters;
    switch (reason) {
    case CRANE_CAN_ERR_UNKNOWN_ID: c->unknown_id++; break;
    case CRANE_CAN_ERR_FORMAT: c->wrong_format++; break;
    case CRANE_CAN_ERR_DLC: c->wrong_dlc++; break;
    case CRANE_CAN_ERR_E2E_CRC: c->wrong_crc++; break;
    case CRANE_CAN_ERR_E2E_REPEATED: c->repeated++; break;
    case CRANE_CAN_ERR_E2E_SEQUENCE: c->wrong_sequence++; break;
    case CRANE_CAN_ERR_RANGE: c->out_of_range++; break;
    case CRANE_CAN_ERR_WRONG_MESSAGE: c->wrong_message++; break;
    default: break; /* no other reasons reach here */
    }
    return reason;
}

int32_t crane_codec_rx_range_error(crane_rx_t *rx, const char *signal)
{
    rx->bad_signal = signal;
    return rx_reject(rx, CRANE_CAN_ERR_RANGE);
}

int32_t crane_codec_rx_accept(crane_rx_t *rx)
{
    rx->counters.accepted++;
    rx->bad_signal = NULL;
    return CRANE_CAN_OK;
}

int32_t crane_codec_rx_precheck(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t first, crane_msg_t last,
                                crane_msg_t *msg)
{
    if (f->extended || f->remote) {
        return rx_reject(rx, CRANE_CAN_ERR_FORMAT);
    }
    crane_msg_t m = CRANE_MSG_COUNT;
    if (crane_catalogue_find(f->id, &m) != CRANE_CAN_OK) {
        return rx_reject(rx, CRANE_CAN_ERR_UNKNOWN_ID);
    }
    if ((m < first) || (m > last)) {
        return rx_reject(rx, CRANE_CAN_ERR_WRONG_MESSAGE);
    }
    *msg = m;
    const crane_msg_info_t *info = &crane_catalogue[m];
    if (f->dlc != info->dlc) {
        return rx_reject(rx, CRANE_CAN_ERR_DLC);
    }
    if (info->e2e) {
        crane_e2e_status_t st = CRANE_E2E_NO_NEW_DATA;
        (void)crane_e2e_check(&rx->e2e[m], &rx->cfg, info->data_id, f->data, f->dlc, &st);
        rx->last_e2e = st;
        int32_t rc = CRANE_CAN_OK;
        switch (st) {
        case CRANE_E2E_OK: rx->counters.lost += rx->e2e[m].lost; break;
        case CRANE_E2E_WRONG_CRC: rc = rx_reject(rx, CRANE_CAN_ERR_E2E_CRC); break;
        case CRANE_E2E_REPEATED: rc = rx_reject(rx, CRANE_CAN_ERR_E2E_REPEATED); break;
        default: rc = rx_reject(rx, CRANE_CAN_ERR_E2E_SEQUENCE); break;
        }
        if (rc != CRANE_CAN_OK) {
            return rc;
        }
    }
    return CRANE_CAN_OK;
}

int32_t crane_decode_any(crane_rx_t *rx, const crane_can_frame_t *f, crane_decoded_t *out)
{
    if ((rx == NULL) || (f == NULL) || (out == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t msg = CRANE_MSG_COUNT;
    if (f->extended || f->remote) {
        return rx_reject(rx, CRANE_CAN_ERR_FORMAT);
    }
    if (crane_catalogue_find(f->id, &msg) != CRANE_CAN_OK) {
        return rx_reject(rx, CRANE_CAN_ERR_UNKNOWN_ID);
    }
    out->msg = msg;
    return crane_codec_decode_group(rx, f, msg, out);
}

int32_t crane_rx_no_new_data(crane_rx_t *rx, crane_msg_t msg)
{
    if (rx == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    const crane_msg_info_t *info = crane_catalogue_info(msg);
    if ((info == NULL) || (!info->e2e)) {
        return CRANE_CAN_ERR_ARG;
    }
    crane_e2e_status_t st = CRANE_E2E_NO_NEW_DATA;
    (void)crane_e2e_check(&rx->e2e[msg], &rx->cfg, info->data_id, NULL, 0U, &st);
    rx->counters.no_new_data++;
    return CRANE_CAN_OK;
}

int32_t crane_tx_answer_sync(crane_tx_t *tx, uint8_t sync_counter)
{
    if (tx == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    if ((sync_counter < 1U) || (sync_counter > CRANE_SYNC_COUNTER_MAX)) {
        return CRANE_CAN_ERR_ARG;
    }
    const uint8_t echo = (uint8_t)(sync_counter % CRANE_E2E_COUNTER_MODULO);
    for (uint32_t i = 0U; i < (uint32_t)CRANE_MSG_COUNT; i++) {
        if (crane_catalogue[i].freshness) {
            tx->e2e[i].counter = echo;
        }
    }
    return CRANE_CAN_OK;
}

int32_t crane_freshness_age(const crane_can_frame_t *f, uint8_t last_sync, uint8_t *age)
{
    if ((f == NULL) || (age == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    crane_msg_t msg = CRANE_MSG_COUNT;
    if ((last_sync < 1U) || (last_sync > CRANE_SYNC_COUNTER_MAX) || f->extended ||
        (crane_catalogue_find(f->id, &msg) != CRANE_CAN_OK) || !crane_catalogue[msg].freshness ||
        (f->dlc < 2U)) {
        return CRANE_CAN_ERR_ARG;
    }
    const uint32_t counter = (uint32_t)f->data[1] & 0x0FU;
    if (counter > CRANE_E2E_MAX_COUNTER) {
        return CRANE_CAN_ERR_ARG;
    }
    const uint32_t expect = (uint32_t)last_sync % CRANE_E2E_COUNTER_MODULO;
    *age = (uint8_t)((expect + CRANE_E2E_COUNTER_MODULO - counter) % CRANE_E2E_COUNTER_MODULO);
    return CRANE_CAN_OK;
}
