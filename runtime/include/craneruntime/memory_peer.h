/*
 * craneruntime/memory_peer.h - the other node on the in-memory CAN bus (`--interface memory`).
 *
 * Plays the drives and the rope-angle sensor so that the runtime's scan cycle does its full work
 * without a CAN kernel: every cycle it takes and decodes what the runtime sent (with its own E2E
 * state, so a bad frame from the runtime is counted here), and answers the SYNC with the machine's
 * feedback set, drive statuses and (every 10th cycle) heartbeats.
 *
 * Bridge: the trolley-pendulum of the planner's model (trolley mass m1, point payload m on a rope of
 * prescribed length), driven by the force setpoint while the drive is enabled with the brake
 * released, locked otherwise; an ideal hoist follows its length/speed setpoint; the payload mass
 * is the empty grab's from DISCHARGE until WAIT_HANDOVER. The feedforward therefore reaches its
 * end point up to the zero-order hold of the setpoints, which is what a long run can compare from
 * cycle to cycle. Harbour: the axes stay at rest (no plant model).
 *
 * Load cell: when the runtime's configuration requires one ([can] load_cell = required), the peer
 * also sends RopeLoad (before RopeAngle, as the rope sensor does) through the same codec and E2E:
 * the plant's rope tension m (g cos psi + l psi'^2 + xi'' sin psi - l''), l'' the period's mean
 * (what the runtime's estimate assumes), m the full or empty grab's mass, plus a seeded uniform
 * noise of +-CRANE_PEER_LOAD_NOISE_N (a noiseless reading repeats while the trolley cruises and
 * would trip the runtime's stuck-cell supervision). Harbour: m g.
 *
 * With a log file it writes one CSV line per completed automatic cycle (TRANSFER_TO_HOPPER entry
 * to WAIT_HANDOVER entry): scans, frames taken, heartbeats, decode / SYNC counter / Command.Tick
 * errors and the payload's true state at HANDBACK entry (tests/soak reads it).
 */
#ifndef CRANERUNTIME_MEMORY_PEER_H
#define CRANERUNTIME_MEMORY_PEER_H

#include <stdbool.h>
#include <stdint.h>

#include "cranecan/can_port.h"
#include "cranecan/codec.h"
#include "craneruntime/program.h"

#ifdef __cplusplus
extern "C" {
#endif

/** One automatic cycle as the peer saw it on the bus. */
typedef struct {
    uint64_t index;          /**< automatic cycles completed before this one */
    uint64_t start_scan;     /**< scan whose Command first carried TRANSFER_TO_HOPPER */
    uint64_t scans;          /**< scans until the first Command with WAIT_HANDOVER */
    uint64_t frames;         /**< frames taken from the runtime over those scans */
    uint64_t heartbeats;     /**< of which HeartbeatCtrl */
    uint64_t decode_errors;  /**< frames the peer's decoder rejected (E2E, range, DLC, unknown) */
    uint64_t sync_errors;    /**< SYNC counter not the successor of the previous one (1..240) */
    uint64_t tick_errors;    /**< Command.Tick not the scan number mod 65536 */
    double x;                /**< payload at HANDBACK entry [m] */
    double z;
    double psi;              /**< rope angle at HANDBACK entry [rad] */
    double psid;             /**< its rate [rad/s] */
} crane_peer_record_t;

typedef struct {
    crane_machine_kind_t kind;
    double period;
    double g;
    double zt;
    double m1;
    double m_full;
    double m_empty;
    /* plant: trolley xi, rope angle psi, rope length l */
    double xi;
    double xid;
    double psi;
    double psid;
    double l;
    double ld;
    bool empty_grab;
    double mu;               /**< trolley Coulomb friction / wheel load: the runtime's friction_coeff */
    double visc;             /**< viscous trolley friction [N s/m]: the runtime's friction_viscous */
    /* the runtime's latest outputs */
    crane_command_t cmd;
    double force;
    crane_hoist_setpoint_t hoist;
    crane_tx_t tx;
    crane_rx_t rx;
    uint8_t last_sync;       /**< 0: none yet */
    bool have_cmd;
    uint8_t last_phase;
    bool in_cycle;
    crane_peer_record_t rec;
    uint64_t completed;
    /* the load cell (RopeLoad) */
    bool load_cell;          /**< sent: the runtime's [can] load_cell = required */
    double ld_prev;          /**< hoist speed of the previous period [m/s] (l'') */
    uint32_t load_noise;     /**< xorshift32 state of the cell's noise (seeded, never 0) */
    double rope_force;       /**< the true rope tension of the last step [N], before noise */
} crane_memory_peer_t;

/** Half-width of the memory peer's uniform load-cell noise [N] (+-10 quanta of RopeLoad.Force). */
#define CRANE_PEER_LOAD_NOISE_N 100.0

/**
 * Starts the plant at rest with the payload at the crane frame's origin (rope length zt), the
 * full grab. log_path: NULL for no log; else the file is created (start-up only).
 * @return CRANE_RT_OK, CRANE_RT_E_NULL, CRANE_RT_E_CONFIG (period or masses not positive),
 *         CRANE_RT_E_IO (log file cannot be created)
 */
int32_t crane_memory_peer_init(crane_memory_peer_t *peer, const crane_program_config_t *cfg,
                               const char *log_path);

/**
 * One bus cycle before the runtime's scan `scan`: takes the frames of scan - 1, advances the plant
 * by one period under those setpoints, injects the feedback for `scan`.
 * @return CRANE_RT_OK, CRANE_RT_E_NULL, CRANE_RT_E_IO (a frame could not be encoded or injected)
 */
int32_t crane_memory_peer_step(crane_memory_peer_t *peer, crane_can_port_t *port, uint64_t scan);

/** Flushes and closes the log (one per process: the peer is the memory bus's single other node). */
int32_t crane_memory_peer_close(const crane_memory_peer_t *peer);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_MEMORY_PEER_H */
