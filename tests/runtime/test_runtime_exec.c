/* The executive's pure helpers (command parser, latency percentile) and the LCM telemetry module
 * against the real LCM library. LCM runs on its in-process provider memq:// only: the messages go
 * through liblcm's real encode, queue and dispatch, and nothing reaches a network interface. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include <lcm/lcm.h>

#include "craneruntime/executive.h"
#include "craneruntime/telemetry.h"
#include "craneruntime_command_t.h"
#include "craneruntime_event_t.h"
#include "craneruntime_telemetry_t.h"

/* ---- crane_exec_parse_command ------------------------------------------------------------ */

static void test_parse_command_valid(void **state)
{
    (void)state;
    crane_operator_cmd_t c;
    assert_true(crane_exec_parse_command("start 0.25 -1.5 2", &c));
    assert_int_equal(c.kind, CRANE_CMD_START);
    assert_true(c.x0 == 0.25);
    assert_true(c.z0 == -1.5);
    assert_int_equal(c.end_point, 2U);
    assert_true(crane_exec_parse_command("  start 1e-3 4 0\n", &c));
    assert_true(c.x0 == 1e-3);
    assert_int_equal(c.end_point, 0U);
    assert_true(crane_exec_parse_command("reset", &c));
    assert_int_equal(c.kind, CRANE_CMD_RESET);
    assert_true(crane_exec_parse_command("stop\r\n", &c));
    assert_int_equal(c.kind, CRANE_CMD_STOP);
    assert_true(c.x0 == 0.0); /* the whole command is cleared first */
}

static void test_parse_command_invalid(void **state)
{
    (void)state;
    static const char *const bad[] = {
        "",                 /* nothing */
        "   \n",            /* blanks only */
        "start",            /* no arguments */
        "start 1 2",        /* index missing */
        "start x 2 1",      /* not a number */
        "start 1 2 -1",     /* negative index */
        "start 1 2 one",    /* index not a number */
        "go 1 2 3",         /* unknown word */
        "Stop",             /* case matters */
        "startle 1 2 0",    /* a prefix is not the word */
        "start 0 0 1.7",    /* a fractional index is not index 1 */
        "start 0 0 1 2",    /* trailing text */
        "stop now",
        "reset 1",
        "start 1e999 0 1",  /* overflow: not a finite start point */
        "start 0 nan 1",
    };
    for (size_t k = 0U; k < (sizeof(bad) / sizeof(bad[0])); k++) {
        crane_operator_cmd_t c;
        c.kind = CRANE_CMD_RESET;
        if (crane_exec_parse_command(bad[k], &c)) {
            fail_msg("accepted '%s'", bad[k]);
        }
        assert_int_not_equal(c.kind, CRANE_CMD_START);
    }
    crane_operator_cmd_t c;
    assert_false(crane_exec_parse_command(NULL, &c));
    assert_false(crane_exec_parse_command("stop", NULL));
}

/* ---- crane_exec_percentile ---------------------------------------------------------------- */

static crane_exec_stats_t st; /* 80 kB of histogram: static, as in the executive */

static void test_percentile(void **state)
{
    (void)state;
    (void)memset(&st, 0, sizeof(st));
    assert_true(crane_exec_percentile(NULL, 0.5) == 0.0);
    assert_true(crane_exec_percentile(&st, 0.5) == 0.0); /* no cycles yet */

    st.cycles = 1U;
    st.hist[37] = 1U;
    assert_true(crane_exec_percentile(&st, 0.0) == 37.0);
    assert_true(crane_exec_percentile(&st, 0.5) == 37.0);
    assert_true(crane_exec_percentile(&st, 1.0) == 37.0);

    /* 100 samples, one per bin 0..99: the q-quantile is the bin of the ceil(q*100)-th sample */
    (void)memset(&st, 0, sizeof(st));
    st.cycles = 100U;
    for (uint32_t i = 0U; i < 100U; i++) {
        st.hist[i] = 1U;
    }
    assert_true(crane_exec_percentile(&st, 0.5) == 49.0);
    assert_true(crane_exec_percentile(&st, 0.99) == 98.0);
    assert_true(crane_exec_percentile(&st, 0.999) == 99.0);
    assert_true(crane_exec_percentile(&st, 0.0) == 0.0);

    /* odd count, with the overflow bin: 2 x 10 us, 1 x >= 20 ms */
    (void)memset(&st, 0, sizeof(st));
    st.cycles = 3U;
    st.hist[10] = 2U;
    st.hist[CRANE_EXEC_HIST_BINS - 1U] = 1U;
    assert_true(crane_exec_percentile(&st, 0.5) == 10.0);
    assert_true(crane_exec_percentile(&st, 0.67) == (double)(CRANE_EXEC_HIST_BINS - 1U));
}

/* ---- telemetry over LCM memq:// -------------------------------------------------------------- */

static crane_telemetry_t tel;
static craneruntime_telemetry_t got_tel;
static craneruntime_event_t got_ev;
static char got_ev_text[128];
static char got_ev_phase[32];
static char got_ev_cause[32];
static int n_tel;
static int n_ev;

static void on_tel(const lcm_recv_buf_t *rbuf, const char *channel, const craneruntime_telemetry_t *msg, void *user)
{
    (void)rbuf;
    (void)user;
    assert_string_equal(channel, "T_CH");
    got_tel = *msg;
    n_tel++;
}

static void on_ev(const lcm_recv_buf_t *rbuf, const char *channel, const craneruntime_event_t *msg, void *user)
{
    (void)rbuf;
    (void)user;
    assert_string_equal(channel, "E_CH");
    got_ev = *msg;
    /* the strings belong to LCM's receive buffer: copy them */
    (void)strncpy(got_ev_text, msg->text, sizeof(got_ev_text) - 1U);
    (void)strncpy(got_ev_phase, msg->phase_name, sizeof(got_ev_phase) - 1U);
    (void)strncpy(got_ev_cause, msg->cause_name, sizeof(got_ev_cause) - 1U);
    n_ev++;
}

/* Dispatches what is queued in memq (lcm_handle_timeout handles one message per call). */
static void pump(lcm_t *lcm)
{
    while (lcm_handle_timeout(lcm, 0) > 0) {
    }
}

static int tel_open(void **state)
{
    (void)state;
    n_tel = 0;
    n_ev = 0;
    (void)memset(got_ev_text, 0, sizeof(got_ev_text));
    (void)memset(got_ev_phase, 0, sizeof(got_ev_phase));
    (void)memset(got_ev_cause, 0, sizeof(got_ev_cause));
    assert_int_equal(crane_telemetry_open(&tel, "memq://", "T_CH", "E_CH", "C_CH"), CRANE_RT_OK);
    assert_non_null(tel.lcm);
    assert_non_null(tel.cmd_sub);
    return 0;
}

static int tel_close(void **state)
{
    (void)state;
    crane_telemetry_close(&tel);
    assert_null(tel.lcm);
    crane_telemetry_close(&tel); /* twice is harmless */
    return 0;
}

static void test_telemetry_publish_roundtrip(void **state)
{
    (void)state;
    lcm_t *lcm = (lcm_t *)tel.lcm;
    craneruntime_telemetry_t_subscription_t *sub = craneruntime_telemetry_t_subscribe(lcm, "T_CH", &on_tel, NULL);
    assert_non_null(sub);
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    (void)memset(&in, 0, sizeof(in));
    (void)memset(&out, 0, sizeof(out));
    in.axis[CRANE_AXIS_TROLLEY].valid = true;
    in.axis[CRANE_AXIS_TROLLEY].position = 3.25;
    in.axis[CRANE_AXIS_HOIST].velocity = -0.5;
    out.phase = (uint8_t)CRANE_PHASE_DISCHARGE;
    out.mode = 2U;
    out.enable = true;
    out.brake_release = true;
    out.effort[CRANE_AXIS_TROLLEY] = -1234.5;
    out.effort[CRANE_AXIS_LUFF] = 7.0e5;
    out.hoist_mode = 2U;
    out.hoist_speed = 0.75;
    out.ref_x = 9.0;
    out.meas_z = 8.0;
    crane_telemetry_sample_t s;
    (void)memset(&s, 0, sizeof(s));
    s.cycle = 4242U;
    s.t = 42.42;
    s.wall_ns = 123456789;
    s.cause = CRANE_CAUSE_NONE;
    s.inputs = &in;
    s.outputs = &out;
    s.e2e_errors = 3U;
    s.missing = 2U;
    s.lockstep_timeouts = 1U;
    s.exec_us = 12.5;
    s.wake_max_us = 80.0;
    s.overruns = 5U;

    crane_telemetry_publish(&tel, &s);
    crane_telemetry_publish(&tel, &s);
    pump(lcm);
    assert_int_equal(n_tel, 2);
    assert_int_equal(tel.seq, 2);
    assert_int_equal(tel.failures, 0U);
    assert_int_equal(got_tel.seq, 1); /* the second message carries the second sequence number */
    assert_int_equal(got_tel.cycle, 4242);
    assert_true(got_tel.t == 42.42);
    assert_int_equal(got_tel.wall_ns, 123456789);
    assert_int_equal(got_tel.phase, (int8_t)CRANE_PHASE_DISCHARGE);
    assert_int_equal(got_tel.axis_valid[CRANE_AXIS_TROLLEY], 1);
    assert_int_equal(got_tel.axis_valid[CRANE_AXIS_HOIST], 0);
    assert_true(got_tel.axis_pos[CRANE_AXIS_TROLLEY] == 3.25);
    assert_true(got_tel.axis_vel[CRANE_AXIS_HOIST] == -0.5);
    assert_int_equal(got_tel.mode, 2);
    assert_int_equal(got_tel.enable, 1);
    assert_int_equal(got_tel.brake_release, 1);
    assert_true(got_tel.trolley_force == -1234.5);
    assert_true(got_tel.luff_torque == 7.0e5);
    assert_int_equal(got_tel.hoist_mode, 2);
    assert_true(got_tel.hoist_speed == 0.75);
    assert_true(got_tel.ref_x == 9.0);
    assert_true(got_tel.meas_z == 8.0);
    assert_int_equal(got_tel.e2e_errors, 3);
    assert_int_equal(got_tel.missing, 2);
    assert_int_equal(got_tel.lockstep_timeouts, 1);
    assert_true(got_tel.exec_us == 12.5);
    assert_true(got_tel.wake_max_us == 80.0);
    assert_int_equal(got_tel.overruns, 5);

    /* incomplete samples are not published and not counted */
    s.inputs = NULL;
    crane_telemetry_publish(&tel, &s);
    crane_telemetry_publish(&tel, NULL);
    crane_telemetry_publish(NULL, &s);
    pump(lcm);
    assert_int_equal(n_tel, 2);
    assert_int_equal(tel.seq, 2);
    assert_int_equal(craneruntime_telemetry_t_unsubscribe(lcm, sub), 0);
}

static void test_telemetry_event_roundtrip(void **state)
{
    (void)state;
    lcm_t *lcm = (lcm_t *)tel.lcm;
    craneruntime_event_t_subscription_t *sub = craneruntime_event_t_subscribe(lcm, "E_CH", &on_ev, NULL);
    assert_non_null(sub);
    crane_program_event_t ev;
    (void)memset(&ev, 0, sizeof(ev));
    ev.phase_changed = true;
    ev.from = CRANE_PHASE_TRANSFER_TO_HOPPER;
    ev.to = CRANE_PHASE_SAFE_STOP;
    ev.detail = 3;
    ev.text = "feedback missing";
    crane_telemetry_event(&tel, 77U, 0.77, &ev, CRANE_CAUSE_FEEDBACK_MISSING);
    pump(lcm);
    assert_int_equal(n_ev, 1);
    assert_int_equal(got_ev.seq, 0);
    assert_int_equal(got_ev.cycle, 77);
    assert_int_equal(got_ev.from_phase, (int8_t)CRANE_PHASE_TRANSFER_TO_HOPPER);
    assert_int_equal(got_ev.to_phase, (int8_t)CRANE_PHASE_SAFE_STOP);
    assert_int_equal(got_ev.cause, (int8_t)CRANE_CAUSE_FEEDBACK_MISSING);
    assert_int_equal(got_ev.detail, 3);
    assert_int_equal(got_ev.rejected, 0);
    assert_string_equal(got_ev_text, "feedback missing");
    assert_string_equal(got_ev_phase, crane_phase_name(CRANE_PHASE_SAFE_STOP));
    assert_string_equal(got_ev_cause, crane_cause_name(CRANE_CAUSE_FEEDBACK_MISSING));

    /* a rejected command without text: an empty string, not a NULL on the wire */
    ev.phase_changed = false;
    ev.rejected = true;
    ev.text = NULL;
    {
        /* what failed goes into the text (the events channel and the log line) */
        crane_program_event_t why = ev;
        char text[256];
        why.text = "start rejected: planning error";
        why.why.field = "drive_force";
        why.why.value = 5133.0;
        why.why.min = 0.0;
        why.why.max = 4000.0;
        crane_telemetry_event_text(&why, text, sizeof(text));
        assert_string_equal(text, "start rejected: planning error: drive_force = 5133, allowed [0, 4000]");
        crane_telemetry_event(&tel, 78U, 0.78, &why, CRANE_CAUSE_NONE);
        pump(lcm);
        assert_string_equal(got_ev_text, text);
        n_ev = 1;
    }
    crane_telemetry_event(&tel, 78U, 0.78, &ev, CRANE_CAUSE_NONE);
    crane_telemetry_event(&tel, 79U, 0.79, NULL, CRANE_CAUSE_NONE);
    crane_telemetry_event(NULL, 79U, 0.79, &ev, CRANE_CAUSE_NONE);
    pump(lcm);
    assert_int_equal(n_ev, 2);
    assert_int_equal(got_ev.seq, 2);
    assert_int_equal(got_ev.rejected, 1);
    assert_string_equal(got_ev_text, "");
    assert_int_equal(tel.event_seq, 3);
    assert_int_equal(tel.failures, 0U);
    assert_int_equal(craneruntime_event_t_unsubscribe(lcm, sub), 0);
}

static void send_cmd(int8_t kind, double x0, double z0, int32_t end_point)
{
    craneruntime_command_t m;
    m.kind = kind;
    m.x0 = x0;
    m.z0 = z0;
    m.end_point = end_point;
    assert_int_equal(craneruntime_command_t_publish((lcm_t *)tel.lcm, "C_CH", &m), 0);
}

static void test_telemetry_commands(void **state)
{
    (void)state;
    crane_operator_cmd_t c;
    assert_false(crane_telemetry_poll_command(&tel, &c)); /* nothing sent yet */
    send_cmd((int8_t)CRANE_CMD_START, 0.5, -2.0, 1);
    assert_true(crane_telemetry_poll_command(&tel, &c));
    assert_int_equal(c.kind, CRANE_CMD_START);
    assert_true(c.x0 == 0.5);
    assert_true(c.z0 == -2.0);
    assert_int_equal(c.end_point, 1U);
    assert_false(crane_telemetry_poll_command(&tel, &c)); /* taken once */

    /* a negative index becomes one the program rejects, never index 0 */
    send_cmd((int8_t)CRANE_CMD_START, 0.0, 0.0, -1);
    assert_true(crane_telemetry_poll_command(&tel, &c));
    assert_true(c.end_point >= CRANE_END_POINTS);

    /* unknown kinds are dropped */
    send_cmd(0, 0.0, 0.0, 0);
    assert_false(crane_telemetry_poll_command(&tel, &c));
    send_cmd(4, 0.0, 0.0, 0);
    assert_false(crane_telemetry_poll_command(&tel, &c));
    send_cmd((int8_t)CRANE_CMD_STOP, 0.0, 0.0, 0);
    assert_true(crane_telemetry_poll_command(&tel, &c));
    assert_int_equal(c.kind, CRANE_CMD_STOP);
    send_cmd((int8_t)CRANE_CMD_RESET, 0.0, 0.0, 0);
    assert_false(crane_telemetry_poll_command(NULL, &c));
    assert_false(crane_telemetry_poll_command(&tel, NULL));
    assert_true(crane_telemetry_poll_command(&tel, &c));
    assert_int_equal(c.kind, CRANE_CMD_RESET);
}

/* LCM that cannot be opened: control continues, every publish is counted as a failure and the
 * sequence numbers still advance (a gap on the wire, a count in the statistics). */
static void test_telemetry_unavailable(void **state)
{
    (void)state;
    crane_telemetry_t t;
    assert_int_equal(crane_telemetry_open(&t, "nosuchprovider://", "T", "E", "C"), CRANE_RT_E_IO);
    assert_null(t.lcm);
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    crane_program_event_t ev;
    (void)memset(&in, 0, sizeof(in));
    (void)memset(&out, 0, sizeof(out));
    (void)memset(&ev, 0, sizeof(ev));
    crane_telemetry_sample_t s;
    (void)memset(&s, 0, sizeof(s));
    s.inputs = &in;
    s.outputs = &out;
    crane_telemetry_publish(&t, &s);
    crane_telemetry_publish(&t, &s);
    crane_telemetry_event(&t, 1U, 0.01, &ev, CRANE_CAUSE_NONE);
    assert_int_equal(t.seq, 2);
    assert_int_equal(t.event_seq, 1);
    assert_int_equal(t.failures, 3U);
    crane_operator_cmd_t c;
    assert_false(crane_telemetry_poll_command(&t, &c));
    crane_telemetry_close(&t);
    crane_telemetry_close(NULL);

    assert_int_equal(crane_telemetry_open(NULL, "", "T", "E", "C"), CRANE_RT_E_NULL);
    assert_int_equal(crane_telemetry_open(&t, NULL, "T", "E", "C"), CRANE_RT_E_NULL);
    assert_int_equal(crane_telemetry_open(&t, "", NULL, "E", "C"), CRANE_RT_E_NULL);
    assert_int_equal(crane_telemetry_open(&t, "", "T", NULL, "C"), CRANE_RT_E_NULL);
    assert_int_equal(crane_telemetry_open(&t, "", "T", "E", NULL), CRANE_RT_E_NULL);
}

/* An empty URL defers to $LCM_DEFAULT_URL (here memq://, so no network is touched). */
static void test_telemetry_default_url(void **state)
{
    (void)state;
    crane_telemetry_t t;
    assert_int_equal(setenv("LCM_DEFAULT_URL", "memq://", 1), 0);
    assert_int_equal(crane_telemetry_open(&t, "", "T", "E", "C"), CRANE_RT_OK);
    assert_non_null(t.lcm);
    assert_int_equal(craneruntime_command_t_publish((lcm_t *)t.lcm, "C",
                                                    &(craneruntime_command_t){ 3, 0.0, 0.0, 0 }), 0);
    crane_operator_cmd_t c;
    assert_true(crane_telemetry_poll_command(&t, &c));
    assert_int_equal(c.kind, CRANE_CMD_STOP);
    crane_telemetry_close(&t);
    /* a provider that does not exist fails the same way through the variable */
    assert_int_equal(setenv("LCM_DEFAULT_URL", "nosuchprovider://", 1), 0);
    assert_int_equal(crane_telemetry_open(&t, "", "T", "E", "C"), CRANE_RT_E_IO);
    assert_int_equal(unsetenv("LCM_DEFAULT_URL"), 0);
}

int main(void)
{
    /* never let a test fall back to LCM's multicast default */
    (void)unsetenv("LCM_DEFAULT_URL");
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_command_valid),
        cmocka_unit_test(test_parse_command_invalid),
        cmocka_unit_test(test_percentile),
        cmocka_unit_test_setup_teardown(test_telemetry_publish_roundtrip, tel_open, tel_close),
        cmocka_unit_test_setup_teardown(test_telemetry_event_roundtrip, tel_open, tel_close),
        cmocka_unit_test_setup_teardown(test_telemetry_commands, tel_open, tel_close),
        cmocka_unit_test(test_telemetry_unavailable),
        cmocka_unit_test(test_telemetry_default_url),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
