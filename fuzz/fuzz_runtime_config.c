/*
 * libFuzzer target: the runtime's configuration loader and its strict validation, through the
 * entry point `crane-runtime --check-config` uses (crane_config_load on a file that names its crane
 * file), and through crane_config_load_strings (the unit tests' entry) as a differential check.
 *
 * Input: runtime.ini text, a NUL byte, crane.ini text (no NUL: the crane file is empty). Both are
 * written to a private temporary directory; the runtime text names its crane file itself, so a
 * seed has "crane = crane.ini".
 *
 * Properties (each violation aborts, so libFuzzer reports it as a crash):
 *   P1 never crash, never hang, no sanitizer report (ASan + UBSan);
 *   P2 the result is CRANE_RT_OK or CRANE_RT_E_CONFIG;
 *   P3 a rejection has at least one error, every stored message is one non-empty line that names
 *      where: "FILE:LINE:" with 1 <= LINE <= the file's line count, a missing key "[section] key",
 *      "FILE: cannot open (REASON): WHAT TO DO" (or not a regular file, too large, unreadable), or a
 *      cross-field "configuration: KEY = ... allowed [..]" with a key; a runtime file that cannot be
 *      read is the one error (no "missing key" lines after it);
 *   P4 an acceptance has no errors, every numeric field finite and within the range
 *      docs/CONFIG.md documents for it, every string terminated, the node IDs the DBC's, and the
 *      program accepts the configuration (crane_program_config_check);
 *   P5 (differential) when the runtime text names "crane.ini" and has no NUL in the crane text, the
 *      string loader decides the same and, on acceptance, yields the same configuration.
 */
#define _POSIX_C_SOURCE 200809L
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cranecan/catalogue.h"
#include "craneruntime/config.h"

int LLVMFuzzerInitialize(int *argc, char ***argv);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Open findings (docs/RELIABILITY.md, "Findings") whose property is relaxed while they are open, so
 * that the bounded run keeps finding new defects: CRANE_FUZZ_KNOWN="RT-1,..." (run_fuzz_all.sh
 * passes fuzz/known_findings). */
static int g_known_rt1; /* RT-1: lines longer than inih's buffer are split and counted twice */

static char g_dir[256];
static char g_rt_path[300];
static char g_crane_path[300];
static crane_runtime_config_t g_cfg;
static crane_runtime_config_t g_cfg2;
static crane_config_errors_t g_err;
static crane_config_errors_t g_err2;
static char *g_rt_text;
static char *g_crane_text;

static void cleanup(void)
{
    (void)unlink(g_rt_path);
    (void)unlink(g_crane_path);
    (void)rmdir(g_dir);
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    const char *tmp = getenv("TMPDIR");
    (void)snprintf(g_dir, sizeof g_dir, "%s/crane-fuzz-config-XXXXXX", (tmp != NULL) ? tmp : "/tmp");
    if (mkdtemp(g_dir) == NULL) {
        perror("mkdtemp");
        abort();
    }
    (void)snprintf(g_rt_path, sizeof g_rt_path, "%s/runtime.ini", g_dir);
    (void)snprintf(g_crane_path, sizeof g_crane_path, "%s/crane.ini", g_dir);
    (void)atexit(cleanup);
    const char *known = getenv("CRANE_FUZZ_KNOWN");
    g_known_rt1 = (known != NULL) && (strstr(known, "RT-1") != NULL);
    return 0;
}

#include "fuzz_check.h"

static void write_file(const char *path, const uint8_t *p, size_t n)
{
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL, "cannot write %s", path);
    CHECK(fwrite(p, 1, n, f) == n, "short write %s", path);
    CHECK(fclose(f) == 0, "close %s", path);
}

#define INIH_LINE_CHARS 198U /* inih 55: INI_MAX_LINE 200, fgets keeps 199 bytes including '\n' */

/* Lines as a reader counts them: '\n'-terminated lines plus an unterminated tail. With RT-1 open,
 * a file with a line longer than inih's buffer has no upper bound (returns LONG_MAX). */
static long count_lines(const uint8_t *p, size_t n)
{
    long lines = 0;
    size_t len = 0;
    int too_long = 0;
    for (size_t i = 0; i < n; i++) {
        if (p[i] == '\n') {
            lines++;
            len = 0;
        } else {
            len++;
            too_long |= (len > INIH_LINE_CHARS);
        }
    }
    if ((n > 0U) && (p[n - 1U] != '\n')) {
        lines++;
    }
    return (too_long && g_known_rt1) ? LONG_MAX : lines;
}

static int in_range(double x, double lo, double hi)
{
    return isfinite(x) && (x >= lo) && (x <= hi);
}

static int terminated(const char *s, size_t cap)
{
    return memchr(s, '\0', cap) != NULL;
}

/* The file-level rejections: they name the file (the [machine] crane value), no line or key. */
static int file_problem(const char *rest)
{
    return (strncmp(rest, " cannot open (", 14) == 0) || (strcmp(rest, " not a regular file") == 0) ||
           (strcmp(rest, " read error") == 0) || (strncmp(rest, " larger than ", 13) == 0);
}

/* P3 for one message. rt_lines/crane_lines: line counts of the two files. */
static void check_message(const char *msg, const char *rt_name, long rt_lines, const char *crane_name,
                          long crane_lines)
{
    const size_t len = strnlen(msg, CRANE_CFG_ERROR_LEN);
    CHECK(len > 0U, "empty error message");
    CHECK(len < CRANE_CFG_ERROR_LEN, "unterminated error message");
    CHECK(strchr(msg, '\n') == NULL, "multi-line error message: %s", msg);
    const size_t rl = strlen(rt_name);
    const size_t cl = strlen(crane_name);
    const char *rest = NULL;
    long lines = 0;
    if ((strncmp(msg, rt_name, rl) == 0) && (msg[rl] == ':')) {
        rest = &msg[rl + 1U];
        lines = rt_lines;
    } else if ((strncmp(msg, crane_name, cl) == 0) && (msg[cl] == ':')) {
        rest = &msg[cl + 1U];
        lines = crane_lines;
    }
    if (rest != NULL) {
        if (file_problem(rest)) {
            return; /* names the file, which is the [machine] crane value */
        }
        char *end = NULL;
        const long line = strtol(rest, &end, 10);
        if ((end != rest) && (*end == ':') && (rest[0] >= '0') && (rest[0] <= '9')) {
            CHECK((line >= 1) && (line <= lines), "line %ld outside the file's 1..%ld: %s", line, lines, msg);
            CHECK(strlen(end) > 2U, "message names nothing after the line: %s", msg);
            return;
        }
        /* else a crane file whose name merely starts like ours ("crane.ini:x"): below */
    }
    /* a crane file named otherwise ("crane = other.ini"): "PATH: cannot open" or "PATH:LINE: ..." */
    const char *colon = strrchr(msg, ':');
    if (((colon != NULL) && file_problem(&colon[1])) || (strstr(msg, ": cannot open (") != NULL)) {
        return;
    }
    for (const char *q = strchr(msg, ':'); q != NULL; q = strchr(&q[1], ':')) {
        size_t d = 1U;
        while ((q[d] >= '0') && (q[d] <= '9')) {
            d++;
        }
        if ((d > 1U) && (q[d] == ':') && (q[d + 1U] == ' ') && (q[d + 2U] != '\0')) {
            CHECK(strtol(&q[1], NULL, 10) >= 1, "line < 1: %s", msg);
            return;
        }
    }
    if ((strncmp(msg, "runtime file: missing key [", 27) == 0) || (strncmp(msg, "crane file: missing key [", 25) == 0)) {
        return;
    }
    if (strncmp(msg, "configuration: ", 15) == 0) {
        CHECK(strncmp(msg, "configuration: ? ", 17) != 0, "cross-field error without a key: %s", msg);
        CHECK(strstr(msg, "allowed [") != NULL, "cross-field error without a range: %s", msg);
        return;
    }
    CHECK(0, "message names no file/line/key: %s", msg);
}

/* P4: the documented ranges (docs/CONFIG.md), written independently of config.c. */
static void check_accepted(const crane_runtime_config_t *c)
{
    const crane_program_config_t *p = &c->program;
    const double per = p->period;
    CHECK(in_range(per, 0.001, 0.020), "period %g", per);
    CHECK((p->kind == CRANE_MACHINE_BRIDGE) || (p->kind == CRANE_MACHINE_HARBOUR), "kind %d", (int)p->kind);
    CHECK(p->transfer_machine.kind == p->kind, "transfer machine kind");
    CHECK(p->return_machine.kind == p->kind, "return machine kind");
    CHECK(in_range(p->g, 9.7, 10.0), "g %g", p->g);
    CHECK(in_range(c->lockstep_timeout, per, 60.0), "lockstep_timeout %g", c->lockstep_timeout);
    CHECK((c->rt_priority >= 0) && (c->rt_priority <= 99), "rt_priority %d", (int)c->rt_priority);
    CHECK((c->overrun_fault_cycles >= 1U) && (c->overrun_fault_cycles <= 1000U), "overrun %u",
          (unsigned)c->overrun_fault_cycles);
    CHECK((c->timebase == CRANE_TIMEBASE_REALTIME) || (c->timebase == CRANE_TIMEBASE_LOCKSTEP), "timebase");
    CHECK(in_range(p->hopper_x, -1000.0, 1000.0) && in_range(p->hopper_z, -200.0, 200.0), "hopper");
    for (uint32_t i = 0U; i < CRANE_END_POINTS; i++) {
        CHECK(in_range(p->end_x[i], -1000.0, 1000.0) && in_range(p->end_z[i], -200.0, 200.0), "end point %u",
              (unsigned)i);
    }
    CHECK((in_range(p->transfer_tc, 1.0, 600.0) || (p->transfer_tc == CRANE_RT_TC_AUTO)) &&
          (in_range(p->return_tc, 1.0, 600.0) || (p->return_tc == CRANE_RT_TC_AUTO)), "tc");
    CHECK(in_range(p->utilisation_margin, 0.5, 1.0), "utilisation_margin");
    CHECK((p->programme == CRANE_PROGRAMME_PAPER) || (p->programme == CRANE_PROGRAMME_SMOOTH), "programme");
    CHECK(p->dwell_cycles <= (uint32_t)ceil(120.0 / per), "dwell_cycles %u", (unsigned)p->dwell_cycles);
    CHECK(p->handback_cycles <= (uint32_t)ceil(10.0 / per), "handback_cycles %u", (unsigned)p->handback_cycles);
    CHECK(in_range(p->start_tolerance, 0.0, 10.0), "start_tolerance");
    CHECK(in_range(p->rest_speed, 0.0, 1.0), "rest_speed");
    CHECK((p->feedback_timeout_cycles >= 1U) && (p->feedback_timeout_cycles <= 100U), "feedback_timeout");
    CHECK((p->status_timeout_cycles >= 1U) && (p->status_timeout_cycles <= 1000U), "status_timeout");
    CHECK((p->heartbeat_timeout_cycles >= 1U) && (p->heartbeat_timeout_cycles <= 1000U), "heartbeat_timeout");
    CHECK((p->ramp_cycles >= 1U) && (p->ramp_cycles <= 10000U), "ramp_cycles");
    CHECK(p->brake_delay_cycles <= 1000U, "brake_delay_cycles");
    CHECK((p->reset_timeout_cycles >= 1U) && (p->reset_timeout_cycles <= 10000U), "reset_timeout");
    CHECK(in_range(p->force_rate, 1.0, 1e9), "force_rate");
    CHECK(in_range(p->torque_rate, 1.0, 1e10), "torque_rate");
    CHECK(in_range(p->hoist_accel, 0.01, 100.0), "hoist_accel");
    for (uint32_t i = 0U; i < (uint32_t)CRANE_AXIS_COUNT; i++) {
        CHECK((p->hold[i] == CRANE_HOLD_ZERO) || (p->hold[i] == CRANE_HOLD_BRAKE), "hold %u", (unsigned)i);
    }
    CHECK((c->heartbeat_cycles >= 1U) && (c->heartbeat_cycles <= (uint32_t)ceil(10.0 / per)), "heartbeat_cycles %u",
          (unsigned)c->heartbeat_cycles);
    const uint32_t dbc[(uint32_t)CRANE_AXIS_COUNT + 1U] = {CRANE_NODE_TROLLEY, CRANE_NODE_SLEW, CRANE_NODE_LUFF,
                                                           CRANE_NODE_HOIST, CRANE_NODE_ROPESENS, CRANE_NODE_CTRL};
    for (uint32_t i = 0U; i <= (uint32_t)CRANE_AXIS_COUNT; i++) {
        CHECK(c->node_id[i] == dbc[i], "node id %u = %u", (unsigned)i, (unsigned)c->node_id[i]);
    }
    CHECK(terminated(c->can_interface, sizeof c->can_interface) && (strlen(c->can_interface) <= 15U), "interface");
    CHECK(terminated(c->lcm_url, sizeof c->lcm_url), "lcm url");
    CHECK(terminated(c->telemetry_channel, sizeof c->telemetry_channel), "telemetry channel");
    CHECK(terminated(c->events_channel, sizeof c->events_channel), "events channel");
    CHECK(terminated(c->command_channel, sizeof c->command_channel), "command channel");
    CHECK(terminated(c->crane_file, sizeof c->crane_file), "crane file");
    /* the machine: crane.ini's ranges */
    const crane_machine_t *ms[2] = {&p->transfer_machine, &p->return_machine};
    for (int k = 0; k < 2; k++) {
        const crane_machine_t *m = ms[k];
        if (p->kind == CRANE_MACHINE_BRIDGE) {
            const crane_bridge_params_t *b = &m->bridge;
            CHECK(in_range(b->zt, -200.0, 200.0) && in_range(b->m1, 1.0, 1e6) && in_range(b->m, 1.0, 1e6),
                  "bridge params");
        } else {
            const crane_harbour_params_t *h = &m->harbour;
            CHECK(in_range(h->l1, 1.0, 100.0) && in_range(h->l2, 1.0, 100.0), "l1 l2");
            CHECK(in_range(h->lc1, 0.0, 100.0) && in_range(h->lc2, 0.0, 100.0), "lc1 lc2");
            CHECK(in_range(h->m1, 1.0, 1e6) && in_range(h->m2, 1.0, 1e6) && in_range(h->m, 1.0, 1e6), "masses");
            CHECK(in_range(h->J_A, 1.0, 1e10) && in_range(h->J_c2, 1.0, 1e10), "inertias");
            CHECK(in_range(h->x_A, -2000.0, 2000.0) && in_range(h->z_A, -1200.0, 1200.0), "pivot A");
            CHECK(in_range(h->tip_height, -200.0, 200.0), "tip_height");
            CHECK(in_range(h->g, 9.7, 10.0) && (h->g == p->g), "harbour g");
            CHECK(in_range(h->min_cos_gamma, 1e-6, 0.999999), "min_cos_gamma");
            CHECK(in_range(h->phi_min, -3.2, 3.2) && in_range(h->phi_max, -3.2, 3.2) && (h->phi_min < h->phi_max),
                  "phi range");
        }
    }
    const double full_m = (p->kind == CRANE_MACHINE_BRIDGE) ? p->transfer_machine.bridge.m : p->transfer_machine.harbour.m;
    const double empty_m = (p->kind == CRANE_MACHINE_BRIDGE) ? p->return_machine.bridge.m : p->return_machine.harbour.m;
    CHECK(empty_m <= full_m, "empty_grab_mass %g > m %g", empty_m, full_m);
    for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_COUNT; i++) {
        const double lim = p->limits.max[i];
        CHECK(isfinite(lim) && (lim > 0.0) && (lim <= 1e10), "limit %d = %g", (int)i, lim);
    }
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    CHECK(crane_program_config_check(p, &d) == CRANE_RT_OK, "accepted but the program refuses it: %s",
          (d.field != NULL) ? d.field : "?");
}

static void check_result(crane_rt_status_t st, const crane_runtime_config_t *c, const crane_config_errors_t *e,
                         const char *rt_name, long rt_lines, const char *crane_name, long crane_lines)
{
    CHECK((st == CRANE_RT_OK) || (st == CRANE_RT_E_CONFIG), "status %d", (int)st);
    if (st == CRANE_RT_OK) {
        CHECK(e->count == 0U, "accepted with %u errors", (unsigned)e->count);
        check_accepted(c);
    } else {
        CHECK(e->count >= 1U, "rejected without an error");
        const uint32_t n = (e->count < CRANE_CFG_ERRORS_MAX) ? e->count : CRANE_CFG_ERRORS_MAX;
        const size_t rl = strlen(rt_name);
        for (uint32_t i = 0U; i < n; i++) {
            check_message(e->text[i], rt_name, rt_lines, crane_name, crane_lines);
            if ((strncmp(e->text[i], rt_name, rl) == 0) && (strncmp(&e->text[i][rl], ": cannot open", 13) == 0)) {
                CHECK(e->count == 1U, "an unreadable runtime file and %u more errors", (unsigned)(e->count - 1U));
            }
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const uint8_t *nul = memchr(data, 0, size);
    const size_t rt_len = (nul != NULL) ? (size_t)(nul - data) : size;
    const uint8_t *crane = (nul != NULL) ? &nul[1] : &data[size];
    const size_t crane_len = (nul != NULL) ? (size - rt_len - 1U) : 0U;
    write_file(g_rt_path, data, rt_len);
    write_file(g_crane_path, crane, crane_len);
    const long rt_lines = count_lines(data, rt_len);
    const long crane_lines = count_lines(crane, crane_len);

    /* the --check-config path */
    memset(&g_cfg, 0xA5, sizeof g_cfg);
    const crane_rt_status_t st = crane_config_load(g_rt_path, &g_cfg, &g_err);
    check_result(st, &g_cfg, &g_err, g_rt_path, rt_lines, g_crane_path, crane_lines);

    /* P5: the string loader, same text, when the runtime text names this crane file */
    const int names_crane_ini = (st == CRANE_RT_OK) && (strcmp(g_cfg.crane_file, "crane.ini") == 0);
    if (memchr(crane, 0, crane_len) == NULL) {
        free(g_rt_text);
        free(g_crane_text);
        g_rt_text = malloc(rt_len + 1U);
        g_crane_text = malloc(crane_len + 1U);
        CHECK((g_rt_text != NULL) && (g_crane_text != NULL), "malloc");
        memcpy(g_rt_text, data, rt_len);
        g_rt_text[rt_len] = '\0';
        memcpy(g_crane_text, crane, crane_len);
        g_crane_text[crane_len] = '\0';
        memset(&g_cfg2, 0x5A, sizeof g_cfg2);
        const crane_rt_status_t st2 = crane_config_load_strings(g_rt_text, g_crane_text, &g_cfg2, &g_err2);
        check_result(st2, &g_cfg2, &g_err2, "runtime.ini", rt_lines, "crane.ini", crane_lines);
        if (names_crane_ini) {
            CHECK(st2 == CRANE_RT_OK, "file loader accepts, string loader rejects: %s", g_err2.text[0]);
            CHECK(memcmp(&g_cfg, &g_cfg2, sizeof g_cfg) == 0, "file and string loader disagree on the values");
        }
        if ((st2 == CRANE_RT_OK) && (strcmp(g_cfg2.crane_file, "crane.ini") == 0)) {
            CHECK(st == CRANE_RT_OK, "string loader accepts, file loader rejects: %s", g_err.text[0]);
        }
    }
    return 0;
}
