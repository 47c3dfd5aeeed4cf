/* The generic half of the codec (can/src/codec.c), shared with the wrappers that
 * can/gen/gen_can.py generates from crane.dbc (codec_gen.c). Not installed. */
#ifndef CRANECAN_CODEC_INTERNAL_H
#define CRANECAN_CODEC_INTERNAL_H

#include "cranecan/codec.h"

/** Records the failing signal and returns CRANE_CAN_ERR_RANGE. */
int32_t crane_codec_tx_range_error(crane_tx_t *tx, const char *signal);

/** Completes a packed payload: identifier, DLC and, for protected messages, the alive
 *  counter and CRC (tx may be NULL only for unprotected ones). pack_rc is the generated
 *  pack function's result. */
int32_t crane_codec_tx_finish(crane_tx_t *tx, crane_msg_t msg, int pack_rc, const uint8_t *buf,
                              crane_can_frame_t *out);

/** Everything a frame must pass before its signals are looked at: format, identifier,
 *  the decoder's message set [first, last], DLC, E2E. *msg is set once the id is known. */
int32_t crane_codec_rx_precheck(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t first, crane_msg_t last,
                                crane_msg_t *msg);

/** Records the failing signal, counts the rejection, returns CRANE_CAN_ERR_RANGE. */
int32_t crane_codec_rx_range_error(crane_rx_t *rx, const char *signal);

/** Counts an accepted frame and returns CRANE_CAN_OK. */
int32_t crane_codec_rx_accept(crane_rx_t *rx);

/** Dispatches a frame of a known message to its group's decoder (generated). */
int32_t crane_codec_decode_group(crane_rx_t *rx, const crane_can_frame_t *f, crane_msg_t msg,
                                 crane_decoded_t *out);

#endif
