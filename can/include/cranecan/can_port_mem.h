/**
 * @file can_port_mem.h
 * @brief Test-double controls for a port opened with crane_can_port_open_memory().
 *
 * The double behaves like a bus with one other node: the test injects what that
 * node sends (data frames, error frames) and takes what the code under test sent.
 * Filters, bounded queues, drop counting, bus-off refusal and error-state logic
 * are the real port's, so logic tests see the same behaviour as on vcan.
 */
#ifndef CRANECAN_CAN_PORT_MEM_H
#define CRANECAN_CAN_PORT_MEM_H

#include "cranecan/can_port.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Delivers a frame as if received at t_ns. Frames outside the filters are
 * discarded (counted rx_filtered); a full queue drops it (counted rx_dropped).
 * @return CRANE_CAN_OK (delivered or filtered), CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_ARG
 *         (not a memory port, dlc > 8), CRANE_CAN_ERR_TX_FULL (queue full: dropped)
 */
int32_t crane_can_port_mem_inject(crane_can_port_t *port, const crane_can_frame_t *frame, uint64_t t_ns);

/** Delivers an error frame (class bits and data as in linux/can/error.h). */
int32_t crane_can_port_mem_inject_error(crane_can_port_t *port, uint32_t err_class, const uint8_t *data);

/**
 * Takes the oldest frame the code under test sent.
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_AGAIN (none), CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_ARG
 */
int32_t crane_can_port_mem_take_tx(crane_can_port_t *port, crane_can_frame_t *frame);

/** Limits the tx queue (1..CRANE_CAN_PORT_TXQ_LEN) to provoke CRANE_CAN_ERR_TX_FULL. */
int32_t crane_can_port_mem_set_tx_capacity(crane_can_port_t *port, uint32_t capacity);

#ifdef __cplusplus
}
#endif
#endif
