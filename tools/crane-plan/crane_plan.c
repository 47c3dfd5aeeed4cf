/*
 * crane-plan: the offline planning tool used at commissioning.
 *
 *   crane-plan bridge|harbour [--OPTION VALUE ...]
 *
 * Plans one transfer with the library's defaults (config/crane.ini) overridden by the options,
 * and prints the per-tick profile as CSV or a JSON summary. Invalid input of any kind exits with
 * status 2, prints nothing on stdout and one line on stderr naming the parameter and its range.
 * The whole profile is computed and checked before the first byte goes to stdout.
 */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "craneopt/defaults.h"
#include "craneopt/planner.h"

#define EXIT_USAGE 2
#define DT_MIN 1e-4
#define DT_MAX 1.0
#define MAX_ROWS 2000000L
#define CHECK_INTERVALS 2000
#define TC_TOLERANCE 1e-3

typedef enum { FOR_ALL, FOR_BRIDGE, FOR_HARBOUR } scope_t;

/* One numeric option: its name on the command line is "--" + name; `field` is the library's
 * diagnostic name for it, so library errors are reported under the option the user typed. */
typedef struct {
    const char *name;
    const char *field;
    scope_t scope;
    double *target;
    const char *help;
} option_t;

typedef struct {
    crane_machine_t machine;
    crane_limits_t limits;
    crane_trajectory_request_t request;
    double dt;
    double tc_min;
    double tc_max;
    bool tc_auto;
    bool json;
} plan_args_t;

static const char *prog = "crane-plan";

static void fail_line(const char *msg)
{
    (void)fprintf(stderr, "%s: %s\n", prog, msg);
}

static int usage_error(const char *fmt, const char *a, const char *b)
{
    char line[512];
    (void)snprintf(line, sizeof line, fmt, a, b);
    fail_line(line);
    return EXIT_USAGE;
}

static size_t build_options(plan_args_t *a, option_t *o, size_t cap)
{
    crane_bridge_params_t *b = &a->machine.bridge;
    crane_harbour_params_t *h = &a->machine.harbour;
    crane_trajectory_request_t *r = &a->request;
    const option_t table[] = {
        {"xk", "xk", FOR_ALL, &r->xk, "horizontal displacement to the end point [m]"},
        {"zk", "zk", FOR_ALL, &r->zk, "vertical displacement to the end point [m], up positive"},
        {"x0", "x0", FOR_ALL, &r->x0, "measured start point, horizontal [m]"},
        {"z0", "z0", FOR_ALL, &r->z0, "measured start point, vertical [m]"},
        {"g", "g", FOR_ALL, &r->g, "gravity [m/s^2]"},
        {"dt", "dt", FOR_ALL, &a->dt, "output step [s]"},
        {"tc-min", "tc_min", FOR_ALL, &a->tc_min, "--tc auto: shortest tc searched [s]"},
        {"tc-max", "tc_max", FOR_ALL, &a->tc_max, "--tc auto: longest tc searched [s]"},
        {"zt", "zt", FOR_BRIDGE, &b->zt, "rope suspension (trolley) height [m]"},
        {"m1", "m1", FOR_BRIDGE, &b->m1, "trolley mass [kg]"},
        {"m", "m", FOR_BRIDGE, &b->m, "grab + cargo mass [kg]"},
        {"max-force", "drive_force", FOR_BRIDGE, &a->limits.max[CRANE_LIMIT_DRIVE_FORCE], "limit |F_d| [N]"},
        {"l1", "l1", FOR_HARBOUR, &h->l1, "jib length [m]"},
        {"l2", "l2", FOR_HARBOUR, &h->l2, "lever length [m]"},
        {"lc1", "lc1", FOR_HARBOUR, &h->lc1, "A to jib centre of gravity [m]"},
        {"lc2", "lc2", FOR_HARBOUR, &h->lc2, "B to lever centre of gravity [m]"},
        {"m1", "m1", FOR_HARBOUR, &h->m1, "jib mass [kg]"},
        {"m2", "m2", FOR_HARBOUR, &h->m2, "lever mass [kg]"},
        {"J_A", "J_A", FOR_HARBOUR, &h->J_A, "jib inertia about A [kg m^2]"},
        {"J_c2", "J_c2", FOR_HARBOUR, &h->J_c2, "lever inertia about its centre of gravity [kg m^2]"},
        {"x_A", "x_A", FOR_HARBOUR, &h->x_A, "jib pivot A, horizontal [m]"},
        {"z_A", "z_A", FOR_HARBOUR, &h->z_A, "jib pivot A, vertical [m]"},
        {"tip_height", "tip_height", FOR_HARBOUR, &h->tip_height, "level-luffing sheave height above A [m]"},
        {"m", "m", FOR_HARBOUR, &h->m, "grab + cargo mass [kg]"},
        {"phi_min", "phi_min", FOR_HARBOUR, &h->phi_min, "smallest jib angle [rad]"},
        {"phi_max", "phi_max", FOR_HARBOUR, &h->phi_max, "largest jib angle [rad]"},
        {"min_cos_gamma", "min_cos_gamma", FOR_HARBOUR, &h->min_cos_gamma, "singularity guard on |cos(phi-theta)|"},
        {"max-jib-torque", "jib_torque", FOR_HARBOUR, &a->limits.max[CRANE_LIMIT_JIB_TORQUE], "limit |M_A| [N m]"},
        {"max-lever-torque", "lever_torque", FOR_HARBOUR, &a->limits.max[CRANE_LIMIT_LEVER_TORQUE], "limit |M_B| [N m]"},
        {"max-speed", "suspension_speed", FOR_ALL, &a->limits.max[CRANE_LIMIT_SUSPENSION_SPEED], "limit |xi'| trolley/sheave speed [m/s]"},
        {"max-accel", "suspension_accel", FOR_ALL, &a->limits.max[CRANE_LIMIT_SUSPENSION_ACCEL], "limit |xi''| [m/s^2]"},
        {"max-psi", "rope_angle", FOR_ALL, &a->limits.max[CRANE_LIMIT_ROPE_ANGLE], "limit |psi| [rad]"},
        {"max-hoist-speed", "hoist_speed", FOR_ALL, &a->limits.max[CRANE_LIMIT_HOIST_SPEED], "limit |l'| [m/s]"},
    };
    const crane_machine_kind_t kind = a->machine.kind;
    size_t n = 0;
    for (size_t i = 0; (i < (sizeof table / sizeof table[0])) && (n < cap); i++) {
        const scope_t s = table[i].scope;
        if ((s == FOR_ALL) || ((s == FOR_BRIDGE) && (kind == CRANE_MACHINE_BRIDGE)) ||
            ((s == FOR_HARBOUR) && (kind == CRANE_MACHINE_HARBOUR))) {
            o[n] = table[i];
            n++;
        }
    }
    return n;
}

static void print_help(void)
{
    plan_args_t a;
    option_t opts[64];
    (void)printf("usage: crane-plan bridge|harbour [--OPTION VALUE ...]\n\n"
                 "Plans one optimal transfer (seed paper phase I + II) and prints it.\n"
                 "  --tc SECONDS|auto     transfer time; auto = shortest within the limits\n"
                 "  --direction transfer|return  shape of the path: lift first, then travel at height\n"
                 "                        (vessel -> hopper), or travel at height, then lower\n"
                 "                        (hopper -> vessel). Either way the path starts at (x0, z0)\n"
                 "                        and moves by (xk, zk): the return of a cycle starts at the\n"
                 "                        hopper, --x0 XK --z0 ZK --xk -XK --zk -ZK.\n"
                 "  --format csv|json     per-tick CSV (default) or a JSON summary\n"
                 "CSV rows: t = k dt on [0, tc) take the right-hand limit, the row at tc the left-hand one.\n"
                 "Defaults come from config/crane.ini. Numeric options:\n");
    for (int32_t k = 0; k < 2; k++) {
        const crane_machine_kind_t kind = (k == 0) ? CRANE_MACHINE_BRIDGE : CRANE_MACHINE_HARBOUR;
        (void)crane_default_machine(kind, &a.machine, &a.limits, &a.request);
        const size_t n = build_options(&a, opts, 64);
        (void)printf(" %s:\n", (k == 0) ? "bridge" : "harbour");
        for (size_t i = 0; i < n; i++) {
            (void)printf("  --%-18s %s\n", opts[i].name, opts[i].help);
        }
    }
}

/* Strict number parsing: the whole token, finite. */
static int parse_number(const char *opt, const char *text, double *out)
{
    char *end = NULL;
    errno = 0;
    const double v = strtod(text, &end);
    int rc = 0;
    if ((end == text) || (*end != '\0')) {
        rc = usage_error("--%s: '%s' is not a number", opt, text);
    } else if ((isnan(v) != 0) || (isinf(v) != 0) || (errno == ERANGE)) {
        rc = usage_error("--%s: '%s' is not a finite number", opt, text);
    } else {
        *out = v;
    }
    return rc;
}

static const char *option_for_field(const option_t *opts, size_t n, const char *field)
{
    const char *name = field;
    for (size_t i = 0; (field != NULL) && (i < n); i++) {
        if (strcmp(opts[i].field, field) == 0) {
            name = opts[i].name;
            break;
        }
    }
    return name;
}

/* One stderr line for a library failure, naming the option and its allowed range. */
static int report(const plan_args_t *a, const char *what, crane_status_t st, const crane_diag_t *d)
{
    option_t opts[64];
    plan_args_t copy = *a;
    const size_t n = build_options(&copy, opts, 64);
    char line[512];
    if ((st == CRANE_E_INFEASIBLE) && (d->field != NULL)) {
        (void)snprintf(line, sizeof line, "%s: infeasible: limit --%s = %.6g exceeded (peak %.6g)", what,
                       option_for_field(opts, n, d->field), d->max, d->value);
    } else if (d->field != NULL) {
        (void)snprintf(line, sizeof line, "%s: --%s = %.9g: %s, allowed range [%.9g, %.9g]", what,
                       option_for_field(opts, n, d->field), d->value, crane_status_name(st), d->min, d->max);
    } else {
        (void)snprintf(line, sizeof line, "%s: %s", what, crane_status_name(st));
    }
    fail_line(line);
    return EXIT_USAGE;
}

static int parse_args(int argc, char **argv, plan_args_t *a)
{
    int rc = 0;
    option_t opts[64];
    if (strcmp(argv[1], "bridge") == 0) {
        (void)crane_default_machine(CRANE_MACHINE_BRIDGE, &a->machine, &a->limits, &a->request);
    } else if (strcmp(argv[1], "harbour") == 0) {
        (void)crane_default_machine(CRANE_MACHINE_HARBOUR, &a->machine, &a->limits, &a->request);
    } else {
        return usage_error("unknown machine '%s' (expected bridge or harbour)%s", argv[1], "");
    }
    a->machine.harbour.g = a->request.g;
    a->dt = 0.01;
    a->tc_min = 2.0;
    a->tc_max = 120.0;
    a->tc_auto = false;
    a->json = false;
    const size_t n = build_options(a, opts, 64);
    bool seen_tc = false;
    for (int i = 2; (i < argc) && (rc == 0); i += 2) {
        const char *arg = argv[i];
        if (strncmp(arg, "--", 2) != 0) {
            rc = usage_error("unexpected argument '%s'%s", arg, "");
            break;
        }
        const char *name = arg + 2;
        if (i + 1 >= argc) {
            rc = usage_error("--%s: missing value%s", name, "");
            break;
        }
        const char *val = argv[i + 1];
        if (strcmp(name, "tc") == 0) {
            seen_tc = true;
            if (strcmp(val, "auto") == 0) {
                a->tc_auto = true;
            } else {
                rc = parse_number("tc", val, &a->request.tc);
            }
        } else if (strcmp(name, "direction") == 0) {
            if (strcmp(val, "transfer") == 0) {
                a->request.direction = CRANE_DIRECTION_TO_HOPPER;
            } else if (strcmp(val, "return") == 0) {
                a->request.direction = CRANE_DIRECTION_TO_VESSEL;
            } else {
                rc = usage_error("--direction: '%s' is not one of transfer, return%s", val, "");
            }
        } else if (strcmp(name, "format") == 0) {
            if (strcmp(val, "csv") == 0) {
                a->json = false;
            } else if (strcmp(val, "json") == 0) {
                a->json = true;
            } else {
                rc = usage_error("--format: '%s' is not one of csv, json%s", val, "");
            }
        } else {
            size_t k = 0;
            while ((k < n) && (strcmp(opts[k].name, name) != 0)) {
                k++;
            }
            if (k == n) {
                rc = usage_error("unknown option --%s for this machine (see --help)%s", name, "");
            } else {
                rc = parse_number(name, val, opts[k].target);
            }
        }
    }
    (void)seen_tc;
    a->machine.harbour.g = a->request.g;
    if ((rc == 0) && ((a->dt < DT_MIN) || (a->dt > DT_MAX))) {
        char lo[32];
        char hi[32];
        (void)snprintf(lo, sizeof lo, "%g", a->dt);
        (void)snprintf(hi, sizeof hi, "[%g, %g]", DT_MIN, DT_MAX);
        rc = usage_error("--dt = %s: out of range, allowed range %s", lo, hi);
    }
    return rc;
}

static void print_csv_header(crane_machine_kind_t kind)
{
    (void)fputs("t,x,xd,xdd,xddd,xdddd,z,zd,zdd,zddd,zdddd,psi,psid,psidd,S,Sd,xi,xid,xidd,l,ld,ldd", stdout);
    if (kind == CRANE_MACHINE_BRIDGE) {
        (void)fputs(",Fd\n", stdout);
    } else {
        (void)fputs(",phi,phid,phidd,theta,thetad,thetadd,M_A,M_B\n", stdout);
    }
}

static void print_csv_row(crane_machine_kind_t kind, double t, const crane_setpoint_t *s)
{
    const crane_payload_state_t *p = &s->payload;
    const crane_rope_state_t *r = (kind == CRANE_MACHINE_BRIDGE) ? &s->bridge.rope : &s->harbour.rope;
    (void)printf("%.17g", t);
    for (int32_t k = 0; k < 5; k++) { (void)printf(",%.17g", p->x[k]); }
    for (int32_t k = 0; k < 5; k++) { (void)printf(",%.17g", p->z[k]); }
    for (int32_t k = 0; k < 3; k++) { (void)printf(",%.17g", p->psi[k]); }
    (void)printf(",%.17g,%.17g", p->S[0], p->S[1]);
    for (int32_t k = 0; k < 3; k++) { (void)printf(",%.17g", r->xi[k]); }
    for (int32_t k = 0; k < 3; k++) { (void)printf(",%.17g", r->l[k]); }
    if (kind == CRANE_MACHINE_BRIDGE) {
        (void)printf(",%.17g\n", s->bridge.Fd);
    } else {
        const crane_harbour_setpoint_t *h = &s->harbour;
        (void)printf(",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", h->phi[0], h->phi[1], h->phi[2],
                     h->theta[0], h->theta[1], h->theta[2], h->M_A, h->M_B);
    }
}

/* Rows at t = k dt on [0, tc) (right limits) and a last row at tc (left limit). */
static long row_count(double tc, double dt)
{
    long n = (long)floor((tc / dt) + 1e-9);
    if (((double)n * dt) < (tc - 1e-9)) {
        n++;
    }
    return n + 1;
}

static double row_time(long k, long rows, double tc, double dt)
{
    return (k == (rows - 1)) ? tc : ((double)k * dt);
}

static void print_json(const plan_args_t *a, const crane_trajectory_t *tr, const crane_peaks_t *pk,
                       crane_limit_t binding, double utilisation, double cost)
{
    const crane_machine_kind_t kind = a->machine.kind;
    option_t opts[64];
    plan_args_t copy = *a;
    const size_t n = build_options(&copy, opts, 64);
    double tau = 0.0;
    (void)crane_trajectory_tau(tr, &tau);
    (void)printf("{\n  \"machine\": \"%s\",\n  \"direction\": \"%s\",\n", (kind == CRANE_MACHINE_BRIDGE) ? "bridge" : "harbour",
                 (a->request.direction == CRANE_DIRECTION_TO_HOPPER) ? "transfer" : "return");
    (void)printf("  \"tc\": %.17g,\n  \"tc_auto\": %s,\n  \"tau\": %.17g,\n  \"J\": %.17g,\n", tr->request.tc,
                 a->tc_auto ? "true" : "false", tau, cost);
    (void)printf("  \"coefficients\": {\n    \"basis\": \"x = x0 + xk*(1/2 + c1*sig + c3*sig^3 + Re[(wr + i wi) sinh(r s)]/cosh(a T)),"
                 " s = t - T, sig = s/T, T = tc/2, r = sqrt(3)/2 + i/2, a = sqrt(3)/2; z = z0 + zk*(10 u^3 - 15 u^4 + 6 u^5),"
                 " u = t/tau (transfer; return by time reversal)\",\n");
    (void)printf("    \"c1\": %.17g, \"c3\": %.17g, \"wr\": %.17g, \"wi\": %.17g, \"T\": %.17g\n  },\n", tr->c1, tr->c3,
                 tr->wr, tr->wi, tr->half);
    (void)printf("  \"peaks\": {\n");
    bool first = true;
    for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_COUNT; i++) {
        const crane_limit_t lim = (crane_limit_t)i;
        if (crane_limit_applies(kind, lim)) {
            (void)printf("%s    \"%s\": {\"value\": %.17g, \"time\": %.17g, \"limit\": %.17g}", first ? "" : ",\n",
                         crane_limit_name(lim), pk->value[i], pk->time[i], a->limits.max[i]);
            first = false;
        }
    }
    (void)printf("\n  },\n  \"binding_limit\": \"%s\",\n  \"utilisation\": %.17g,\n  \"parameters\": {\n",
                 crane_limit_name(binding), utilisation);
    (void)printf("    \"tc\": %.17g", tr->request.tc);
    for (size_t i = 0; i < n; i++) {
        (void)printf(",\n    \"%s\": %.17g", opts[i].name, *opts[i].target);
    }
    (void)printf("\n  }\n}\n");
}

int main(int argc, char **argv)
{
    plan_args_t a;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    crane_trajectory_t tr;
    if ((argc >= 2) && ((strcmp(argv[1], "--help") == 0) || (strcmp(argv[1], "-h") == 0))) {
        print_help();
        return 0;
    }
    if (argc < 2) {
        fail_line("missing machine: crane-plan bridge|harbour [--OPTION VALUE ...] (see --help)");
        return EXIT_USAGE;
    }
    int rc = parse_args(argc, argv, &a);
    if (rc != 0) {
        return rc;
    }
    crane_status_t st = crane_limits_validate(&a.machine, &a.limits, &d);
    if (st != CRANE_OK) {
        return report(&a, "parameters", st, &d);
    }
    double utilisation = 0.0;
    crane_limit_t binding = CRANE_LIMIT_SUSPENSION_SPEED;
    if (a.tc_auto) {
        crane_tc_result_t res;
        st = crane_plan_shortest_tc(&a.machine, &a.request, &a.limits, a.tc_min, a.tc_max, TC_TOLERANCE,
                                    CHECK_INTERVALS, &res, &d);
        if (st != CRANE_OK) {
            return report(&a, "tc auto", st, &d);
        }
        a.request.tc = res.tc;
    }
    st = crane_trajectory_solve(&a.request, &tr, &d);
    if (st != CRANE_OK) {
        return report(&a, "trajectory", st, &d);
    }
    crane_peaks_t peaks;
    st = crane_plan_peaks(&a.machine, &tr, CHECK_INTERVALS, &peaks, &d);
    if (st != CRANE_OK) {
        return report(&a, "plan", st, &d);
    }
    for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_COUNT; i++) {
        if (crane_limit_applies(a.machine.kind, (crane_limit_t)i) && ((peaks.value[i] / a.limits.max[i]) > utilisation)) {
            utilisation = peaks.value[i] / a.limits.max[i];
            binding = (crane_limit_t)i;
        }
    }
    const long rows = row_count(a.request.tc, a.dt);
    if (rows > MAX_ROWS) {
        char lo[32];
        (void)snprintf(lo, sizeof lo, "%ld", rows);
        return usage_error("--dt: %s rows exceed the output limit; use a larger --dt%s", lo, "");
    }
    /* First pass: every tick must evaluate, so that an error never leaves partial output. */
    crane_setpoint_t sp;
    for (long k = 0; k < rows; k++) {
        const double t = row_time(k, rows, a.request.tc, a.dt);
        st = crane_machine_eval(&a.machine, &tr, t, (k == (rows - 1)) ? CRANE_SIDE_LEFT : CRANE_SIDE_RIGHT, &sp, &d);
        if (st != CRANE_OK) {
            char what[64];
            (void)snprintf(what, sizeof what, "at t = %.6g s", t);
            return report(&a, what, st, &d);
        }
    }
    if (a.json) {
        double cost = 0.0;
        (void)crane_trajectory_cost(&tr, &cost);
        print_json(&a, &tr, &peaks, binding, utilisation, cost);
    } else {
        print_csv_header(a.machine.kind);
        for (long k = 0; k < rows; k++) {
            const double t = row_time(k, rows, a.request.tc, a.dt);
            (void)crane_machine_eval(&a.machine, &tr, t, (k == (rows - 1)) ? CRANE_SIDE_LEFT : CRANE_SIDE_RIGHT, &sp, &d);
            print_csv_row(a.machine.kind, t, &sp);
        }
    }
    return (fflush(stdout) == 0) ? 0 : 1;
}
