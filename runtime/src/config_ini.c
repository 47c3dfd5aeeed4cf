/*
 * The INI reader of the runtime's configuration (config_ini.h): inih does the INI syntax, this file
 * checks every key against the generated schema table into the caller's parse_t.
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

#include "config_ini.h"

void crane_cfg_error(parse_t *ps, const char *fmt, ...)
{
    if (ps->errors->count < CRANE_CFG_ERRORS_MAX) {
        va_list ap; /* cppcheck-suppress misra-c2012-17.1 ; the one variadic formatter of the diagnostics, at start-up only */
        va_start(ap, fmt); /* cppcheck-suppress misra-c2012-17.1 ; the one variadic formatter of the diagnostics, at start-up only */
        (void)vsnprintf(ps->errors->text[ps->errors->count], CRANE_CFG_ERROR_LEN, fmt, ap);
        va_end(ap); /* cppcheck-suppress misra-c2012-17.1 ; the one variadic formatter of the diagnostics, at start-up only */
    }
    ps->errors->count++;
}

int32_t crane_cfg_find_key(const char *section, const char *name, crane_cfg_file_t file)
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
    const int32_t i = crane_cfg_find_key(section, name, ps->file);
    if (i < 0) {
        if (!section_known(section, ps->file)) {
            crane_cfg_error(ps, "%s:%d: unknown section [%s] (key %s)", ps->name, (int)ps->lineno, section, name);
        } else {
            crane_cfg_error(ps, "%s:%d: unknown key %s in [%s]", ps->name, (int)ps->lineno, name, section);
        }
    } else if (ps->seen[i]) {
        crane_cfg_error(ps, "%s:%d: duplicate key [%s] %s (first set on line %d)", ps->name, (int)ps->lineno, section,
                  name, (int)ps->line[i]);
    } else {
        const key_t_ *k = &KEYS[i];
        ps->seen[i] = true;
        ps->line[i] = ps->lineno;
        ps->file_name[i] = ps->name;
        if (k->type == CRANE_CFG_T_STR) {
            if (strlen(value) >= STR_LEN) {
                crane_cfg_error(ps, "%s:%d: [%s] %s: value longer than %u characters", ps->name, (int)ps->lineno,
                          section, name, STR_LEN - 1U);
            } else if ((k->choices != NULL) && !choice_ok(k->choices, value)) {
                crane_cfg_error(ps, "%s:%d: [%s] %s = '%s': allowed %s", ps->name, (int)ps->lineno, section, name,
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
                crane_cfg_error(ps, "%s:%d: [%s] %s = '%s': %s; allowed [%g, %g] %s%s", ps->name, (int)ps->lineno,
                          section, name, value, why, k->min, k->max, k->unit,
                          (k->type == CRANE_CFG_T_NUM_AUTO) ? " or auto" : "");
            } else if ((x < k->min) || (x > k->max)) {
                crane_cfg_error(ps, "%s:%d: [%s] %s = %g outside the allowed range [%g, %g] %s%s", ps->name,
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
    crane_cfg_error(ps, "%s:%d: line longer than %d characters", ps->name, (int)ps->lineno, num - 2);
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
static bool crane_cfg_read_file(parse_t *ps, const char *path)
{
    bool ok = false;
    const int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    struct stat sb;
    if (fd < 0) {
        crane_cfg_error(ps, "%s: cannot open (%s): %s", path, strerror(errno), open_hint(ps->file)); /* cppcheck-suppress misra-c2012-22.10 ; errno of the failed POSIX open() */
    } else if ((fstat(fd, &sb) != 0) || !S_ISREG(sb.st_mode)) {
        crane_cfg_error(ps, "%s: not a regular file", path);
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
            crane_cfg_error(ps, "%s: read error", path);
        } else if (len > (size_t)CFG_FILE_MAX) {
            crane_cfg_error(ps, "%s: larger than %d bytes", path, CFG_FILE_MAX);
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
                crane_cfg_error(ps, "%s:%d: NUL byte in the file", path, line);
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

void crane_cfg_parse_text(parse_t *ps, crane_cfg_file_t file, const char *name, const char *text, const char *path)
{
    int rc = 0;
    bool ok = true;
    ps->file = file;
    ps->name = name;
    ps->lineno = 0;
    ps->text = text;
    if (path != NULL) {
        ok = crane_cfg_read_file(ps, path);
        ps->text = ps->file_text;
    }
    if (ok) {
        rc = ini_parse_stream(&string_reader, ps, &handler, ps);
    } else {
        ps->unreadable[file] = true;
    }
    if (rc > 0) {
        crane_cfg_error(ps, "%s:%d: INI syntax error", name, rc);
    }
}

double crane_cfg_val(const parse_t *ps, key_id_t k)
{
    return ps->num[k];
}

const char *crane_cfg_sval(const parse_t *ps, key_id_t k)
{
    return ps->str[k];
}

/* Copies a validated string (build() reports the ones that do not fit). */
/* Every key starts at its schema default: numbers (the DBC's node IDs included) and strings. */
void crane_cfg_reset(parse_t *ps, crane_config_errors_t *errors)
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
void crane_cfg_check_required(parse_t *ps)
{
    int32_t i;
    const crane_cfg_machine_t machine = (strcmp(crane_cfg_sval(ps, CRANE_CFG_KEY_KIND), "harbour") != 0)
                                            ? CRANE_CFG_MACHINE_BRIDGE : CRANE_CFG_MACHINE_HARBOUR;
    for (i = 0; i < (int32_t)K_COUNT; i++) {
        const key_t_ *k = &KEYS[i];
        const bool needed = (k->default_kind == CRANE_CFG_DEF_REQUIRED) &&
                            ((k->machine == CRANE_CFG_MACHINE_ANY) || (k->machine == machine));
        if (needed && !ps->seen[i] && !ps->unreadable[k->file]) {
            crane_cfg_error(ps, "%s: missing key [%s] %s (required)",
                      (k->file == CRANE_CFG_FILE_CRANE) ? "crane file" : "runtime file", k->section, k->name);
        }
    }
}

