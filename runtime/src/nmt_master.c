/*
 * The runtime as NMT master, heartbeat consumer and EMCY producer (craneruntime/nmt_master.h).
 */
#include <stddef.h>
#include <stdio.h>  /* cppcheck-suppress misra-c2012-21.6 ; the refusal and event texts, outside the control path */
#include <string.h>
#include <time.h>   /* cppcheck-suppress misra-c2012-21.10 ; CLOCK_MONOTONIC bounds the boot sequence */

#include "craneruntime/nmt_master.h"

#define NS_PER_S 1000000000LL
#define BOOT_TIMEOUT_MIN 0.1
#define BOOT_TIMEOUT_MAX 60.0
#define HEARTBEAT_BASE 0x700U
#define ERR_REG_GENERIC ((uint8_t)0x01U)       /* CiA 301 0x1001 bit 0 */
#define ERR_REG_COMMUNICATION ((uint8_t)0x10U) /* bit 4 */

/* The axes' node IDs as the catalogue fixes them (the configuration refuses any other). */
static const uint8_t NODE_OF_AXIS[CRANE_AXIS_COUNT] = {
    (uint8_t)CRANE_NODE_TROLLEY, (uint8_t)CRANE_NODE_SLEW, (uint8_t)CRANE_NODE_LUFF, (uint8_t)CRANE_NODE_HOIST,
    (uint8_t)CRANE_NODE_ROPESENS};
static const char *const AXIS_NAME[CRANE_AXIS_COUNT] = {"trolley", "slew", "luff", "hoist", "ropesens"};

int32_t crane_nmt_init(crane_nmt_master_t *m, crane_can_port_t *port, const crane_rt_machine_t *machine,
                       double boot_timeout_s, uint32_t consumer_cycles)
{
    int32_t st = CRANE_RT_OK;
    if ((m == NULL) || (port == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if ((machine == NULL) || (consumer_cycles < 1U) || !(boot_timeout_s >= BOOT_TIMEOUT_MIN) ||
               !(boot_timeout_s <= BOOT_TIMEOUT_MAX)) {
        st = CRANE_RT_E_CONFIG;
    } else {
        uint32_t a;
        (void)memset(m, 0, sizeof(*m));
        m->port = port;
        m->boot_timeout_ns = (int64_t)(boot_timeout_s * (double)NS_PER_S);
        m->consumer_cycles = consumer_cycles;
        m->boot = CRANE_NMT_BOOT_RESET;
        m->missing_axis = -1;
        m->last_event.axis = -1;
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            m->expected[a] = machine->axis[a].required;
            m->node_id[a] = NODE_OF_AXIS[a];
            m->last_state[a] = CRANE_NMT_STATE_OPERATIONAL;
        }
    }
    return st;
}

int32_t crane_nmt_set_sdo(crane_nmt_master_t *m, bool on, double timeout_s, bool emcy)
{
    int32_t st = CRANE_RT_OK;
    crane_sdo_client_t probe;
    if (m == NULL) {
        st = CRANE_RT_E_NULL;
    } else if (crane_sdo_init(&probe, m->port, 1U, timeout_s) != CRANE_RT_OK) {
        st = CRANE_RT_E_CONFIG;
    } else {
        m->sdo_on = on;
        m->sdo_timeout_s = timeout_s;
        m->sdo_emcy = emcy;
    }
    return st;
}

int32_t crane_nmt_set_sdo_cia402(crane_nmt_master_t *m, bool cia402)
{
    int32_t st = CRANE_RT_E_NULL;
    if (m != NULL) {
        m->sdo_cia402 = cia402;
        st = CRANE_RT_OK;
    }
    return st;
}

crane_can_filter_t crane_nmt_sdo_filter(void)
{
    crane_can_filter_t f;
    f.id = CRANE_SDO_TX_BASE;
    f.mask = 0x7F8U; /* 0x580..0x587: every node of both machines */
    return f;
}

static void count_send(crane_nmt_master_t *m, const crane_can_frame_t *f)
{
    if (crane_can_port_send(m->port, f) == CRANE_CAN_OK) {
        m->tx_frames++;
    } else {
        m->tx_errors++;
    }
}

int32_t crane_nmt_send(crane_nmt_master_t *m, uint8_t command, uint8_t node)
{
    int32_t st = CRANE_RT_OK;
    if (m == NULL) {
        st = CRANE_RT_E_NULL;
    } else if (node > 127U) {
        st = CRANE_RT_E_CONFIG;
    } else {
        crane_can_frame_t f;
        const uint64_t errors = m->tx_errors;
        (void)memset(&f, 0, sizeof(f));
        f.id = CRANE_NMT_COB_ID;
        f.dlc = 2U;
        f.data[0] = command;
        f.data[1] = node;
        count_send(m, &f);
        st = (m->tx_errors == errors) ? CRANE_RT_OK : CRANE_RT_E_IO;
    }
    return st;
}

static int32_t axis_of_node(const crane_nmt_master_t *m, uint32_t node)
{
    int32_t axis = -1;
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        if (m->expected[a] && ((uint32_t)m->node_id[a] == node)) {
            axis = (int32_t)a;
        }
    }
    return axis;
}

void crane_nmt_boot_frame(crane_nmt_master_t *m, const crane_can_frame_t *f)
{
    if ((m != NULL) && (f != NULL) && (m->boot == CRANE_NMT_BOOT_CONFIGURE)) {
        uint32_t a;
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            if (m->expected[a]) {
                crane_sdo_frame(&m->sdo[a], f); /* each client takes only its node's 0x580+n */
            }
        }
    }
    if ((m != NULL) && (f != NULL) && !f->extended && !f->remote && (f->dlc == 1U) &&
        (f->id > HEARTBEAT_BASE) && (f->id < (HEARTBEAT_BASE + 0x80U))) {
        const int32_t a = axis_of_node(m, f->id - HEARTBEAT_BASE);
        /* only what follows our reset counts: a boot-up of the previous power cycle is no answer */
        if ((a >= 0) && (m->boot != CRANE_NMT_BOOT_RESET)) {
            if (f->data[0] == CRANE_NMT_STATE_BOOTUP) {
                m->booted[a] = true;
            }
            m->operational[a] = (f->data[0] == CRANE_NMT_STATE_OPERATIONAL);
        }
    }
}

/* The first expected node without the flag, -1: all have it. */
static int32_t first_without(const crane_nmt_master_t *m, const bool *flag)
{
    int32_t missing = -1;
    uint32_t a;
    for (a = 0U; (a < (uint32_t)CRANE_AXIS_COUNT) && (missing < 0); a++) {
        if (m->expected[a] && !flag[a]) {
            missing = (int32_t)a;
        }
    }
    return missing;
}

static void configure_step(crane_nmt_master_t *m, int64_t now_ns);

static void send_start(crane_nmt_master_t *m, int64_t now_ns)
{
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        m->operational[a] = false; /* a heartbeat after the start counts, not one before */
    }
    (void)crane_nmt_send(m, CRANE_NMT_CMD_START, 0U);
    m->boot = CRANE_NMT_BOOT_WAIT_OPERATIONAL;
    m->boot_since_ns = now_ns;
}

static void refuse_configure(crane_nmt_master_t *m, uint32_t a)
{
    m->refused_in = CRANE_NMT_BOOT_CONFIGURE;
    m->missing_axis = (int32_t)a;
    m->boot = CRANE_NMT_BOOT_REFUSED;
    if (m->sdo_emcy) {
        const crane_sdo_client_t *c = &m->sdo[a];
        const uint32_t k = (c->next < c->n) ? c->next : 0U;
        crane_emcy_t e;
        crane_can_frame_t f;
        (void)memset(&e, 0, sizeof(e));
        e.error_code = (uint16_t)CRANE_NMT_EMCY_SDO_CONFIG;
        e.error_register = ERR_REG_GENERIC | ERR_REG_COMMUNICATION;
        e.crane_fault = c->plan[k].index;
        e.detail = (uint32_t)m->node_id[a] | ((uint32_t)c->plan[k].sub << 8U) | ((uint32_t)c->fail << 16U);
        if (crane_encode_emcy(CRANE_MSG_EMCY_CTRL, &e, &f) == CRANE_CAN_OK) {
            count_send(m, &f);
            m->emcy_sent++;
        }
    }
}

static void start_configure(crane_nmt_master_t *m, int64_t now_ns)
{
    uint32_t a;
    int32_t bad = -1;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        if (m->expected[a] && (bad < 0) &&
            ((crane_sdo_init(&m->sdo[a], m->port, m->node_id[a], m->sdo_timeout_s) != CRANE_RT_OK) ||
             (crane_sdo_plan_node(&m->sdo[a], m->sdo_cia402) != CRANE_RT_OK))) {
            bad = (int32_t)a; /* no configuration of this node in the tables (crane.dbc) */
        }
    }
    m->boot = CRANE_NMT_BOOT_CONFIGURE;
    m->boot_since_ns = now_ns;
    if (bad >= 0) {
        refuse_configure(m, (uint32_t)bad);
    } else {
        configure_step(m, now_ns);
    }
}

/* Each node's client on its own SDO channel, all at once: the first failure refuses. */
static void configure_step(crane_nmt_master_t *m, int64_t now_ns)
{
    uint32_t a;
    bool all_done = true;
    int32_t failed = -1;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        if (m->expected[a]) {
            const crane_sdo_state_t s = crane_sdo_step(&m->sdo[a], now_ns);
            if ((s == CRANE_SDO_FAILED) && (failed < 0)) {
                failed = (int32_t)a;
            }
            all_done = all_done && (s == CRANE_SDO_DONE);
        }
    }
    if (failed >= 0) {
        refuse_configure(m, (uint32_t)failed);
    } else if (all_done) {
        send_start(m, now_ns);
    } else {
        /* requests outstanding, each bounded by sdo_timeout */
    }
}

crane_nmt_boot_t crane_nmt_boot_step(crane_nmt_master_t *m, int64_t now_ns)
{
    crane_nmt_boot_t b = CRANE_NMT_BOOT_REFUSED;
    if (m != NULL) {
        if (m->boot == CRANE_NMT_BOOT_RESET) {
            crane_can_frame_t f;
            (void)memset(&f, 0, sizeof(f));
            /* our own boot-up first (CiA 301: every node, the master included), then the reset */
            if (crane_encode_heartbeat(CRANE_MSG_HEARTBEAT_CTRL, CRANE_NMT_STATE_BOOTUP, &f) == CRANE_CAN_OK) {
                count_send(m, &f);
            }
            (void)crane_nmt_send(m, CRANE_NMT_CMD_RESET_COMMUNICATION, 0U);
            m->boot = CRANE_NMT_BOOT_WAIT_BOOTUP;
            m->boot_since_ns = now_ns;
        } else if ((m->boot == CRANE_NMT_BOOT_WAIT_BOOTUP) || (m->boot == CRANE_NMT_BOOT_WAIT_OPERATIONAL)) {
            const bool waiting_bootup = (m->boot == CRANE_NMT_BOOT_WAIT_BOOTUP);
            const int32_t missing = first_without(m, waiting_bootup ? m->booted : m->operational);
            if ((missing < 0) && waiting_bootup && m->sdo_on) {
                start_configure(m, now_ns);
            } else if ((missing < 0) && waiting_bootup) {
                send_start(m, now_ns);
            } else if (missing < 0) {
                m->boot = CRANE_NMT_BOOT_DONE;
            } else if ((now_ns - m->boot_since_ns) > m->boot_timeout_ns) {
                m->refused_in = m->boot;
                m->missing_axis = missing;
                m->boot = CRANE_NMT_BOOT_REFUSED;
            } else {
                /* still waiting */
            }
        } else if (m->boot == CRANE_NMT_BOOT_CONFIGURE) {
            configure_step(m, now_ns);
        } else {
            /* DONE or REFUSED: final */
        }
        b = m->boot;
    }
    return b;
}

void crane_nmt_refusal_text(const crane_nmt_master_t *m, char *buf, uint32_t size)
{
    if ((buf != NULL) && (size > 0U)) {
        if ((m == NULL) || (m->boot != CRANE_NMT_BOOT_REFUSED) || (m->missing_axis < 0) ||
            (m->missing_axis >= (int32_t)CRANE_AXIS_COUNT)) {
            (void)snprintf(buf, (size_t)size, "none");
        } else {
            const int32_t a = m->missing_axis;
            if (m->refused_in == CRANE_NMT_BOOT_CONFIGURE) {
                char why[160];
                if (m->sdo[a].state == CRANE_SDO_FAILED) {
                    crane_sdo_fail_text(&m->sdo[a], why, (uint32_t)sizeof(why));
                } else {
                    (void)snprintf(why, sizeof(why), "no SDO configuration of this node in crane.dbc");
                }
                (void)snprintf(buf, (size_t)size, "SDO: node %u (%s) configuration failed: %s",
                               (unsigned)m->node_id[a], AXIS_NAME[a], why);
            } else {
                (void)snprintf(buf, (size_t)size, "NMT: node %u (%s) %s within nmt_boot_timeout = %.3g s",
                               (unsigned)m->node_id[a], AXIS_NAME[a],
                               (m->refused_in == CRANE_NMT_BOOT_WAIT_BOOTUP) ? "sent no boot-up after reset communication"
                                                                             : "reported no operational state after NMT start",
                               (double)m->boot_timeout_ns / (double)NS_PER_S);
            }
        }
    }
}

static int64_t monotonic_ns(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return ((int64_t)ts.tv_sec * NS_PER_S) + (int64_t)ts.tv_nsec;
}

int32_t crane_nmt_filters(const crane_rt_machine_t *machine, bool sdo, crane_can_filter_t *filters, uint32_t cap,
                          uint32_t *n)
{
    int32_t st = CRANE_RT_E_CONFIG;
    if ((filters == NULL) || (n == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if (cap > (sdo ? 1U : 0U)) {
        st = crane_canmap_filters(machine, filters, cap - (sdo ? 1U : 0U), n);
        if ((st == CRANE_RT_OK) && sdo) {
            filters[*n] = crane_nmt_sdo_filter();
            (*n)++;
        }
    } else {
        /* no room */
    }
    return st;
}

int32_t crane_nmt_boot_run(crane_nmt_master_t *m, bool sdo, double sdo_timeout_s, bool emcy)
{
    int32_t st = CRANE_RT_E_IO;
    if (m == NULL) {
        st = CRANE_RT_E_NULL;
    } else if (crane_nmt_set_sdo(m, sdo, sdo_timeout_s, emcy) != CRANE_RT_OK) {
        st = CRANE_RT_E_CONFIG;
        (void)fprintf(stderr, "crane-runtime: SDO: sdo_timeout = %g s outside its bounds; not starting\n",
                      sdo_timeout_s);
    } else {
        crane_can_frame_t old;
        crane_nmt_boot_t b;
        while (crane_can_port_receive(m->port, &old, NULL) == CRANE_CAN_OK) {
            /* queued since the port opened, before our reset: a boot-up in here is no answer to it */
        }
        b = crane_nmt_boot_step(m, monotonic_ns());
        while ((b != CRANE_NMT_BOOT_DONE) && (b != CRANE_NMT_BOOT_REFUSED)) {
            crane_can_frame_t f;
            bool readable = false;
            (void)crane_can_port_poll(m->port, 10, &readable);
            while (crane_can_port_receive(m->port, &f, NULL) == CRANE_CAN_OK) {
                crane_nmt_boot_frame(m, &f); /* nothing else is sent before the first SYNC */
            }
            b = crane_nmt_boot_step(m, monotonic_ns());
        }
        if (b == CRANE_NMT_BOOT_DONE) {
            st = CRANE_RT_OK;
        } else {
            char text[256];
            crane_nmt_refusal_text(m, text, (uint32_t)sizeof(text));
            (void)fprintf(stderr, "crane-runtime: %s; not starting\n", text);
        }
    }
    return st;
}

static bool report(crane_nmt_master_t *m, uint32_t a, crane_nmt_event_kind_t kind, uint64_t cycle,
                   crane_nmt_event_t *ev)
{
    (void)memset(ev, 0, sizeof(*ev));
    ev->kind = kind;
    ev->axis = (int32_t)a;
    ev->node = m->node_id[a];
    ev->state = m->last_state[a];
    ev->emcy_code = m->last_emcy[a];
    ev->cycle = cycle;
    m->last_event = *ev;
    m->events++;
    return true;
}

bool crane_nmt_consume(crane_nmt_master_t *m, const crane_canmap_t *map, const crane_program_inputs_t *in,
                       uint64_t cycle, crane_nmt_event_t *ev)
{
    bool got = false;
    if ((m != NULL) && (map != NULL) && (in != NULL) && (ev != NULL)) {
        uint32_t a;
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            if (m->expected[a]) {
                const crane_node_input_t *nd = &in->node[a];
                const bool bootup = ((map->bootups_taken & (1U << a)) != 0U);
                bool new_event = false;
                crane_nmt_event_kind_t kind = CRANE_NMT_EV_NONE;
                if (nd->heartbeat) {
                    const uint8_t s = bootup ? CRANE_NMT_STATE_BOOTUP : nd->nmt_state;
                    /* each change of state is one event; a node staying stopped is not reported again */
                    new_event = (s != m->last_state[a]) && (s != CRANE_NMT_STATE_OPERATIONAL);
                    kind = bootup ? CRANE_NMT_EV_BOOTUP : CRANE_NMT_EV_STATE;
                    m->last_state[a] = s;
                    m->hb_missing[a] = 0U;
                } else {
                    m->hb_missing[a]++;
                    new_event = (m->hb_missing[a] == m->consumer_cycles);
                    kind = CRANE_NMT_EV_HEARTBEAT_MISSING;
                }
                if (nd->emcy && (map->emcy_code[a] != m->last_emcy[a])) {
                    m->last_emcy[a] = map->emcy_code[a];
                    if (!new_event) {
                        new_event = true;
                        kind = CRANE_NMT_EV_EMCY;
                    }
                } else if (map->emcy_code[a] == 0U) {
                    m->last_emcy[a] = 0U; /* the drive's error reset */
                } else {
                    /* the same EMCY: reported once */
                }
                if (new_event && !got) {
                    got = report(m, a, kind, cycle, ev);
                }
            }
        }
    }
    return got;
}

void crane_nmt_event_text(const crane_nmt_event_t *ev, char *buf, uint32_t size)
{
    if ((buf != NULL) && (size > 0U)) {
        if ((ev == NULL) || (ev->kind == CRANE_NMT_EV_NONE) || (ev->axis < 0) ||
            (ev->axis >= (int32_t)CRANE_AXIS_COUNT)) {
            (void)snprintf(buf, (size_t)size, "none");
        } else {
            const char *name = AXIS_NAME[ev->axis];
            if (ev->kind == CRANE_NMT_EV_HEARTBEAT_MISSING) {
                (void)snprintf(buf, (size_t)size, "node %u (%s): heartbeat missing", (unsigned)ev->node, name);
            } else if (ev->kind == CRANE_NMT_EV_BOOTUP) {
                (void)snprintf(buf, (size_t)size, "node %u (%s): boot-up mid-cycle (reboot)", (unsigned)ev->node, name);
            } else if (ev->kind == CRANE_NMT_EV_STATE) {
                const char *s = (ev->state == CRANE_NMT_STATE_STOPPED) ? "stopped"
                                : (ev->state == CRANE_NMT_STATE_PRE_OPERATIONAL) ? "pre-operational" : "unknown";
                (void)snprintf(buf, (size_t)size, "node %u (%s): NMT state %s (0x%02X)", (unsigned)ev->node, name, s,
                               (unsigned)ev->state);
            } else {
                (void)snprintf(buf, (size_t)size, "node %u (%s): EMCY 0x%04X", (unsigned)ev->node, name,
                               (unsigned)ev->emcy_code);
            }
        }
    }
}

uint16_t crane_nmt_emcy_code(crane_cause_t cause)
{
    uint16_t code = 0U;
    switch (cause) {
    case CRANE_CAUSE_FEEDBACK_MISSING:
    case CRANE_CAUSE_STATUS_MISSING:
        code = 0x8250U; /* RPDO timeout: the feedback and status frames are the runtime's RPDOs */
        break;
    case CRANE_CAUSE_HEARTBEAT_LOST:
        code = 0x8130U; /* life guard or heartbeat error */
        break;
    case CRANE_CAUSE_BUS_OFF:
        code = 0x8140U; /* recovered from bus off: the frame can only leave after the recovery */
        break;
    case CRANE_CAUSE_DRIVE_FAULT:
        code = 0x1000U; /* generic error: a drive reported its fault, the drive's EMCY has the detail */
        break;
    case CRANE_CAUSE_SETPOINT_LIMIT:
    case CRANE_CAUSE_SETPOINT_RATE:
    case CRANE_CAUSE_PLAN_ERROR:
        code = 0x6200U; /* user software: the control program refused its own output or plan */
        break;
    case CRANE_CAUSE_OVERRUN:
    case CRANE_CAUSE_INTERNAL:
        code = 0x6100U; /* internal software */
        break;
    case CRANE_CAUSE_LOAD_CHANGE:
    case CRANE_CAUSE_LOAD_CELL:
        code = 0xFF00U; /* device specific: the load supervision */
        break;
    default:
        code = 0U; /* none, operator stop: no error */
        break;
    }
    return code;
}

static bool is_stop(crane_phase_t p)
{
    return (p == CRANE_PHASE_SAFE_STOP) || (p == CRANE_PHASE_FAULT);
}

/* Causes whose detail is an axis index (program.c's trips). */
static bool detail_is_axis(crane_cause_t c)
{
    return (c == CRANE_CAUSE_FEEDBACK_MISSING) || (c == CRANE_CAUSE_DRIVE_FAULT) || (c == CRANE_CAUSE_HEARTBEAT_LOST) ||
           (c == CRANE_CAUSE_STATUS_MISSING) || (c == CRANE_CAUSE_SETPOINT_LIMIT) || (c == CRANE_CAUSE_SETPOINT_RATE);
}

bool crane_nmt_emcy_for(const crane_program_event_t *pe, const crane_nmt_event_t *last, crane_emcy_t *e)
{
    bool send = false;
    if ((pe != NULL) && (e != NULL) && pe->phase_changed) {
        (void)memset(e, 0, sizeof(*e));
        if (is_stop(pe->to) && !is_stop(pe->from)) {
            e->error_code = crane_nmt_emcy_code(pe->cause);
            send = (e->error_code != 0U);
        } else if (is_stop(pe->from) && !is_stop(pe->to)) {
            send = true; /* error reset: code 0000, register 0 */
        } else {
            send = false;
        }
        if (send && (e->error_code != 0U)) {
            uint32_t node = (uint32_t)pe->detail & 0xFFU; /* -1 (none) is 0xFF */
            e->error_register = ERR_REG_GENERIC;
            if ((e->error_code & 0xF000U) == 0x8000U) {
                e->error_register |= ERR_REG_COMMUNICATION;
            }
            e->crane_fault = (uint16_t)pe->cause;
            if (detail_is_axis(pe->cause) && (pe->detail >= 0) && (pe->detail < (int32_t)CRANE_AXIS_COUNT)) {
                node = NODE_OF_AXIS[pe->detail];
                if ((last != NULL) && (last->kind != CRANE_NMT_EV_NONE) && (last->axis == pe->detail)) {
                    node |= ((uint32_t)last->kind << 8U) | ((uint32_t)last->state << 16U);
                }
            }
            e->detail = node;
        }
    }
    return send;
}

void crane_nmt_after_scan(crane_nmt_master_t *m, crane_canmap_t *map, const crane_program_inputs_t *in,
                          const crane_program_outputs_t *out, uint64_t cycle, uint32_t flags)
{
    if ((m != NULL) && (map != NULL) && (in != NULL) && (out != NULL)) {
        crane_nmt_event_t ev;
        crane_emcy_t e;
        if (((flags & CRANE_NMT_CONSUME) != 0U) && crane_nmt_consume(m, map, in, cycle, &ev) &&
            ((flags & CRANE_NMT_QUIET) == 0U)) {
            char text[96];
            crane_nmt_event_text(&ev, text, (uint32_t)sizeof(text));
            (void)fprintf(stderr, "crane-runtime: cycle %llu: NMT: %s\n", (unsigned long long)cycle, text);
        }
        if (((flags & CRANE_NMT_EMCY) != 0U) && crane_nmt_emcy_for(&out->event, &m->last_event, &e)) {
            if (crane_canmap_send_emcy(map, &e) == CRANE_RT_OK) {
                m->emcy_sent++;
            }
        }
    }
}
