/* In-memory test double of the CAN port, and the pieces both backends share
 * (queues, filter matching, error-frame interpretation). */
#include <string.h>

#include "can_port_internal.h"
#include "cranecan/can_port_mem.h"

void crane_can_queue_init(crane_can_queue_t *q, uint32_t capacity)
{
    q->head = 0U;
    q->count = 0U;
    q->capacity = (capacity > CRANE_CAN_PORT_RXQ_LEN) ? CRANE_CAN_PORT_RXQ_LEN : capacity;
}

bool crane_can_queue_push(crane_can_queue_t *q, const crane_can_frame_t *f, uint64_t t_ns)
{
    bool ok = false;
    if (q->count < q->capacity) {
        const uint32_t tail = (q->head + q->count) % CRANE_CAN_PORT_RXQ_LEN;
        q->slot[tail].frame = *f;
        q->slot[tail].t_ns = t_ns;
        q->count++;
        ok = true;
    }
    return ok;
}

bool crane_can_queue_peek(const crane_can_queue_t *q, crane_can_timed_frame_t *out)
{
    bool ok = false;
    if (q->count > 0U) {
        *out = q->slot[q->head];
        ok = true;
    }
    return ok;
}

void crane_can_queue_drop_head(crane_can_queue_t *q)
{
    if (q->count > 0U) {
        q->head = (q->head + 1U) % CRANE_CAN_PORT_RXQ_LEN;
        q->count--;
    }
}

bool crane_can_port_filters_valid(const crane_can_filter_t *filters, uint32_t n_filters)
{
    bool ok = (n_filters <= CRANE_CAN_PORT_MAX_FILTERS) && ((filters != NULL) || (n_filters == 0U));
    for (uint32_t i = 0U; ok && (i < n_filters); i++) {
        ok = (filters[i].id <= CAN_SFF_MAX_ID) && (filters[i].mask <= CAN_SFF_MAX_ID);
    }
    return ok;
}

bool crane_can_port_frame_valid(const crane_can_frame_t *f)
{
    const uint32_t max_id = f->extended ? CAN_EFF_MAX_ID : CAN_SFF_MAX_ID;
    return (f->dlc <= CRANE_CAN_MAX_DLC) && (f->id <= max_id);
}

/* Same semantics as the kernel filter the SocketCAN backend installs: standard
 * data frames only when filters are set; everything when none are. */
bool crane_can_port_filter_match(const crane_can_port_t *port, const crane_can_frame_t *f)
{
    bool match = (port->n_filters == 0U);
    if ((!match) && (!f->extended) && (!f->remote)) {
        for (uint32_t i = 0U; (!match) && (i < port->n_filters); i++) {
            const crane_can_filter_t *flt = &port->filters[i];
            match = ((f->id & flt->mask) == (flt->id & flt->mask));
        }
    }
    return match;
}

void crane_can_port_reset(crane_can_port_t *port)
{
    (void)memset(port, 0, sizeof(*port));
    port->backend = CRANE_CAN_BACKEND_CLOSED;
    port->fd = -1;
    port->state = CRANE_CAN_STATE_ERROR_ACTIVE;
    crane_can_queue_init(&port->txq, CRANE_CAN_PORT_TXQ_LEN);
    crane_can_queue_init(&port->rxq, CRANE_CAN_PORT_RXQ_LEN);
}

static void enter_state(crane_can_port_t *port, crane_can_state_t s)
{
    if (s != port->state) {
        switch (s) {
        case CRANE_CAN_STATE_BUS_OFF: port->counters.bus_off++; break;
        case CRANE_CAN_STATE_ERROR_PASSIVE: port->counters.error_passive++; break;
        case CRANE_CAN_STATE_ERROR_WARNING: port->counters.error_warning++; break;
        default: break;
        }
        port->state = s;
    }
}

int32_t crane_can_port_apply_error_frame(crane_can_port_t *port, uint32_t err_class, const uint8_t *data)
{
    if ((port == NULL) || (data == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    port->counters.error_frames++;
    /* Order matters: a restart clears bus-off; a controller report of "back to
     * active" clears passive/warning; bus-off dominates anything in the same frame. */
    if ((err_class & CRANE_CAN_ERRCLASS_RESTARTED) != 0UL) {
        port->counters.restarts++;
        enter_state(port, CRANE_CAN_STATE_ERROR_ACTIVE);
    }
    if ((err_class & CRANE_CAN_ERRCLASS_CRTL) != 0UL) {
        const uint8_t c = data[1];
        if ((c & (CRANE_CAN_ERRCRTL_RX_OVERFLOW | CRANE_CAN_ERRCRTL_TX_OVERFLOW)) != 0U) {
            port->counters.controller_overflow++;
        }
        if ((c & (CRANE_CAN_ERRCRTL_RX_PASSIVE | CRANE_CAN_ERRCRTL_TX_PASSIVE)) != 0U) {
            enter_state(port, CRANE_CAN_STATE_ERROR_PASSIVE);
        } else if ((c & (CRANE_CAN_ERRCRTL_RX_WARNING | CRANE_CAN_ERRCRTL_TX_WARNING)) != 0U) {
            /* Warning is reported on the way up; never downgrade passive to it. */
            if (port->state == CRANE_CAN_STATE_ERROR_ACTIVE) {
                enter_state(port, CRANE_CAN_STATE_ERROR_WARNING);
            }
        } else if ((c & CRANE_CAN_ERRCRTL_ACTIVE) != 0U) {
            if (port->state != CRANE_CAN_STATE_BUS_OFF) {
                enter_state(port, CRANE_CAN_STATE_ERROR_ACTIVE);
            }
        } else {
            /* overflow only: no state change */
        }
    }
    if ((err_class & CRANE_CAN_ERRCLASS_BUSOFF) != 0UL) {
        enter_state(port, CRANE_CAN_STATE_BUS_OFF);
    }
    return CRANE_CAN_OK;
}

int32_t crane_can_port_open_memory(crane_can_port_t *port, const crane_can_filter_t *filters, uint32_t n_filters)
{
    if (port == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    if (!crane_can_port_filters_valid(filters, n_filters)) {
        return CRANE_CAN_ERR_ARG;
    }
    crane_can_port_reset(port);
    for (uint32_t i = 0U; i < n_filters; i++) {
        port->filters[i] = filters[i];
    }
    port->n_filters = n_filters;
    (void)memcpy(port->ifname, "mem", 4U);
    port->backend = CRANE_CAN_BACKEND_MEMORY;
    return CRANE_CAN_OK;
}

int32_t crane_can_mem_send(crane_can_port_t *port, const crane_can_frame_t *frame)
{
    int32_t rc = CRANE_CAN_OK;
    if (crane_can_queue_push(&port->txq, frame, 0U)) {
        port->counters.tx_frames++;
    } else {
        port->counters.tx_dropped++;
        rc = CRANE_CAN_ERR_TX_FULL;
    }
    return rc;
}

int32_t crane_can_mem_receive(crane_can_port_t *port, crane_can_frame_t *frame, uint64_t *t_ns)
{
    crane_can_timed_frame_t tf;
    int32_t rc = CRANE_CAN_ERR_AGAIN;
    if (crane_can_queue_peek(&port->rxq, &tf)) {
        crane_can_queue_drop_head(&port->rxq);
        *frame = tf.frame;
        if (t_ns != NULL) {
            *t_ns = tf.t_ns;
        }
        port->counters.rx_frames++;
        rc = CRANE_CAN_OK;
    }
    return rc;
}

int32_t crane_can_mem_poll(const crane_can_port_t *port, bool *readable)
{
    *readable = (port->rxq.count > 0U);
    return CRANE_CAN_OK;
}

int32_t crane_can_port_mem_inject(crane_can_port_t *port, const crane_can_frame_t *frame, uint64_t t_ns)
{
    if ((port == NULL) || (frame == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    if ((port->backend != CRANE_CAN_BACKEND_MEMORY) || (!crane_can_port_frame_valid(frame))) {
        return CRANE_CAN_ERR_ARG;
    }
    int32_t rc = CRANE_CAN_OK;
    if (!crane_can_port_filter_match(port, frame)) {
        port->counters.rx_filtered++;
    } else if (!crane_can_queue_push(&port->rxq, frame, t_ns)) {
        port->counters.rx_dropped++;
        rc = CRANE_CAN_ERR_TX_FULL;
    } else {
        /* delivered */
    }
    return rc;
}

int32_t crane_can_port_mem_inject_error(crane_can_port_t *port, uint32_t err_class, const uint8_t *data)
{
    if ((port == NULL) || (data == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    if (port->backend != CRANE_CAN_BACKEND_MEMORY) {
        return CRANE_CAN_ERR_ARG;
    }
    return crane_can_port_apply_error_frame(port, err_class, data);
}

int32_t crane_can_port_mem_take_tx(crane_can_port_t *port, crane_can_frame_t *frame)
{
    if ((port == NULL) || (frame == NULL)) {
        return CRANE_CAN_ERR_NULL;
    }
    if (port->backend != CRANE_CAN_BACKEND_MEMORY) {
        return CRANE_CAN_ERR_ARG;
    }
    crane_can_timed_frame_t tf;
    int32_t rc = CRANE_CAN_ERR_AGAIN;
    if (crane_can_queue_peek(&port->txq, &tf)) {
        crane_can_queue_drop_head(&port->txq);
        *frame = tf.frame;
        rc = CRANE_CAN_OK;
    }
    return rc;
}

int32_t crane_can_port_mem_set_tx_capacity(crane_can_port_t *port, uint32_t capacity)
{
    if (port == NULL) {
        return CRANE_CAN_ERR_NULL;
    }
    if ((port->backend != CRANE_CAN_BACKEND_MEMORY) || (capacity < 1U) || (capacity > CRANE_CAN_PORT_TXQ_LEN)) {
        return CRANE_CAN_ERR_ARG;
    }
    port->txq.capacity = capacity;
    return CRANE_CAN_OK;
}
