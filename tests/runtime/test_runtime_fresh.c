/*
 * cmocka tests of the feedback's freshness value (docs/CAN.md "Freshness"): the runtime accepts
 * feedback whose E2E alive counter answers the last SYNC it sent (or one of the window before it),
 * rejects a stale one (counted, the bounded reaction of invalid feedback: SAFE_STOP after
 * feedback_timeout_cycles), and a replayed run of frames recorded with other SYNC counters, in
 * sequence among themselves so that Profile 11 alone passes them, is rejected.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "cranecan/can_port_mem.h"
#include "craneopt/defaults.h"
#include "craneruntime/canmap.h"
#include "craneruntime/program.h"

#define N_FB 3U
#define HISTORY 64U

typedef struct {
    crane_program_config_t cfg;
    crane_program_t prog;
    crane_can_port_t port;
    crane_canmap_t map;
    crane_tx_t peer;
    crane_rx_t peer_rx;
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    uint64_t cycle;
    uint8_t sync_counter; /* the last SYNC the runtime sent (0: none yet) */
    bool echo;            /* the peer answers with the SYNC echo (else a plain +1 counter) */
    uint32_t lag;         /* the peer answers the SYNC this many cycles before the last one */
    uint32_t replay_back; /* > 0: TrolleyFeedback recorded replay_back cycles ago replaces this one */
    crane_can_frame_t trolley[HISTORY]; /* the TrolleyFeedback frames sent, by cycle */
    double pos[CRANE_AXIS_COUNT];
} env_t;

static env_t E;

static void config_bridge(crane_program_config_t *c)
{
    crane_trajectory_request_t ex;
    (void)memset(c, 0, sizeof(*c));
    assert_int_equal(crane_default_machine(CRANE_MACHINE_BRIDGE, &c->transfer_machine, &c->limits, &ex), CRANE_OK);
    c->kind = CRANE_MACHINE_BRIDGE;
    c->return_machine = c->transfer_machine;
    c->return_machine.bridge.m = 5000.0;
    c->period = 0.01;
    c->g = ex.g;
    c->hopper_x = ex.x0 + ex.xk;
    c->hopper_z = ex.z0 + ex.zk;
    c->end_z[1] = -2.0;
    c->end_z[2] = -4.0;
    c->transfer_tc = 20.0;
    c->return_tc = 20.0;
    c->start_tolerance = 0.5;
    c->rest_speed = 0.05;
    c->dwell_cycles = 300U;
    c->handback_cycles = 50U;
    c->feedback_timeout_cycles = N_FB;
    c->status_timeout_cycles = 15U;
    c->heartbeat_timeout_cycles = 50U;
    c->ramp_cycles = 50U;
    c->brake_delay_cycles = 20U;
    c->reset_timeout_cycles = 50U;
    c->force_rate = 2.0e6;
    c->torque_rate = 5.0e7;
    c->hoist_accel = 5.0;
    c->hold[CRANE_AXIS_TROLLEY] = CRANE_HOLD_ZERO;
    c->hold[CRANE_AXIS_SLEW] = CRANE_HOLD_BRAKE;
    c->hold[CRANE_AXIS_LUFF] = CRANE_HOLD_BRAKE;
    c->hold[CRANE_AXIS_HOIST] = CRANE_HOLD_BRAKE;
    c->servo_bandwidth = 6.0;
}

static void env_init(void)
{
    crane_can_filter_t f[8];
    uint32_t n = 0U;
    crane_diag_t d;
    (void)memset(&E, 0, sizeof(E));
    config_bridge(&E.cfg);
    E.echo = true;
    assert_int_equal(crane_program_init(&E.prog, &E.cfg, &d), CRANE_RT_OK);
    assert_int_equal(crane_canmap_filters(crane_rt_machine_of(E.cfg.kind), f, 8U, &n), CRANE_RT_OK);
    assert_int_equal(crane_can_port_open_memory(&E.port, f, n), CRANE_CAN_OK);
    assert_int_equal(crane_canmap_init(&E.map, &E.port, crane_rt_machine_of(E.cfg.kind), 10U), CRANE_RT_OK);
    assert_int_equal(crane_tx_init(&E.peer), CRANE_CAN_OK);
    assert_int_equal(crane_rx_init(&E.peer_rx, NULL), CRANE_CAN_OK);
    E.pos[CRANE_AXIS_HOIST] = E.cfg.transfer_machine.bridge.zt;
}

static void inject(const crane_can_frame_t *f)
{
    assert_int_equal(crane_can_port_mem_inject(&E.port, f, 0U), CRANE_CAN_OK);
}

/* The SYNC counter `back` SYNCs before s (1..240 wrapping). */
static uint8_t sync_before(uint8_t s, uint32_t back)
{
    return (uint8_t)((((uint32_t)s - 1U + (CRANE_SYNC_COUNTER_MAX * 4U) - back) % CRANE_SYNC_COUNTER_MAX) + 1U);
}

/* The drives' and the sensor's answer to the last SYNC (E.lag SYNCs late when set). */
static void peer_answer(void)
{
    crane_can_frame_t f;
    const crane_axis_feedback_t tr = {E.pos[CRANE_AXIS_TROLLEY], 0.0};
    const crane_axis_feedback_t ho = {E.pos[CRANE_AXIS_HOIST], 0.0};
    const crane_drive_status_t ds = {0x0237U, 10, 0U};
    const crane_rope_angle_t ra = {true, 0.0, 0.0};
    if (E.echo && (E.sync_counter != 0U)) {
        assert_int_equal(crane_tx_answer_sync(&E.peer, sync_before(E.sync_counter, E.lag)), CRANE_CAN_OK);
    }
    assert_int_equal(crane_encode_axis_feedback(&E.peer, CRANE_MSG_TROLLEY_FEEDBACK, &tr, &f), CRANE_CAN_OK);
    E.trolley[E.cycle % HISTORY] = f;
    if (E.replay_back > 0U) {
        inject(&E.trolley[(E.cycle - E.replay_back) % HISTORY]);
    } else {
        inject(&f);
    }
    assert_int_equal(crane_encode_drive_status(&E.peer, CRANE_MSG_TROLLEY_STATUS, &ds, &f), CRANE_CAN_OK);
    inject(&f);
    assert_int_equal(crane_encode_axis_feedback(&E.peer, CRANE_MSG_HOIST_FEEDBACK, &ho, &f), CRANE_CAN_OK);
    inject(&f);
    assert_int_equal(crane_encode_drive_status(&E.peer, CRANE_MSG_HOIST_STATUS, &ds, &f), CRANE_CAN_OK);
    inject(&f);
    assert_int_equal(crane_encode_rope_angle(&E.peer, &ra, &f), CRANE_CAN_OK);
    inject(&f);
    if ((E.cycle % 10U) == 0U) {
        assert_int_equal(crane_encode_heartbeat(CRANE_MSG_HEARTBEAT_TROLLEY, 5U, &f), CRANE_CAN_OK);
        inject(&f);
        assert_int_equal(crane_encode_heartbeat(CRANE_MSG_HEARTBEAT_HOIST, 5U, &f), CRANE_CAN_OK);
        inject(&f);
        assert_int_equal(crane_encode_heartbeat(CRANE_MSG_HEARTBEAT_ROPE_SENS, 5U, &f), CRANE_CAN_OK);
        inject(&f);
    }
}

static void take_sent(void)
{
    crane_can_frame_t f;
    while (crane_can_port_mem_take_tx(&E.port, &f) == CRANE_CAN_OK) {
        crane_decoded_t d;
        assert_int_equal(crane_decode_any(&E.peer_rx, &f, &d), CRANE_CAN_OK);
        if (d.msg == CRANE_MSG_SYNC) {
            E.sync_counter = d.sync_counter;
        }
    }
}

static void step_cmd(crane_cmd_kind_t kind)
{
    if (E.cycle > 0U) {
        peer_answer();
    }
    assert_int_equal(crane_canmap_drain(&E.map), CRANE_RT_OK);
    assert_int_equal(crane_canmap_take_inputs(&E.map, &E.in), CRANE_RT_OK);
    E.in.cmd.kind = kind;
    E.in.cmd.x0 = 0.0;
    E.in.cmd.z0 = 0.0;
    E.in.cmd.end_point = 1U;
    assert_int_equal(crane_program_step(&E.prog, &E.in, &E.out), CRANE_RT_OK);
    assert_int_equal(crane_canmap_write(&E.map, &E.out), CRANE_RT_OK);
    take_sent();
    E.cycle++;
    E.pos[CRANE_AXIS_TROLLEY] = E.out.ref_x + (E.out.hoist_length * sin(E.out.ref_psi));
    if (E.out.hoist_mode == 1U) {
        E.pos[CRANE_AXIS_HOIST] = E.out.hoist_length;
    }
}

static void step(void)
{
    step_cmd(CRANE_CMD_NONE);
}

static void into_transfer(uint32_t ticks)
{
    uint32_t k;
    for (k = 0U; k < 12U; k++) {
        step();
    }
    step_cmd(CRANE_CMD_START);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    for (k = 0U; k < ticks; k++) {
        step();
    }
}

/* The echo of the last SYNC: accepted in every cycle, through the SYNC counter's wrap. */
static void test_current_echo_accepted(void **state)
{
    (void)state;
    env_init();
    into_transfer(300U); /* > 240 SYNCs */
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_int_equal(E.map.counters.stale, 0U);
    assert_int_equal(E.map.counters.e2e_errors, 0U);
    assert_int_equal(E.map.counters.missing, 3U); /* the first scan only: no SYNC answered yet */
}

/* As late as the window allows (a free-running node, a frame held a cycle on the way): accepted. */
static void test_window(void **state)
{
    (void)state;
    env_init();
    E.lag = CRANE_FRESHNESS_WINDOW;
    into_transfer(100U);
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_int_equal(E.map.counters.stale, 0U);
    /* the very first answer (the echo of SYNC 1 - lag, 239: counter 14) repeats Profile 11's initial reference 14:
     * REPEATED for its three frames (trolley, hoist, rope angle), before the transfer; none after */
    assert_int_equal(E.map.counters.e2e_errors, 3U);
}

/* Every frame answering a SYNC older than the window (in sequence, so Profile 11 passes it):
 * each one stale, SAFE_STOP (feedback_missing) after exactly N cycles. */
static void test_stale_echo_rejected(void **state)
{
    uint32_t lag;
    (void)state;
    for (lag = CRANE_FRESHNESS_WINDOW + 1U; lag < 15U; lag++) {
        uint32_t n = 0U;
        env_init();
        into_transfer(100U);
        E.lag = lag;
        while ((E.prog.phase == CRANE_PHASE_TRANSFER_TO_HOPPER) && (n < 100U)) {
            step();
            n++;
        }
        assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
        assert_int_equal(E.prog.cause, CRANE_CAUSE_FEEDBACK_MISSING);
        /* the first late cycle's counters step by 16 - lag modulo 15: Profile 11 WRONG_SEQUENCE
         * (lag 2..13) or OKSOMELOST (lag 14, then stale); every later one is in sequence and stale.
         * Three feedback frames a cycle (trolley, hoist, rope angle), each one rejected. */
        assert_int_equal(n, N_FB);
        assert_int_equal(E.map.counters.e2e_errors, 3U * N_FB);
        assert_true(E.map.counters.stale >= (uint64_t)(3U * (N_FB - 1U)));
    }
}

/* A replayed run: TrolleyFeedback recorded 5 SYNCs ago in place of each new one (the fault matrix's
 * replay row). After its first frame the run is in sequence for Profile 11; the freshness value
 * rejects every frame of it: SAFE_STOP after N cycles. */
static void test_replayed_run_rejected(void **state)
{
    uint32_t n = 0U;
    (void)state;
    env_init();
    into_transfer(100U);
    E.replay_back = 5U;
    while ((E.prog.phase == CRANE_PHASE_TRANSFER_TO_HOPPER) && (n < 20U)) {
        step();
        n++;
    }
    assert_int_equal(E.prog.phase, CRANE_PHASE_SAFE_STOP);
    assert_int_equal(E.prog.cause, CRANE_CAUSE_FEEDBACK_MISSING);
    assert_int_equal(n, N_FB);
    assert_int_equal(E.map.counters.stale, N_FB - 1U); /* the first: a counter jump (E2E sequence) */
    assert_int_equal(E.map.counters.e2e_errors, N_FB);
}

/* One replayed frame among fresh ones: counted, below N no reaction. */
static void test_single_stale_frame_counted(void **state)
{
    uint32_t k;
    (void)state;
    env_init();
    into_transfer(100U);
    E.replay_back = 5U;
    step();
    E.replay_back = 0U;
    for (k = 0U; k < 20U; k++) {
        step();
    }
    assert_int_equal(E.prog.phase, CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_true(E.map.counters.e2e_errors >= 1U);
    assert_true(E.map.counters.e2e_errors < N_FB);
}

/* Before the runtime's first SYNC there is nothing to answer: no freshness check. */
static void test_before_first_sync_no_check(void **state)
{
    crane_can_frame_t f;
    const crane_axis_feedback_t tr = {0.0, 0.0};
    (void)state;
    env_init();
    /* the echo of SYNC 15 (counter 0, in sequence for Profile 11's initial state) before any SYNC
     * was sent: accepted, there is nothing it should answer */
    assert_int_equal(crane_tx_answer_sync(&E.peer, 15U), CRANE_CAN_OK);
    assert_int_equal(crane_encode_axis_feedback(&E.peer, CRANE_MSG_TROLLEY_FEEDBACK, &tr, &f), CRANE_CAN_OK);
    inject(&f);
    assert_int_equal(crane_canmap_drain(&E.map), CRANE_RT_OK);
    assert_int_equal(E.map.counters.stale, 0U);
    assert_int_equal(E.map.counters.rx_frames, 1U);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_current_echo_accepted),
        cmocka_unit_test(test_window),
        cmocka_unit_test(test_stale_echo_rejected),
        cmocka_unit_test(test_replayed_run_rejected),
        cmocka_unit_test(test_single_stale_frame_counted),
        cmocka_unit_test(test_before_first_sync_no_check),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
