/*
 * cmocka tests of the configuration: the shipped files load; every error names the key, the line
 * and the allowed range; unknown keys, duplicates, units, ranges and cross-field checks.
 */
#define _POSIX_C_SOURCE 200809L /* mkdtemp, rmdir */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <math.h>

#include "craneruntime/config.h"

static crane_runtime_config_t CFG;
static crane_config_errors_t ERR;
static char CRANE[16384];

static void load_crane(void)
{
    FILE *f = fopen(CRANE_SOURCE_DIR "/config/crane.ini", "r");
    size_t n;
    assert_non_null(f);
    n = fread(CRANE, 1U, sizeof(CRANE) - 1U, f);
    CRANE[n] = '\0';
    (void)fclose(f);
}

static const char *BASE = "[machine]\nkind = bridge\ncrane = crane.ini\n";

static crane_rt_status_t load(const char *extra)
{
    static char text[4096];
    (void)snprintf(text, sizeof(text), "%s%s", BASE, extra);
    load_crane();
    return crane_config_load_strings(text, CRANE, &CFG, &ERR);
}

static void expect_error(const char *extra, const char *needle)
{
    uint32_t i;
    bool found = false;
    assert_int_equal(load(extra), CRANE_RT_E_CONFIG);
    for (i = 0U; (i < ERR.count) && (i < CRANE_CFG_ERRORS_MAX); i++) {
        if (strstr(ERR.text[i], needle) != NULL) {
            found = true;
        }
    }
    if (!found) {
        print_error("expected '%s' in: %s\n", needle, ERR.text[0]);
    }
    assert_true(found);
}

static void test_shipped_file(void **state)
{
    (void)state;
    assert_int_equal(crane_config_load(CRANE_SOURCE_DIR "/config/runtime.ini", &CFG, &ERR), CRANE_RT_OK);
    assert_int_equal(CFG.program.kind, CRANE_MACHINE_BRIDGE);
    assert_true(CFG.program.period == 0.010);
    assert_int_equal(CFG.program.dwell_cycles, 300U);
    assert_int_equal(CFG.program.handback_cycles, 50U);
    assert_true(CFG.program.transfer_machine.bridge.zt == 17.0);
    assert_true(CFG.program.return_machine.bridge.m == 5000.0);
    assert_true(CFG.program.limits.max[CRANE_LIMIT_DRIVE_FORCE] == 60000.0);
    assert_string_equal(CFG.can_interface, "vcan0");
    assert_int_equal(CFG.heartbeat_cycles, 10U);
}

static void test_defaults_and_units(void **state)
{
    (void)state;
    assert_int_equal(load("[runtime]\nperiod = 10 ms\n[cycle]\ndwell = 2 s\n"), CRANE_RT_OK);
    assert_true(CFG.program.period == 0.010);
    assert_int_equal(CFG.program.dwell_cycles, 200U);
    assert_true(CFG.program.hopper_x == 9.0); /* crane.ini xk */
    assert_true(CFG.program.transfer_tc == 20.0);
    assert_int_equal(CFG.timebase, CRANE_TIMEBASE_REALTIME);
    assert_int_equal(load("[runtime]\ntimebase = lockstep\n"), CRANE_RT_OK);
    assert_int_equal(CFG.timebase, CRANE_TIMEBASE_LOCKSTEP);
}

static void test_harbour(void **state)
{
    (void)state;
    load_crane();
    assert_int_equal(crane_config_load_strings("[machine]\nkind = harbour\ncrane = c\n", CRANE, &CFG, &ERR),
                     CRANE_RT_OK);
    assert_int_equal(CFG.program.kind, CRANE_MACHINE_HARBOUR);
    /* pivot A = (xk + a, zk + b) of config/crane.ini: the expectation tests/python/config checks too */
    assert_true(CFG.program.transfer_machine.harbour.x_A == 20.0 + 12.0);
    assert_true(CFG.program.transfer_machine.harbour.z_A == 8.0 + 4.0);
    assert_true(CFG.program.hopper_x == 20.0);
}

/* [can] profile = cia402: the torque drives' scales from crane.ini; a drive limit beyond the drive's max
 * torque refused naming both; native leaves them unused (and unchecked). */
static void test_cia402_profile(void **state)
{
    (void)state;
    int16_t pm = 0;
    assert_int_equal(load(""), CRANE_RT_OK);
    assert_false(CFG.cia402);
    assert_int_equal(load("[can]\nprofile = cia402\n"), CRANE_RT_OK);
    assert_true(CFG.cia402);
    assert_true(CFG.cia402_boot_cycles >= 1U);
    assert_true(CFG.cia402_enable_cycles >= 1U);
    /* the configured force limit is a target torque the drive accepts, the inverse gives it back */
    const crane_cia402_scale_t *t = &CFG.cia402_scale[CRANE_AXIS_TROLLEY];
    const double lim = CFG.program.limits.max[CRANE_LIMIT_DRIVE_FORCE];
    assert_int_equal(crane_cia402_per_mille(t, lim, &pm), CRANE_RT_OK);
    assert_true(fabs(crane_cia402_effort(t, pm) - lim) <= 0.5 * crane_cia402_effort(t, 1));
    assert_true(CFG.cia402_scale[CRANE_AXIS_HOIST].ratio == 0.0); /* the hoist: position, no torque scale */
    load_crane();
    assert_int_equal(crane_config_load_strings("[machine]\nkind = harbour\ncrane = c\n[can]\nprofile = cia402\n", CRANE,
                                               &CFG, &ERR), CRANE_RT_OK);
    assert_int_equal(crane_cia402_per_mille(&CFG.cia402_scale[CRANE_AXIS_SLEW],
                                            CFG.program.limits.max[CRANE_LIMIT_JIB_TORQUE], &pm), CRANE_RT_OK);
    assert_int_equal(crane_cia402_per_mille(&CFG.cia402_scale[CRANE_AXIS_LUFF],
                                            CFG.program.limits.max[CRANE_LIMIT_LEVER_TORQUE], &pm), CRANE_RT_OK);
    /* the trolley's max torque below what drive_force needs */
    static char bad[sizeof(CRANE)];
    load_crane();
    const char *key = strstr(CRANE, "\nmax_torque = ");
    assert_non_null(key);
    const size_t at = (size_t)(key - CRANE) + strlen("\nmax_torque = ");
    (void)memcpy(bad, CRANE, at);
    (void)snprintf(&bad[at], sizeof(bad) - at, "10%s", strchr(&CRANE[at], ' '));
    static char rt[256];
    (void)snprintf(rt, sizeof(rt), "%s[can]\nprofile = cia402\n", BASE);
    assert_int_equal(crane_config_load_strings(rt, bad, &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(ERR.text[0], "[bridge.limits] drive_force"));
    assert_non_null(strstr(ERR.text[0], "max_torque = 10 per-mille"));
    (void)snprintf(rt, sizeof(rt), "%s", BASE);
    assert_int_equal(crane_config_load_strings(rt, bad, &CFG, &ERR), CRANE_RT_OK); /* native: not used */
}

static void test_load_cell_keys(void **state)
{
    (void)state;
    /* default: the load cell required, the measured masses, a start waiting 3 s for the estimate */
    assert_int_equal(load(""), CRANE_RT_OK);
    assert_true(CFG.program.load.supervise);
    assert_true(CFG.program.load.measured);
    assert_int_equal(CFG.program.load.wait_cycles, 300U);
    assert_int_equal(load("[cycle]\nmass_source = configured\n[can]\nload_cell = off\n"), CRANE_RT_OK);
    assert_false(CFG.program.load.supervise || CFG.program.load.measured);
    assert_int_equal(load("[cycle]\nmass_source = measured\noverload_factor = 1.2\nload_window_cycles = 80\n"
                          "load_wait = 0.5\n[safety]\nload_stuck_cycles = 200\n[can]\nload_cell = required\n"),
                     CRANE_RT_OK);
    assert_true(CFG.program.load.supervise && CFG.program.load.measured);
    assert_true(CFG.program.load.overload_factor == 1.2);
    assert_true(CFG.program.load.change_tolerance == 0.1);
    assert_int_equal(CFG.program.load.window_cycles, 80U);
    assert_int_equal(CFG.program.load.stuck_cycles, 200U);
    assert_int_equal(CFG.program.load.wait_cycles, 50U);
    expect_error("[cycle]\nload_wait = 31\n", "[cycle] load_wait = 31 outside the allowed range [0, 30] s");
    expect_error("[cycle]\nmass_source = measured\n[can]\nload_cell = off\n",
                 "runtime.ini:5: [cycle] mass_source = measured: needs [can] load_cell = required");
    expect_error("[cycle]\noverload_factor = 3\n", "[cycle] overload_factor = 3 outside the allowed range [1, 2]");
    expect_error("[can]\nload_cell = maybe\n", "allowed required|off");
}

static void test_errors(void **state)
{
    (void)state;
    expect_error("[runtime]\nperiod = 0.03\n", "runtime.ini:5: [runtime] period = 0.03 outside the allowed range [0.001, 0.02] s");
    expect_error("[runtime]\nperiod = 10 kg\n", "runtime.ini:5: [runtime] period = '10 kg': wrong unit; allowed [0.001, 0.02] s");
    expect_error("[runtime]\nperiod = fast\n", "not a finite number");
    expect_error("[runtime]\nperiod = 0.01\nperiod = 0.01\n", "runtime.ini:6: duplicate key [runtime] period (first set on line 5)");
    expect_error("[runtime]\nperoid = 0.01\n", "runtime.ini:5: unknown key peroid in [runtime]");
    expect_error("[bridge]\nzt = 1\n", "unknown section [bridge]");
    expect_error("[runtime]\ntimebase = fast\n", "allowed realtime|lockstep");
    expect_error("[safety]\nramp_cycles = 2.5\n", "not an integer");
    expect_error("[can]\nnode_hoist = 7\n", "runtime.ini:5: [can] node_hoist = 7: the catalogue (can/crane.dbc) fixes it to 5");
    expect_error("[cycle]\nempty_grab_mass = 20000\n", "empty_grab_mass = 20000 kg: allowed [1, 12500] kg");
    expect_error("[safety]\nramp_cycles = 2\n", "safety.ramp_cycles = 2 inconsistent; allowed [3, 10000]");
    expect_error("[runtime]\nlockstep_timeout = 0.01\nperiod = 0.02\n", "lockstep_timeout = 0.01 s: allowed [0.02, 60] s");
    load_crane();
    assert_int_equal(crane_config_load_strings("[machine]\ncrane = c\n", CRANE, &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(ERR.text[0], "missing key [machine] kind"));
    assert_int_equal(crane_config_load_strings(BASE, "[bridge]\nzt = 17\n", &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(ERR.text[0], "missing key [bridge] m1"));
    assert_int_equal(crane_config_load("/nonexistent/runtime.ini", &CFG, &ERR), CRANE_RT_E_CONFIG);
}

/* Issue 17: a file that cannot be read is one error naming it and what to do, not a cascade of
 * "missing key" lines for every key it would have held. */
static void test_missing_file_one_error(void **state)
{
    static char dir[] = "/tmp/crane-cfg-test-XXXXXX";
    char rt[128];
    FILE *f;
    (void)state;
    assert_int_equal(crane_config_load("/nonexistent/runtime.ini", &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_int_equal(ERR.count, 1U);
    assert_non_null(strstr(ERR.text[0], "/nonexistent/runtime.ini: cannot open ("));
    assert_non_null(strstr(ERR.text[0], "--config FILE"));
    assert_null(strchr(ERR.text[0], '\n'));

    /* the crane file named by a readable runtime file: one error naming it and the key to fix */
    assert_non_null(mkdtemp(dir));
    (void)snprintf(rt, sizeof(rt), "%s/runtime.ini", dir);
    f = fopen(rt, "w");
    assert_non_null(f);
    (void)fputs("[machine]\nkind = harbour\ncrane = no-such-crane.ini\n", f);
    (void)fclose(f);
    assert_int_equal(crane_config_load(rt, &CFG, &ERR), CRANE_RT_E_CONFIG);
    assert_int_equal(ERR.count, 1U);
    assert_non_null(strstr(ERR.text[0], "/no-such-crane.ini: cannot open ("));
    assert_non_null(strstr(ERR.text[0], "[machine] crane"));
    (void)remove(rt);
    (void)rmdir(dir);
}

static void test_range_lookup(void **state)
{
    double lo = 0.0;
    double hi = 0.0;
    (void)state;
    /* the documented scan period range (docs/CONFIG.md) */
    assert_int_equal(crane_config_range("runtime", "period", &lo, &hi), CRANE_RT_OK);
    assert_true((lo == 0.001) && (hi == 0.020));
    assert_int_equal(crane_config_range("runtime", "timebase", &lo, &hi), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_config_range("runtime", "nope", &lo, &hi), CRANE_RT_E_CONFIG);
    assert_int_equal(crane_config_range("bridge", "zt", &lo, &hi), CRANE_RT_E_CONFIG); /* crane.ini's */
    assert_int_equal(crane_config_range(NULL, "period", &lo, &hi), CRANE_RT_E_NULL);
}

static void test_control(void **state)
{
    (void)state;
    /* defaults: feedback off, the documented weights */
    assert_int_equal(load(""), CRANE_RT_OK);
    assert_false(CFG.program.feedback.enabled);
    assert_true(CFG.program.feedback.q_position == 3.0e4);
    assert_true(CFG.program.feedback.r_force == 1.0e-5);
    assert_int_equal(CFG.program.feedback.hold_cycles, 800U);
    assert_int_equal(load("[control]\nfeedback = on\nq_angle = 2e5\nhold_time = 1500 ms\nangle_noise = 0.001 rad\n"),
                     CRANE_RT_OK);
    assert_true(CFG.program.feedback.enabled);
    assert_true(CFG.program.feedback.q_angle == 2.0e5);
    assert_true(CFG.program.feedback.angle_noise == 0.001);
    assert_true(CFG.program.feedback.force_noise == 5000.0);
    assert_int_equal(CFG.program.feedback.hold_cycles, 150U);
    /* the shipped file: the [control] section is present and valid */
    assert_int_equal(crane_config_load(CRANE_SOURCE_DIR "/config/runtime.ini", &CFG, &ERR), CRANE_RT_OK);
    assert_true(CFG.program.feedback.q_rate == 3.0e5);
    /* invalid values: key, line and range */
    expect_error("[control]\nfeedback = yes\n", "runtime.ini:5: [control] feedback = 'yes': allowed on|off");
    expect_error("[control]\nq_position = 0\n",
                 "runtime.ini:5: [control] q_position = 0 outside the allowed range [1e-06, 1e+09]");
    expect_error("[control]\nq_velocity = -1\n",
                 "runtime.ini:5: [control] q_velocity = -1 outside the allowed range [0, 1e+09]");
    expect_error("[control]\nq_angle = 1e13\n",
                 "runtime.ini:5: [control] q_angle = 1e+13 outside the allowed range [0, 1e+12]");
    expect_error("[control]\nq_rate = lots\n", "runtime.ini:5: [control] q_rate = 'lots': not a finite number");
    expect_error("[control]\nr_force = 0\n",
                 "runtime.ini:5: [control] r_force = 0 outside the allowed range [1e-15, 1]");
    expect_error("[control]\nangle_noise = 0.2 rad\n",
                 "runtime.ini:5: [control] angle_noise = 0.2 outside the allowed range [1e-06, 0.1] rad");
    expect_error("[control]\nforce_noise = 0.5 N\n",
                 "runtime.ini:5: [control] force_noise = 0.5 outside the allowed range [1, 1e+07] N");
    expect_error("[control]\nhold_time = 61\n",
                 "runtime.ini:5: [control] hold_time = 61 outside the allowed range [0, 60] s");
    expect_error("[control]\nhold_time = 5 kg\n", "runtime.ini:5: [control] hold_time = '5 kg': wrong unit");
    expect_error("[control]\nfeedback = on\nfeedback = off\n",
                 "runtime.ini:6: duplicate key [control] feedback (first set on line 5)");
    expect_error("[control]\nq_pos = 1\n", "runtime.ini:5: unknown key q_pos in [control]");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_shipped_file),
        cmocka_unit_test(test_defaults_and_units),
        cmocka_unit_test(test_harbour),
        cmocka_unit_test(test_cia402_profile),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_load_cell_keys),
        cmocka_unit_test(test_missing_file_one_error),
        cmocka_unit_test(test_range_lookup),
        cmocka_unit_test(test_control),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
