/*
 * cmocka tests of the runtime as NMT master, heartbeat consumer and EMCY producer (nmt_master.h)
 * over the CAN port's memory double: the receive filters admit every node's boot-up / heartbeat
 * and EMCY; the boot sequence sends our boot-up, reset communication, waits for every expected
 * node's boot-up, sends start and waits for operational, bounded by the boot timeout with a refusal
 * naming the node; the consumer names a stop, a reboot (also one hidden by a quick restart in the
 * same scan), a missing heartbeat after exactly the consumer time, and a drive EMCY, each once; the
 * program's supervision trips on each; the runtime's EMCY has the CiA 301 layout.
 *
 * Frames are written here byte by byte from CiA 301 (NMT 0x000 [command, node], heartbeat
 * 0x700+n [state], EMCY 0x080+n [code lo, code hi, register, 5 manufacturer bytes]), not with the
 * codec, so the tests check the wire format rather than the code's own idea of it.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "cranecan/can_port_mem.h"
#include "craneruntime/canmap.h"
#include "craneruntime/nmt_master.h"
#include "craneruntime/supervision.h"

#define MS 1000000LL
#define BOOT_TIMEOUT_S 0.5
#define CONSUMER_CYCLES 5U

static crane_can_port_t port;
static crane_canmap_t map;
static crane_nmt_master_t nmt;
static crane_program_inputs_t in;

static crane_can_frame_t frame(uint32_t id, uint8_t dlc, const uint8_t *data)
{
    crane_can_frame_t f;
    (void)memset(&f, 0, sizeof(f));
    f.id = id;
    f.dlc = dlc;
    (void)memcpy(f.data, data, dlc);
    return f;
}

static crane_can_frame_t heartbeat(uint32_t node, uint8_t state)
{
    return frame(0x700U + node, 1U, &state);
}

static void open_all(const crane_rt_machine_t *machine)
{
    crane_can_filter_t filters[8];
    uint32_t n = 0U;
    assert_int_equal(crane_canmap_filters(machine, filters, 8U, &n), CRANE_RT_OK);
    assert_int_equal(crane_can_port_open_memory(&port, filters, n), CRANE_CAN_OK);
    assert_int_equal(crane_canmap_init(&map, &port, machine, 10U), CRANE_RT_OK);
    assert_int_equal(crane_nmt_init(&nmt, &port, machine, BOOT_TIMEOUT_S, CONSUMER_CYCLES), CRANE_RT_OK);
}

static void take_expect(uint32_t id, uint8_t dlc, const uint8_t *data)
{
    crane_can_frame_t f;
    assert_int_equal(crane_can_port_mem_take_tx(&port, &f), CRANE_CAN_OK);
    assert_int_equal(f.id, id);
    assert_int_equal(f.dlc, dlc);
    assert_memory_equal(f.data, data, dlc);
}

static void take_none(void)
{
    crane_can_frame_t f;
    assert_int_not_equal(crane_can_port_mem_take_tx(&port, &f), CRANE_CAN_OK);
}

static bool admitted(const crane_can_filter_t *flt, uint32_t n, uint32_t id)
{
    bool ok = false;
    for (uint32_t i = 0U; i < n; i++) {
        ok = ok || ((id & flt[i].mask) == (flt[i].id & flt[i].mask));
    }
    return ok;
}

static void test_filters_admit_heartbeat_and_emcy_of_every_node(void **state)
{
    (void)state;
    const crane_rt_machine_t *machines[2] = {&crane_rt_machine_bridge, &crane_rt_machine_harbour};
    for (uint32_t m = 0U; m < 2U; m++) {
        crane_can_filter_t flt[8];
        uint32_t n = 0U;
        assert_int_equal(crane_canmap_filters(machines[m], flt, 8U, &n), CRANE_RT_OK);
        for (uint32_t node = CRANE_NODE_TROLLEY; node <= CRANE_NODE_OPPANEL; node++) {
            assert_true(admitted(flt, n, 0x700U + node)); /* boot-up and heartbeat */
            assert_true(admitted(flt, n, 0x080U + node)); /* EMCY */
        }
        assert_false(admitted(flt, n, CRANE_NMT_COB_ID)); /* the master sends NMT, it never needs it */
    }
}

static void boot_to_wait_bootup(void)
{
    const uint8_t bootup = 0x00U;
    const uint8_t reset_all[2] = {CRANE_NMT_CMD_RESET_COMMUNICATION, 0x00U};
    /* a boot-up from before our reset (the plant's power-on) is no answer to it */
    crane_can_frame_t early = heartbeat(CRANE_NODE_TROLLEY, 0x00U);
    crane_nmt_boot_frame(&nmt, &early);
    assert_int_equal(crane_nmt_boot_step(&nmt, 0), CRANE_NMT_BOOT_WAIT_BOOTUP);
    take_expect(0x700U + CRANE_NODE_CTRL, 1U, &bootup);
    take_expect(CRANE_NMT_COB_ID, 2U, reset_all);
    take_none();
    assert_false(nmt.booted[CRANE_AXIS_TROLLEY]);
}

static void feed(uint32_t node, uint8_t state)
{
    const crane_can_frame_t f = heartbeat(node, state);
    crane_nmt_boot_frame(&nmt, &f);
}

static void test_boot_sequence(void **state)
{
    (void)state;
    const uint8_t start_all[2] = {CRANE_NMT_CMD_START, 0x00U};
    open_all(&crane_rt_machine_bridge);
    boot_to_wait_bootup();
    feed(CRANE_NODE_TROLLEY, CRANE_NMT_STATE_BOOTUP);
    feed(CRANE_NODE_HOIST, CRANE_NMT_STATE_BOOTUP);
    feed(CRANE_NODE_SLEW, CRANE_NMT_STATE_BOOTUP); /* not a node of the bridge: ignored */
    assert_int_equal(crane_nmt_boot_step(&nmt, 10 * MS), CRANE_NMT_BOOT_WAIT_BOOTUP);
    take_none(); /* no start while the rope sensor has not booted */
    /* an autostart node's operational heartbeat before our start does not count */
    feed(CRANE_NODE_TROLLEY, CRANE_NMT_STATE_OPERATIONAL);
    feed(CRANE_NODE_ROPESENS, CRANE_NMT_STATE_BOOTUP);
    assert_int_equal(crane_nmt_boot_step(&nmt, 20 * MS), CRANE_NMT_BOOT_WAIT_OPERATIONAL);
    take_expect(CRANE_NMT_COB_ID, 2U, start_all);
    take_none();
    feed(CRANE_NODE_TROLLEY, CRANE_NMT_STATE_OPERATIONAL);
    feed(CRANE_NODE_HOIST, CRANE_NMT_STATE_OPERATIONAL);
    assert_int_equal(crane_nmt_boot_step(&nmt, 30 * MS), CRANE_NMT_BOOT_WAIT_OPERATIONAL);
    feed(CRANE_NODE_ROPESENS, CRANE_NMT_STATE_PRE_OPERATIONAL);
    assert_int_equal(crane_nmt_boot_step(&nmt, 40 * MS), CRANE_NMT_BOOT_WAIT_OPERATIONAL);
    feed(CRANE_NODE_ROPESENS, CRANE_NMT_STATE_OPERATIONAL);
    assert_int_equal(crane_nmt_boot_step(&nmt, 50 * MS), CRANE_NMT_BOOT_DONE);
    assert_int_equal(crane_nmt_boot_step(&nmt, 60 * MS), CRANE_NMT_BOOT_DONE); /* final */
    take_none();
    assert_int_equal(nmt.missing_axis, -1);
}

static void test_boot_refused_without_bootup(void **state)
{
    (void)state;
    const int64_t timeout = (int64_t)(BOOT_TIMEOUT_S * 1e9);
    open_all(&crane_rt_machine_harbour);
    boot_to_wait_bootup();
    feed(CRANE_NODE_SLEW, CRANE_NMT_STATE_BOOTUP);
    feed(CRANE_NODE_HOIST, CRANE_NMT_STATE_BOOTUP);
    feed(CRANE_NODE_ROPESENS, CRANE_NMT_STATE_BOOTUP);
    assert_int_equal(crane_nmt_boot_step(&nmt, timeout), CRANE_NMT_BOOT_WAIT_BOOTUP); /* at the bound: waits */
    assert_int_equal(crane_nmt_boot_step(&nmt, timeout + 1), CRANE_NMT_BOOT_REFUSED);
    assert_int_equal(nmt.missing_axis, CRANE_AXIS_LUFF);
    assert_int_equal(nmt.node_id[nmt.missing_axis], CRANE_NODE_LUFF);
    assert_int_equal(nmt.refused_in, CRANE_NMT_BOOT_WAIT_BOOTUP);
    take_none(); /* no start after a refusal */
    feed(CRANE_NODE_LUFF, CRANE_NMT_STATE_BOOTUP); /* too late: the refusal is final */
    assert_int_equal(crane_nmt_boot_step(&nmt, timeout + 2), CRANE_NMT_BOOT_REFUSED);
}

static void test_boot_refused_without_operational(void **state)
{
    (void)state;
    const uint8_t start_all[2] = {CRANE_NMT_CMD_START, 0x00U};
    const int64_t t_start = 100 * MS;
    const int64_t timeout = (int64_t)(BOOT_TIMEOUT_S * 1e9);
    open_all(&crane_rt_machine_bridge);
    boot_to_wait_bootup();
    feed(CRANE_NODE_TROLLEY, CRANE_NMT_STATE_BOOTUP);
    feed(CRANE_NODE_HOIST, CRANE_NMT_STATE_BOOTUP);
    feed(CRANE_NODE_ROPESENS, CRANE_NMT_STATE_BOOTUP);
    assert_int_equal(crane_nmt_boot_step(&nmt, t_start), CRANE_NMT_BOOT_WAIT_OPERATIONAL);
    take_expect(CRANE_NMT_COB_ID, 2U, start_all);
    feed(CRANE_NODE_TROLLEY, CRANE_NMT_STATE_OPERATIONAL);
    feed(CRANE_NODE_HOIST, CRANE_NMT_STATE_PRE_OPERATIONAL); /* ignores the start */
    feed(CRANE_NODE_ROPESENS, CRANE_NMT_STATE_OPERATIONAL);
    /* the bound runs from the start, not from the reset */
    assert_int_equal(crane_nmt_boot_step(&nmt, t_start + timeout), CRANE_NMT_BOOT_WAIT_OPERATIONAL);
    assert_int_equal(crane_nmt_boot_step(&nmt, t_start + timeout + 1), CRANE_NMT_BOOT_REFUSED);
    assert_int_equal(nmt.missing_axis, CRANE_AXIS_HOIST);
    assert_int_equal(nmt.refused_in, CRANE_NMT_BOOT_WAIT_OPERATIONAL);
}

static void test_init_and_send_checks(void **state)
{
    (void)state;
    const uint8_t stop_2[2] = {CRANE_NMT_CMD_STOP, CRANE_NODE_TROLLEY};
    open_all(&crane_rt_machine_bridge);
    assert_int_equal(crane_nmt_init(NULL, &port, &crane_rt_machine_bridge, 1.0, 5U), CRANE_RT_E_NULL);
    assert_int_equal(crane_nmt_init(&nmt, &port, NULL, 1.0, 5U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_nmt_init(&nmt, &port, &crane_rt_machine_bridge, 1.0, 0U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_nmt_init(&nmt, &port, &crane_rt_machine_bridge, 0.09, 5U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_nmt_init(&nmt, &port, &crane_rt_machine_bridge, 60.1, 5U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_nmt_init(&nmt, &port, &crane_rt_machine_bridge, NAN, 5U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_nmt_init(&nmt, &port, &crane_rt_machine_bridge, 1.0, 5U), CRANE_RT_OK);
    assert_int_equal(crane_nmt_send(&nmt, CRANE_NMT_CMD_STOP, 128U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_nmt_send(&nmt, CRANE_NMT_CMD_STOP, CRANE_NODE_TROLLEY), CRANE_RT_OK);
    take_expect(CRANE_NMT_COB_ID, 2U, stop_2);
    assert_int_equal(crane_nmt_boot_step(NULL, 0), CRANE_NMT_BOOT_REFUSED);
}

/* One scan of the consumer: inject, drain, take, consume. */
static bool scan(const crane_can_frame_t *frames, uint32_t n, uint64_t cycle, crane_nmt_event_t *ev)
{
    for (uint32_t i = 0U; i < n; i++) {
        assert_int_equal(crane_can_port_mem_inject(&port, &frames[i], 0U), CRANE_CAN_OK);
    }
    assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
    assert_int_equal(crane_canmap_take_inputs(&map, &in), CRANE_RT_OK);
    return crane_nmt_consume(&nmt, &map, &in, cycle, ev);
}

static void all_operational(crane_can_frame_t *f)
{
    f[0] = heartbeat(CRANE_NODE_TROLLEY, CRANE_NMT_STATE_OPERATIONAL);
    f[1] = heartbeat(CRANE_NODE_HOIST, CRANE_NMT_STATE_OPERATIONAL);
    f[2] = heartbeat(CRANE_NODE_ROPESENS, CRANE_NMT_STATE_OPERATIONAL);
}

static void test_consumer_stop_and_reboot(void **state)
{
    (void)state;
    crane_can_frame_t f[4];
    crane_nmt_event_t ev;
    char text[96];
    open_all(&crane_rt_machine_bridge);
    all_operational(f);
    assert_false(scan(f, 3U, 0U, &ev));
    /* a third party stops the trolley drive */
    f[0] = heartbeat(CRANE_NODE_TROLLEY, CRANE_NMT_STATE_STOPPED);
    assert_true(scan(f, 3U, 1U, &ev));
    assert_int_equal(ev.kind, CRANE_NMT_EV_STATE);
    assert_int_equal(ev.node, CRANE_NODE_TROLLEY);
    assert_int_equal(ev.state, CRANE_NMT_STATE_STOPPED);
    assert_int_equal(ev.cycle, 1U);
    crane_nmt_event_text(&ev, text, (uint32_t)sizeof(text));
    assert_string_equal(text, "node 2 (trolley): NMT state stopped (0x04)");
    assert_false(scan(f, 3U, 2U, &ev)); /* still stopped: reported once */
    /* the hoist reboots and is operational again within the same scan (autostart) */
    all_operational(f);
    f[3] = f[1];
    f[1] = heartbeat(CRANE_NODE_HOIST, CRANE_NMT_STATE_BOOTUP);
    assert_true(scan(f, 4U, 3U, &ev));
    assert_int_equal(in.node[CRANE_AXIS_HOIST].nmt_state, CRANE_NMT_STATE_BOOTUP); /* latched for the program */
    assert_int_equal(ev.kind, CRANE_NMT_EV_BOOTUP);
    assert_int_equal(ev.node, CRANE_NODE_HOIST);
    crane_nmt_event_text(&ev, text, (uint32_t)sizeof(text));
    assert_string_equal(text, "node 5 (hoist): boot-up mid-cycle (reboot)");
    assert_int_equal(nmt.last_event.kind, CRANE_NMT_EV_BOOTUP);
    all_operational(f);
    assert_false(scan(f, 3U, 4U, &ev)); /* the latch lasts one scan */
    assert_int_equal(in.node[CRANE_AXIS_HOIST].nmt_state, CRANE_NMT_STATE_OPERATIONAL);
    assert_int_equal(nmt.events, 2U);
}

static void test_consumer_heartbeat_missing_after_consumer_time(void **state)
{
    (void)state;
    crane_can_frame_t f[3];
    crane_nmt_event_t ev;
    open_all(&crane_rt_machine_bridge);
    all_operational(f);
    assert_false(scan(f, 3U, 0U, &ev));
    for (uint32_t k = 1U; k < CONSUMER_CYCLES; k++) {
        assert_false(scan(f, 2U, k, &ev)); /* the rope sensor (last) silent, within the consumer time */
    }
    assert_true(scan(f, 2U, CONSUMER_CYCLES, &ev));
    assert_int_equal(ev.kind, CRANE_NMT_EV_HEARTBEAT_MISSING);
    assert_int_equal(ev.node, CRANE_NODE_ROPESENS);
    assert_false(scan(f, 2U, CONSUMER_CYCLES + 1U, &ev)); /* once */
}

static void test_consumer_drive_emcy(void **state)
{
    (void)state;
    crane_can_frame_t f[4];
    crane_nmt_event_t ev;
    const uint8_t emcy[8] = {0x00U, 0x50U, 0x01U, 0U, 0U, 0U, 0U, 0U}; /* 0x5000 device hardware */
    const uint8_t reset[8] = {0U, 0U, 0U, 0U, 0U, 0U, 0U, 0U};
    open_all(&crane_rt_machine_bridge);
    all_operational(f);
    f[3] = frame(0x080U + CRANE_NODE_TROLLEY, 8U, emcy);
    assert_true(scan(f, 4U, 7U, &ev));
    assert_int_equal(ev.kind, CRANE_NMT_EV_EMCY);
    assert_int_equal(ev.node, CRANE_NODE_TROLLEY);
    assert_int_equal(ev.emcy_code, 0x5000U);
    assert_true(in.node[CRANE_AXIS_TROLLEY].emcy); /* the program's drive fault input */
    assert_false(scan(f, 4U, 8U, &ev));            /* the same EMCY again: once */
    f[3] = frame(0x080U + CRANE_NODE_TROLLEY, 8U, reset);
    assert_false(scan(f, 4U, 9U, &ev));
    f[3] = frame(0x080U + CRANE_NODE_TROLLEY, 8U, emcy);
    assert_true(scan(f, 4U, 10U, &ev)); /* after the drive's reset, a new one is reported */
}

/* The program's reaction to each consumer event: supervision trips on the first scan that has it. */
static void test_supervision_trips_on_each(void **state)
{
    (void)state;
    static crane_program_config_t cfg;
    crane_rt_supervision_t sv;
    crane_program_inputs_t pin;
    int32_t detail = 0;
    const uint8_t states[3] = {CRANE_NMT_STATE_STOPPED, CRANE_NMT_STATE_BOOTUP, CRANE_NMT_STATE_PRE_OPERATIONAL};
    (void)memset(&cfg, 0, sizeof(cfg));
    cfg.feedback_timeout_cycles = 3U;
    cfg.status_timeout_cycles = 10U;
    cfg.heartbeat_timeout_cycles = CONSUMER_CYCLES;
    for (uint32_t s = 0U; s < 4U; s++) {
        (void)memset(&sv, 0, sizeof(sv));
        (void)memset(&pin, 0, sizeof(pin));
        for (uint32_t a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            pin.axis[a].valid = true;
            pin.node[a].received = true;
            pin.node[a].heartbeat = true;
            pin.node[a].nmt_state = CRANE_NMT_STATE_OPERATIONAL;
        }
        assert_int_equal(crane_rt_supervise(&sv, &crane_rt_machine_bridge, &cfg, &pin, &detail), CRANE_CAUSE_NONE);
        if (s < 3U) {
            pin.node[CRANE_AXIS_HOIST].nmt_state = states[s];
            assert_int_equal(crane_rt_supervise(&sv, &crane_rt_machine_bridge, &cfg, &pin, &detail),
                             CRANE_CAUSE_HEARTBEAT_LOST);
        } else {
            pin.node[CRANE_AXIS_HOIST].emcy = true;
            assert_int_equal(crane_rt_supervise(&sv, &crane_rt_machine_bridge, &cfg, &pin, &detail),
                             CRANE_CAUSE_DRIVE_FAULT);
        }
        assert_int_equal(detail, CRANE_AXIS_HOIST);
    }
    /* the rope sensor (no drive, no status frame): its EMCY trips as a drive's, on that scan */
    (void)memset(&sv, 0, sizeof(sv));
    pin.node[CRANE_AXIS_HOIST].emcy = false;
    assert_int_equal(crane_rt_supervise(&sv, &crane_rt_machine_bridge, &cfg, &pin, &detail), CRANE_CAUSE_NONE);
    pin.node[CRANE_AXIS_ROPESENS].emcy = true;
    assert_int_equal(crane_rt_supervise(&sv, &crane_rt_machine_bridge, &cfg, &pin, &detail), CRANE_CAUSE_DRIVE_FAULT);
    assert_int_equal(detail, CRANE_AXIS_ROPESENS);
    pin.node[CRANE_AXIS_ROPESENS].emcy = false; /* no new EMCY: nothing latched for the sensor */
    assert_int_equal(crane_rt_supervise(&sv, &crane_rt_machine_bridge, &cfg, &pin, &detail), CRANE_CAUSE_NONE);
}

static void test_emcy_of_a_safety_reaction(void **state)
{
    (void)state;
    crane_program_event_t pe;
    crane_nmt_event_t last;
    crane_emcy_t e;
    open_all(&crane_rt_machine_bridge);
    (void)memset(&pe, 0, sizeof(pe));
    (void)memset(&last, 0, sizeof(last));
    pe.phase_changed = true;
    pe.from = CRANE_PHASE_TRANSFER_TO_HOPPER;
    pe.to = CRANE_PHASE_SAFE_STOP;
    pe.cause = CRANE_CAUSE_HEARTBEAT_LOST;
    pe.detail = (int32_t)CRANE_AXIS_HOIST;
    last.kind = CRANE_NMT_EV_BOOTUP;
    last.axis = (int32_t)CRANE_AXIS_HOIST;
    last.state = CRANE_NMT_STATE_BOOTUP;
    assert_true(crane_nmt_emcy_for(&pe, &last, &e));
    assert_int_equal(crane_canmap_send_emcy(&map, &e), CRANE_RT_OK);
    {
        /* CiA 301: 0x8130 heartbeat error, register generic | communication, then the cause and the
         * node with what happened to it */
        const uint8_t want[8] = {0x30U, 0x81U, 0x11U, (uint8_t)CRANE_CAUSE_HEARTBEAT_LOST, 0x00U,
                                 (uint8_t)CRANE_NODE_HOIST, (uint8_t)CRANE_NMT_EV_BOOTUP, 0x00U};
        take_expect(0x080U + CRANE_NODE_CTRL, 8U, want);
    }
    /* an operator stop is no error: no EMCY */
    pe.cause = CRANE_CAUSE_OPERATOR_STOP;
    pe.detail = -1;
    assert_false(crane_nmt_emcy_for(&pe, &last, &e));
    /* the reset out of SAFE_STOP: error reset 0000 */
    pe.from = CRANE_PHASE_SAFE_STOP;
    pe.to = CRANE_PHASE_WAIT_HANDOVER;
    pe.cause = CRANE_CAUSE_NONE;
    assert_true(crane_nmt_emcy_for(&pe, &last, &e));
    assert_int_equal(crane_canmap_send_emcy(&map, &e), CRANE_RT_OK);
    {
        const uint8_t zero[8] = {0U, 0U, 0U, 0U, 0U, 0U, 0U, 0U};
        take_expect(0x080U + CRANE_NODE_CTRL, 8U, zero);
    }
    /* no phase change, or SAFE_STOP -> FAULT: nothing new */
    pe.phase_changed = false;
    assert_false(crane_nmt_emcy_for(&pe, &last, &e));
    pe.phase_changed = true;
    pe.to = CRANE_PHASE_FAULT;
    assert_false(crane_nmt_emcy_for(&pe, &last, &e));
    /* every trip cause but the operator's has an error code; none is 0000 */
    for (uint32_t c = 1U; c < (uint32_t)CRANE_CAUSE_COUNT; c++) {
        const uint16_t code = crane_nmt_emcy_code((crane_cause_t)c);
        assert_true((c == (uint32_t)CRANE_CAUSE_OPERATOR_STOP) ? (code == 0U) : (code != 0U));
    }
}

/* What the operator reads on stderr and in the stats file: each consumer event names the node, its
 * axis and what happened; no event (or no axis) reads "none"; a short buffer is truncated, not
 * overrun. */
static void test_event_texts(void **state)
{
    char buf[96];
    crane_nmt_event_t ev;
    (void)state;
    (void)memset(&ev, 0, sizeof(ev));
    ev.axis = (int32_t)CRANE_AXIS_TROLLEY;
    ev.node = 2U;
    crane_nmt_event_text(NULL, buf, (uint32_t)sizeof(buf));
    assert_string_equal(buf, "none");
    crane_nmt_event_text(&ev, buf, (uint32_t)sizeof(buf)); /* kind NONE */
    assert_string_equal(buf, "none");
    ev.kind = CRANE_NMT_EV_HEARTBEAT_MISSING;
    ev.axis = -1;
    crane_nmt_event_text(&ev, buf, (uint32_t)sizeof(buf));
    assert_string_equal(buf, "none");
    ev.axis = (int32_t)CRANE_AXIS_COUNT;
    crane_nmt_event_text(&ev, buf, (uint32_t)sizeof(buf));
    assert_string_equal(buf, "none");
    ev.axis = (int32_t)CRANE_AXIS_TROLLEY;
    crane_nmt_event_text(&ev, buf, (uint32_t)sizeof(buf));
    assert_non_null(strstr(buf, "node 2 ("));
    assert_non_null(strstr(buf, "heartbeat missing"));
    ev.kind = CRANE_NMT_EV_BOOTUP;
    crane_nmt_event_text(&ev, buf, (uint32_t)sizeof(buf));
    assert_non_null(strstr(buf, "reboot"));
    ev.kind = CRANE_NMT_EV_STATE;
    ev.state = CRANE_NMT_STATE_STOPPED;
    crane_nmt_event_text(&ev, buf, (uint32_t)sizeof(buf));
    assert_non_null(strstr(buf, "stopped (0x04)"));
    ev.state = CRANE_NMT_STATE_PRE_OPERATIONAL;
    crane_nmt_event_text(&ev, buf, (uint32_t)sizeof(buf));
    assert_non_null(strstr(buf, "pre-operational (0x7F)"));
    ev.state = 0x42U;
    crane_nmt_event_text(&ev, buf, (uint32_t)sizeof(buf));
    assert_non_null(strstr(buf, "unknown (0x42)"));
    ev.kind = CRANE_NMT_EV_EMCY;
    ev.emcy_code = 0x5000U;
    crane_nmt_event_text(&ev, buf, (uint32_t)sizeof(buf));
    assert_non_null(strstr(buf, "EMCY 0x5000"));
    buf[8] = 'X';
    crane_nmt_event_text(&ev, buf, 8U);
    assert_int_equal(strlen(buf), 7U);
    assert_int_equal(buf[8], 'X');
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_filters_admit_heartbeat_and_emcy_of_every_node),
        cmocka_unit_test(test_boot_sequence),
        cmocka_unit_test(test_boot_refused_without_bootup),
        cmocka_unit_test(test_boot_refused_without_operational),
        cmocka_unit_test(test_init_and_send_checks),
        cmocka_unit_test(test_consumer_stop_and_reboot),
        cmocka_unit_test(test_consumer_heartbeat_missing_after_consumer_time),
        cmocka_unit_test(test_consumer_drive_emcy),
        cmocka_unit_test(test_supervision_trips_on_each),
        cmocka_unit_test(test_emcy_of_a_safety_reaction),
        cmocka_unit_test(test_event_texts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
