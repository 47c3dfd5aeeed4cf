/*
 * craneruntime/nmt_master.h - the runtime as CiA 301 NMT master and heartbeat consumer, and its
 * EMCY producer ([can] nmt_master, nmt_boot_timeout, emcy_producer; docs/CAN.md "NMT master").
 *
 * Boot sequence (before the first scan, crane_nmt_boot_step from a loop that feeds it every frame):
 *   RESET       our own boot-up 0x701#00, then NMT reset communication to all nodes (0x000#8200)
 *   WAIT_BOOTUP every expected node (the machine's required axes) sends its boot-up 0x700+n#00
 *   CONFIGURE   ([can] sdo_config, crane_nmt_set_sdo) each expected node configured by SDO, all
 *               in parallel (sdo_client.h: PDO parameters, 0x1017, read back); the first failure
 *               refuses the start naming node, object and abort code, and sends the runtime's EMCY
 *   WAIT_OPER   NMT start to all (0x000#0100); every expected node reports operational (05)
 *   DONE        the cycle may start
 *   REFUSED     a node missed the boot timeout in WAIT_BOOTUP or WAIT_OPER: `missing_axis` names it
 * Heartbeat consumer (crane_nmt_consume, once per scan after the inputs are taken): per expected
 * node, a boot-up (a reboot), a state other than operational, or no heartbeat for consumer_cycles
 * (the program's heartbeat_timeout_cycles: one consumer time, one reaction) is an event naming the
 * node. The reaction itself is the program's (heartbeat_lost / drive_fault -> SAFE_STOP); this
 * module says what happened, in the log, the statistics and the runtime's EMCY.
 */
#ifndef CRANERUNTIME_NMT_MASTER_H
#define CRANERUNTIME_NMT_MASTER_H

#include <stdbool.h>
#include <stdint.h>

#include "cranecan/can_port.h"
#include "cranecan/codec.h"
#include "craneruntime/canmap.h"
#include "craneruntime/program.h"
#include "craneruntime/sdo_client.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_NMT_COB_ID 0x000U
#define CRANE_NMT_CMD_START ((uint8_t)0x01U)
#define CRANE_NMT_CMD_STOP ((uint8_t)0x02U)
#define CRANE_NMT_CMD_PRE_OPERATIONAL ((uint8_t)0x80U)
#define CRANE_NMT_CMD_RESET_NODE ((uint8_t)0x81U)
#define CRANE_NMT_CMD_RESET_COMMUNICATION ((uint8_t)0x82U)
#define CRANE_NMT_STATE_BOOTUP ((uint8_t)0x00U)
#define CRANE_NMT_STATE_STOPPED ((uint8_t)0x04U)
#define CRANE_NMT_STATE_OPERATIONAL ((uint8_t)0x05U)
#define CRANE_NMT_STATE_PRE_OPERATIONAL ((uint8_t)0x7FU)

typedef enum {
    CRANE_NMT_BOOT_RESET = 0,
    CRANE_NMT_BOOT_WAIT_BOOTUP = 1,
    CRANE_NMT_BOOT_WAIT_OPERATIONAL = 2,
    CRANE_NMT_BOOT_DONE = 3,
    CRANE_NMT_BOOT_REFUSED = 4,
    CRANE_NMT_BOOT_CONFIGURE = 5
} crane_nmt_boot_t;

/** The runtime's EMCY when the SDO configuration of a node fails at boot (CiA 301: communication,
 *  generic); CraneFault = the object index, Detail = node | sub-index << 8 | crane_sdo_fail_t << 16. */
#define CRANE_NMT_EMCY_SDO_CONFIG 0x8100U

typedef enum {
    CRANE_NMT_EV_NONE = 0,
    CRANE_NMT_EV_HEARTBEAT_MISSING = 1, /**< no heartbeat for the consumer time */
    CRANE_NMT_EV_STATE = 2,             /**< a heartbeat with a state other than operational */
    CRANE_NMT_EV_BOOTUP = 3,            /**< a boot-up mid-cycle: the node rebooted */
    CRANE_NMT_EV_EMCY = 4               /**< an EMCY with an error code != 0 */
} crane_nmt_event_kind_t;

typedef struct {
    crane_nmt_event_kind_t kind;
    int32_t axis;        /**< crane_axis_t of the node, -1: none */
    uint8_t node;        /**< its CANopen node ID */
    uint8_t state;       /**< CRANE_NMT_EV_STATE: the state it reported */
    uint16_t emcy_code;  /**< CRANE_NMT_EV_EMCY: its error code */
    uint64_t cycle;      /**< scan of the event */
} crane_nmt_event_t;

typedef struct {
    crane_can_port_t *port;
    bool expected[CRANE_AXIS_COUNT];
    uint8_t node_id[CRANE_AXIS_COUNT];
    int64_t boot_timeout_ns;
    uint32_t consumer_cycles;
    crane_nmt_boot_t boot;
    int64_t boot_since_ns;             /**< entry into the current boot state */
    bool booted[CRANE_AXIS_COUNT];
    bool operational[CRANE_AXIS_COUNT];
    int32_t missing_axis;              /**< REFUSED: the first node that missed, -1: none */
    crane_nmt_boot_t refused_in;       /**< REFUSED: in which state */
    uint32_t hb_missing[CRANE_AXIS_COUNT];
    uint8_t last_state[CRANE_AXIS_COUNT];
    uint16_t last_emcy[CRANE_AXIS_COUNT];
    crane_nmt_event_t last_event;      /**< the last consumer event (kind NONE: none yet) */
    uint64_t events;
    uint64_t tx_frames;
    uint64_t tx_errors;
    uint64_t emcy_sent;                /**< EmcyCtrl frames sent */
    bool sdo_on;                       /**< CONFIGURE between WAIT_BOOTUP and WAIT_OPER */
    bool sdo_emcy;                     /**< an EmcyCtrl on a failed configuration */
    bool sdo_cia402;                   /**< the cia402 profile's tables (crane_nmt_set_sdo_cia402) */
    double sdo_timeout_s;
    crane_sdo_client_t sdo[CRANE_AXIS_COUNT];
} crane_nmt_master_t;

#define CRANE_NMT_CONSUME 1U /**< crane_nmt_after_scan: run the heartbeat consumer */
#define CRANE_NMT_EMCY 2U    /**< ... send the runtime's EMCY */
#define CRANE_NMT_QUIET 4U   /**< ... without the event line on stderr */

/** CRANE_RT_E_CONFIG for no machine, consumer_cycles 0 or a boot timeout outside [0.1, 60] s. */
int32_t crane_nmt_init(crane_nmt_master_t *m, crane_can_port_t *port, const crane_rt_machine_t *machine,
                       double boot_timeout_s, uint32_t consumer_cycles);

/** The SDO configuration step at boot (off after crane_nmt_init): on, the per-request timeout
 *  (crane_sdo_init's bounds) and whether a failure sends the runtime's EMCY. */
int32_t crane_nmt_set_sdo(crane_nmt_master_t *m, bool on, double timeout_s, bool emcy);

/** The bus profile of the SDO configuration ([can] profile; native after crane_nmt_init): cia402
 *  writes the CiA 402 drives' maps (can/eds/cia402/), not the native ones. */
int32_t crane_nmt_set_sdo_cia402(crane_nmt_master_t *m, bool cia402);

/** The receive filter of the SDO responses 0x581..0x587 (the nodes' SDO servers). */
crane_can_filter_t crane_nmt_sdo_filter(void);

/** The refusal of a REFUSED boot, as crane_nmt_boot_run prints it (without the prefix). */
void crane_nmt_refusal_text(const crane_nmt_master_t *m, char *buf, uint32_t size);

/** Sends one NMT command (0x000, 2 bytes) to node (0: all). */
int32_t crane_nmt_send(crane_nmt_master_t *m, uint8_t command, uint8_t node);

/** A frame received during the boot sequence: the boot-ups and heartbeats of the expected nodes,
 *  and in CONFIGURE their SDO responses. */
void crane_nmt_boot_frame(crane_nmt_master_t *m, const crane_can_frame_t *f);

/** One step of the boot sequence at time now_ns (any monotonic clock); returns the new state. */
crane_nmt_boot_t crane_nmt_boot_step(crane_nmt_master_t *m, int64_t now_ns);

/** The whole boot sequence on the port, on CLOCK_MONOTONIC, with the SDO configuration step as
 *  crane_nmt_set_sdo(sdo, sdo_timeout_s, emcy) sets it: CRANE_RT_OK when DONE, else CRANE_RT_E_IO
 *  with the refusal, naming the node (and object, abort code), on stderr. */
int32_t crane_nmt_boot_run(crane_nmt_master_t *m, bool sdo, double sdo_timeout_s, bool emcy);

/** The port's receive filters: the canmap's (crane_canmap_filters), and with sdo the nodes' SDO
 *  responses; CRANE_RT_E_CONFIG when cap has no room for them. */
int32_t crane_nmt_filters(const crane_rt_machine_t *machine, bool sdo, crane_can_filter_t *filters, uint32_t cap,
                          uint32_t *n);

/** The heartbeat consumer, once per scan, on the inputs the scan took (canmap's bootups and EMCY
 *  codes of that scan); true and *ev when a new event happened. */
bool crane_nmt_consume(crane_nmt_master_t *m, const crane_canmap_t *map, const crane_program_inputs_t *in,
                       uint64_t cycle, crane_nmt_event_t *ev);

/** Text of an event ("node 2 (trolley): boot-up mid-cycle (reboot)"); "none" for kind NONE. */
void crane_nmt_event_text(const crane_nmt_event_t *ev, char *buf, uint32_t size);

/**
 * The runtime's EMCY for this scan's program event: a trip into SAFE_STOP / FAULT (but an operator
 * stop, which is no error) gives the cause's error code, the leaving of SAFE_STOP / FAULT the
 * error reset 0000. The NMT event of that node, when there is one, goes into Detail. False: none.
 */
bool crane_nmt_emcy_for(const crane_program_event_t *pe, const crane_nmt_event_t *last, crane_emcy_t *e);

/** The executive's hook after each scan: the consumer and / or the EMCY producer (flags). */
void crane_nmt_after_scan(crane_nmt_master_t *m, crane_canmap_t *map, const crane_program_inputs_t *in,
                          const crane_program_outputs_t *out, uint64_t cycle, uint32_t flags);

/** The CiA 301 error code of a cause (0 for none and operator_stop). */
uint16_t crane_nmt_emcy_code(crane_cause_t cause);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_NMT_MASTER_H */
