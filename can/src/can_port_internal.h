/* Shared between the port backends; not installed. */
#ifndef CRANECAN_CAN_PORT_INTERNAL_H
#define CRANECAN_CAN_PORT_INTERNAL_H

#include "cranecan/can_port.h"

#define CAN_SFF_MAX_ID (0x7FFUL)
#define CAN_EFF_MAX_ID (0x1FFFFFFFUL)

void crane_can_queue_init(crane_can_queue_t *q, uint32_t capacity);
bool crane_can_queue_push(crane_can_queue_t *q, const crane_can_frame_t *f, uint64_t t_ns);
bool crane_can_queue_peek(const crane_can_queue_t *q, crane_can_timed_frame_t *out);
void crane_can_queue_drop_head(crane_can_queue_t *q);
bool crane_can_port_filters_valid(const crane_can_filter_t *filters, uint32_t n_filters);
bool crane_can_port_frame_valid(const crane_can_frame_t *f);
bool crane_can_port_filter_match(const crane_can_port_t *port, const crane_can_frame_t *f);
void crane_can_port_reset(crane_can_port_t *port);

int32_t crane_can_mem_send(crane_can_port_t *port, const crane_can_frame_t *frame);
int32_t crane_can_mem_receive(crane_can_port_t *port, crane_can_frame_t *frame, uint64_t *t_ns);
int32_t crane_can_mem_poll(const crane_can_port_t *port, bool *readable);

#endif
