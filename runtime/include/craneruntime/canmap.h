/*
 * craneruntime/canmap.h - the runtime's CAN mapping: which frames it sends and expects, over the
 * can/ layer's port (SocketCAN in deployment, the memory double in the unit tests).
 *
 * Per cycle, in scan order:
 *   crane_canmap_drain()           receive and decode whatever has arrived (non-blocking)
 *   crane_canmap_feedback_complete() lock-step: has this cycle's feedback set arrived?
 *   crane_canmap_take_inputs()     hand the cycle's inputs to the program, start the next cycle
 *   crane_canmap_write()           Command, setpoints, heartbeat (when due), then SYNC
 * Sent: Command 0x181, one setpoint frame per drive of the machine descriptor (TrolleySetpoint
 * 0x202, SlewSetpoint 0x203, LuffSetpoint 0x204, HoistSetpoint 0x205, in axis order), HeartbeatCtrl 0x701 every heartbeat_cycles, Sync 0x080 last (CANopen:
 * synchronous RPDOs before the SYNC that applies them).
 * Expected: the feedback of the descriptor's required axes, RopeAngle (each once per SYNC: the "feedback set"),
 * *Status, Emcy*, Heartbeat* of the machine's nodes. A frame failing E2E or range counts as missing.
 * Freshness (cranecan/codec.h): once a SYNC has been sent, a frame of an E2EFreshness message
 * (the feedback set, RopeLoad) whose alive counter does not answer the last SYNC sent or one of
 * the CRANE_FRESHNESS_WINDOW before it is stale: counted (stale, e2e_errors, rx_rejected) and
 * treated as an E2E failure, i.e. missing.
 * Operator commands (crane_canmap_set_operator_commands, [can] operator_commands): OperatorCommand
 * 0x187 of the operator panel (node 7), event-triggered. It has its own E2E receive state with the
 * widest counter window (any CRC-valid counter other than the last one is a new command, a lost
 * command between two is no gap to report) and no re-initialisation on repeats, so a command is
 * taken once per counter value: the same counter again is a repeat (counted, not executed). A frame
 * failing E2E (CRC, counter 15) or range (unknown Kind, start point or end point outside the DBC's
 * range) is counted with its reason and never executed. With operator_commands off the frame is
 * counted as ignored and not decoded.
 * A boot-up (heartbeat state 0) is latched for its cycle: take_inputs reports the node's state of
 * that cycle as boot-up even when a later heartbeat of the same cycle says operational, so a reboot
 * is never hidden by a quick restart (the NMT master's consumer, nmt_master.h, names it).
 * *Status, Emcy*, Heartbeat* of the machine's nodes, and RopeLoad 0x286 (the load cell, not part of the
 * feedback set: supervised by the program when [can] load_cell = required). A frame failing E2E or
 * range counts as missing.
 */
#ifndef CRANERUNTIME_CANMAP_H
#define CRANERUNTIME_CANMAP_H

#include <stdbool.h>
#include <stdint.h>

#include "cranecan/can_port.h"
#include "cranecan/codec.h"
#include "craneruntime/cia402_master.h"
#include "craneruntime/program.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    uint64_t rx_frames;      /**< frames received and accepted */
    uint64_t rx_rejected;    /**< frames rejected by the codec (any reason) */
    uint64_t e2e_errors;     /**< of which E2E failures (CRC, repeated, sequence, stale) */
    uint64_t stale;          /**< of which feedback answering an older SYNC than the window allows */
    uint64_t rx_ignored;     /**< valid frames the runtime does not use */
    uint64_t tx_frames;
    uint64_t tx_errors;      /**< sends / encodes refused */
    uint64_t missing;        /**< required feedback frames missing at take_inputs */
} crane_canmap_counters_t;

/** OperatorCommand 0x187 (the per-reason counts are in crane_canmap_t.op_rx.counters). */
typedef struct {
    uint64_t taken;          /**< commands handed to the program's inputs */
    uint64_t repeats;        /**< the counter of the previous frame: a repeat, not executed */
    uint64_t rejected;       /**< E2E (CRC, counter 15), DLC or range failures: never executed */
    uint64_t ignored_off;    /**< frames while operator_commands is off */
    uint64_t superseded;     /**< commands of any source dropped by the scan's merge (stop wins) */
    int32_t last_reason;     /**< CRANE_CAN_ERR_* of the last rejected frame, CRANE_CAN_OK: none */
    const char *last_signal; /**< the failing signal of the last range rejection ("OperatorCommand.Kind") */
} crane_canmap_operator_counters_t;

typedef struct {
    crane_can_port_t *port;
    const crane_rt_machine_t *machine; /**< which frames are expected and sent */
    crane_tx_t tx;
    crane_rx_t rx;
    uint8_t sync_counter;          /**< 1..240 */
    uint32_t heartbeat_cycles;
    uint64_t cycle;
    crane_program_inputs_t pending;
    uint32_t arrived;              /**< feedback frames of this cycle, bit per axis (valid or not) */
    crane_canmap_counters_t counters;
    bool operator_commands;        /**< OperatorCommand 0x187 is a command source */
    crane_rx_t op_rx;              /**< its E2E state and per-reason counters */
    crane_canmap_operator_counters_t op;
    bool load_seen;                /**< a RopeLoad (load cell) frame has been accepted once */
    bool load_arrived;             /**< ... in this cycle */
    uint32_t bootups;              /**< boot-up heartbeats (state 0) of this cycle, bit per axis */
    uint32_t bootups_taken;        /**< ... of the cycle the last take_inputs handed over */
    uint16_t emcy_code[CRANE_AXIS_COUNT]; /**< the last EMCY error code of each node (0: reset / none) */
    bool cia402;                   /**< [can] profile = cia402 (crane_canmap_set_cia402) */
    crane_cia402_drive_t drive[CRANE_AXIS_COUNT]; /**< the CiA 402 master's view of each drive */
    crane_cia402_scale_t scale[CRANE_AXIS_COUNT]; /**< the torque drives' conversion */
    uint32_t cia402_boot_cycles;   /**< bound of a wait for ready / switched on */
    uint32_t cia402_enable_cycles; /**< bound of a wait for operation enabled / quick stop active */
    int32_t cia402_reported;       /**< the axis of the refusal crane_canmap_cia402_news returned last, -1 none */
    char cia402_text[128];         /**< its text */
} crane_canmap_t;

/** The receive filters for the machine (for crane_can_port_open / _open_memory). */
int32_t crane_canmap_filters(const crane_rt_machine_t *machine, crane_can_filter_t *filters, uint32_t capacity,
                             uint32_t *count);

/** CRANE_RT_E_CONFIG for heartbeat_cycles 0 or no machine (crane_rt_machine_of of an unknown kind). */
int32_t crane_canmap_init(crane_canmap_t *map, crane_can_port_t *port, const crane_rt_machine_t *machine,
                          uint32_t heartbeat_cycles);

/** OperatorCommand 0x187 as a command source on (the default after init is off). */
int32_t crane_canmap_set_operator_commands(crane_canmap_t *map, bool on);

/**
 * The merge rule of two operator commands of one scan (several OperatorCommand frames, or the CAN
 * command and the host sources'): a stop wins over everything; otherwise the command already in
 * *into (the earlier source) stays. Returns true when a command was dropped (the caller counts it).
 */
bool crane_canmap_merge_command(crane_operator_cmd_t *into, const crane_operator_cmd_t *other);

/** Receives every frame available now. Returns CRANE_RT_OK or CRANE_RT_E_IO (port error). */
int32_t crane_canmap_drain(crane_canmap_t *map);

/** True when every required feedback frame of the current cycle has arrived (valid or not). */
bool crane_canmap_feedback_complete(const crane_canmap_t *map);

/** Moves the cycle's inputs out and resets them; inputs->cmd is the scan's OperatorCommand
 *  (CRANE_CMD_NONE: none), which crane_rt_scan_cycle merges with the host sources' command. */
int32_t crane_canmap_take_inputs(crane_canmap_t *map, crane_program_inputs_t *inputs);

/** Sends EmcyCtrl 0x081 (the runtime's CiA 301 EMCY). */
int32_t crane_canmap_send_emcy(crane_canmap_t *map, const crane_emcy_t *emcy);

/**
 * The cia402 profile (docs/CAN.md "Profile cia402"; on = false: native, the rest unused): the drives' PDOs of can/crane_cia402.dbc in place
 * of the Command frame and the native setpoints, feedback and status; every drive axis of the
 * machine that carries an effort needs its scale. CRANE_RT_E_NULL, CRANE_RT_E_CONFIG (a bound 0, a
 * torque drive without a valid scale).
 */
int32_t crane_canmap_set_cia402(crane_canmap_t *map, bool on, const crane_cia402_scale_t *scale, uint32_t boot_cycles,
                                uint32_t enable_cycles);

/**
 * The first drive whose CiA 402 wait has timed out, as text: "CiA 402: node 2 (trolley) statusword
 * 0x0240 (switch on disabled): not operation enabled after 20 scans". Returns the axis, -1 for none
 * (text "" then). CRANE_RT_E_NULL for a NULL map or text with cap 0.
 */
int32_t crane_canmap_cia402_refusal(const crane_canmap_t *map, char *text, uint32_t cap);

/** The refusal text once per refusal (a new axis timing out), else NULL; the executive logs it. */
const char *crane_canmap_cia402_news(crane_canmap_t *map);

/** Encodes and sends the cycle's frames. A refused frame is counted; the SYNC is always tried. */
int32_t crane_canmap_write(crane_canmap_t *map, const crane_program_outputs_t *out);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_CANMAP_H */
