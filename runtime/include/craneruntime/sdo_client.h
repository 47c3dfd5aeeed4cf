/*
 * craneruntime/sdo_client.h - a CiA 301 SDO client (expedited transfers) for the NMT master's
 * configuration of the nodes at boot ([can] sdo_config, sdo_timeout; docs/CAN.md "SDO
 * configuration at boot").
 *
 * One client per node (its SDO channel 0x600+n / 0x580+n). A plan is a list of requests, each an
 * expedited download (write) or an upload (read back) with the expected value. The client is a
 * non-blocking state machine: crane_sdo_step sends the next request when the previous one is
 * answered and bounds each answer by the timeout; crane_sdo_frame takes the node's responses. The
 * first abort, timeout, read-back mismatch or protocol error ends the plan as FAILED with what,
 * where and why (crane_sdo_fail_text).
 *
 * crane_sdo_plan_node builds a node's plan from the generated tables (cranecan/sdo_config_gen.h,
 * gen_eds.py over crane.dbc, one set per bus profile: the values of the node's EDS), in the order a CiA 301 master uses:
 * per PDO, COB-ID with bit 31 (disable), mapping count 0, each mapping entry, the count,
 * transmission type, COB-ID valid (enable); then 0x1017 producer heartbeat time; then the upload
 * of every final value, compared with what was written.
 */
#ifndef CRANERUNTIME_SDO_CLIENT_H
#define CRANERUNTIME_SDO_CLIENT_H

#include <stdbool.h>
#include <stdint.h>

#include "cranecan/can_port.h"
#include "cranecan/sdo_config_gen.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_SDO_RX_BASE 0x600U /**< client -> server (the node receives) */
#define CRANE_SDO_TX_BASE 0x580U /**< server -> client */
#define CRANE_SDO_PLAN_MAX CRANE_SDO_CFG_REQUESTS_MAX

typedef enum {
    CRANE_SDO_IDLE = 0,   /**< no plan yet */
    CRANE_SDO_BUSY = 1,   /**< requests outstanding */
    CRANE_SDO_DONE = 2,   /**< every request answered as expected */
    CRANE_SDO_FAILED = 3  /**< see fail, fail_at */
} crane_sdo_state_t;

typedef enum {
    CRANE_SDO_FAIL_NONE = 0,
    CRANE_SDO_FAIL_ABORT = 1,    /**< the node aborted the transfer (abort_code) */
    CRANE_SDO_FAIL_TIMEOUT = 2,  /**< no response within the timeout */
    CRANE_SDO_FAIL_MISMATCH = 3, /**< the read-back value differs from the written one (got) */
    CRANE_SDO_FAIL_PROTOCOL = 4, /**< a response of the wrong kind, object or size */
    CRANE_SDO_FAIL_IO = 5        /**< the request could not be sent */
} crane_sdo_fail_t;

typedef struct {
    uint16_t index;
    uint8_t sub;
    uint8_t size;    /**< bytes, 1..4 */
    bool upload;     /**< false: download value; true: upload and compare with value */
    uint32_t value;
} crane_sdo_request_t;

typedef struct {
    crane_can_port_t *port;
    uint8_t node;
    int64_t timeout_ns;
    crane_sdo_request_t plan[CRANE_SDO_PLAN_MAX];
    uint32_t n;          /**< requests in the plan */
    uint32_t next;       /**< the request outstanding (BUSY) or failed (FAILED) */
    bool waiting;        /**< a request is on the bus */
    int64_t sent_ns;
    crane_sdo_state_t state;
    crane_sdo_fail_t fail;
    uint32_t abort_code; /**< FAIL_ABORT */
    uint32_t got;        /**< FAIL_MISMATCH: the value read back */
    uint32_t requests;   /**< sent */
    uint32_t responses;  /**< accepted */
} crane_sdo_client_t;

/** CRANE_RT_E_CONFIG for node outside 1..127 or a timeout outside [0.001, 60] s. */
int32_t crane_sdo_init(crane_sdo_client_t *c, crane_can_port_t *port, uint8_t node, double timeout_s);

/** Appends one request; CRANE_RT_E_CONFIG when the plan is full, the size is not 1..4 or the
 *  value does not fit the size. */
int32_t crane_sdo_add(crane_sdo_client_t *c, bool upload, uint16_t index, uint8_t sub, uint8_t size, uint32_t value);

/** The node's boot configuration from the generated tables of the bus profile (see above; cia402:
 *  [can] profile = cia402, the maps of can/eds/cia402/, else the native ones of can/eds/);
 *  CRANE_RT_E_CONFIG when the tables have no such node. */
int32_t crane_sdo_plan_node(crane_sdo_client_t *c, bool cia402);

/** A received frame: the node's SDO response (0x580+n), others are ignored. */
void crane_sdo_frame(crane_sdo_client_t *c, const crane_can_frame_t *f);

/** One step at now_ns (any monotonic clock): sends the next request, or fails on the timeout. */
crane_sdo_state_t crane_sdo_step(crane_sdo_client_t *c, int64_t now_ns);

/** The CiA 301 name of an SDO abort code ("unknown abort code" if not one of CiA 301's). */
const char *crane_sdo_abort_name(uint32_t code);

/** Text of a failure: "download 0x1600:01 = 0x20070108: aborted, 0x06010002 (attempt to write a
 *  read only object)"; "none" when not FAILED. */
void crane_sdo_fail_text(const crane_sdo_client_t *c, char *buf, uint32_t size);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_SDO_CLIENT_H */
