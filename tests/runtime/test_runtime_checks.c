/*
 * cmocka tests of the runtime's checks through its public headers: the program's configuration
 * check (each field, and the cross-field ramp checks whose reported minimum must be exactly
 * sufficient), the names, the CAN mapping's argument checks and lock-step completion for both
 * machines, and the configuration loader's file-level errors.
 */
#include <fcntl.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "cranecan/can_port_mem.h"
#include "craneruntime/canmap.h"
#include "craneruntime/config.h"
#include "craneruntime/program.h"

static crane_runtime_config_t CFG;
static crane_config_errors_t ERR;

static void load_shipped(crane_machine_kind_t kind)
{
    assert_int_equal(crane_config_load(CRANE_SOURCE_DIR "/config/runtime.ini", &CFG, &ERR), CRANE_RT_OK);
    if (kind == CRANE_MACHINE_HARBOUR) {
        static char text[4096];
        static char crane[16384];
        FILE *f = fopen(CRANE_SOURCE_DIR "/config/crane.ini", "r");
        assert_non_null(f);
        const size_t n = fread(crane, 1U, sizeof(crane) - 1U, f);
        crane[n] = '\0';
        (void)fclose(f);
        (void)snprintf(text, sizeof(text), "[machine]\nkind = harbour\ncrane = crane.ini\n");
        assert_int_equal(crane_config_load_strings(text, crane, &CFG, &ERR), CRANE_RT_OK);
    }
    assert_int_equal(CFG.program.kind, kind);
}

/* ---- crane_program_config_check ---------------------------------------------------------- */

static void expect_field(const crane_program_config_t *c, const char *field, double lo, double hi)
{
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_program_config_check(c, &d), CRANE_RT_E_CONFIG);
    assert_non_null(d.field);
    assert_string_equal(d.field, field);
    assert_true(d.min == lo);
    assert_true(d.max == hi);
}

static void test_config_check_fields(void **state)
{
    (void)state;
    load_shipped(CRANE_MACHINE_BRIDGE);
    const crane_program_config_t base = CFG.program;
    crane_program_config_t c;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_program_config_check(&base, &d), CRANE_RT_OK);
    assert_int_equal(crane_program_config_check(NULL, &d), CRANE_RT_E_NULL);

    c = base; c.kind = (crane_machine_kind_t)7;
    expect_field(&c, "machine.kind", 0.0, 1.0);
    c = base; c.return_machine.kind = CRANE_MACHINE_HARBOUR;
    expect_field(&c, "machine.kind", (double)CRANE_MACHINE_BRIDGE, (double)CRANE_MACHINE_BRIDGE);
    c = base; c.period = 0.5;
    expect_field(&c, "runtime.period", 0.001, 0.020);
    c = base; c.period = NAN;
    expect_field(&c, "runtime.period", 0.001, 0.020);
    c = base; c.transfer_tc = 0.5;
    expect_field(&c, "cycle.transfer_tc", CRANE_TC_MIN, CRANE_TC_MAX);
    c = base; c.return_tc = INFINITY;
    expect_field(&c, "cycle.return_tc", CRANE_TC_MIN, CRANE_TC_MAX);
    c = base; c.feedback_timeout_cycles = 0U;
    expect_field(&c, "safety.feedback_timeout_cycles", 1.0, 100.0);
    c = base; c.feedback_timeout_cycles = 101U;
    expect_field(&c, "safety.feedback_timeout_cycles", 1.0, 100.0);
    c = base; c.ramp_cycles = 0U;
    expect_field(&c, "safety.ramp_cycles", 1.0, 10000.0);
    c = base; c.ramp_cycles = 10001U;
    expect_field(&c, "safety.ramp_cycles", 1.0, 10000.0);
    /* the return trip runs the same bridge: another trolley height is an error */
    c = base; c.return_machine.bridge.zt = base.transfer_machine.bridge.zt + 1.0;
    expect_field(&c, "bridge.zt", base.transfer_machine.bridge.zt, base.transfer_machine.bridge.zt);
    /* the library's own validation of the machines and limits */
    c = base; c.limits.max[CRANE_LIMIT_HOIST_SPEED] = -1.0;
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_E_CONFIG);
    c = base; c.return_machine.bridge.m = -1.0;
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_E_CONFIG);
    /* a feedback configuration is checked only when the feedback is on */
    c = base; c.feedback.enabled = false; c.feedback.q_position = -1.0;
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_OK);
    c.feedback.enabled = true;
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_E_CONFIG);
}

/* A rate limit too slow for the safe-stop ramp: the check names ramp_cycles, and the minimum it
 * reports is exactly the smallest ramp that passes. */
static void expect_ramp_minimum(crane_program_config_t c)
{
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_E_CONFIG);
    assert_string_equal(d.field, "safety.ramp_cycles");
    assert_true(d.value == (double)c.ramp_cycles);
    assert_true(d.min > (double)c.ramp_cycles);
    assert_true(d.min <= 10000.0);
    c.ramp_cycles = (uint32_t)d.min;
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_OK);
    c.ramp_cycles--;
    assert_int_equal(crane_program_config_check(&c, &d), CRANE_RT_E_CONFIG);
}

static void test_config_check_ramp(void **state)
{
    (void)state;
    load_shipped(CRANE_MACHINE_BRIDGE);
    crane_program_config_t c = CFG.program;
    c.force_rate /= 100.0;
    expect_ramp_minimum(c);
    c = CFG.program;
    c.hoist_accel /= 100.0;
    expect_ramp_minimum(c);
    load_shipped(CRANE_MACHINE_HARBOUR);
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    assert_int_equal(crane_program_config_check(&CFG.program, &d), CRANE_RT_OK);
    c = CFG.program;
    c.torque_rate /= 100.0;
    expect_ramp_minimum(c);
    c = CFG.program;
    c.transfer_machine.kind = CRANE_MACHINE_BRIDGE;
    expect_field(&c, "machine.kind", (double)CRANE_MACHINE_HARBOUR, (double)CRANE_MACHINE_HARBOUR);
}

static void test_names(void **state)
{
    (void)state;
    for (int32_t p = 0; p < (int32_t)CRANE_PHASE_COUNT; p++) {
        const char *n = crane_phase_name((crane_phase_t)p);
        assert_string_not_equal(n, "INVALID");
        for (int32_t q = 0; q < p; q++) {
            assert_string_not_equal(n, crane_phase_name((crane_phase_t)q));
        }
    }
    assert_string_equal(crane_phase_name(CRANE_PHASE_COUNT), "INVALID");
    assert_string_equal(crane_phase_name((crane_phase_t)-1), "INVALID");
    for (int32_t k = 0; k < (int32_t)CRANE_CAUSE_COUNT; k++) {
        const char *n = crane_cause_name((crane_cause_t)k);
        assert_non_null(n);
        for (int32_t q = 0; q < k; q++) {
            assert_string_not_equal(n, crane_cause_name((crane_cause_t)q));
        }
    }
    assert_string_equal(crane_cause_name(CRANE_CAUSE_NONE), "none");
    assert_string_equal(crane_cause_name(CRANE_CAUSE_OPERATOR_STOP), "operator_stop");
    assert_string_not_equal(crane_cause_name(CRANE_CAUSE_COUNT), crane_cause_name(CRANE_CAUSE_NONE));
}

/* ---- the CAN mapping ------------------------------------------------------------------------ */

static crane_can_port_t port;
static crane_canmap_t map;
static crane_tx_t peer;

static void test_canmap_arguments(void **state)
{
    (void)state;
    crane_can_filter_t f[8];
    uint32_t n = 0U;
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    (void)memset(&out, 0, sizeof(out));
    assert_int_equal(crane_canmap_filters(&crane_rt_machine_bridge, NULL, 8U, &n), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_filters(&crane_rt_machine_bridge, f, 8U, NULL), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_filters(&crane_rt_machine_bridge, f, 3U, &n), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_canmap_filters(&crane_rt_machine_harbour, f, 8U, &n), CRANE_RT_OK);
    assert_int_equal(n, 4U);
    assert_int_equal(crane_can_port_open_memory(&port, f, n), CRANE_CAN_OK);
    assert_int_equal(crane_canmap_init(NULL, &port, &crane_rt_machine_bridge, 10U), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_init(&map, NULL, &crane_rt_machine_bridge, 10U), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_init(&map, &port, &crane_rt_machine_bridge, 0U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_canmap_init(&map, &port, crane_rt_machine_of((crane_machine_kind_t)5), 10U), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_canmap_drain(NULL), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_take_inputs(NULL, &in), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_take_inputs(&map, NULL), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_write(NULL, &out), CRANE_RT_E_NULL);
    assert_int_equal(crane_canmap_write(&map, NULL), CRANE_RT_E_NULL);
    assert_false(crane_canmap_feedback_complete(NULL));
    /* a closed port: draining reports the I/O error */
    assert_int_equal(crane_canmap_init(&map, &port, &crane_rt_machine_bridge, 10U), CRANE_RT_OK);
    assert_int_equal(crane_can_port_close(&port), CRANE_CAN_OK);
    assert_int_equal(crane_canmap_drain(&map), CRANE_RT_E_IO);
}

static void inject_feedback(crane_axis_t a)
{
    crane_can_frame_t f;
    if (a == CRANE_AXIS_ROPESENS) {
        const crane_rope_angle_t r = {true, 0.01, 0.0};
        assert_int_equal(crane_encode_rope_angle(&peer, &r, &f), CRANE_CAN_OK);
    } else {
        static const crane_msg_t MSG[4] = {CRANE_MSG_TROLLEY_FEEDBACK, CRANE_MSG_SLEW_FEEDBACK,
                                           CRANE_MSG_LUFF_FEEDBACK, CRANE_MSG_HOIST_FEEDBACK};
        static const double POS[4] = {0.5, 1.5, 1.25, 17.0}; /* inside each signal's DBC range */
        const crane_axis_feedback_t v = {POS[a], 0.0};
        assert_int_equal(crane_encode_axis_feedback(&peer, MSG[a], &v, &f), CRANE_CAN_OK);
    }
    assert_int_equal(crane_can_port_mem_inject(&port, &f, 0U), CRANE_CAN_OK);
}

/* Lock-step: a cycle is complete exactly when every feedback frame the machine requires has
 * arrived; frames of axes the machine does not have neither complete it nor count as inputs. */
static void lockstep_completion(crane_machine_kind_t kind)
{
    crane_can_filter_t f[8];
    uint32_t n = 0U;
    crane_program_inputs_t in;
    assert_int_equal(crane_canmap_filters(crane_rt_machine_of(kind), f, 8U, &n), CRANE_RT_OK);
    assert_int_equal(crane_can_port_open_memory(&port, f, n), CRANE_CAN_OK);
    assert_int_equal(crane_canmap_init(&map, &port, crane_rt_machine_of(kind), 10U), CRANE_RT_OK);
    assert_int_equal(crane_tx_init(&peer), CRANE_CAN_OK);
    uint32_t required = 0U;
    for (int32_t a = 0; a < (int32_t)CRANE_AXIS_COUNT; a++) {
        if (crane_program_axis_required(kind, (crane_axis_t)a)) {
            required++;
        }
    }
    assert_true(required >= 3U);
    for (int cycle = 0; cycle < 2; cycle++) {
        uint32_t sent = 0U;
        assert_false(crane_canmap_feedback_complete(&map));
        for (int32_t a = 0; a < (int32_t)CRANE_AXIS_COUNT; a++) {
            if (!crane_program_axis_required(kind, (crane_axis_t)a)) {
                inject_feedback((crane_axis_t)a); /* another machine's axis */
                assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
                assert_false(crane_canmap_feedback_complete(&map));
                continue;
            }
            assert_false(crane_canmap_feedback_complete(&map));
            inject_feedback((crane_axis_t)a);
            sent++;
            assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
        }
        assert_int_equal(sent, required);
        assert_true(crane_canmap_feedback_complete(&map));
        assert_int_equal(crane_canmap_take_inputs(&map, &in), CRANE_RT_OK);
        for (int32_t a = 0; a < (int32_t)CRANE_AXIS_COUNT; a++) {
            assert_int_equal(in.axis[a].valid, crane_program_axis_required(kind, (crane_axis_t)a));
        }
        if (kind == CRANE_MACHINE_HARBOUR) {
            assert_true(fabs(in.axis[CRANE_AXIS_SLEW].position - 1.5) < 1e-6);
            assert_true(fabs(in.axis[CRANE_AXIS_LUFF].position - 1.25) < 1e-6);
        } else {
            assert_true(fabs(in.axis[CRANE_AXIS_TROLLEY].position - 0.5) < 1e-6);
        }
        assert_true(in.rope_angle_valid);
        assert_int_equal(map.counters.missing, 0U);
        assert_int_equal(map.counters.rx_rejected, 0U);
    }
    assert_int_equal(map.counters.rx_ignored, 2U * ((uint32_t)CRANE_AXIS_COUNT - required));
    /* a corrupted frame has arrived (the cycle is complete, no point waiting) but is no input */
    for (int32_t a = 0; a < (int32_t)CRANE_AXIS_COUNT; a++) {
        if (crane_program_axis_required(kind, (crane_axis_t)a)) {
            inject_feedback((crane_axis_t)a);
        }
    }
    crane_can_frame_t bad;
    const crane_axis_feedback_t v = {1.0, 0.0};
    assert_int_equal(crane_encode_axis_feedback(&peer, CRANE_MSG_HOIST_FEEDBACK, &v, &bad), CRANE_CAN_OK);
    bad.data[5] ^= 0x40U;
    assert_int_equal(crane_can_port_mem_inject(&port, &bad, 0U), CRANE_CAN_OK);
    assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
    assert_int_equal(map.counters.e2e_errors, 1U);
    assert_true(crane_canmap_feedback_complete(&map));
    assert_int_equal(crane_canmap_take_inputs(&map, &in), CRANE_RT_OK);
    assert_true(in.axis[CRANE_AXIS_HOIST].valid); /* the good hoist frame of this cycle */
    /* next cycle: only the corrupted hoist frame: complete, but hoist missing */
    assert_int_equal(crane_encode_axis_feedback(&peer, CRANE_MSG_HOIST_FEEDBACK, &v, &bad), CRANE_CAN_OK);
    bad.data[5] ^= 0x40U;
    for (int32_t a = 0; a < (int32_t)CRANE_AXIS_COUNT; a++) {
        if (crane_program_axis_required(kind, (crane_axis_t)a) && (a != (int32_t)CRANE_AXIS_HOIST)) {
            inject_feedback((crane_axis_t)a);
        }
    }
    assert_int_equal(crane_can_port_mem_inject(&port, &bad, 0U), CRANE_CAN_OK);
    assert_int_equal(crane_canmap_drain(&map), CRANE_RT_OK);
    assert_true(crane_canmap_feedback_complete(&map));
    assert_int_equal(crane_canmap_take_inputs(&map, &in), CRANE_RT_OK);
    assert_false(in.axis[CRANE_AXIS_HOIST].valid);
    assert_int_equal(map.counters.missing, 1U);
    (void)crane_can_port_close(&port);
}

static void test_canmap_lockstep_bridge(void **state)
{
    (void)state;
    lockstep_completion(CRANE_MACHINE_BRIDGE);
}

static void test_canmap_lockstep_harbour(void **state)
{
    (void)state;
    lockstep_completion(CRANE_MACHINE_HARBOUR);
}

/* ---- the configuration loader's file-level errors ------------------------------------------ */

static bool has_error(const char *needle)
{
    for (uint32_t i = 0U; (i < ERR.count) && (i < CRANE_CFG_ERRORS_MAX); i++) {
        if (strstr(ERR.text[i], needle) != NULL) {
            return true;
        }
    }
    print_error("expected '%s' in: %s\n", needle, (ERR.count > 0U) ? ERR.text[0] : "(no error)");
    return false;
}

static char tmp_path[64];

static void write_tmp(const char *text, size_t len)
{
    (void)snprintf(tmp_path, sizeof(tmp_path), "/tmp/crane-cfg-XXXXXX");
    const int fd = mkstemp(tmp_path);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, text, len), (ssize_t)len);
    assert_int_equal(close(fd), 0);
}

static void test_config_files(void **state)
{
    (void)state;
    assert_int_equal(crane_config_load(NULL, &CFG, &ERR), CRANE_RT_E_NULL);
    assert_int_equal(crane_config_load("x", NULL, &ERR), CRANE_RT_E_NULL);
    assert_int_equal(crane_config_load("x", &CFG, NULL), CRANE_RT_E_NULL);
    assert_int_equal(crane_config_load_strings(NULL, "", &CFG, &ERR), CRANE_RT_E_NULL);
    assert_int_equal(crane_config_load_strings("", NULL, &CFG, &ERR), CRANE_RT_E_NULL);
    assert_int_equal(crane_config_load_strings("", "", NULL, &ERR), CRANE_RT_E_NULL);
    assert_int_equal(crane_config_load_strings("", "", &CFG, NULL), CRANE_RT_E_NULL);

    /* only regular files: a device or a directory named by mistake is refused, not read */
    assert_int_equal(crane_config_load("/dev/null", &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_true(has_error("/dev/null: not a regular file"));
    assert_int_equal(crane_config_load(CRANE_SOURCE_DIR "/config", &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_true(has_error("config: not a regular file"));

    /* a NUL byte would hide the rest of the file from the parser */
    static const char nul[] = "[machine]\nkind = bridge\0\ncrane = crane.ini\n";
    write_tmp(nul, sizeof(nul) - 1U);
    assert_int_equal(crane_config_load(tmp_path, &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_true(has_error(":2: NUL byte in the file"));
    (void)unlink(tmp_path);

    /* larger than 64 KiB */
    static char big[70000];
    (void)memset(big, ';', sizeof(big));
    for (size_t i = 79U; i < sizeof(big); i += 80U) {
        big[i] = '\n';
    }
    write_tmp(big, sizeof(big));
    assert_int_equal(crane_config_load(tmp_path, &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_true(has_error("larger than 65536 bytes"));
    (void)unlink(tmp_path);

    /* a crane file relative to a runtime file given without a directory: the working directory */
    char cwd[512];
    assert_non_null(getcwd(cwd, sizeof(cwd)));
    assert_int_equal(chdir(CRANE_SOURCE_DIR "/config"), 0);
    const crane_rt_status_t st = crane_config_load("runtime.ini", &CFG, &ERR);
    assert_int_equal(chdir(cwd), 0);
    assert_int_equal(st, CRANE_RT_OK);
    assert_int_equal(CFG.program.kind, CRANE_MACHINE_BRIDGE);
}

static void test_config_values(void **state)
{
    (void)state;
    static char crane[16384];
    static char text[4096];
    FILE *f = fopen(CRANE_SOURCE_DIR "/config/crane.ini", "r");
    assert_non_null(f);
    const size_t n = fread(crane, 1U, sizeof(crane) - 1U, f);
    crane[n] = '\0';
    (void)fclose(f);
    const char *base = "[machine]\nkind = bridge\ncrane = c\n";

    (void)snprintf(text, sizeof(text), "%s[runtime]\nperiod = 1e999\n", base);
    assert_int_equal(crane_config_load_strings(text, crane, &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_true(has_error("[runtime] period = '1e999': not a finite number"));

    /* the interface name must fit IFNAMSIZ */
    (void)snprintf(text, sizeof(text), "%s[can]\ninterface = abcdefghijklmnop\n", base);
    assert_int_equal(crane_config_load_strings(text, crane, &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_true(has_error("[can] interface: longer than 15 characters"));

    /* a line inih cannot hold is reported, not silently cut */
    char longline[1200];
    (void)memset(longline, ' ', sizeof(longline) - 1U);
    longline[0] = ';';
    longline[sizeof(longline) - 1U] = '\0';
    (void)snprintf(text, sizeof(text), "%s%s\n", base, longline);
    assert_int_equal(crane_config_load_strings(text, crane, &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_true(has_error("runtime.ini:4: line longer than"));

    (void)snprintf(text, sizeof(text), "%s[runtime\n", base);
    assert_int_equal(crane_config_load_strings(text, crane, &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_true(has_error("INI syntax error"));

    /* the harbour jib's angle range must not be empty */
    char *phi = strstr(crane, "\nphi_min = ");
    assert_non_null(phi);
    static char crane2[16384];
    (void)snprintf(crane2, sizeof(crane2), "%.*s\nphi_min = 1.4835298642 ;%s", (int)(phi - crane), crane,
                   &phi[strlen("\nphi_min = ")]);
    (void)snprintf(text, sizeof(text), "[machine]\nkind = harbour\ncrane = c\n");
    assert_int_equal(crane_config_load_strings(text, crane, &CFG, &ERR), CRANE_RT_OK);
    assert_int_equal(crane_config_load_strings(text, crane2, &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_true(has_error("[harbour] phi_min = 1.48353 rad: allowed below phi_max = 1.48353 rad"));

    /* a heartbeat faster than the scan cycle is sent every cycle, not never */
    (void)snprintf(text, sizeof(text), "%s[can]\nheartbeat_period = 0.002\n", base);
    assert_int_equal(crane_config_load_strings(text, crane, &CFG, &ERR), CRANE_RT_OK);
    assert_int_equal(CFG.heartbeat_cycles, 1U);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_config_check_fields),
        cmocka_unit_test(test_config_check_ramp),
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_canmap_arguments),
        cmocka_unit_test(test_canmap_lockstep_bridge),
        cmocka_unit_test(test_canmap_lockstep_harbour),
        cmocka_unit_test(test_config_files),
        cmocka_unit_test(test_config_values),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
