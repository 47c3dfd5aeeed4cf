/*
 * The other node of the in-memory CAN bus (craneruntime/memory_peer.h).
 *
 * Bridge plant, from the Lagrangian of trolley (xi) and point payload on a rope of prescribed
 * length l (payload x = xi - l sin psi, z = zt - l cos psi):
 *   (m1 + m sin^2 psi) xi'' = F - m g sin psi cos psi - m l psi'^2 sin psi + m l'' sin psi
 *   l psi'' = xi'' cos psi - 2 l' psi' - g sin psi
 * The hoist holds l' constant over a period (l'' = 0 inside it), so the feedforward's rope
 * terms enter through l and l' only. RK4 with PEER_SUBSTEPS steps per period.
 * The trolley's travel resistance is the runtime's own friction model (friction_coeff,
 * friction_viscous: the feedforward's plant): F has F_c = mu (m1 + m) g sign(xi') + c_v xi'
 * subtracted while it slides, and a trolley at rest sticks while the force it would need to stay
 * there is within F_c, so a hold at rest is rest (a payload weighed by the load cell, a dwell).
 */
#include <math.h>
#include <stdio.h> /* cppcheck-suppress misra-c2012-21.6 ; the soak log of the test double, one line per automatic cycle */
#include <string.h>

#include "cranecan/can_port_mem.h"
#include "craneruntime/memory_peer.h"

#define PEER_SUBSTEPS 10U
#define PEER_HEARTBEAT_CYCLES 10U
#define PEER_STATUS_OPERATION_ENABLED 0x0237U
#define PEER_NMT_OPERATIONAL 5U
#define PEER_SYNC_MAX 240U
/* any non-zero seed: the same noise every run, so a memory-bus run repeats bit for bit */
#define PEER_LOAD_NOISE_SEED 0x2545F491U

/* One log per process: the peer is a single node of the single memory bus. */
static FILE *g_log = NULL;

typedef struct {
    double xi;
    double xid;
    double psi;
    double psid;
    double l;
} plant_state_t;

/* held: the trolley does not move (brake, drive off, or stuck by friction); coulomb: the signed
 * Coulomb force while it slides. */
static plant_state_t derivative(const crane_memory_peer_t *p, const plant_state_t *y, double force, double m,
                                bool held, double coulomb)
{
    plant_state_t d;
    const double s = sin(y->psi);
    const double c = cos(y->psi);
    double xidd = 0.0;
    if (!held) {
        xidd = (force - coulomb - (p->visc * y->xid) - (m * p->g * s * c) - (m * y->l * y->psid * y->psid * s)) /
               (p->m1 + (m * s * s));
    }
    d.xi = held ? 0.0 : y->xid;
    d.xid = xidd;
    d.psi = y->psid;
    d.psid = ((xidd * c) - (2.0 * p->ld * y->psid) - (p->g * s)) / y->l;
    d.l = p->ld;
    return d;
}

/* One substep's friction state: held (stuck, or not driven) or sliding against *coulomb. */
static bool trolley_held(const crane_memory_peer_t *p, const plant_state_t *y, double m, bool driven,
                         double *coulomb)
{
    const double fs = p->mu * (p->m1 + m) * p->g;
    bool held = !driven;
    *coulomb = 0.0;
    if (driven && (fs > 0.0)) {
        if (y->xid == 0.0) {
            const double s = sin(y->psi);
            /* the force on the trolley at rest beyond the friction it can take */
            const double need = p->force - (m * p->g * s * cos(y->psi)) - (m * y->l * y->psid * y->psid * s);
            held = fabs(need) <= fs;
            *coulomb = held ? 0.0 : copysign(fs, need);
        } else {
            *coulomb = copysign(fs, y->xid);
        }
    }
    return held;
}

static plant_state_t add_scaled(const plant_state_t *y, const plant_state_t *d, double h)
{
    plant_state_t r;
    r.xi = y->xi + (h * d->xi);
    r.xid = y->xid + (h * d->xid);
    r.psi = y->psi + (h * d->psi);
    r.psid = y->psid + (h * d->psid);
    r.l = y->l + (h * d->l);
    return r;
}

/* The trolley moves only while its drive is enabled with the brake released; the hoist follows its
 * mode. At exact rest with a locked trolley and a still rope nothing moves, so the integration is
 * skipped: the idle runtime's scan (the latency benchmark's) pays only for the peer's decoding. */
static void advance_plant(crane_memory_peer_t *p)
{
    const bool driven = p->have_cmd && p->cmd.enable && p->cmd.brake_release;
    const double m = p->empty_grab ? p->m_empty : p->m_full;
    plant_state_t y;
    const double h = p->period / (double)PEER_SUBSTEPS;
    if (!p->have_cmd || !p->cmd.enable || (p->hoist.mode == CRANE_HOIST_HOLD)) {
        p->ld = 0.0;
    } else if (p->hoist.mode == CRANE_HOIST_LENGTH) {
        p->l = p->hoist.length_m;
        p->ld = p->hoist.speed_mps;
    } else {
        p->ld = p->hoist.speed_mps;
    }
    if (!driven) {
        p->xid = 0.0;
    }
    if (driven || (p->psi != 0.0) || (p->psid != 0.0) || (p->ld != 0.0)) {
        y.xi = p->xi;
        y.xid = p->xid;
        y.psi = p->psi;
        y.psid = p->psid;
        y.l = p->l;
        for (uint32_t k = 0U; k < PEER_SUBSTEPS; k++) {
            double fc = 0.0;
            const bool held = trolley_held(p, &y, m, driven, &fc);
            const plant_state_t k1 = derivative(p, &y, p->force, m, held, fc);
            const plant_state_t y2 = add_scaled(&y, &k1, 0.5 * h);
            const plant_state_t k2 = derivative(p, &y2, p->force, m, held, fc);
            const plant_state_t y3 = add_scaled(&y, &k2, 0.5 * h);
            const plant_state_t k3 = derivative(p, &y3, p->force, m, held, fc);
            const plant_state_t y4 = add_scaled(&y, &k3, h);
            const plant_state_t k4 = derivative(p, &y4, p->force, m, held, fc);
            y.xi += (h / 6.0) * (k1.xi + (2.0 * k2.xi) + (2.0 * k3.xi) + k4.xi);
            y.xid += (h / 6.0) * (k1.xid + (2.0 * k2.xid) + (2.0 * k3.xid) + k4.xid);
            y.psi += (h / 6.0) * (k1.psi + (2.0 * k2.psi) + (2.0 * k3.psi) + k4.psi);
            y.psid += (h / 6.0) * (k1.psid + (2.0 * k2.psid) + (2.0 * k3.psid) + k4.psid);
            y.l += (h / 6.0) * (k1.l + (2.0 * k2.l) + (2.0 * k3.l) + k4.l);
            if ((y.xid * fc) < 0.0) {
                y.xid = 0.0; /* the friction stopped the slide within the substep: it sticks */
            }
        }
        p->xi = y.xi;
        p->xid = y.xid;
        p->psi = y.psi;
        p->psid = y.psid;
        p->l = y.l;
    }
}

static void write_record(const crane_peer_record_t *r)
{
    if (g_log != NULL) {
        (void)fprintf(g_log, "%llu,%llu,%llu,%llu,%llu,%llu,%llu,%llu,%.9e,%.9e,%.9e,%.9e\n",
                      (unsigned long long)r->index, (unsigned long long)r->start_scan,
                      (unsigned long long)r->scans, (unsigned long long)r->frames,
                      (unsigned long long)r->heartbeats, (unsigned long long)r->decode_errors,
                      (unsigned long long)r->sync_errors, (unsigned long long)r->tick_errors, r->x, r->z, r->psi,
                      r->psid);
    }
}

/* Cycle bookkeeping on the phase the runtime announces in Command.Phase. */
static void on_phase(crane_memory_peer_t *p, uint8_t phase, uint64_t scan)
{
    if (phase != p->last_phase) {
        if ((phase == (uint8_t)CRANE_PHASE_TRANSFER_TO_HOPPER) &&
            (p->last_phase == (uint8_t)CRANE_PHASE_WAIT_HANDOVER)) {
            (void)memset(&p->rec, 0, sizeof(p->rec));
            p->rec.index = p->completed;
            p->rec.start_scan = scan;
            p->in_cycle = true;
        } else if (phase == (uint8_t)CRANE_PHASE_DISCHARGE) {
            p->empty_grab = true;
        } else if (phase == (uint8_t)CRANE_PHASE_HANDBACK) {
            p->rec.x = p->xi - (p->l * sin(p->psi));
            p->rec.z = p->zt - (p->l * cos(p->psi));
            p->rec.psi = p->psi;
            p->rec.psid = p->psid;
        } else if (phase == (uint8_t)CRANE_PHASE_WAIT_HANDOVER) {
            p->empty_grab = false; /* the operator fills the grab at the vessel */
            if (p->in_cycle && (p->last_phase == (uint8_t)CRANE_PHASE_HANDBACK)) {
                p->rec.scans = scan - p->rec.start_scan;
                write_record(&p->rec);
                p->completed++;
            }
            p->in_cycle = false;
        } else {
            if (phase >= (uint8_t)CRANE_PHASE_SAFE_STOP) {
                p->in_cycle = false; /* not an automatic cycle: no record */
            }
        }
        p->last_phase = phase;
    }
}

/* Takes and checks everything the runtime sent in scan - 1. */
static void take_frames(crane_memory_peer_t *p, crane_can_port_t *port, uint64_t scan)
{
    crane_can_frame_t f;
    crane_decoded_t d;
    uint64_t sent_in = 0U;
    if (scan > 0U) {
        sent_in = scan - 1U;
    }
    while (crane_can_port_mem_take_tx(port, &f) == CRANE_CAN_OK) {
        const int32_t rc = crane_decode_any(&p->rx, &f, &d);
        if (rc != CRANE_CAN_OK) {
            p->rec.decode_errors++;
        } else if (d.msg == CRANE_MSG_COMMAND) {
            p->cmd = d.command;
            p->have_cmd = true;
            if (d.command.tick != (uint16_t)(sent_in & 0xFFFFU)) {
                p->rec.tick_errors++;
            }
            on_phase(p, d.command.phase, sent_in);
        } else if (d.msg == CRANE_MSG_TROLLEY_SETPOINT) {
            p->force = d.trolley_setpoint.force_n;
        } else if (d.msg == CRANE_MSG_HOIST_SETPOINT) {
            p->hoist = d.hoist_setpoint;
        } else if (d.msg == CRANE_MSG_SYNC) {
            const uint8_t expect = ((p->last_sync == 0U) || (p->last_sync >= PEER_SYNC_MAX))
                                       ? 1U : (uint8_t)(p->last_sync + 1U);
            if ((p->last_sync != 0U) && (d.sync_counter != expect)) {
                p->rec.sync_errors++;
            }
            p->last_sync = d.sync_counter;
        } else if (d.msg == CRANE_MSG_HEARTBEAT_CTRL) {
            p->rec.heartbeats++;
        } else {
            /* slew/luff setpoints: the harbour axes stay at rest */
        }
        /* counted after the Command that opens a record: a record holds whole scans (Command first) */
        p->rec.frames++;
    }
}

static int32_t inject(crane_can_port_t *port, int32_t enc_rc, const crane_can_frame_t *f)
{
    int32_t rc = CRANE_RT_OK;
    if ((enc_rc != CRANE_CAN_OK) || (crane_can_port_mem_inject(port, f, 0U) != CRANE_CAN_OK)) {
        rc = CRANE_RT_E_IO;
    }
    return rc;
}

/* The load cell's noise: uniform in [-1, 1), xorshift32 (no libc state, the same on every host). */
static double load_noise(crane_memory_peer_t *p)
{
    uint32_t x = p->load_noise;
    x ^= x << 13U;
    x ^= x >> 17U;
    x ^= x << 5U;
    p->load_noise = x;
    return ((double)x / 2147483648.0) - 1.0;
}

/* The rope tension along the rope (memory_peer.h): the payload's radial equation of motion with
 * the trolley's acceleration of the plant's model at the end of the period. */
static double rope_tension(crane_memory_peer_t *p)
{
    const double m = p->empty_grab ? p->m_empty : p->m_full;
    const double ldd = (p->ld - p->ld_prev) / p->period;
    double t = m * (p->g - ldd);
    p->ld_prev = p->ld;
    if (p->kind == CRANE_MACHINE_BRIDGE) {
        const bool driven = p->have_cmd && p->cmd.enable && p->cmd.brake_release;
        const double s = sin(p->psi);
        const double c = cos(p->psi);
        double xidd = 0.0;
        if (driven) {
            xidd = (p->force - (m * p->g * s * c) - (m * p->l * p->psid * p->psid * s)) / (p->m1 + (m * s * s));
        }
        t = m * ((p->g * c) + (p->l * p->psid * p->psid) + (xidd * s) - ldd);
    }
    return t;
}

/* RopeLoad before RopeAngle: the rope sensor's order, which the runtime's lock-step relies on. */
static int32_t inject_rope_load(crane_memory_peer_t *p, crane_can_port_t *port)
{
    int32_t rc = CRANE_RT_OK;
    if (p->load_cell) {
        crane_rope_load_t rl;
        crane_can_frame_t f;
        p->rope_force = rope_tension(p);
        rl.valid = true;
        /* a slack rope reads zero: the cell measures tension only */
        rl.force_n = fmax(0.0, p->rope_force + (CRANE_PEER_LOAD_NOISE_N * load_noise(p)));
        rc = inject(port, crane_encode_rope_load(&p->tx, &rl, &f), &f);
    }
    return rc;
}

/* The cell's part of the start: the machine's own masses (the harbour crane has no plant of its
 * own above, but its cell still weighs the configured grab). */
static void load_cell_init(crane_memory_peer_t *p, const crane_program_config_t *cfg)
{
    p->load_cell = cfg->load.supervise;
    p->load_noise = PEER_LOAD_NOISE_SEED;
    if (cfg->kind == CRANE_MACHINE_HARBOUR) {
        p->m_full = cfg->transfer_machine.harbour.m;
        p->m_empty = cfg->return_machine.harbour.m;
    }
}

int32_t crane_memory_peer_init(crane_memory_peer_t *peer, const crane_program_config_t *cfg,
                               const char *log_path)
{
    int32_t rc = CRANE_RT_OK;
    if ((peer == NULL) || (cfg == NULL)) {
        rc = CRANE_RT_E_NULL;
    } else if (!(cfg->period > 0.0) || !(cfg->g > 0.0) ||
               ((cfg->kind == CRANE_MACHINE_BRIDGE) &&
                (!(cfg->transfer_machine.bridge.m1 > 0.0) || !(cfg->transfer_machine.bridge.m > 0.0) ||
                 !(cfg->return_machine.bridge.m > 0.0) || !(cfg->transfer_machine.bridge.zt > 0.0)))) {
        rc = CRANE_RT_E_CONFIG;
    } else {
        (void)memset(peer, 0, sizeof(*peer));
        peer->kind = cfg->kind;
        peer->period = cfg->period;
        peer->g = cfg->g;
        peer->zt = cfg->transfer_machine.bridge.zt;
        peer->m1 = cfg->transfer_machine.bridge.m1;
        peer->m_full = cfg->transfer_machine.bridge.m;
        peer->m_empty = cfg->return_machine.bridge.m;
        peer->mu = cfg->friction_coeff;
        peer->visc = cfg->friction_viscous;
        peer->l = (cfg->kind == CRANE_MACHINE_BRIDGE) ? peer->zt : 17.0;
        peer->last_phase = (uint8_t)CRANE_PHASE_WAIT_HANDOVER;
        load_cell_init(peer, cfg);
        (void)crane_tx_init(&peer->tx);
        (void)crane_rx_init(&peer->rx, NULL);
        if (log_path != NULL) {
            g_log = fopen(log_path, "w");
            if (g_log == NULL) {
                rc = CRANE_RT_E_IO;
            } else {
                (void)fprintf(g_log, "index,start_scan,scans,frames,heartbeats,decode_errors,sync_errors,"
                                     "tick_errors,x,z,psi,psid\n");
            }
        }
    }
    return rc;
}

int32_t crane_memory_peer_step(crane_memory_peer_t *peer, crane_can_port_t *port, uint64_t scan)
{
    int32_t rc = CRANE_RT_OK;
    if ((peer == NULL) || (port == NULL)) {
        rc = CRANE_RT_E_NULL;
    } else {
        static const crane_msg_t FB[4] = {CRANE_MSG_TROLLEY_FEEDBACK, CRANE_MSG_SLEW_FEEDBACK,
                                          CRANE_MSG_LUFF_FEEDBACK, CRANE_MSG_HOIST_FEEDBACK};
        static const crane_msg_t STS[4] = {CRANE_MSG_TROLLEY_STATUS, CRANE_MSG_SLEW_STATUS, CRANE_MSG_LUFF_STATUS,
                                           CRANE_MSG_HOIST_STATUS};
        static const crane_msg_t HB[5] = {CRANE_MSG_HEARTBEAT_TROLLEY, CRANE_MSG_HEARTBEAT_SLEW,
                                          CRANE_MSG_HEARTBEAT_LUFF, CRANE_MSG_HEARTBEAT_HOIST,
                                          CRANE_MSG_HEARTBEAT_ROPE_SENS};
        /* harbour rest pose: jib and luffing angles of the default crane near its working point */
        static const double REST[2] = {0.8, 1.25};
        crane_can_frame_t f;
        crane_axis_feedback_t fb;
        crane_drive_status_t ds;
        crane_rope_angle_t ra;
        uint32_t a;
        take_frames(peer, port, scan);
        if (peer->last_sync != 0U) {
            /* freshness: the feedback echoes the SYNC it answers (cranecan/codec.h) */
            (void)crane_tx_answer_sync(&peer->tx, (uint8_t)peer->last_sync);
        }
        if (peer->kind == CRANE_MACHINE_BRIDGE) {
            advance_plant(peer);
        }
        for (a = 0U; a < 4U; a++) {
            if (crane_program_axis_required(peer->kind, (crane_axis_t)a)) {
                if (a == (uint32_t)CRANE_AXIS_TROLLEY) {
                    fb.position = peer->xi;
                    fb.velocity = peer->xid;
                } else if (a == (uint32_t)CRANE_AXIS_HOIST) {
                    fb.position = peer->l;
                    fb.velocity = peer->ld;
                } else {
                    fb.position = REST[a - 1U];
                    fb.velocity = 0.0;
                }
                if (inject(port, crane_encode_axis_feedback(&peer->tx, FB[a], &fb, &f), &f) != CRANE_RT_OK) {
                    rc = CRANE_RT_E_IO;
                }
                ds.status_word = PEER_STATUS_OPERATION_ENABLED;
                ds.mode_display = 10;
                ds.error_code = 0U;
                if (inject(port, crane_encode_drive_status(&peer->tx, STS[a], &ds, &f), &f) != CRANE_RT_OK) {
                    rc = CRANE_RT_E_IO;
                }
            }
        }
        if (inject_rope_load(peer, port) != CRANE_RT_OK) {
            rc = CRANE_RT_E_IO;
        }
        ra.valid = true;
        ra.angle_x_rad = (peer->kind == CRANE_MACHINE_BRIDGE) ? peer->psi : 0.0;
        ra.angle_y_rad = 0.0;
        if (inject(port, crane_encode_rope_angle(&peer->tx, &ra, &f), &f) != CRANE_RT_OK) {
            rc = CRANE_RT_E_IO;
        }
        if ((scan % PEER_HEARTBEAT_CYCLES) == 0U) {
            for (a = 0U; a < 5U; a++) {
                if (crane_program_axis_required(peer->kind, (crane_axis_t)a) &&
                    (inject(port, crane_encode_heartbeat(HB[a], PEER_NMT_OPERATIONAL, &f), &f) != CRANE_RT_OK)) {
                    rc = CRANE_RT_E_IO;
                }
            }
        }
    }
    return rc;
}

int32_t crane_memory_peer_close(const crane_memory_peer_t *peer)
{
    int32_t rc = CRANE_RT_OK;
    if (peer == NULL) {
        rc = CRANE_RT_E_NULL;
    } else if (g_log != NULL) {
        if (fclose(g_log) != 0) {
            rc = CRANE_RT_E_IO;
        }
        g_log = NULL;
    } else {
        /* no log */
    }
    return rc;
}
