/*
 * crane_plan_args.h - the argument handling of crane-plan, split from its main so that it can be
 * fuzzed (fuzz/fuzz_crane_plan_args.c) and unit-tested without running a process.
 *
 * Contract (tests/cli/test_cli_errors.sh): invalid input of any kind gives exit status 2
 * (CRANE_PLAN_EXIT_USAGE), nothing on the output stream and exactly one line on the error stream,
 * naming the parameter and, where there is one, its range. Control characters of the user's text
 * are escaped (\xNN) in that line, so that it stays one line whatever argv holds.
 */
#ifndef CRANE_PLAN_ARGS_H
#define CRANE_PLAN_ARGS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "craneopt/planner.h"
#include "craneopt/status.h"

#define CRANE_PLAN_EXIT_USAGE 2
#define CRANE_PLAN_DT_MIN 1e-4
#define CRANE_PLAN_DT_MAX 1.0
#define CRANE_PLAN_MAX_OPTIONS 64U
/* --time-unit auto: the time units [s] the search tries (docs/BENCHMARKS.md, the time-optimal section) */
#define CRANE_PLAN_TIME_UNITS {0.8, 1.0, 0.0, 0.0}

typedef enum { CRANE_PLAN_FOR_ALL, CRANE_PLAN_FOR_BRIDGE, CRANE_PLAN_FOR_HARBOUR } crane_plan_scope_t;

/* One numeric option: its name on the command line is "--" + name; `field` is the library's
 * diagnostic name for it, so library errors are reported under the option the user typed. */
typedef struct {
    const char *name;
    const char *field;
    crane_plan_scope_t scope;
    double *target;
    const char *help;
} crane_plan_option_t;

typedef struct {
    crane_machine_t machine;
    crane_limits_t limits;
    crane_rate_limits_t rates;      /**< setpoint-rate limits, 0 = none (the default) */
    crane_programme_t programme;    /**< --programme paper|smooth */
    crane_lift_t lift;              /**< --lift paper|overlap */
    double lift_fraction;           /**< --lift-fraction: t_b / tc of the overlap, 0 = chosen by the planner */
    crane_obstacles_t obstacles;    /**< --obstacles none|FILE; crane.ini's by default */
    char obstacle_names[CRANE_OBSTACLES_MAX][32]; /**< their keys (coaming, hopper_rim, ...) */
    crane_trajectory_request_t request;
    double dt;
    double tc_min;
    double tc_max;
    bool tc_auto;
    bool json;
    bool report_violation; /**< --limits report: print a plan beyond a limit (exit 0) instead of refusing it */
    double scan_period;    /**< --scan-period: the runtime's scan period [s]; 0 = lib's grid check only */
    double margin;         /**< --margin: fraction of every limit a --tc auto plan may use (1 = none) */
    double hoist_accel;    /**< --max-hoist-accel: the runtime's rope speed rate limit [m/s^2], 0 = none */
    double time_unit;      /**< --time-unit: the smooth cost's time unit theta [s], 0 = 1 s (the unit weights) */
    bool time_unit_auto;   /**< --time-unit auto: --tc auto also chooses theta among CRANE_PLAN_TIME_UNITS */
    double cruise_speed;   /**< --cruise-speed: the cruise lift's speed as a share of the hoist limit, 0 = lib's 0.95 */
    double cruise_blend;   /**< --cruise-blend: t_a / t_b of the cruise lift with an explicit --tc */
} crane_plan_args_t;

/** The numeric options of a->machine.kind, pointing into *a; at most cap. Returns the count. */
size_t crane_plan_options(crane_plan_args_t *a, crane_plan_option_t *o, size_t cap);

/** The --help text. */
void crane_plan_help(FILE *out);

/**
 * Parses argv[1..argc-1] (machine, then --OPTION VALUE pairs) into *a, starting from the library's
 * defaults. Returns 0, or CRANE_PLAN_EXIT_USAGE after writing exactly one line to err.
 * (--help is the caller's: it is not a parse error.)
 */
int crane_plan_parse(int argc, char **argv, crane_plan_args_t *a, FILE *err);

/** One error line "crane-plan: MSG" (control characters escaped). */
void crane_plan_fail_line(FILE *err, const char *msg);

/** fmt with two %s, as one error line; returns CRANE_PLAN_EXIT_USAGE. */
int crane_plan_usage_error(FILE *err, const char *fmt, const char *a, const char *b);

/** One error line for an obstacle validation failure, naming the obstacle by its key; returns 2. */
int crane_plan_report_obstacles(const crane_plan_args_t *a, crane_status_t st, const crane_diag_t *d, FILE *err);

/**
 * Reads an obstacle file: lines `NAME = "x1 z1, x2 z2, ..., x1 z1"` (one closed polygon each, at most
 * CRANE_OBSTACLES_MAX) and `clearance = METRES`, with crane.ini's comments (; #) and optional
 * [section] lines, i.e. crane.ini's [MACHINE.obstacles] section is such a file. Returns 0, or
 * CRANE_PLAN_EXIT_USAGE after one error line naming the file, the line and the field.
 */
int crane_plan_read_obstacles(const char *path, crane_plan_args_t *a, FILE *err);

/** One error line for a library failure, naming the option and its allowed range; returns 2. */
int crane_plan_report(const crane_plan_args_t *a, const char *what, crane_status_t st, const crane_diag_t *d,
                      FILE *err);

#endif /* CRANE_PLAN_ARGS_H */
