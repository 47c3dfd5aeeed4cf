/*
 * Between the CAN mapping's two files (canmap.c, canmap_cia402.c): not part of the API.
 */
#ifndef CRANERUNTIME_CANMAP_INTERNAL_H
#define CRANERUNTIME_CANMAP_INTERNAL_H

#include <stdbool.h>

#include "craneruntime/canmap.h"

/** Sends an encoded frame (enc: the encoder's status), counting it as sent or as a tx error. */
void crane_canmap_count_send(crane_canmap_t *map, int32_t enc, const crane_can_frame_t *f);

/** A drive TPDO of the cia402 profile into the pending inputs; false: not one of them. */
bool crane_canmap_take_cia402(crane_canmap_t *map, const crane_can_frame_t *f);

/** One drive's RPDOs of the cia402 profile for this scan. */
void crane_canmap_send_cia402(crane_canmap_t *map, crane_axis_t axis, const crane_program_outputs_t *out);

#endif
