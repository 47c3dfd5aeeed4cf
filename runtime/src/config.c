/*
 * Configuration: inih does the INI syntax, this file the strict validation (craneruntime/config.h).
 */
#define _POSIX_C_SOURCE 200809L /* cppcheck-suppress misra-c2012-21.1 ; feature-test macro for open(2), fstat(2), read(2) */
#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <math.h>
#include <stddef.h>
#include <stdarg.h> /* cppcheck-suppress misra-c2012-17.1 ; one formatter for every diagnostic, before the scan cycle */
#include <stdio.h>  /* cppcheck-suppress misra-c2012-21.6 ; reading the INI files and formatting diagnostics, at start-up only */
#include <stdlib.h>
#include <string.h>

#include <ini.h>

#include "craneruntime/config.h"
#include "craneruntime/wire_limits.h"

typedef enum { T_NUM = 0, T_UINT = 1, T_STR = 2 } key_type_t;
typedef enum { F_RUNTIME = 0, F_CRANE = 1 } key_file_t;

typedef enum {
    /* runtime.ini */
    K_KIND = 0, K_CRANE, K_PERIOD, K_TIMEBASE, K_LS_TIMEOUT, K_PRIO, K_OVERRUN,
    K_HOPPER_X, K_HOPPER_Z, K_END_X0, K_END_Z0, K_END_X1, K_END_Z1, K_END_X2, K_END_Z2,
    K_TRANSFER_TC, K_RETURN_TC, K_DWELL, K_HANDBACK, K_EMPTY_MASS, K_START_TOL, K_REST_SPEED,
    K_FB_TIMEOUT, K_ST_TIMEOUT, K_HB_TIMEOUT, K_RAMP, K_BRAKE_DELAY, K_RESET_TIMEOUT,
    K_FORCE_RATE, K_TORQUE_RATE, K_HOIST_ACCEL, K_HOLD_TROLLEY, K_HOLD_SLEW, K_HOLD_LUFF,
    K_IFACE, K_N_CTRL, K_N_TROLLEY, K_N_SLEW, K_N_LUFF, K_N_HOIST, K_N_ROPE, K_HB_PERIOD,
    K_LCM_URL, K_LCM_TEL, K_LCM_EV, K_LCM_CMD,
    K_C_FEEDBACK, K_C_QPOS, K_C_QVEL, K_C_QANG, K_C_QRATE, K_C_RFORCE, K_C_ANGLE_NOISE, K_C_FORCE_NOISE, K_C_HOLD,
    K_C_REFERENCE, K_C_FRIC_COEFF, K_C_FRIC_VISC, K_C_SERVO_BW,
    /* crane.ini [bridge] */
    K_B_ZT, K_B_M1, K_B_M, K_B_G, K_B_XK, K_B_ZK, K_B_TC,
    K_BL_SPEED, K_BL_ACCEL, K_BL_FORCE, K_BL_ANGLE, K_BL_HOIST,
    /* crane.ini [harbour] */
    K_H_L1, K_H_L2, K_H_LC1, K_H_LC2, K_H_M1, K_H_M2, K_H_JA, K_H_JC2, K_H_A, K_H_B, K_H_TIP,
    K_H_M, K_H_G, K_H_XK, K_H_ZK, K_H_TC, K_H_MINCOS, K_H_PHIMIN, K_H_PHIMAX,
    K_HL_SPEED, K_HL_ACCEL, K_HL_JIB, K_HL_LEVER, K_HL_ANGLE, K_HL_HOIST,
    K_COUNT
} key_id_t;

typedef struct {
    key_file_t file;
    const char *section;
    const char *name;
    key_type_t type;
    const char *unit;   /* SI unit ("" = dimensionless); "s" also accepts "ms" */
    double min;
    double max;
    double def;         /* NAN: required (crane file) or derived (see build()) */
    const char *choices; /* T_STR with fixed choices: "a|b" */
} key_t_;

#define NODEF (NAN)

/* cppcheck-suppress misra-c2012-9.3 ; every member is initialised explicitly, row by row */
static const key_t_ KEYS[K_COUNT] = {
    {F_RUNTIME, "machine", "kind", T_STR, "", 0.0, 0.0, NODEF, "bridge|harbour"},
    {F_RUNTIME, "machine", "crane", T_STR, "", 0.0, 0.0, NODEF, NULL},
    {F_RUNTIME, "runtime", "period", T_NUM, "s", 0.001, 0.020, 0.010, NULL},
    {F_RUNTIME, "runtime", "timebase", T_STR, "", 0.0, 0.0, NODEF, "realtime|lockstep"},
    {F_RUNTIME, "runtime", "lockstep_timeout", T_NUM, "s", 0.01, 60.0, 1.0, NULL},
    {F_RUNTIME, "runtime", "rt_priority", T_UINT, "", 0.0, 99.0, 80.0, NULL},
    {F_RUNTIME, "runtime", "overrun_fault_cycles", T_UINT, "cycles", 1.0, 1000.0, 3.0, NULL},
    {F_RUNTIME, "cycle", "hopper_x", T_NUM, "m", -1000.0, 1000.0, NODEF, NULL},
    {F_RUNTIME, "cycle", "hopper_z", T_NUM, "m", -200.0, 200.0, NODEF, NULL},
    {F_RUNTIME, "cycle", "end_x0", T_NUM, "m", -1000.0, 1000.0, 0.0, NULL},
    {F_RUNTIME, "cycle", "end_z0", T_NUM, "m", -200.0, 200.0, 0.0, NULL},
    {F_RUNTIME, "cycle", "end_x1", T_NUM, "m", -1000.0, 1000.0, 0.0, NULL},
    {F_RUNTIME, "cycle", "end_z1", T_NUM, "m", -200.0, 200.0, -2.0, NULL},
    {F_RUNTIME, "cycle", "end_x2", T_NUM, "m", -1000.0, 1000.0, 0.0, NULL},
    {F_RUNTIME, "cycle", "end_z2", T_NUM, "m", -200.0, 200.0, -4.0, NULL},
    {F_RUNTIME, "cycle", "transfer_tc", T_NUM, "s", 1.0, 600.0, NODEF, NULL},
    {F_RUNTIME, "cycle", "return_tc", T_NUM, "s", 1.0, 600.0, NODEF, NULL},
    {F_RUNTIME, "cycle", "dwell", T_NUM, "s", 0.0, 120.0, 3.0, NULL},
    {F_RUNTIME, "cycle", "handback", T_NUM, "s", 0.0, 10.0, 0.5, NULL},
    {F_RUNTIME, "cycle", "empty_grab_mass", T_NUM, "kg", 1.0, 1.0e6, NODEF, NULL},
    {F_RUNTIME, "cycle", "start_tolerance", T_NUM, "m", 0.0, 10.0, 0.5, NULL},
    {F_RUNTIME, "cycle", "rest_speed", T_NUM, "m/s", 0.0, 1.0, 0.05, NULL},
    {F_RUNTIME, "safety", "feedback_timeout_cycles", T_UINT, "cycles", 1.0, 100.0, 3.0, NULL},
    {F_RUNTIME, "safety", "status_timeout_cycles", T_UINT, "cycles", 1.0, 1000.0, 15.0, NULL},
    {F_RUNTIME, "safety", "heartbeat_timeout_cycles", T_UINT, "cycles", 1.0, 1000.0, 50.0, NULL},
    {F_RUNTIME, "safety", "ramp_cycles", T_UINT, "cycles", 1.0, 10000.0, 50.0, NULL},
    {F_RUNTIME, "safety", "brake_delay_cycles", T_UINT, "cycles", 0.0, 1000.0, 20.0, NULL},
    {F_RUNTIME, "safety", "reset_timeout_cycles", T_UINT, "cycles", 1.0, 10000.0, 50.0, NULL},
    {F_RUNTIME, "safety", "force_rate", T_NUM, "N/s", 1.0, 1.0e9, 2.0e6, NULL},
    {F_RUNTIME, "safety", "torque_rate", T_NUM, "N m/s", 1.0, 1.0e10, 5.0e7, NULL},
    {F_RUNTIME, "safety", "hoist_accel", T_NUM, "m/s^2", 0.01, 100.0, 5.0, NULL},
    {F_RUNTIME, "safety", "trolley_hold", T_STR, "", 0.0, 0.0, NODEF, "zero|brake"},
    {F_RUNTIME, "safety", "slew_hold", T_STR, "", 0.0, 0.0, NODEF, "zero|brake"},
    {F_RUNTIME, "safety", "luff_hold", T_STR, "", 0.0, 0.0, NODEF, "zero|brake"},
    {F_RUNTIME, "can", "interface", T_STR, "", 0.0, 0.0, NODEF, NULL},
    {F_RUNTIME, "can", "node_ctrl", T_UINT, "", 1.0, 127.0, 1.0, NULL},
    {F_RUNTIME, "can", "node_trolley", T_UINT, "", 1.0, 127.0, 2.0, NULL},
    {F_RUNTIME, "can", "node_slew", T_UINT, "", 1.0, 127.0, 3.0, NULL},
    {F_RUNTIME, "can", "node_luff", T_UINT, "", 1.0, 127.0, 4.0, NULL},
    {F_RUNTIME, "can", "node_hoist", T_UINT, "", 1.0, 127.0, 5.0, NULL},
    {F_RUNTIME, "can", "node_ropesens", T_UINT, "", 1.0, 127.0, 6.0, NULL},
    {F_RUNTIME, "can", "heartbeat_period", T_NUM, "s", 0.001, 10.0, 0.1, NULL},
    {F_RUNTIME, "lcm", "url", T_STR, "", 0.0, 0.0, NODEF, NULL},
    {F_RUNTIME, "lcm", "telemetry_channel", T_STR, "", 0.0, 0.0, NODEF, NULL},
    {F_RUNTIME, "lcm", "events_channel", T_STR, "", 0.0, 0.0, NODEF, NULL},
    {F_RUNTIME, "lcm", "command_channel", T_STR, "", 0.0, 0.0, NODEF, NULL},
    {F_RUNTIME, "control", "feedback", T_STR, "", 0.0, 0.0, NODEF, "on|off"},
    {F_RUNTIME, "control", "q_position", T_NUM, "", 1e-6, 1e9, 3.0e4, NULL},
    {F_RUNTIME, "control", "q_velocity", T_NUM, "", 0.0, 1e9, 3.0e3, NULL},
    {F_RUNTIME, "control", "q_angle", T_NUM, "", 0.0, 1e12, 1.0e6, NULL},
    {F_RUNTIME, "control", "q_rate", T_NUM, "", 0.0, 1e12, 1.0e5, NULL},
    {F_RUNTIME, "control", "r_force", T_NUM, "", 1e-15, 1.0, 1.0e-7, NULL},
    {F_RUNTIME, "control", "angle_noise", T_NUM, "rad", 1e-6, 0.1, 6.0e-3, NULL},
    {F_RUNTIME, "control", "force_noise", T_NUM, "N", 1.0, 1.0e7, 5000.0, NULL},
    {F_RUNTIME, "control", "hold_time", T_NUM, "s", 0.0, 60.0, 8.0, NULL},
    {F_RUNTIME, "control", "reference", T_STR, "", 0.0, 0.0, NODEF, "optimal|trapezoid|zv|zvd"},
    {F_RUNTIME, "control", "friction_coeff", T_NUM, "", 0.0, 0.1, 0.0, NULL},
    {F_RUNTIME, "control", "friction_viscous", T_NUM, "N s/m", 0.0, 1.0e6, 0.0, NULL},
    {F_RUNTIME, "control", "servo_bandwidth", T_NUM, "rad/s", 0.1, 100.0, 6.0, NULL},
    {F_CRANE, "bridge", "zt", T_NUM, "m", -200.0, 200.0, NODEF, NULL},
    {F_CRANE, "bridge", "m1", T_NUM, "kg", 1.0, 1.0e6, NODEF, NULL},
    {F_CRANE, "bridge", "m", T_NUM, "kg", 1.0, 1.0e6, NODEF, NULL},
    {F_CRANE, "bridge", "g", T_NUM, "m/s^2", 9.7, 10.0, NODEF, NULL},
    {F_CRANE, "bridge", "xk", T_NUM, "m", -1000.0, 1000.0, NODEF, NULL},
    {F_CRANE, "bridge", "zk", T_NUM, "m", -200.0, 200.0, NODEF, NULL},
    {F_CRANE, "bridge", "tc", T_NUM, "s", 1.0, 600.0, NODEF, NULL},
    {F_CRANE, "bridge.limits", "trolley_speed", T_NUM, "m/s", 1e-6, 100.0, NODEF, NULL},
    {F_CRANE, "bridge.limits", "trolley_accel", T_NUM, "m/s^2", 1e-6, 100.0, NODEF, NULL},
    {F_CRANE, "bridge.limits", "drive_force", T_NUM, "N", 1e-6, 1.0e8, NODEF, NULL},
    {F_CRANE, "bridge.limits", "rope_angle", T_NUM, "rad", 1e-6, 1.5, NODEF, NULL},
    {F_CRANE, "bridge.limits", "hoist_speed", T_NUM, "m/s", 1e-6, 100.0, NODEF, NULL},
    {F_CRANE, "harbour", "l1", T_NUM, "m", 1.0, 100.0, NODEF, NULL},
    {F_CRANE, "harbour", "l2", T_NUM, "m", 1.0, 100.0, NODEF, NULL},
    {F_CRANE, "harbour", "lc1", T_NUM, "m", 0.0, 100.0, NODEF, NULL},
    {F_CRANE, "harbour", "lc2", T_NUM, "m", 0.0, 100.0, NODEF, NULL},
    {F_CRANE, "harbour", "m1", T_NUM, "kg", 1.0, 1.0e6, NODEF, NULL},
    {F_CRANE, "harbour", "m2", T_NUM, "kg", 1.0, 1.0e6, NODEF, NULL},
    {F_CRANE, "harbour", "J_A", T_NUM, "kg m^2", 1.0, 1.0e10, NODEF, NULL},
    {F_CRANE, "harbour", "J_c2", T_NUM, "kg m^2", 1.0, 1.0e10, NODEF, NULL},
    {F_CRANE, "harbour", "a", T_NUM, "m", -1000.0, 1000.0, NODEF, NULL},
    {F_CRANE, "harbour", "b", T_NUM, "m", -1000.0, 1000.0, NODEF, NULL},
    {F_CRANE, "harbour", "tip_height", T_NUM, "m", -200.0, 200.0, NODEF, NULL},
    {F_CRANE, "harbour", "m", T_NUM, "kg", 1.0, 1.0e6, NODEF, NULL},
    {F_CRANE, "harbour", "g", T_NUM, "m/s^2", 9.7, 10.0, NODEF, NULL},
    {F_CRANE, "harbour", "xk", T_NUM, "m", -1000.0, 1000.0, NODEF, NULL},
    {F_CRANE, "harbour", "zk", T_NUM, "m", -200.0, 200.0, NODEF, NULL},
    {F_CRANE, "harbour", "tc", T_NUM, "s", 1.0, 600.0, NODEF, NULL},
    {F_CRANE, "harbour", "min_cos_gamma", T_NUM, "", 1e-6, 0.999999, NODEF, NULL},
    {F_CRANE, "harbour", "phi_min", T_NUM, "rad", -3.2, 3.2, NODEF, NULL},
    {F_CRANE, "harbour", "phi_max", T_NUM, "rad", -3.2, 3.2, NODEF, NULL},
    {F_CRANE, "harbour.limits", "sheave_speed", T_NUM, "m/s", 1e-6, 100.0, NODEF, NULL},
    {F_CRANE, "harbour.limits", "sheave_accel", T_NUM, "m/s^2", 1e-6, 100.0, NODEF, NULL},
    {F_CRANE, "harbour.limits", "jib_torque", T_NUM, "N m", 1e-6, 1.0e10, NODEF, NULL},
    {F_CRANE, "harbour.limits", "lever_torque", T_NUM, "N m", 1e-6, 1.0e10, NODEF, NULL},
    {F_CRANE, "harbour.limits", "rope_angle", T_NUM, "rad", 1e-6, 1.5, NODEF, NULL},
    {F_CRANE, "harbour.limits", "hoist_speed", T_NUM, "m/s", 1e-6, 100.0, NODEF, NULL},
};

#define STR_LEN 256U

typedef struct {
    double num[K_COUNT];
    char str[K_COUNT][STR_LEN];
    bool seen[K_COUNT];
    int32_t line[K_COUNT];
    const char *file_name[K_COUNT];
    key_file_t file;          /* the file being parsed */
    const char *name;         /* its name, for messages */
    int32_t lineno;           /* line counter of the reader */
    const char *text;         /* string reader position */
    crane_config_errors_t *errors;
} parse_t;

/* One parse state; the runtime loads its configuration once, before the scan cycle starts. */
static parse_t g_parse;

static void add_error(parse_t *ps, const char *fmt, ...)
{
    if (ps->errors->count < CRANE_CFG_ERRORS_MAX) {
        va_list ap; /* cppcheck-suppress misra-c2012-17.1 ; see the include */
        va_start(ap, fmt); /* cppcheck-suppress misra-c2012-17.1 ; see the include */
        (void)vsnprintf(ps->errors->text[ps->errors->count], CRANE_CFG_ERROR_LEN, fmt, ap);
        va_end(ap); /* cppcheck-suppress misra-c2012-17.1 ; see the include */
    }
    ps->errors->count++;
}

static int32_t find_key(const char *section, const char *name, key_file_t file)
{
    int32_t found = -1;
    int32_t i;
    for (i = 0; (i < (int32_t)K_COUNT) && (found < 0); i++) {
        if ((KEYS[i].file == file) && (strcmp(KEYS[i].section, section) == 0) && (strcmp(KEYS[i].name, name) == 0)) {
            found = i;
        }
    }
    return found;
}

static bool section_known(const char *section, key_file_t file)
{
    bool known = false;
    int32_t i;
    for (i = 0; i < (int32_t)K_COUNT; i++) {
        if ((KEYS[i].file == file) && (strcmp(KEYS[i].section, section) == 0)) {
            known = true;
        }
    }
    return known;
}

static bool choice_ok(const char *choices, const char *v)
{
    bool ok = false;
    const char *p = choices;
    const size_t n = strlen(v);
    while ((p != NULL) && !ok) {
        const char *bar = strchr(p, (int)'|');
        const size_t len = strcspn(p, "|");
        if ((len == n) && (strncmp(p, v, n) == 0)) {
            ok = true;
        }
        p = (bar != NULL) ? &bar[1] : NULL;
    }
    return ok;
}

/* Number with optional unit: returns false with a reason. */
static bool parse_number(const key_t_ *k, const char *v, double *out, const char **why)
{
    bool ok = true;
    char *end = NULL;
    double x;
    *why = "";
    errno = 0;
    x = strtod(v, &end);
    if (errno != 0) {
        ok = false;
        *why = "not a finite number";
    } else if ((end == v) || (isfinite(x) == 0)) {
        ok = false;
        *why = "not a finite number";
    } else {
        while (*end == ' ') {
            end++;
        }
        if (*end != '\0') {
            if ((strcmp(k->unit, "s") == 0) && (strcmp(end, "ms") == 0)) {
                x *= 1e-3;
            } else if ((strlen(k->unit) > 0U) && (strcmp(end, k->unit) == 0)) {
                /* the key's own unit */
            } else {
                ok = false;
                *why = "wrong unit";
            }
        }
        if (ok && (k->type == T_UINT) && (floor(x) != x)) {
            ok = false;
            *why = "not an integer";
        }
    }
    *out = x;
    return ok;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    parse_t *ps = (parse_t *)user; /* cppcheck-suppress misra-c2012-11.5 ; inih's handler API passes the user pointer as void * */
    const int32_t i = find_key(section, name, ps->file);
    if (i < 0) {
        if (!section_known(section, ps->file)) {
            add_error(ps, "%s:%d: unknown section [%s] (key %s)", ps->name, (int)ps->lineno, section, name);
        } else {
            add_error(ps, "%s:%d: unknown key %s in [%s]", ps->name, (int)ps->lineno, name, section);
        }
    } else if (ps->seen[i]) {
        add_error(ps, "%s:%d: duplicate key [%s] %s (first set on line %d)", ps->name, (int)ps->lineno, section,
                  name, (int)ps->line[i]);
    } else {
        const key_t_ *k = &KEYS[i];
        ps->seen[i] = true;
        ps->line[i] = ps->lineno;
        ps->file_name[i] = ps->name;
        if (k->type == T_STR) {
            if (strlen(value) >= STR_LEN) {
                add_error(ps, "%s:%d: [%s] %s: value longer than %u characters", ps->name, (int)ps->lineno,
                          section, name, STR_LEN - 1U);
            } else if ((k->choices != NULL) && !choice_ok(k->choices, value)) {
                add_error(ps, "%s:%d: [%s] %s = '%s': allowed %s", ps->name, (int)ps->lineno, section, name,
                          value, k->choices);
            } else {
                (void)snprintf(ps->str[i], STR_LEN, "%s", value);
            }
        } else {
            double x = 0.0;
            const char *why = "";
            if (!parse_number(k, value, &x, &why)) {
                add_error(ps, "%s:%d: [%s] %s = '%s': %s; allowed [%g, %g] %s", ps->name, (int)ps->lineno,
                          section, name, value, why, k->min, k->max, k->unit);
            } else if ((x < k->min) || (x > k->max)) {
                add_error(ps, "%s:%d: [%s] %s = %g outside the allowed range [%g, %g] %s", ps->name,
                          (int)ps->lineno, section, name, x, k->min, k->max, k->unit);
            } else {
                ps->num[i] = x;
            }
        }
    }
    return 1; /* keep parsing: report every error */
}

/* A configuration file is read whole into this buffer, then parsed like a string: one reader,
 * and the checks below see the whole file. Only regular files are read (a FIFO or /dev/zero named by
 * mistake must not stall start-up), at most CFG_FILE_MAX bytes, and a NUL byte is an error (text
 * after it would be invisible to the parser). */
#define CFG_FILE_MAX 65536

static char g_file_text[CFG_FILE_MAX + 1];

static void line_too_long(char *str, int num)
{
    add_error(&g_parse, "%s:%d: line longer than %d characters", g_parse.name, (int)g_parse.lineno, num - 2);
    str[0] = '\0'; /* inih sees an empty line */
}

/* Reads path into g_file_text; false (with the error added) when it cannot be used. */
static bool read_file(const char *path)
{
    bool ok = false;
    const int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat sb;
    if (fd < 0) {
        add_error(&g_parse, "%s: cannot open", path);
    } else if ((fstat(fd, &sb) != 0) || !S_ISREG(sb.st_mode)) {
        add_error(&g_parse, "%s: not a regular file", path);
    } else {
        size_t len = 0U;
        bool done = false;
        ok = true;
        while (!done) {
            const ssize_t n = read(fd, &g_file_text[len], (size_t)CFG_FILE_MAX + 1U - len);
            if (n > 0) {
                len += (size_t)n;
                done = (len > (size_t)CFG_FILE_MAX);
            } else if ((n < 0) && (errno == EINTR)) { /* cppcheck-suppress misra-c2012-22.10 ; errno of the failed POSIX read() */
                /* interrupted: read again */
            } else {
                done = true;
                ok = (n == 0);
            }
        }
        if (!ok) {
            add_error(&g_parse, "%s: read error", path);
        } else if (len > (size_t)CFG_FILE_MAX) {
            add_error(&g_parse, "%s: larger than %d bytes", path, CFG_FILE_MAX);
            ok = false;
        } else {
            int line = 1;
            size_t i = 0U;
            while ((i < len) && (g_file_text[i] != '\0')) {
                line += (g_file_text[i] == '\n') ? 1 : 0;
                i++;
            }
            g_file_text[len] = '\0';
            if (i < len) {
                add_error(&g_parse, "%s:%d: NUL byte in the file", path, line);
                ok = false;
            }
        }
    }
    if (fd >= 0) {
        (void)close(fd);
    }
    return ok;
}

static char *string_reader(char *str, int num, void *stream)
{
    char *r = NULL;
    (void)stream;
    if ((g_parse.text != NULL) && (*g_parse.text != '\0') && (num > 1)) {
        const int32_t lim = (int32_t)num - (int32_t)1;
        int32_t n = 0;
        bool more = true;
        while (more && (n < lim)) {
            const char ch = g_parse.text[n];
            if (ch == '\0') {
                more = false;
            } else {
                n++;
                more = (ch != '\n');
            }
        }
        (void)memcpy(str, g_parse.text, (size_t)n);
        str[n] = '\0';
        g_parse.text = &g_parse.text[n];
        g_parse.lineno++;
        r = str;
        if (more && (*g_parse.text != '\0')) {
            const char *rest = g_parse.text;
            while ((*rest != '\0') && (*rest != '\n')) {
                rest++; /* skip the tail of the over-long line */
            }
            /* cppcheck-suppress objectIndex ; rest points into the NUL-terminated text and steps past a '\n' only, never past the terminator */
            g_parse.text = (*rest == '\n') ? &rest[1] : rest;
            line_too_long(str, num);
        }
    }
    return r;
}

static void parse_text(key_file_t file, const char *name, const char *text, const char *path)
{
    int rc = 0;
    bool ok = true;
    g_parse.file = file;
    g_parse.name = name;
    g_parse.lineno = 0;
    g_parse.text = text;
    if (path != NULL) {
        ok = read_file(path);
        g_parse.text = g_file_text;
    }
    if (ok) {
        rc = ini_parse_stream(&string_reader, NULL, &handler, &g_parse);
    }
    if (rc > 0) {
        add_error(&g_parse, "%s:%d: INI syntax error", name, rc);
    }
}

static double val(key_id_t k)
{
    return g_parse.num[k];
}

static const char *sval(key_id_t k)
{
    return g_parse.str[k];
}

/* Copies a validated string (build() reports the ones that do not fit). */
static void copy_str(char *dst, size_t cap, const char *src)
{
    size_t n = strlen(src);
    if (n >= cap) {
        n = cap - 1U;
    }
    (void)memcpy(dst, src, n);
    dst[n] = '\0';
}

static void check_len(key_id_t k, size_t cap)
{
    if (g_parse.seen[k] && (strlen(g_parse.str[k]) >= cap)) {
        add_error(&g_parse, "%s:%d: [%s] %s: longer than %u characters", g_parse.file_name[k], (int)g_parse.line[k],
                  KEYS[k].section, KEYS[k].name, (unsigned)(cap - 1U));
    }
}

static uint32_t cycles_of(double seconds, double period)
{
    return (uint32_t)ceil((seconds / period) - 1e-9);
}

static crane_hold_t hold_of(key_id_t k, const char *def)
{
    const char *s = g_parse.seen[k] ? sval(k) : def;
    return (strcmp(s, "brake") == 0) ? CRANE_HOLD_BRAKE : CRANE_HOLD_ZERO;
}

/* The choices were checked by the parser ("optimal|trapezoid|zv|zvd"). */
static crane_reference_t reference_of(const char *s)
{
    crane_reference_t r = CRANE_REF_OPTIMAL;
    if (strcmp(s, "trapezoid") == 0) {
        r = CRANE_REF_TRAPEZOID;
    } else if (strcmp(s, "zv") == 0) {
        r = CRANE_REF_ZV;
    } else if (strcmp(s, "zvd") == 0) {
        r = CRANE_REF_ZVD;
    } else {
        r = CRANE_REF_OPTIMAL;
    }
    return r;
}

/* Builds the configuration from the parsed values; cross-field checks. */
static void build(crane_runtime_config_t *cfg)
{
    crane_program_config_t *pc = &cfg->program;
    const bool bridge = (strcmp(sval(K_KIND), "harbour") != 0);
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    uint32_t i;
    const uint32_t nodes_dbc[(uint32_t)CRANE_AXIS_COUNT + 1U] = {2U, 3U, 4U, 5U, 6U, 1U};
    const key_id_t node_keys[(uint32_t)CRANE_AXIS_COUNT + 1U] = {K_N_TROLLEY, K_N_SLEW, K_N_LUFF, K_N_HOIST, K_N_ROPE, K_N_CTRL};

    (void)memset(cfg, 0, sizeof(*cfg));
    pc->kind = bridge ? CRANE_MACHINE_BRIDGE : CRANE_MACHINE_HARBOUR;
    pc->period = val(K_PERIOD);
    pc->transfer_machine.kind = pc->kind;
    if (bridge) {
        pc->transfer_machine.bridge.zt = val(K_B_ZT);
        pc->transfer_machine.bridge.m1 = val(K_B_M1);
        pc->transfer_machine.bridge.m = val(K_B_M);
        pc->g = val(K_B_G);
        pc->limits.max[CRANE_LIMIT_SUSPENSION_SPEED] = val(K_BL_SPEED);
        pc->limits.max[CRANE_LIMIT_SUSPENSION_ACCEL] = val(K_BL_ACCEL);
        pc->limits.max[CRANE_LIMIT_DRIVE_FORCE] = val(K_BL_FORCE);
        pc->limits.max[CRANE_LIMIT_ROPE_ANGLE] = val(K_BL_ANGLE);
        pc->limits.max[CRANE_LIMIT_HOIST_SPEED] = val(K_BL_HOIST);
        pc->limits.max[CRANE_LIMIT_JIB_TORQUE] = 1.0;
        pc->limits.max[CRANE_LIMIT_LEVER_TORQUE] = 1.0;
        pc->hopper_x = g_parse.seen[K_HOPPER_X] ? val(K_HOPPER_X) : val(K_B_XK);
        pc->hopper_z = g_parse.seen[K_HOPPER_Z] ? val(K_HOPPER_Z) : val(K_B_ZK);
        pc->transfer_tc = g_parse.seen[K_TRANSFER_TC] ? val(K_TRANSFER_TC) : val(K_B_TC);
    } else {
        crane_harbour_params_t *h = &pc->transfer_machine.harbour;
        h->l1 = val(K_H_L1);
        h->l2 = val(K_H_L2);
        h->lc1 = val(K_H_LC1);
        h->lc2 = val(K_H_LC2);
        h->m1 = val(K_H_M1);
        h->m2 = val(K_H_M2);
        h->J_A = val(K_H_JA);
        h->J_c2 = val(K_H_JC2);
        /* as tools/gen_crane_defaults.py: pivot A = discharge point + (a, b) */
        h->x_A = val(K_H_XK) + val(K_H_A);
        h->z_A = val(K_H_ZK) + val(K_H_B);
        h->tip_height = val(K_H_TIP);
        h->m = val(K_H_M);
        h->g = val(K_H_G);
        h->phi_min = val(K_H_PHIMIN);
        h->phi_max = val(K_H_PHIMAX);
        h->min_cos_gamma = val(K_H_MINCOS);
        pc->g = h->g;
        pc->limits.max[CRANE_LIMIT_SUSPENSION_SPEED] = val(K_HL_SPEED);
        pc->limits.max[CRANE_LIMIT_SUSPENSION_ACCEL] = val(K_HL_ACCEL);
        pc->limits.max[CRANE_LIMIT_JIB_TORQUE] = val(K_HL_JIB);
        pc->limits.max[CRANE_LIMIT_LEVER_TORQUE] = val(K_HL_LEVER);
        pc->limits.max[CRANE_LIMIT_ROPE_ANGLE] = val(K_HL_ANGLE);
        pc->limits.max[CRANE_LIMIT_HOIST_SPEED] = val(K_HL_HOIST);
        pc->limits.max[CRANE_LIMIT_DRIVE_FORCE] = 1.0;
        pc->hopper_x = g_parse.seen[K_HOPPER_X] ? val(K_HOPPER_X) : val(K_H_XK);
        pc->hopper_z = g_parse.seen[K_HOPPER_Z] ? val(K_HOPPER_Z) : val(K_H_ZK);
        pc->transfer_tc = g_parse.seen[K_TRANSFER_TC] ? val(K_TRANSFER_TC) : val(K_H_TC);
    }
    pc->return_tc = g_parse.seen[K_RETURN_TC] ? val(K_RETURN_TC) : pc->transfer_tc;
    pc->return_machine = pc->transfer_machine;
    if (g_parse.seen[K_EMPTY_MASS]) {
        pc->return_machine.bridge.m = val(K_EMPTY_MASS);
        pc->return_machine.harbour.m = val(K_EMPTY_MASS);
    }
    pc->end_x[0] = val(K_END_X0);
    pc->end_z[0] = val(K_END_Z0);
    pc->end_x[1] = val(K_END_X1);
    pc->end_z[1] = val(K_END_Z1);
    pc->end_x[2] = val(K_END_X2);
    pc->end_z[2] = val(K_END_Z2);
    pc->dwell_cycles = cycles_of(val(K_DWELL), pc->period);
    pc->handback_cycles = cycles_of(val(K_HANDBACK), pc->period);
    pc->start_tolerance = val(K_START_TOL);
    pc->rest_speed = val(K_REST_SPEED);
    pc->feedback_timeout_cycles = (uint32_t)val(K_FB_TIMEOUT);
    pc->status_timeout_cycles = (uint32_t)val(K_ST_TIMEOUT);
    pc->heartbeat_timeout_cycles = (uint32_t)val(K_HB_TIMEOUT);
    pc->ramp_cycles = (uint32_t)val(K_RAMP);
    pc->brake_delay_cycles = (uint32_t)val(K_BRAKE_DELAY);
    pc->reset_timeout_cycles = (uint32_t)val(K_RESET_TIMEOUT);
    pc->force_rate = val(K_FORCE_RATE);
    pc->torque_rate = val(K_TORQUE_RATE);
    pc->hoist_accel = val(K_HOIST_ACCEL);
    pc->hold[CRANE_AXIS_TROLLEY] = hold_of(K_HOLD_TROLLEY, "zero");
    pc->hold[CRANE_AXIS_SLEW] = hold_of(K_HOLD_SLEW, "brake");
    pc->hold[CRANE_AXIS_LUFF] = hold_of(K_HOLD_LUFF, "brake");
    pc->hold[CRANE_AXIS_HOIST] = CRANE_HOLD_BRAKE;
    pc->hold[CRANE_AXIS_ROPESENS] = CRANE_HOLD_ZERO;
    pc->feedback.enabled = g_parse.seen[K_C_FEEDBACK] && (strcmp(sval(K_C_FEEDBACK), "on") == 0);
    pc->feedback.q_position = val(K_C_QPOS);
    pc->feedback.q_velocity = val(K_C_QVEL);
    pc->feedback.q_angle = val(K_C_QANG);
    pc->feedback.q_rate = val(K_C_QRATE);
    pc->feedback.r_force = val(K_C_RFORCE);
    pc->feedback.angle_noise = val(K_C_ANGLE_NOISE);
    pc->feedback.force_noise = val(K_C_FORCE_NOISE);
    pc->feedback.hold_cycles = cycles_of(val(K_C_HOLD), pc->period);
    pc->reference = CRANE_REF_OPTIMAL;
    if (g_parse.seen[K_C_REFERENCE]) {
        pc->reference = reference_of(sval(K_C_REFERENCE));
    }
    pc->friction_coeff = val(K_C_FRIC_COEFF);
    pc->friction_viscous = val(K_C_FRIC_VISC);
    pc->servo_bandwidth = val(K_C_SERVO_BW);

    cfg->timebase = (strcmp(g_parse.seen[K_TIMEBASE] ? sval(K_TIMEBASE) : "realtime", "lockstep") == 0)
                        ? CRANE_TIMEBASE_LOCKSTEP : CRANE_TIMEBASE_REALTIME;
    cfg->lockstep_timeout = val(K_LS_TIMEOUT);
    cfg->rt_priority = (int32_t)val(K_PRIO);
    cfg->overrun_fault_cycles = (uint32_t)val(K_OVERRUN);
    cfg->heartbeat_cycles = cycles_of(val(K_HB_PERIOD), pc->period);
    if (cfg->heartbeat_cycles < 1U) {
        cfg->heartbeat_cycles = 1U;
    }
    check_len(K_IFACE, sizeof(cfg->can_interface));
    check_len(K_LCM_TEL, sizeof(cfg->telemetry_channel));
    check_len(K_LCM_EV, sizeof(cfg->events_channel));
    check_len(K_LCM_CMD, sizeof(cfg->command_channel));
    copy_str(cfg->can_interface, sizeof(cfg->can_interface), g_parse.seen[K_IFACE] ? sval(K_IFACE) : "can0");
    copy_str(cfg->lcm_url, sizeof(cfg->lcm_url), sval(K_LCM_URL));
    copy_str(cfg->telemetry_channel, sizeof(cfg->telemetry_channel),
             g_parse.seen[K_LCM_TEL] ? sval(K_LCM_TEL) : "CRANE_TELEMETRY");
    copy_str(cfg->events_channel, sizeof(cfg->events_channel),
             g_parse.seen[K_LCM_EV] ? sval(K_LCM_EV) : "CRANE_EVENTS");
    copy_str(cfg->command_channel, sizeof(cfg->command_channel),
             g_parse.seen[K_LCM_CMD] ? sval(K_LCM_CMD) : "CRANE_COMMAND");
    copy_str(cfg->crane_file, sizeof(cfg->crane_file), sval(K_CRANE));

    /* cross-field checks, each naming the key and its line */
    for (i = 0U; i <= (uint32_t)CRANE_AXIS_COUNT; i++) {
        cfg->node_id[i] = (uint32_t)val(node_keys[i]);
        if (cfg->node_id[i] != nodes_dbc[i]) {
            add_error(&g_parse, "%s:%d: [can] %s = %u: the catalogue (can/crane.dbc) fixes it to %u",
                      (g_parse.file_name[node_keys[i]] != NULL) ? g_parse.file_name[node_keys[i]] : "runtime.ini",
                      (int)g_parse.line[node_keys[i]], KEYS[node_keys[i]].name, (unsigned)cfg->node_id[i],
                      (unsigned)nodes_dbc[i]);
        }
    }
    if (g_parse.seen[K_EMPTY_MASS] && (val(K_EMPTY_MASS) > (bridge ? val(K_B_M) : val(K_H_M)))) {
        add_error(&g_parse, "%s:%d: [cycle] empty_grab_mass = %g kg: allowed [1, %g] kg (the full grab's mass m)",
                  g_parse.file_name[K_EMPTY_MASS], (int)g_parse.line[K_EMPTY_MASS], val(K_EMPTY_MASS),
                  bridge ? val(K_B_M) : val(K_H_M));
    }
    if (!bridge && (val(K_H_PHIMIN) >= val(K_H_PHIMAX))) {
        add_error(&g_parse, "%s:%d: [harbour] phi_min = %g rad: allowed below phi_max = %g rad",
                  g_parse.file_name[K_H_PHIMIN], (int)g_parse.line[K_H_PHIMIN], val(K_H_PHIMIN), val(K_H_PHIMAX));
    }
    if (val(K_LS_TIMEOUT) < pc->period) {
        add_error(&g_parse, "%s:%d: [runtime] lockstep_timeout = %g s: allowed [%g, 60] s (at least one period)",
                  (g_parse.file_name[K_LS_TIMEOUT] != NULL) ? g_parse.file_name[K_LS_TIMEOUT] : "runtime.ini",
                  (int)g_parse.line[K_LS_TIMEOUT], val(K_LS_TIMEOUT), pc->period);
    }
    if ((g_parse.errors->count == 0U) && (crane_program_config_check(pc, &diag) != CRANE_RT_OK)) {
        add_error(&g_parse, "configuration: %s = %g inconsistent; allowed [%g, %g]",
                  (diag.field != NULL) ? diag.field : "?", diag.value, diag.min, diag.max);
    }
}

static void reset_parse(crane_config_errors_t *errors)
{
    int32_t i;
    (void)memset(&g_parse, 0, sizeof(g_parse));
    g_parse.errors = errors;
    (void)memset(errors, 0, sizeof(*errors));
    for (i = 0; i < (int32_t)K_COUNT; i++) {
        g_parse.num[i] = KEYS[i].def;
    }
}

static void check_required(void)
{
    int32_t i;
    const bool bridge = (strcmp(sval(K_KIND), "harbour") != 0);
    for (i = 0; i < (int32_t)K_COUNT; i++) {
        const bool needed = (KEYS[i].file == F_CRANE)
                                ? ((strncmp(KEYS[i].section, "bridge", 6U) == 0) == bridge)
                                : ((i == (int32_t)K_KIND) || (i == (int32_t)K_CRANE));
        if (needed && !g_parse.seen[i]) {
            add_error(&g_parse, "%s: missing key [%s] %s (required)",
                      (KEYS[i].file == F_CRANE) ? "crane file" : "runtime file", KEYS[i].section, KEYS[i].name);
        }
    }
}

crane_rt_status_t crane_config_load_strings(const char *runtime_text, const char *crane_text,
                                            crane_runtime_config_t *cfg, crane_config_errors_t *errors)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((runtime_text == NULL) || (crane_text == NULL) || (cfg == NULL) || (errors == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        reset_parse(errors);
        parse_text(F_RUNTIME, "runtime.ini", runtime_text, NULL);
        parse_text(F_CRANE, "crane.ini", crane_text, NULL);
        check_required();
        if (errors->count == 0U) {
            build(cfg);
        }
        st = (errors->count == 0U) ? CRANE_RT_OK : CRANE_RT_E_CONFIG;
    }
    return st;
}

crane_rt_status_t crane_config_load(const char *path, crane_runtime_config_t *cfg, crane_config_errors_t *errors)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((path == NULL) || (cfg == NULL) || (errors == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        reset_parse(errors);
        parse_text(F_RUNTIME, path, NULL, path);
        if (g_parse.seen[K_CRANE]) {
            static char crane_path[2U * CRANE_CFG_PATH_MAX];
            const char *slash = strrchr(path, (int)'/');
            int dir_len = 0;
            if (slash != NULL) {
                const size_t dir = strlen(path) - strlen(slash);
                dir_len = (int)dir;
            }
            if ((slash == NULL) || (strncmp(g_parse.str[K_CRANE], "/", 1U) == 0)) {
                (void)snprintf(crane_path, sizeof(crane_path), "%s", g_parse.str[K_CRANE]);
            } else {
                (void)snprintf(crane_path, sizeof(crane_path), "%.*s/%s", dir_len, path,
                               g_parse.str[K_CRANE]);
            }
            parse_text(F_CRANE, crane_path, NULL, crane_path);
        }
        check_required();
        if (errors->count == 0U) {
            build(cfg);
        }
        st = (errors->count == 0U) ? CRANE_RT_OK : CRANE_RT_E_CONFIG;
    }
    return st;
}
