/* libFuzzer target: frame decode and E2E check over arbitrary frame sequences.
 *
 * Input: byte 0 = receiver config (max_delta = 1 + low nibble % 15, max_no_new_data
 * = high nibble), then 11-byte records: id low, id high (bits 0..2) + flags
 * (bit 3 extended, bit 4 remote, bit 5 "cycle without data" before this frame),
 * DLC (any value 0..255, to exercise validation), 8 data bytes.
 *
 * Beyond "no crash, no UB" (ASan/UBSan), it checks properties and abort()s when
 * one fails:
 *   - every frame is counted exactly once (accepted or one reject reason);
 *   - an accepted frame's values re-encode without a range error (decode and
 *     encode agree on the DBC ranges), and the re-encoded frame decodes to the
 *     very same values;
 *   - E2E: a frame the checker accepted never has a CRC that differs from a
 *     recomputation.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cranecan/codec.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static uint32_t counted(const crane_rx_counters_t *c)
{
    return c->accepted + c->unknown_id + c->wrong_format + c->wrong_dlc + c->wrong_crc + c->repeated +
           c->wrong_sequence + c->out_of_range + c->wrong_message;
}

/* Re-encodes any decoded message through the generated value-list API, so every message of the
 * DBC is covered without a list kept here by hand. */
static int32_t reencode(const crane_decoded_t *d, crane_tx_t *tx, crane_can_frame_t *f)
{
    double values[16];
    const crane_msg_info_t *info = crane_catalogue_info(d->msg);
    int32_t rc = CRANE_CAN_ERR_ARG;
    if ((info != NULL) && (info->n_signals <= 16U) &&
        (crane_decoded_values(d, values, info->n_signals) == CRANE_CAN_OK)) {
        rc = crane_encode_values(tx, d->msg, values, info->n_signals, f);
    }
    return rc;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1U) {
        return 0;
    }
    /* max_delta 1..14, the Profile 11 window (CRANE_E2E_COUNTER_MODULO - 1 values) */
    const crane_e2e_config_t cfg = { (uint8_t)(1U + ((data[0] & 0x0FU) % (CRANE_E2E_COUNTER_MODULO - 1U))), (uint8_t)(data[0] >> 4U) };
    crane_rx_t rx;
    if (crane_rx_init(&rx, &cfg) != CRANE_CAN_OK) {
        abort();
    }
    uint32_t frames = 0U;
    for (size_t off = 1U; (off + 11U) <= size; off += 11U) {
        const uint8_t *r = &data[off];
        crane_can_frame_t f;
        (void)memset(&f, 0, sizeof(f));
        f.id = (uint32_t)r[0] | ((uint32_t)(r[1] & 0x07U) << 8U);
        f.extended = (r[1] & 0x08U) != 0U;
        f.remote = (r[1] & 0x10U) != 0U;
        f.dlc = r[2];
        (void)memcpy(f.data, &r[3], 8U);
        if ((r[1] & 0x20U) != 0U) {
            crane_msg_t m = CRANE_MSG_COUNT;
            if (crane_catalogue_find(f.id, &m) == CRANE_CAN_OK) {
                (void)crane_rx_no_new_data(&rx, m);
            }
        }
        crane_decoded_t d;
        (void)memset(&d, 0, sizeof(d));
        const int32_t rc = crane_decode_any(&rx, &f, &d);
        frames++;
        if (counted(&rx.counters) != frames) {
            abort();
        }
        if (rc != CRANE_CAN_OK) {
            continue;
        }
        const crane_msg_info_t *info = crane_catalogue_info(d.msg);
        if ((info == NULL) || (info->id != f.id) || (info->dlc != f.dlc)) {
            abort();
        }
        if (info->e2e) {
            uint8_t crc = 0U;
            if ((crane_e2e_crc(info->data_id, f.data, f.dlc, &crc) != CRANE_CAN_OK) || (crc != f.data[0])) {
                abort();
            }
        }
        crane_tx_t tx;
        (void)crane_tx_init(&tx);
        crane_can_frame_t g;
        if (reencode(&d, &tx, &g) != CRANE_CAN_OK) {
            abort(); /* accepted on decode but out of range on encode */
        }
        crane_rx_t rx2;
        (void)crane_rx_init(&rx2, NULL);
        crane_decoded_t d2;
        (void)memset(&d2, 0, sizeof(d2));
        if ((crane_decode_any(&rx2, &g, &d2) != CRANE_CAN_OK) || (memcmp(&d, &d2, sizeof(d)) != 0)) {
            abort(); /* decode(encode(decode(f))) != decode(f) */
        }
    }
    return 0;
}
