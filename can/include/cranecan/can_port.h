/**
 * @file can_port.h
 * @brief The runtime's window onto a CAN bus: SocketCAN, or an in-memory double.
 *
 * Small on purpose: open with kernel receive filters, non-blocking send and
 * receive, poll with a timeout, bus state, counters, close. The same functions
 * serve two backends selected at open time:
 *   - crane_can_port_open():        a raw SocketCAN socket on "can0", "vcan0", ...
 *   - crane_can_port_open_memory(): in-memory queues for unit tests of logic
 *     (cranecan/can_port_mem.h injects frames and error frames, takes sent ones).
 * The runtime's code path is identical for both: no function pointers, no
 * link-time substitution, one switch per call.
 *
 * Error frames never reach the caller. They are consumed by the port, counted,
 * and turned into a bus state (ERROR_ACTIVE, ERROR_WARNING, ERROR_PASSIVE,
 * BUS_OFF) following the Linux CAN error-frame ABI (linux/can/error.h). A flood
 * of them costs at most CRANE_CAN_PORT_RX_BUDGET frames per receive call.
 *
 * Bounded queues: the kernel socket buffer is sized (SO_RCVBUF) and its drops are
 * read back (SO_RXQ_OVFL) into counters.rx_dropped; frames the kernel refuses to
 * send (ENOBUFS: the interface's txqueuelen is full) wait in a fixed queue of
 * CRANE_CAN_PORT_TXQ_LEN frames and are retried first; beyond that send fails with
 * CRANE_CAN_ERR_TX_FULL. No heap.
 *
 * Receive timestamps are the kernel's (SO_TIMESTAMPNS, CLOCK_REALTIME, ns), taken
 * when the driver received the frame, not when the application got round to it.
 */
#ifndef CRANECAN_CAN_PORT_H
#define CRANECAN_CAN_PORT_H

#include <stdbool.h>
#include <stdint.h>

#include "cranecan/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_CAN_PORT_MAX_FILTERS (32U)
#define CRANE_CAN_PORT_TXQ_LEN     (16U)
#define CRANE_CAN_PORT_RXQ_LEN     (64U)  /**< memory backend's receive queue */
#define CRANE_CAN_PORT_RX_BUDGET   (64U)  /**< frames inspected per receive call */
#define CRANE_CAN_PORT_IFNAME_LEN  (16U)  /**< IFNAMSIZ, including the NUL */

typedef enum {
    CRANE_CAN_STATE_ERROR_ACTIVE = 0,
    CRANE_CAN_STATE_ERROR_WARNING = 1,  /**< an error counter reached 96 */
    CRANE_CAN_STATE_ERROR_PASSIVE = 2,  /**< an error counter reached 128 */
    CRANE_CAN_STATE_BUS_OFF = 3         /**< TEC reached 256: the node is off the bus */
} crane_can_state_t;

/** Accepts a standard data frame when (frame.id & mask) == (id & mask). */
typedef struct {
    uint32_t id;
    uint32_t mask;
} crane_can_filter_t;

typedef struct {
    uint64_t rx_frames;          /**< data frames handed to the caller */
    uint64_t tx_frames;          /**< frames accepted by the kernel (or the double) */
    uint64_t tx_queued;          /**< frames that had to wait in the port's tx queue */
    uint64_t tx_dropped;         /**< sends refused with CRANE_CAN_ERR_TX_FULL / BUS_OFF */
    uint64_t rx_dropped;         /**< frames the kernel (or the double) dropped: queue full */
    uint64_t rx_filtered;        /**< memory backend: injected frames outside the filters */
    uint64_t error_frames;       /**< error frames consumed */
    uint64_t bus_off;            /**< transitions into BUS_OFF */
    uint64_t error_passive;      /**< transitions into ERROR_PASSIVE */
    uint64_t error_warning;      /**< transitions into ERROR_WARNING */
    uint64_t restarts;           /**< controller restarts after bus-off */
    uint64_t controller_overflow; /**< controller reported rx/tx overflow */
} crane_can_port_counters_t;

typedef struct {
    crane_can_frame_t frame;
    uint64_t t_ns;
} crane_can_timed_frame_t;

/** Fixed ring of frames. */
typedef struct {
    crane_can_timed_frame_t slot[CRANE_CAN_PORT_RXQ_LEN];
    uint32_t head;
    uint32_t count;
    uint32_t capacity;           /**< <= CRANE_CAN_PORT_RXQ_LEN */
} crane_can_queue_t;

typedef enum {
    CRANE_CAN_BACKEND_CLOSED = 0,
    CRANE_CAN_BACKEND_SOCKETCAN = 1,
    CRANE_CAN_BACKEND_MEMORY = 2
} crane_can_backend_t;

/** A port. Treat the members as private; read them through the functions. */
typedef struct {
    crane_can_backend_t backend;
    int fd;                              /**< SocketCAN socket, -1 otherwise */
    crane_can_state_t state;
    crane_can_port_counters_t counters;
    int last_errno;                      /**< errno of the last CRANE_CAN_ERR_SYS */
    char ifname[CRANE_CAN_PORT_IFNAME_LEN];
    crane_can_filter_t filters[CRANE_CAN_PORT_MAX_FILTERS];
    uint32_t n_filters;
    crane_can_queue_t txq;               /**< socketcan: backlog; memory: the "wire" */
    crane_can_queue_t rxq;               /**< memory: injected frames */
} crane_can_port_t;

/**
 * Opens a raw SocketCAN socket bound to ifname, non-blocking, with kernel
 * receive filters (n_filters == 0: receive every standard and extended frame),
 * all error classes enabled, kernel timestamps and drop accounting on.
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_ARG (name too long,
 *         too many filters, filter id/mask beyond 11 bits), CRANE_CAN_ERR_IFNAME,
 *         CRANE_CAN_ERR_SYS (socket calls; see last_errno)
 */
int32_t crane_can_port_open(crane_can_port_t *port, const char *ifname, const crane_can_filter_t *filters,
                            uint32_t n_filters);

/** Opens the in-memory test double with the same filter semantics. */
int32_t crane_can_port_open_memory(crane_can_port_t *port, const crane_can_filter_t *filters,
                                   uint32_t n_filters);

/**
 * Sends one frame without blocking. Queued frames go first, preserving order.
 * @return CRANE_CAN_OK (sent or queued), CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_CLOSED,
 *         CRANE_CAN_ERR_ARG (dlc > 8, id beyond 11/29 bits), CRANE_CAN_ERR_BUS_OFF,
 *         CRANE_CAN_ERR_TX_FULL, CRANE_CAN_ERR_SYS
 */
int32_t crane_can_port_send(crane_can_port_t *port, const crane_can_frame_t *frame);

/**
 * Receives one data frame without blocking. Error frames met on the way are
 * consumed (state, counters) and not returned.
 * @param t_ns out, optional: kernel receive time (memory backend: injected time)
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_AGAIN (nothing, or only error frames, within
 *         the budget), CRANE_CAN_ERR_NULL, CRANE_CAN_ERR_CLOSED, CRANE_CAN_ERR_SYS
 */
int32_t crane_can_port_receive(crane_can_port_t *port, crane_can_frame_t *frame, uint64_t *t_ns);

/**
 * Waits up to timeout_ms (0: just look; < 0: forever) until a frame can be
 * received; also flushes the tx queue when the socket becomes writable. The
 * memory backend never waits.
 * @return CRANE_CAN_OK (*readable says whether to call receive), CRANE_CAN_ERR_NULL,
 *         CRANE_CAN_ERR_CLOSED, CRANE_CAN_ERR_SYS
 */
int32_t crane_can_port_poll(crane_can_port_t *port, int32_t timeout_ms, bool *readable);

int32_t crane_can_port_state(const crane_can_port_t *port, crane_can_state_t *state);
int32_t crane_can_port_counters(const crane_can_port_t *port, crane_can_port_counters_t *counters);

/** Closes the port; closing a closed port is OK. */
int32_t crane_can_port_close(crane_can_port_t *port);

/** "ERROR_ACTIVE", ... ; "INVALID" for others. Never NULL. */
const char *crane_can_state_name(crane_can_state_t state);

/* Linux CAN error-frame ABI (linux/can/error.h), restated so that the state
 * logic is shared by both backends and testable without a kernel. */
#define CRANE_CAN_ERR_FLAG_BIT        (0x20000000UL) /**< CAN_ERR_FLAG in can_id */
#define CRANE_CAN_ERRCLASS_TX_TIMEOUT (0x001UL)
#define CRANE_CAN_ERRCLASS_LOSTARB    (0x002UL)
#define CRANE_CAN_ERRCLASS_CRTL       (0x004UL)      /**< details in data[1] */
#define CRANE_CAN_ERRCLASS_PROT       (0x008UL)
#define CRANE_CAN_ERRCLASS_TRX        (0x010UL)
#define CRANE_CAN_ERRCLASS_ACK        (0x020UL)
#define CRANE_CAN_ERRCLASS_BUSOFF     (0x040UL)
#define CRANE_CAN_ERRCLASS_BUSERROR   (0x080UL)
#define CRANE_CAN_ERRCLASS_RESTARTED  (0x100UL)
#define CRANE_CAN_ERRCLASS_CNT        (0x200UL)      /**< TEC in data[6], REC in data[7] */
#define CRANE_CAN_ERRCRTL_RX_OVERFLOW (0x01U)
#define CRANE_CAN_ERRCRTL_TX_OVERFLOW (0x02U)
#define CRANE_CAN_ERRCRTL_RX_WARNING  (0x04U)
#define CRANE_CAN_ERRCRTL_TX_WARNING  (0x08U)
#define CRANE_CAN_ERRCRTL_RX_PASSIVE  (0x10U)
#define CRANE_CAN_ERRCRTL_TX_PASSIVE  (0x20U)
#define CRANE_CAN_ERRCRTL_ACTIVE      (0x40U)

/**
 * Applies one error frame (class bits from can_id without CAN_ERR_FLAG, 8 data
 * bytes) to the port's state and counters. Used by both backends; public so the
 * interpretation can be unit-tested frame by frame.
 * @return CRANE_CAN_OK, CRANE_CAN_ERR_NULL
 */
int32_t crane_can_port_apply_error_frame(crane_can_port_t *port, uint32_t err_class, const uint8_t *data);

#ifdef __cplusplus
}
#endif
#endif
