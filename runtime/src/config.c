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

#include "config_schema.h"

/* The generated key table (config/schema.toml -> config_schema.c): one row per key, indexed by
 * its CRANE_CFG_KEY_* id, so no order is kept by hand. */
#define KEYS CRANE_CFG_KEYS
#define K_COUNT CRANE_CFG_KEY_COUNT
typedef crane_cfg_key_id_t key_id_t;
typedef crane_cfg_key_t key_t_;

#define STR_LEN 256U

/* A configuration file is read whole into a buffer, then parsed like a string: one reader, and the
 * checks below see the whole file. Only regular files are read (a FIFO or /dev/zero named by mistake
 * must not stall start-up), at most CFG_FILE_MAX bytes, and a NUL byte is an error (text after it
 * would be invisible to the parser). */
#define CFG_FILE_MAX 65536

/* The whole parser state. The loader owns it (on its stack, at start-up only) and hands it to inih
 * as the user pointer and the reader's stream: no file-scope mutable state. */
typedef struct {
    double num[K_COUNT];
    char str[K_COUNT][STR_LEN];
    bool seen[K_COUNT];
    int32_t line[K_COUNT];
    const char *file_name[K_COUNT];
    crane_cfg_file_t file;    /* the file being parsed */
    const char *name;         /* its name, for messages */
    int32_t lineno;           /* line counter of the reader */
    const char *text;         /* string reader position */
    bool unreadable[2];       /* per file: it could not be read (its one error is reported) */
    crane_config_errors_t *errors;
    char file_text[CFG_FILE_MAX + 1];
    char crane_path[2U * CRANE_CFG_PATH_MAX];
} parse_t;

static void add_error(parse_t *ps, const char *fmt, ...)
{
    if (ps->errors->count < CRANE_CFG_ERRORS_MAX) {
        va_list ap; /* cppcheck-suppress misra-c2012-17.1 ; the one variadic formatter of the diagnostics, at start-up only */
        va_start(ap, fmt); /* cppcheck-suppress misra-c2012-17.1 ; the one variadic formatter of the diagnostics, at start-up only */
        (void)vsnprintf(ps->errors->text[ps->errors->count], CRANE_CFG_ERROR_LEN, fmt, ap);
        va_end(ap); /* cppcheck-suppress misra-c2012-17.1 ; the one variadic formatter of the diagnostics, at start-up only */
    }
    ps->errors->count++;
}

static int32_t find_key(const char *section, const char *name, crane_cfg_file_t file)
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

static bool section_known(const char *section, crane_cfg_file_t file)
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
        if (ok && (k->type == CRANE_CFG_T_UINT) && (floor(x) != x)) {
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
        if (k->type == CRANE_CFG_T_STR) {
            if (strlen(value) >= STR_LEN) {
                add_error(ps, "%s:%d: [%s] %s: value longer than %u characters", ps->name, (int)ps->lineno,
                          section, name, STR_LEN - 1U);
            } else if ((k->choices != NULL) && !choice_ok(k->choices, value)) {
                add_error(ps, "%s:%d: [%s] %s = '%s': allowed %s", ps->name, (int)ps->lineno, section, name,
                          value, k->choices);
            } else {
                (void)snprintf(ps->str[i], STR_LEN, "%s", value);
            }
        } else if ((k->type == CRANE_CFG_T_NUM_AUTO) && (strcmp(value, "auto") == 0)) {
            ps->num[i] = CRANE_CFG_AUTO;
        } else {
            double x = 0.0;
            const char *why = "";
            if (!parse_number(k, value, &x, &why)) {
                add_error(ps, "%s:%d: [%s] %s = '%s': %s; allowed [%g, %g] %s%s", ps->name, (int)ps->lineno,
                          section, name, value, why, k->min, k->max, k->unit,
                          (k->type == CRANE_CFG_T_NUM_AUTO) ? " or auto" : "");
            } else if ((x < k->min) || (x > k->max)) {
                add_error(ps, "%s:%d: [%s] %s = %g outside the allowed range [%g, %g] %s%s", ps->name,
                          (int)ps->lineno, section, name, x, k->min, k->max, k->unit,
                          (k->type == CRANE_CFG_T_NUM_AUTO) ? " or auto" : "");
            } else {
                ps->num[i] = x;
            }
        }
    }
    return 1; /* keep parsing: report every error */
}

static void line_too_long(parse_t *ps, char *str, int num)
{
    add_error(ps, "%s:%d: line longer than %d characters", ps->name, (int)ps->lineno, num - 2);
    str[0] = '\0'; /* inih sees an empty line */
}

/* What to do when a file cannot be opened: the one error of that file (no "missing key" lines). */
static const char *open_hint(crane_cfg_file_t file)
{
    return (file == CRANE_CFG_FILE_RUNTIME)
               ? "give an existing runtime configuration (--config FILE; config/runtime.ini is the shipped one)"
               : "fix [machine] crane of the runtime configuration (relative to its directory, or absolute)";
}

/* Reads path into ps->file_text; false (with the error added) when it cannot be used. */
static bool read_file(parse_t *ps, const char *path)
{
    bool ok = false;
    const int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat sb;
    if (fd < 0) {
        add_error(ps, "%s: cannot open (%s): %s", path, strerror(errno), open_hint(ps->file)); /* cppcheck-suppress misra-c2012-22.10 ; errno of the failed POSIX open() */
    } else if ((fstat(fd, &sb) != 0) || !S_ISREG(sb.st_mode)) {
        add_error(ps, "%s: not a regular file", path);
    } else {
        size_t len = 0U;
        bool done = false;
        ok = true;
        while (!done) {
            const ssize_t n = read(fd, &ps->file_text[len], (size_t)CFG_FILE_MAX + 1U - len);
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
            add_error(ps, "%s: read error", path);
        } else if (len > (size_t)CFG_FILE_MAX) {
            add_error(ps, "%s: larger than %d bytes", path, CFG_FILE_MAX);
            ok = false;
        } else {
            const char *text = ps->file_text;
            int line = 1;
            size_t i = 0U;
            while ((i < len) && (text[i] != '\0')) {
                line += (text[i] == '\n') ? 1 : 0;
                i++;
            }
            ps->file_text[len] = '\0';
            if (i < len) {
                add_error(ps, "%s:%d: NUL byte in the file", path, line);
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
    parse_t *ps = (parse_t *)stream; /* cppcheck-suppress misra-c2012-11.5 ; inih's reader API passes the stream as void * */
    if ((ps->text != NULL) && (*ps->text != '\0') && (num > 1)) {
        const int32_t lim = (int32_t)num - (int32_t)1;
        int32_t n = 0;
        bool more = true;
        while (more && (n < lim)) {
            const char ch = ps->text[n];
            if (ch == '\0') {
                more = false;
            } else {
                n++;
                more = (ch != '\n');
            }
        }
        (void)memcpy(str, ps->text, (size_t)n);
        str[n] = '\0';
        ps->text = &ps->text[n];
        ps->lineno++;
        r = str;
        if (more && (*ps->text != '\0')) {
            const char *rest = ps->text;
            while ((*rest != '\0') && (*rest != '\n')) {
                rest++; /* skip the tail of the over-long line */
            }
            /* cppcheck-suppress objectIndex ; rest points into the NUL-terminated text and steps past a '\n' only, never past the terminator */
            ps->text = (*rest == '\n') ? &rest[1] : rest;
            line_too_long(ps, str, num);
        }
    }
    return r;
}

static void parse_text(parse_t *ps, crane_cfg_file_t file, const char *name, const char *text, const char *path)
{
    int rc = 0;
    bool ok = true;
    ps->file = file;
    ps->name = name;
    ps->lineno = 0;
    ps->text = text;
    if (path != NULL) {
        ok = read_file(ps, path);
        ps->text = ps->file_text;
    }
    if (ok) {
        rc = ini_parse_stream(&string_reader, ps, &handler, ps);
    } else {
        ps->unreadable[file] = true;
    }
    if (rc > 0) {
        add_error(ps, "%s:%d: INI syntax error", name, rc);
    }
}

static double val(const parse_t *ps, key_id_t k)
{
    return ps->num[k];
}

static const char *sval(const parse_t *ps, key_id_t k)
{
    return ps->str[k];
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

static void check_len(parse_t *ps, key_id_t k, size_t cap)
{
    if (ps->seen[k] && (strlen(ps->str[k]) >= cap)) {
        add_error(ps, "%s:%d: [%s] %s: longer than %u characters", ps->file_name[k], (int)ps->line[k],
                  KEYS[k].section, KEYS[k].name, (unsigned)(cap - 1U));
    }
}

static uint32_t cycles_of(double seconds, double period)
{
    return (uint32_t)ceil((seconds / period) - 1e-9);
}

/* The choices were checked by the parser ("zero|brake"); an absent key has the schema's default. */
static crane_hold_t hold_of(const parse_t *ps, key_id_t k)
{
    return (strcmp(sval(ps, k), "brake") == 0) ? CRANE_HOLD_BRAKE : CRANE_HOLD_ZERO;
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

/* A phase time: auto (the parser's CRANE_CFG_AUTO) becomes the program's CRANE_RT_TC_AUTO. */
static double tc_of(double v)
{
    return (v <= CRANE_CFG_AUTO) ? CRANE_RT_TC_AUTO : v; /* every number the key allows is >= its min > 0 */
}

/* A derived default (config/schema.toml): the key's own value when it was set, else the source's. */
static double val_or(const parse_t *ps, key_id_t k, double derived)
{
    return ps->seen[k] ? val(ps, k) : derived;
}

/* The file a message names for a key that may have kept its default (no line then: 0). */
static const char *file_of(const parse_t *ps, key_id_t k)
{
    return (ps->file_name[k] != NULL) ? ps->file_name[k] : "runtime.ini";
}

static void build_bridge(parse_t *ps, crane_program_config_t *pc)
{
    pc->transfer_machine.bridge.zt = val(ps, CRANE_CFG_KEY_BRIDGE_ZT);
    pc->transfer_machine.bridge.m1 = val(ps, CRANE_CFG_KEY_BRIDGE_M1);
    pc->transfer_machine.bridge.m = val(ps, CRANE_CFG_KEY_BRIDGE_M);
    pc->g = val(ps, CRANE_CFG_KEY_BRIDGE_G);
    pc->limits.max[CRANE_LIMIT_SUSPENSION_SPEED] = val(ps, CRANE_CFG_KEY_BRIDGE_LIMITS_TROLLEY_SPEED);
    pc->limits.max[CRANE_LIMIT_SUSPENSION_ACCEL] = val(ps, CRANE_CFG_KEY_BRIDGE_LIMITS_TROLLEY_ACCEL);
    pc->limits.max[CRANE_LIMIT_DRIVE_FORCE] = val(ps, CRANE_CFG_KEY_BRIDGE_LIMITS_DRIVE_FORCE);
    pc->limits.max[CRANE_LIMIT_ROPE_ANGLE] = val(ps, CRANE_CFG_KEY_BRIDGE_LIMITS_ROPE_ANGLE);
    pc->limits.max[CRANE_LIMIT_HOIST_SPEED] = val(ps, CRANE_CFG_KEY_BRIDGE_LIMITS_HOIST_SPEED);
    pc->limits.max[CRANE_LIMIT_JIB_TORQUE] = 1.0;
    pc->limits.max[CRANE_LIMIT_LEVER_TORQUE] = 1.0;
    pc->hopper_x = val_or(ps, CRANE_CFG_KEY_HOPPER_X, val(ps, CRANE_CFG_KEY_BRIDGE_XK));
    pc->hopper_z = val_or(ps, CRANE_CFG_KEY_HOPPER_Z, val(ps, CRANE_CFG_KEY_BRIDGE_ZK));
    pc->transfer_tc = tc_of(val_or(ps, CRANE_CFG_KEY_TRANSFER_TC, val(ps, CRANE_CFG_KEY_BRIDGE_TC)));
}

static void build_harbour(parse_t *ps, crane_program_config_t *pc)
{
    crane_harbour_params_t *h = &pc->transfer_machine.harbour;
    h->l1 = val(ps, CRANE_CFG_KEY_HARBOUR_L1);
    h->l2 = val(ps, CRANE_CFG_KEY_HARBOUR_L2);
    h->lc1 = val(ps, CRANE_CFG_KEY_HARBOUR_LC1);
    h->lc2 = val(ps, CRANE_CFG_KEY_HARBOUR_LC2);
    h->m1 = val(ps, CRANE_CFG_KEY_HARBOUR_M1);
    h->m2 = val(ps, CRANE_CFG_KEY_HARBOUR_M2);
    h->J_A = val(ps, CRANE_CFG_KEY_HARBOUR_J_A);
    h->J_c2 = val(ps, CRANE_CFG_KEY_HARBOUR_J_C2);
    /* pivot A: derived as config/schema.toml describes it (the generated config_schema.c) */
    h->x_A = crane_cfg_harbour_x_A(ps->num);
    h->z_A = crane_cfg_harbour_z_A(ps->num);
    h->tip_height = val(ps, CRANE_CFG_KEY_HARBOUR_TIP_HEIGHT);
    h->m = val(ps, CRANE_CFG_KEY_HARBOUR_M);
    h->g = val(ps, CRANE_CFG_KEY_HARBOUR_G);
    h->phi_min = val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MIN);
    h->phi_max = val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MAX);
    h->min_cos_gamma = val(ps, CRANE_CFG_KEY_HARBOUR_MIN_COS_GAMMA);
    pc->g = h->g;
    pc->limits.max[CRANE_LIMIT_SUSPENSION_SPEED] = val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_SHEAVE_SPEED);
    pc->limits.max[CRANE_LIMIT_SUSPENSION_ACCEL] = val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_SHEAVE_ACCEL);
    pc->limits.max[CRANE_LIMIT_JIB_TORQUE] = val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_JIB_TORQUE);
    pc->limits.max[CRANE_LIMIT_LEVER_TORQUE] = val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_LEVER_TORQUE);
    pc->limits.max[CRANE_LIMIT_ROPE_ANGLE] = val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_ROPE_ANGLE);
    pc->limits.max[CRANE_LIMIT_HOIST_SPEED] = val(ps, CRANE_CFG_KEY_HARBOUR_LIMITS_HOIST_SPEED);
    pc->limits.max[CRANE_LIMIT_DRIVE_FORCE] = 1.0;
    pc->hopper_x = val_or(ps, CRANE_CFG_KEY_HOPPER_X, val(ps, CRANE_CFG_KEY_HARBOUR_XK));
    pc->hopper_z = val_or(ps, CRANE_CFG_KEY_HOPPER_Z, val(ps, CRANE_CFG_KEY_HARBOUR_ZK));
    pc->transfer_tc = tc_of(val_or(ps, CRANE_CFG_KEY_TRANSFER_TC, val(ps, CRANE_CFG_KEY_HARBOUR_TC)));
}

static void build_runtime(parse_t *ps, crane_runtime_config_t *cfg)
{
    cfg->timebase = (strcmp(sval(ps, CRANE_CFG_KEY_TIMEBASE), "lockstep") == 0) ? CRANE_TIMEBASE_LOCKSTEP
                                                                              : CRANE_TIMEBASE_REALTIME;
    cfg->lockstep_timeout = val(ps, CRANE_CFG_KEY_LOCKSTEP_TIMEOUT);
    cfg->rt_priority = (int32_t)val(ps, CRANE_CFG_KEY_RT_PRIORITY);
    cfg->overrun_fault_cycles = (uint32_t)val(ps, CRANE_CFG_KEY_OVERRUN_FAULT_CYCLES);
    cfg->heartbeat_cycles = cycles_of(val(ps, CRANE_CFG_KEY_HEARTBEAT_PERIOD), cfg->program.period);
    if (cfg->heartbeat_cycles < 1U) {
        cfg->heartbeat_cycles = 1U;
    }
    check_len(ps, CRANE_CFG_KEY_INTERFACE, sizeof(cfg->can_interface));
    check_len(ps, CRANE_CFG_KEY_TELEMETRY_CHANNEL, sizeof(cfg->telemetry_channel));
    check_len(ps, CRANE_CFG_KEY_EVENTS_CHANNEL, sizeof(cfg->events_channel));
    check_len(ps, CRANE_CFG_KEY_COMMAND_CHANNEL, sizeof(cfg->command_channel));
    copy_str(cfg->can_interface, sizeof(cfg->can_interface), sval(ps, CRANE_CFG_KEY_INTERFACE));
    copy_str(cfg->lcm_url, sizeof(cfg->lcm_url), sval(ps, CRANE_CFG_KEY_URL));
    copy_str(cfg->telemetry_channel, sizeof(cfg->telemetry_channel), sval(ps, CRANE_CFG_KEY_TELEMETRY_CHANNEL));
    copy_str(cfg->events_channel, sizeof(cfg->events_channel), sval(ps, CRANE_CFG_KEY_EVENTS_CHANNEL));
    copy_str(cfg->command_channel, sizeof(cfg->command_channel), sval(ps, CRANE_CFG_KEY_COMMAND_CHANNEL));
    copy_str(cfg->crane_file, sizeof(cfg->crane_file), sval(ps, CRANE_CFG_KEY_CRANE));
}

/* Builds the configuration from the parsed values; cross-field checks. */
static void build(parse_t *ps, crane_runtime_config_t *cfg)
{
    crane_program_config_t *pc = &cfg->program;
    const bool bridge = (strcmp(sval(ps, CRANE_CFG_KEY_KIND), "harbour") != 0);
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    uint32_t i;
    /* node_id[] order: the axes, then the controller; the values the DBC fixes are the keys' defaults */
    const key_id_t node_keys[(uint32_t)CRANE_AXIS_COUNT + 1U] = {
        CRANE_CFG_KEY_NODE_TROLLEY, CRANE_CFG_KEY_NODE_SLEW, CRANE_CFG_KEY_NODE_LUFF,
        CRANE_CFG_KEY_NODE_HOIST, CRANE_CFG_KEY_NODE_ROPESENS, CRANE_CFG_KEY_NODE_CTRL};
    const double empty_mass = val(ps, CRANE_CFG_KEY_EMPTY_GRAB_MASS);
    const double full_mass = bridge ? val(ps, CRANE_CFG_KEY_BRIDGE_M) : val(ps, CRANE_CFG_KEY_HARBOUR_M);

    (void)memset(cfg, 0, sizeof(*cfg));
    pc->kind = bridge ? CRANE_MACHINE_BRIDGE : CRANE_MACHINE_HARBOUR;
    pc->period = val(ps, CRANE_CFG_KEY_PERIOD);
    pc->transfer_machine.kind = pc->kind;
    if (bridge) {
        build_bridge(ps, pc);
    } else {
        build_harbour(ps, pc);
    }
    pc->return_tc = ps->seen[CRANE_CFG_KEY_RETURN_TC] ? tc_of(val(ps, CRANE_CFG_KEY_RETURN_TC)) : pc->transfer_tc;
    pc->programme = (strcmp(sval(ps, CRANE_CFG_KEY_PROGRAMME), "smooth") == 0) ? CRANE_PROGRAMME_SMOOTH
                                                                              : CRANE_PROGRAMME_PAPER;
    pc->utilisation_margin = val(ps, CRANE_CFG_KEY_UTILISATION_MARGIN);
    pc->return_machine = pc->transfer_machine;
    if (ps->seen[CRANE_CFG_KEY_EMPTY_GRAB_MASS]) {
        pc->return_machine.bridge.m = empty_mass;
        pc->return_machine.harbour.m = empty_mass;
    }
    pc->end_x[0] = val(ps, CRANE_CFG_KEY_END_X0);
    pc->end_z[0] = val(ps, CRANE_CFG_KEY_END_Z0);
    pc->end_x[1] = val(ps, CRANE_CFG_KEY_END_X1);
    pc->end_z[1] = val(ps, CRANE_CFG_KEY_END_Z1);
    pc->end_x[2] = val(ps, CRANE_CFG_KEY_END_X2);
    pc->end_z[2] = val(ps, CRANE_CFG_KEY_END_Z2);
    pc->dwell_cycles = cycles_of(val(ps, CRANE_CFG_KEY_DWELL), pc->period);
    pc->handback_cycles = cycles_of(val(ps, CRANE_CFG_KEY_HANDBACK), pc->period);
    pc->start_tolerance = val(ps, CRANE_CFG_KEY_START_TOLERANCE);
    pc->rest_speed = val(ps, CRANE_CFG_KEY_REST_SPEED);
    pc->feedback_timeout_cycles = (uint32_t)val(ps, CRANE_CFG_KEY_FEEDBACK_TIMEOUT_CYCLES);
    pc->status_timeout_cycles = (uint32_t)val(ps, CRANE_CFG_KEY_STATUS_TIMEOUT_CYCLES);
    pc->heartbeat_timeout_cycles = (uint32_t)val(ps, CRANE_CFG_KEY_HEARTBEAT_TIMEOUT_CYCLES);
    pc->ramp_cycles = (uint32_t)val(ps, CRANE_CFG_KEY_RAMP_CYCLES);
    pc->brake_delay_cycles = (uint32_t)val(ps, CRANE_CFG_KEY_BRAKE_DELAY_CYCLES);
    pc->reset_timeout_cycles = (uint32_t)val(ps, CRANE_CFG_KEY_RESET_TIMEOUT_CYCLES);
    pc->force_rate = val(ps, CRANE_CFG_KEY_FORCE_RATE);
    pc->torque_rate = val(ps, CRANE_CFG_KEY_TORQUE_RATE);
    pc->hoist_accel = val(ps, CRANE_CFG_KEY_HOIST_ACCEL);
    pc->hold[CRANE_AXIS_TROLLEY] = hold_of(ps, CRANE_CFG_KEY_TROLLEY_HOLD);
    pc->hold[CRANE_AXIS_SLEW] = hold_of(ps, CRANE_CFG_KEY_SLEW_HOLD);
    pc->hold[CRANE_AXIS_LUFF] = hold_of(ps, CRANE_CFG_KEY_LUFF_HOLD);
    pc->hold[CRANE_AXIS_HOIST] = CRANE_HOLD_BRAKE;
    pc->hold[CRANE_AXIS_ROPESENS] = CRANE_HOLD_ZERO;
    pc->feedback.enabled = (strcmp(sval(ps, CRANE_CFG_KEY_FEEDBACK), "on") == 0);
    cfg->operator_commands = (strcmp(sval(ps, CRANE_CFG_KEY_OPERATOR_COMMANDS), "on") == 0);
    pc->feedback.q_position = val(ps, CRANE_CFG_KEY_Q_POSITION);
    pc->feedback.q_velocity = val(ps, CRANE_CFG_KEY_Q_VELOCITY);
    pc->feedback.q_angle = val(ps, CRANE_CFG_KEY_Q_ANGLE);
    pc->feedback.q_rate = val(ps, CRANE_CFG_KEY_Q_RATE);
    pc->feedback.r_force = val(ps, CRANE_CFG_KEY_R_FORCE);
    pc->feedback.angle_noise = val(ps, CRANE_CFG_KEY_ANGLE_NOISE);
    pc->feedback.force_noise = val(ps, CRANE_CFG_KEY_FORCE_NOISE);
    pc->feedback.hold_cycles = cycles_of(val(ps, CRANE_CFG_KEY_HOLD_TIME), pc->period);
    pc->reference = reference_of(sval(ps, CRANE_CFG_KEY_REFERENCE));
    pc->friction_coeff = val(ps, CRANE_CFG_KEY_FRICTION_COEFF);
    pc->friction_viscous = val(ps, CRANE_CFG_KEY_FRICTION_VISCOUS);
    pc->servo_bandwidth = val(ps, CRANE_CFG_KEY_SERVO_BANDWIDTH);
    pc->load.supervise = (strcmp(sval(ps, CRANE_CFG_KEY_LOAD_CELL), "required") == 0);
    pc->load.measured = (strcmp(sval(ps, CRANE_CFG_KEY_MASS_SOURCE), "measured") == 0);
    pc->load.overload_factor = val(ps, CRANE_CFG_KEY_OVERLOAD_FACTOR);
    pc->load.change_tolerance = val(ps, CRANE_CFG_KEY_LOAD_CHANGE_TOLERANCE);
    pc->load.window_cycles = (uint32_t)val(ps, CRANE_CFG_KEY_LOAD_WINDOW_CYCLES);
    pc->load.stuck_cycles = (uint32_t)val(ps, CRANE_CFG_KEY_LOAD_STUCK_CYCLES);
    pc->start_window_cycles = cycles_of(val(ps, CRANE_CFG_KEY_START_WINDOW), pc->period);
    pc->discharge_friction_aware = (strcmp(sval(ps, CRANE_CFG_KEY_DISCHARGE_HOLD), "friction_aware") == 0);
    build_runtime(ps, cfg);

    /* cross-field checks, each naming the key and its line */
    for (i = 0U; i <= (uint32_t)CRANE_AXIS_COUNT; i++) {
        const key_id_t k = node_keys[i];
        const uint32_t dbc = (uint32_t)KEYS[k].def;
        cfg->node_id[i] = (uint32_t)val(ps, k);
        if (cfg->node_id[i] != dbc) {
            add_error(ps, "%s:%d: [can] %s = %u: the catalogue (can/crane.dbc) fixes it to %u", file_of(ps, k),
                      (int)ps->line[k], KEYS[k].name, (unsigned)cfg->node_id[i], (unsigned)dbc);
        }
    }
    if (pc->start_window_cycles > CRANE_RT_START_WINDOW_MAX) {
        add_error(ps, "%s:%d: [cycle] start_window = %g s: allowed at most %u scans of [runtime] period = %g s (%g s)",
                  file_of(ps, CRANE_CFG_KEY_START_WINDOW), (int)ps->line[CRANE_CFG_KEY_START_WINDOW],
                  val(ps, CRANE_CFG_KEY_START_WINDOW), (unsigned)CRANE_RT_START_WINDOW_MAX, pc->period,
                  (double)CRANE_RT_START_WINDOW_MAX * pc->period);
    }
    if (ps->seen[CRANE_CFG_KEY_EMPTY_GRAB_MASS] && (empty_mass > full_mass)) {
        add_error(ps, "%s:%d: [cycle] empty_grab_mass = %g kg: allowed [1, %g] kg (the full grab's mass m)",
                  ps->file_name[CRANE_CFG_KEY_EMPTY_GRAB_MASS], (int)ps->line[CRANE_CFG_KEY_EMPTY_GRAB_MASS],
                  empty_mass, full_mass);
    }
    if (!bridge && (val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MIN) >= val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MAX))) {
        add_error(ps, "%s:%d: [harbour] phi_min = %g rad: allowed below phi_max = %g rad",
                  ps->file_name[CRANE_CFG_KEY_HARBOUR_PHI_MIN], (int)ps->line[CRANE_CFG_KEY_HARBOUR_PHI_MIN],
                  val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MIN), val(ps, CRANE_CFG_KEY_HARBOUR_PHI_MAX));
    }
    if (pc->load.measured && !pc->load.supervise) {
        add_error(ps, "%s:%d: [cycle] mass_source = measured: needs [can] load_cell = required (it is off)",
                  file_of(ps, CRANE_CFG_KEY_MASS_SOURCE), (int)ps->line[CRANE_CFG_KEY_MASS_SOURCE]);
    }
    if (val(ps, CRANE_CFG_KEY_LOCKSTEP_TIMEOUT) < pc->period) {
        add_error(ps, "%s:%d: [runtime] lockstep_timeout = %g s: allowed [%g, 60] s (at least one period)",
                  file_of(ps, CRANE_CFG_KEY_LOCKSTEP_TIMEOUT), (int)ps->line[CRANE_CFG_KEY_LOCKSTEP_TIMEOUT],
                  val(ps, CRANE_CFG_KEY_LOCKSTEP_TIMEOUT), pc->period);
    }
    if ((ps->errors->count == 0U) && (crane_program_config_check(pc, &diag) != CRANE_RT_OK)) {
        add_error(ps, "configuration: %s = %g inconsistent; allowed [%g, %g]",
                  (diag.field != NULL) ? diag.field : "?", diag.value, diag.min, diag.max);
    }
}

/* Every key starts at its schema default: numbers (the DBC's node IDs included) and strings. */
static void reset_parse(parse_t *ps, crane_config_errors_t *errors)
{
    int32_t i;
    (void)memset(ps, 0, sizeof(*ps));
    ps->errors = errors;
    (void)memset(errors, 0, sizeof(*errors));
    for (i = 0; i < (int32_t)K_COUNT; i++) {
        ps->num[i] = (KEYS[i].default_kind == CRANE_CFG_DEF_VALUE) || (KEYS[i].default_kind == CRANE_CFG_DEF_DBC)
                         ? KEYS[i].def : NAN;
        if (KEYS[i].sdef != NULL) {
            (void)snprintf(ps->str[i], STR_LEN, "%s", KEYS[i].sdef);
        }
    }
}

/* Missing required keys; a file that could not be read has had its one error already. */
static void check_required(parse_t *ps)
{
    int32_t i;
    const crane_cfg_machine_t machine = (strcmp(sval(ps, CRANE_CFG_KEY_KIND), "harbour") != 0)
                                            ? CRANE_CFG_MACHINE_BRIDGE : CRANE_CFG_MACHINE_HARBOUR;
    for (i = 0; i < (int32_t)K_COUNT; i++) {
        const key_t_ *k = &KEYS[i];
        const bool needed = (k->default_kind == CRANE_CFG_DEF_REQUIRED) &&
                            ((k->machine == CRANE_CFG_MACHINE_ANY) || (k->machine == machine));
        if (needed && !ps->seen[i] && !ps->unreadable[k->file]) {
            add_error(ps, "%s: missing key [%s] %s (required)",
                      (k->file == CRANE_CFG_FILE_CRANE) ? "crane file" : "runtime file", k->section, k->name);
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
        parse_t ps; /* ~90 kB on the caller's stack, once at start-up */
        reset_parse(&ps, errors);
        parse_text(&ps, CRANE_CFG_FILE_RUNTIME, "runtime.ini", runtime_text, NULL);
        parse_text(&ps, CRANE_CFG_FILE_CRANE, "crane.ini", crane_text, NULL);
        check_required(&ps);
        if (errors->count == 0U) {
            build(&ps, cfg);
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
        parse_t ps; /* ~90 kB on the caller's stack, once at start-up */
        reset_parse(&ps, errors);
        parse_text(&ps, CRANE_CFG_FILE_RUNTIME, path, NULL, path);
        if (ps.seen[CRANE_CFG_KEY_CRANE]) {
            const char *crane = ps.str[CRANE_CFG_KEY_CRANE];
            const char *slash = strrchr(path, (int)'/');
            int dir_len = 0;
            if (slash != NULL) {
                const size_t dir = strlen(path) - strlen(slash);
                dir_len = (int)dir;
            }
            if ((slash == NULL) || (strncmp(crane, "/", 1U) == 0)) {
                (void)snprintf(ps.crane_path, sizeof(ps.crane_path), "%s", crane);
            } else {
                (void)snprintf(ps.crane_path, sizeof(ps.crane_path), "%.*s/%s", dir_len, path, crane);
            }
            parse_text(&ps, CRANE_CFG_FILE_CRANE, ps.crane_path, NULL, ps.crane_path);
        }
        if (!ps.unreadable[CRANE_CFG_FILE_RUNTIME]) {
            check_required(&ps);
        }
        if (errors->count == 0U) {
            build(&ps, cfg);
        }
        st = (errors->count == 0U) ? CRANE_RT_OK : CRANE_RT_E_CONFIG;
    }
    return st;
}

crane_rt_status_t crane_config_range(const char *section, const char *name, double *min, double *max)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((section == NULL) || (name == NULL) || (min == NULL) || (max == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        const int32_t i = find_key(section, name, CRANE_CFG_FILE_RUNTIME);
        if ((i < 0) || (KEYS[i].type == CRANE_CFG_T_STR)) {
            st = CRANE_RT_E_CONFIG;
        } else {
            *min = KEYS[i].min;
            *max = KEYS[i].max;
        }
    }
    return st;
}
