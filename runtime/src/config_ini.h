/*
 * The INI reader of the runtime's configuration (internal, not installed): inih does the syntax,
 * config_ini.c checks each key against the generated schema table (name, type, unit, range,
 * choices) into a parse_t; config.c builds the configuration from it and checks across keys.
 */
#ifndef CRANERUNTIME_CONFIG_INI_H
#define CRANERUNTIME_CONFIG_INI_H

#include <stdbool.h>
#include <stdint.h>

#include "craneruntime/config.h"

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


/* Collects one formatted error (at most CRANE_CFG_ERRORS_MAX; the rest are counted as dropped). */
void crane_cfg_error(parse_t *ps, const char *fmt, ...);
/* The row of (file, section, name) in the key table, or -1. */
int32_t crane_cfg_find_key(const char *section, const char *name, crane_cfg_file_t file);
/* Every key at its schema default, no errors. */
void crane_cfg_reset(parse_t *ps, crane_config_errors_t *errors);
/* Parses text (or, with path, the file read whole) as the given file; errors name file:line. */
void crane_cfg_parse_text(parse_t *ps, crane_cfg_file_t file, const char *name, const char *text, const char *path);
/* An error for every required key that is missing (a file that could not be read has had its one). */
void crane_cfg_check_required(parse_t *ps);
/* The parsed (or default) value of a key. */
double crane_cfg_val(const parse_t *ps, key_id_t k);
const char *crane_cfg_sval(const parse_t *ps, key_id_t k);

#endif /* CRANERUNTIME_CONFIG_INI_H */
