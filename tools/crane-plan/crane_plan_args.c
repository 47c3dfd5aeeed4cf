/*
 * crane-plan argument handling (crane_plan_args.h): defaults, options, strict number parsing and
 * the one-line error reports. No I/O other than the streams it is given.
 */
#include "crane_plan_args.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "craneopt/defaults.h"

#define LINE_MAX_CHARS 512
static const char *const prog = "crane-plan";

size_t crane_plan_options(crane_plan_args_t *a, crane_plan_option_t *o, size_t cap)
{
    crane_bridge_params_t *b = &a->machine.bridge;
    crane_harbour_params_t *h = &a->machine.harbour;
    crane_trajectory_request_t *r = &a->request;
    const crane_plan_option_t table[] = {
        {"xk", "xk", CRANE_PLAN_FOR_ALL, &r->xk, "horizontal displacement to the end point [m]"},
        {"zk", "zk", CRANE_PLAN_FOR_ALL, &r->zk, "vertical displacement to the end point [m], up positive"},
        {"x0", "x0", CRANE_PLAN_FOR_ALL, &r->x0, "measured start point, horizontal [m]"},
        {"z0", "z0", CRANE_PLAN_FOR_ALL, &r->z0, "measured start point, vertical [m]"},
        {"g", "g", CRANE_PLAN_FOR_ALL, &r->g, "gravity [m/s^2]"},
        {"dt", "dt", CRANE_PLAN_FOR_ALL, &a->dt, "output step [s]"},
        {"tc-min", "tc_min", CRANE_PLAN_FOR_ALL, &a->tc_min, "--tc auto: shortest tc searched [s]"},
        {"tc-max", "tc_max", CRANE_PLAN_FOR_ALL, &a->tc_max, "--tc auto: longest tc searched [s]"},
        {"margin", "margin", CRANE_PLAN_FOR_ALL, &a->margin,
         "--tc auto: fraction of every limit the plan may use, (0, 1] (the runtime's utilisation_margin)"},
        {"scan-period", "scan_period", CRANE_PLAN_FOR_ALL, &a->scan_period,
         "the runtime's scan period [s]: the rates are then its per-scan checks and the plan must pass "
         "every check of the runtime's phase entry; 0 = the check grid's"},
        {"max-hoist-accel", "hoist_accel", CRANE_PLAN_FOR_ALL, &a->hoist_accel,
         "with --scan-period: limit the rope speed's step per scan [m/s^2] (the runtime's hoist_accel), 0 = none"},
        {"zt", "zt", CRANE_PLAN_FOR_BRIDGE, &b->zt, "rope suspension (trolley) height [m]"},
        {"m1", "m1", CRANE_PLAN_FOR_BRIDGE, &b->m1, "trolley mass [kg]"},
        {"m", "m", CRANE_PLAN_FOR_BRIDGE, &b->m, "grab + cargo mass [kg]"},
        {"max-force", "drive_force", CRANE_PLAN_FOR_BRIDGE, &a->limits.max[CRANE_LIMIT_DRIVE_FORCE], "limit |F_d| [N]"},
        {"max-force-rate", "drive_force_rate", CRANE_PLAN_FOR_BRIDGE, &a->rates.max[CRANE_RATE_DRIVE_FORCE],
         "limit |dF_d/dt| per check step [N/s], 0 = none"},
        {"l1", "l1", CRANE_PLAN_FOR_HARBOUR, &h->l1, "jib length [m]"},
        {"l2", "l2", CRANE_PLAN_FOR_HARBOUR, &h->l2, "lever length [m]"},
        {"lc1", "lc1", CRANE_PLAN_FOR_HARBOUR, &h->lc1, "A to jib centre of gravity [m]"},
        {"lc2", "lc2", CRANE_PLAN_FOR_HARBOUR, &h->lc2, "B to lever centre of gravity [m]"},
        {"m1", "m1", CRANE_PLAN_FOR_HARBOUR, &h->m1, "jib mass [kg]"},
        {"m2", "m2", CRANE_PLAN_FOR_HARBOUR, &h->m2, "lever mass [kg]"},
        {"J_A", "J_A", CRANE_PLAN_FOR_HARBOUR, &h->J_A, "jib inertia about A [kg m^2]"},
        {"J_c2", "J_c2", CRANE_PLAN_FOR_HARBOUR, &h->J_c2, "lever inertia about its centre of gravity [kg m^2]"},
        {"x_A", "x_A", CRANE_PLAN_FOR_HARBOUR, &h->x_A, "jib pivot A, horizontal [m]"},
        {"z_A", "z_A", CRANE_PLAN_FOR_HARBOUR, &h->z_A, "jib pivot A, vertical [m]"},
        {"tip_height", "tip_height", CRANE_PLAN_FOR_HARBOUR, &h->tip_height, "level-luffing sheave height above A [m]"},
        {"m", "m", CRANE_PLAN_FOR_HARBOUR, &h->m, "grab + cargo mass [kg]"},
        {"phi_min", "phi_min", CRANE_PLAN_FOR_HARBOUR, &h->phi_min, "smallest jib angle [rad]"},
        {"phi_max", "phi_max", CRANE_PLAN_FOR_HARBOUR, &h->phi_max, "largest jib angle [rad]"},
        {"min_cos_gamma", "min_cos_gamma", CRANE_PLAN_FOR_HARBOUR, &h->min_cos_gamma, "singularity guard on |cos(phi-theta)|"},
        {"m_cw", "m_cw", CRANE_PLAN_FOR_HARBOUR, &h->m_cw, "counterweight mass on the jib's tail [kg] (0: none)"},
        {"l_cw", "l_cw", CRANE_PLAN_FOR_HARBOUR, &h->l_cw, "A to the counterweight, beyond A on the jib line [m]"},
        {"max-jib-torque", "jib_torque", CRANE_PLAN_FOR_HARBOUR, &a->limits.max[CRANE_LIMIT_JIB_TORQUE], "limit |M_A| [N m]"},
        {"max-lever-torque", "lever_torque", CRANE_PLAN_FOR_HARBOUR, &a->limits.max[CRANE_LIMIT_LEVER_TORQUE], "limit |M_B| [N m]"},
        {"max-torque-rate", "jib_torque_rate", CRANE_PLAN_FOR_HARBOUR, &a->rates.max[CRANE_RATE_JIB_TORQUE],
         "limit |dM_A/dt| and, unless --max-lever-torque-rate, |dM_B/dt| [N m/s], 0 = none"},
        {"max-lever-torque-rate", "lever_torque_rate", CRANE_PLAN_FOR_HARBOUR, &a->rates.max[CRANE_RATE_LEVER_TORQUE],
         "limit |dM_B/dt| [N m/s], 0 = none"},
        {"max-speed", "suspension_speed", CRANE_PLAN_FOR_ALL, &a->limits.max[CRANE_LIMIT_SUSPENSION_SPEED], "limit |xi'| trolley/sheave speed [m/s]"},
        {"max-accel", "suspension_accel", CRANE_PLAN_FOR_ALL, &a->limits.max[CRANE_LIMIT_SUSPENSION_ACCEL], "limit |xi''| [m/s^2]"},
        {"max-psi", "rope_angle", CRANE_PLAN_FOR_ALL, &a->limits.max[CRANE_LIMIT_ROPE_ANGLE], "limit |psi| [rad]"},
        {"max-hoist-speed", "hoist_speed", CRANE_PLAN_FOR_ALL, &a->limits.max[CRANE_LIMIT_HOIST_SPEED], "limit |l'| [m/s]"},
    };
    const crane_machine_kind_t kind = a->machine.kind;
    size_t n = 0;
    for (size_t i = 0; (i < (sizeof table / sizeof table[0])) && (n < cap); i++) {
        const crane_plan_scope_t s = table[i].scope;
        if ((s == CRANE_PLAN_FOR_ALL) || ((s == CRANE_PLAN_FOR_BRIDGE) && (kind == CRANE_MACHINE_BRIDGE)) ||
            ((s == CRANE_PLAN_FOR_HARBOUR) && (kind == CRANE_MACHINE_HARBOUR))) {
            o[n] = table[i];
            n++;
        }
    }
    return n;
}

void crane_plan_help(FILE *out)
{
    crane_plan_args_t a;
    crane_plan_option_t opts[CRANE_PLAN_MAX_OPTIONS];
    (void)fprintf(out, "usage: crane-plan bridge|harbour [--OPTION VALUE ...]\n\n"
                 "Plans one optimal transfer (seed paper phase I + II) and prints it.\n"
                 "  --tc SECONDS|auto     transfer time; auto = shortest within the limits\n"
                 "  --direction transfer|return  shape of the path: lift first, then travel at height\n"
                 "                        (vessel -> hopper), or travel at height, then lower\n"
                 "                        (hopper -> vessel). Either way the path starts at (x0, z0)\n"
                 "                        and moves by (xk, zk): the return of a cycle starts at the\n"
                 "                        hopper, --x0 XK --z0 ZK --xk -XK --zk -ZK.\n"
                 "  --format csv|json     per-tick CSV (default) or a JSON summary\n"
                 "  --programme paper|smooth  the paper's optimal path (default), or the smooth one whose\n"
                 "                        drive force and torques are continuous (docs/MATH.md)\n"
                 "  --lift paper|overlap|cruise  the paper's lift, done by tc/2 (default), or a lift window\n"
                 "                        [0, t_b] that overlaps the travel, chosen with tc (--tc auto);\n"
                 "                        cruise: the window's lift has a constant-speed arc\n"
                 "  --cruise-speed F      cruise: its speed as a share of the hoist limit, (0, 1] (0.95)\n"
                 "  --cruise-blend B      cruise, explicit --tc: each speed blend lasts B t_b, [0.02, 0.5]\n"
                 "  --time-unit S|auto    smooth: the cost's time unit theta [s] (1 = the paper's unit\n"
                 "                        weights); auto: --tc auto chooses it among 0.8 and 1\n"
                 "  --lift-fraction F     overlap: the window [0, F tc] (F in [0.25, 1]) instead of the\n"
                 "                        planner's choice; with an explicit --tc only\n"
                 "  --obstacles none|FILE polygons the payload (sway included) must clear by a margin;\n"
                 "                        default crane.ini's [MACHINE.obstacles]; FILE: lines\n"
                 "                        NAME = \"x1 z1, x2 z2, ..., x1 z1\" and clearance = METRES\n"
                 "  --limits enforce|report  a plan beyond a limit is refused with exit 2 naming the\n"
                 "                        limit (enforce, default), or printed with its utilisation\n"
                 "                        above 1 (report: for studies of the maths, never for a crane;\n"
                 "                        an end point within an obstacle is reported, not refused)\n"
                 "Rates are differences between ticks of the check grid (tc/2000) over its step; with\n"
                 "--scan-period P they are the runtime's per-scan checks: |step| / P between the ticks\n"
                 "k P the runtime sends, from the hold value 0 (as after the handover: a static torque's\n"
                 "first step is exempt), and --tc auto is the runtime's own search (0.01 s grid).\n"
                 "CSV rows: t = k dt on [0, tc) take the right-hand limit, the row at tc the left-hand one.\n"
                 "Defaults come from config/crane.ini. Numeric options:\n");
    for (int32_t k = 0; k < 2; k++) {
        const crane_machine_kind_t kind = (k == 0) ? CRANE_MACHINE_BRIDGE : CRANE_MACHINE_HARBOUR;
        (void)crane_default_machine(kind, &a.machine, &a.limits, &a.request);
        const size_t n = crane_plan_options(&a, opts, CRANE_PLAN_MAX_OPTIONS);
        (void)fprintf(out, " %s:\n", (k == 0) ? "bridge" : "harbour");
        for (size_t i = 0; i < n; i++) {
            (void)fprintf(out, "  --%-18s %s\n", opts[i].name, opts[i].help);
        }
    }
}

void crane_plan_fail_line(FILE *err, const char *msg)
{
    /* The message quotes argv text: escape what would break the one-line contract. */
    char line[4 * LINE_MAX_CHARS];
    size_t n = 0;
    for (const char *p = msg; (*p != '\0') && (n + 5U < sizeof line); p++) {
        const unsigned char c = (unsigned char)*p;
        if ((c < 0x20U) || (c == 0x7fU)) {
            (void)snprintf(&line[n], sizeof line - n, "\\x%02x", (unsigned)c);
            n += 4U;
        } else {
            line[n] = (char)c;
            n++;
        }
    }
    line[n] = '\0';
    (void)fprintf(err, "%s: %s\n", prog, line);
}

int crane_plan_usage_error(FILE *err, const char *fmt, const char *a, const char *b)
{
    char line[LINE_MAX_CHARS];
    (void)snprintf(line, sizeof line, fmt, a, b);
    crane_plan_fail_line(err, line);
    return CRANE_PLAN_EXIT_USAGE;
}

/* Strict number parsing: the whole token, finite. */
static int parse_number(FILE *err, const char *opt, const char *text, double *out)
{
    char *end = NULL;
    errno = 0;
    const double v = strtod(text, &end);
    int rc = 0;
    if ((end == text) || (*end != '\0')) {
        rc = crane_plan_usage_error(err, "--%s: '%s' is not a number", opt, text);
    } else if ((isnan(v) != 0) || (isinf(v) != 0) || (errno == ERANGE)) {
        rc = crane_plan_usage_error(err, "--%s: '%s' is not a finite number", opt, text);
    } else {
        *out = v;
    }
    return rc;
}

static const char *option_for_field(const crane_plan_option_t *opts, size_t n, const char *field)
{
    /* the shape options are parsed by name, not through the numeric table */
    static const char *const SHAPE_FIELDS[3][2] = {
        {"time_unit", "time-unit"}, {"cruise_blend", "cruise-blend"}, {"cruise_speed", "cruise-speed"}};
    const char *name = field;
    for (size_t i = 0; (field != NULL) && (i < 3U); i++) {
        if (strcmp(SHAPE_FIELDS[i][0], field) == 0) {
            name = SHAPE_FIELDS[i][1];
        }
    }
    for (size_t i = 0; (field != NULL) && (i < n); i++) {
        if (strcmp(opts[i].field, field) == 0) {
            name = opts[i].name;
            break;
        }
    }
    return name;
}

int crane_plan_report(const crane_plan_args_t *a, const char *what, crane_status_t st, const crane_diag_t *d,
                      FILE *err)
{
    crane_plan_option_t opts[CRANE_PLAN_MAX_OPTIONS];
    crane_plan_args_t copy = *a;
    const size_t n = crane_plan_options(&copy, opts, CRANE_PLAN_MAX_OPTIONS);
    char line[LINE_MAX_CHARS];
    if ((st == CRANE_E_INFEASIBLE) && (d->field != NULL) && (strcmp(d->field, "obstacle_clearance") == 0)) {
        (void)snprintf(line, sizeof line, "%s: infeasible: obstacle_clearance: the payload comes %.6g m closer to an "
                       "obstacle than its margin (--obstacles)", what, -d->value);
    } else if ((st == CRANE_E_INFEASIBLE) && (d->field != NULL)) {
        (void)snprintf(line, sizeof line, "%s: infeasible: limit --%s = %.6g exceeded (peak %.6g)", what,
                       option_for_field(opts, n, d->field), d->max, d->value);
    } else if (d->field != NULL) {
        (void)snprintf(line, sizeof line, "%s: --%s = %.9g: %s, allowed range [%.9g, %.9g]", what,
                       option_for_field(opts, n, d->field), d->value, crane_status_name(st), d->min, d->max);
    } else {
        (void)snprintf(line, sizeof line, "%s: %s", what, crane_status_name(st));
    }
    crane_plan_fail_line(err, line);
    return CRANE_PLAN_EXIT_USAGE;
}

int crane_plan_parse(int argc, char **argv, crane_plan_args_t *a, FILE *err)
{
    int rc = 0;
    crane_plan_option_t opts[CRANE_PLAN_MAX_OPTIONS];
    if (argc < 2) {
        crane_plan_fail_line(err, "missing machine: crane-plan bridge|harbour [--OPTION VALUE ...] (see --help)");
        return CRANE_PLAN_EXIT_USAGE;
    }
    if (strcmp(argv[1], "bridge") == 0) {
        (void)crane_default_machine(CRANE_MACHINE_BRIDGE, &a->machine, &a->limits, &a->request);
    } else if (strcmp(argv[1], "harbour") == 0) {
        (void)crane_default_machine(CRANE_MACHINE_HARBOUR, &a->machine, &a->limits, &a->request);
    } else {
        return crane_plan_usage_error(err, "unknown machine '%s' (expected bridge or harbour)%s", argv[1], "");
    }
    a->machine.harbour.g = a->request.g;
    a->dt = 0.01;
    a->tc_min = 2.0;
    a->tc_max = 120.0;
    a->tc_auto = false;
    a->json = false;
    a->programme = CRANE_PROGRAMME_PAPER;
    a->lift = CRANE_LIFT_PAPER;
    a->lift_fraction = 0.0;
    (void)crane_default_obstacles(a->machine.kind, &a->obstacles);
    {
        /* the names of the defaults: gen_config.py numbers crane.ini's non-empty keys in this order */
        static const char *const DEFAULT_NAMES[2] = {"coaming", "hopper_rim"};
        for (int32_t k = 0; k < CRANE_OBSTACLES_MAX; k++) {
            (void)snprintf(a->obstacle_names[k], sizeof a->obstacle_names[k], "%s",
                           (k < 2) ? DEFAULT_NAMES[k] : "obstacle");
        }
    }
    a->report_violation = false;
    a->scan_period = 0.0;
    a->margin = 1.0;
    a->hoist_accel = 0.0;
    a->time_unit = 0.0;
    a->time_unit_auto = false;
    a->cruise_speed = 0.0;
    a->cruise_blend = 0.0;
    for (int32_t i = 0; i < (int32_t)CRANE_RATE_COUNT; i++) {
        a->rates.max[i] = 0.0;
    }
    bool lever_rate_given = false;
    const size_t n = crane_plan_options(a, opts, CRANE_PLAN_MAX_OPTIONS);
    for (int i = 2; (i < argc) && (rc == 0); i += 2) {
        const char *arg = argv[i];
        if (strncmp(arg, "--", 2) != 0) {
            rc = crane_plan_usage_error(err, "unexpected argument '%s'%s", arg, "");
            break;
        }
        const char *name = arg + 2;
        if (i + 1 >= argc) {
            rc = crane_plan_usage_error(err, "--%s: missing value%s", name, "");
            break;
        }
        const char *val = argv[i + 1];
        if (strcmp(name, "tc") == 0) {
            if (strcmp(val, "auto") == 0) {
                a->tc_auto = true;
            } else {
                rc = parse_number(err, "tc", val, &a->request.tc);
            }
        } else if (strcmp(name, "direction") == 0) {
            if (strcmp(val, "transfer") == 0) {
                a->request.direction = CRANE_DIRECTION_TO_HOPPER;
            } else if (strcmp(val, "return") == 0) {
                a->request.direction = CRANE_DIRECTION_TO_VESSEL;
            } else {
                rc = crane_plan_usage_error(err, "--direction: '%s' is not one of transfer, return%s", val, "");
            }
        } else if (strcmp(name, "programme") == 0) {
            if (strcmp(val, "paper") == 0) {
                a->programme = CRANE_PROGRAMME_PAPER;
            } else if (strcmp(val, "smooth") == 0) {
                a->programme = CRANE_PROGRAMME_SMOOTH;
            } else {
                rc = crane_plan_usage_error(err, "--programme: '%s' is not one of paper, smooth%s", val, "");
            }
        } else if (strcmp(name, "lift") == 0) {
            if (strcmp(val, "paper") == 0) {
                a->lift = CRANE_LIFT_PAPER;
            } else if (strcmp(val, "overlap") == 0) {
                a->lift = CRANE_LIFT_OVERLAP;
            } else if (strcmp(val, "cruise") == 0) {
                a->lift = CRANE_LIFT_CRUISE;
            } else {
                rc = crane_plan_usage_error(err, "--lift: '%s' is not one of paper, overlap, cruise%s", val, "");
            }
        } else if (strcmp(name, "time-unit") == 0) {
            if (strcmp(val, "auto") == 0) {
                a->time_unit_auto = true;
            } else {
                rc = parse_number(err, "time-unit", val, &a->time_unit);
            }
        } else if (strcmp(name, "cruise-speed") == 0) {
            rc = parse_number(err, "cruise-speed", val, &a->cruise_speed);
        } else if (strcmp(name, "cruise-blend") == 0) {
            rc = parse_number(err, "cruise-blend", val, &a->cruise_blend);
        } else if (strcmp(name, "lift-fraction") == 0) {
            rc = parse_number(err, "lift-fraction", val, &a->lift_fraction);
        } else if (strcmp(name, "obstacles") == 0) {
            if (strcmp(val, "none") == 0) {
                a->obstacles.count = 0;
            } else {
                rc = crane_plan_read_obstacles(val, a, err);
            }
        } else if (strcmp(name, "limits") == 0) {
            if (strcmp(val, "enforce") == 0) {
                a->report_violation = false;
            } else if (strcmp(val, "report") == 0) {
                a->report_violation = true;
            } else {
                rc = crane_plan_usage_error(err, "--limits: '%s' is not one of enforce, report%s", val, "");
            }
        } else if (strcmp(name, "format") == 0) {
            if (strcmp(val, "csv") == 0) {
                a->json = false;
            } else if (strcmp(val, "json") == 0) {
                a->json = true;
            } else {
                rc = crane_plan_usage_error(err, "--format: '%s' is not one of csv, json%s", val, "");
            }
        } else {
            size_t k = 0;
            while ((k < n) && (strcmp(opts[k].name, name) != 0)) {
                k++;
            }
            if (k == n) {
                rc = crane_plan_usage_error(err, "unknown option --%s for this machine (see --help)%s", name, "");
            } else {
                rc = parse_number(err, name, val, opts[k].target);
                lever_rate_given = lever_rate_given || (opts[k].target == &a->rates.max[CRANE_RATE_LEVER_TORQUE]);
            }
        }
    }
    a->machine.harbour.g = a->request.g;
    if (!lever_rate_given) {
        a->rates.max[CRANE_RATE_LEVER_TORQUE] = a->rates.max[CRANE_RATE_JIB_TORQUE];
    }
    if ((rc == 0) && !((a->margin > 0.0) && (a->margin <= 1.0))) {
        char v[32];
        (void)snprintf(v, sizeof v, "%g", a->margin);
        rc = crane_plan_usage_error(err, "--margin = %s: out of range, allowed range %s", v, "(0, 1]");
    }
    if ((rc == 0) && (a->hoist_accel < 0.0)) {
        char v[32];
        (void)snprintf(v, sizeof v, "%g", a->hoist_accel);
        rc = crane_plan_usage_error(err, "--max-hoist-accel = %s: negative, allowed range %s", v, "[0, inf) m/s^2");
    }
    if ((rc == 0) && ((a->dt < CRANE_PLAN_DT_MIN) || (a->dt > CRANE_PLAN_DT_MAX))) {
        char lo[32];
        char hi[32];
        (void)snprintf(lo, sizeof lo, "%g", a->dt);
        (void)snprintf(hi, sizeof hi, "[%g, %g]", CRANE_PLAN_DT_MIN, CRANE_PLAN_DT_MAX);
        rc = crane_plan_usage_error(err, "--dt = %s: out of range, allowed range %s", lo, hi);
    }
    return rc;
}

int crane_plan_report_obstacles(const crane_plan_args_t *a, crane_status_t st, const crane_diag_t *d, FILE *err)
{
    char line[LINE_MAX_CHARS];
    const char *field = (d->field != NULL) ? d->field : "obstacles";
    const char *name = "";
    /* "obstacle[K]...." names the K-th polygon: print its key as well */
    if ((strncmp(field, "obstacle[", 9) == 0) && (field[9] >= '0') && (field[9] < (char)('0' + CRANE_OBSTACLES_MAX))) {
        name = a->obstacle_names[field[9] - '0'];
    }
    (void)snprintf(line, sizeof line, "--obstacles: %s%s%s%s = %.9g: %s, allowed range [%.9g, %.9g]", field,
                   (name[0] != '\0') ? " ('" : "", name, (name[0] != '\0') ? "')" : "", d->value, crane_status_name(st),
                   d->min, d->max);
    crane_plan_fail_line(err, line);
    return CRANE_PLAN_EXIT_USAGE;
}

/* Trims blanks in place; returns the start. */
static char *trim(char *s)
{
    char *b = s;
    while ((*b == ' ') || (*b == '\t')) {
        b++;
    }
    size_t n = strlen(b);
    while ((n > 0U) && ((b[n - 1U] == ' ') || (b[n - 1U] == '\t') || (b[n - 1U] == '\r') || (b[n - 1U] == '\n'))) {
        b[n - 1U] = '\0';
        n--;
    }
    return b;
}

static int file_error(FILE *err, const char *path, int line, const char *msg, const char *what)
{
    char where[LINE_MAX_CHARS];
    (void)snprintf(where, sizeof where, "--obstacles %.200s:%d: %.200s", path, line, msg);
    return crane_plan_usage_error(err, "%s%s", where, what);
}

/* "x1 z1, x2 z2, ..." (optionally quoted) into p; 0 or a message. */
static const char *parse_polygon(char *text, crane_polygon_t *p)
{
    const char *msg = NULL;
    char *t = trim(text);
    size_t n = strlen(t);
    if ((n >= 2U) && (t[0] == '"') && (t[n - 1U] == '"')) {
        t[n - 1U] = '\0';
        t++;
    }
    p->count = 0;
    char *cursor = t;
    while ((msg == NULL) && (cursor != NULL)) {
        char *comma = strchr(cursor, ',');
        if (comma != NULL) {
            *comma = '\0';
        }
        char *end = NULL;
        errno = 0;
        const double x = strtod(cursor, &end);
        char *end2 = NULL;
        const double z = (end != cursor) ? strtod(end, &end2) : 0.0;
        if ((end == cursor) || (end2 == end) || (*trim(end2) != '\0') || (errno == ERANGE) || !isfinite(x) || !isfinite(z)) {
            msg = "a point is not 'x z' (two finite numbers)";
        } else if (p->count >= CRANE_OBSTACLE_POINTS_MAX) {
            msg = "too many points (at most 9: 8 vertices and the first again)";
        } else {
            p->x[p->count] = (crane_real_t)x;
            p->z[p->count] = (crane_real_t)z;
            p->count++;
        }
        cursor = (comma != NULL) ? (comma + 1) : NULL;
    }
    return msg;
}

int crane_plan_read_obstacles(const char *path, crane_plan_args_t *a, FILE *err)
{
    FILE *f = fopen(path, "r");
    int rc = 0;
    if (f == NULL) {
        return crane_plan_usage_error(err, "--obstacles: cannot read '%s': %s", path, strerror(errno));
    }
    char buf[LINE_MAX_CHARS];
    int line = 0;
    a->obstacles.count = 0;
    a->obstacles.clearance = 0.0;
    while ((rc == 0) && (fgets(buf, sizeof buf, f) != NULL)) {
        line++;
        char *s = trim(buf);
        if ((s[0] == '\0') || (s[0] == ';') || (s[0] == '#') || (s[0] == '[')) {
            continue;
        }
        char *eq = strchr(s, '=');
        if (eq == NULL) {
            rc = file_error(err, path, line, "expected NAME = VALUE", "");
            break;
        }
        *eq = '\0';
        char *key = trim(s);
        char *val = eq + 1;
        char *comment = strchr(val, ';');
        if (comment != NULL) {
            *comment = '\0';
        }
        if (strcmp(key, "clearance") == 0) {
            char *end = NULL;
            const double c = strtod(trim(val), &end);
            if ((end == val) || (*trim(end) != '\0') || !isfinite(c)) {
                rc = file_error(err, path, line, "clearance is not a number", "");
            } else {
                a->obstacles.clearance = (crane_real_t)c;
            }
        } else if (a->obstacles.count >= CRANE_OBSTACLES_MAX) {
            rc = file_error(err, path, line, "too many obstacles (at most 4): ", key);
        } else {
            const int32_t k = a->obstacles.count;
            const char *msg = parse_polygon(val, &a->obstacles.polygon[k]);
            if (msg != NULL) {
                char what[LINE_MAX_CHARS];
                (void)snprintf(what, sizeof what, "%.64s: %.100s", key, msg);
                rc = file_error(err, path, line, what, "");
            } else {
                (void)snprintf(a->obstacle_names[k], sizeof a->obstacle_names[k], "%s", key);
                a->obstacles.count++;
            }
        }
    }
    (void)fclose(f);
    return rc;
}
