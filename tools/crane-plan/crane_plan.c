/*
 * crane-plan: the offline planning tool used at commissioning.
 *
 *   crane-plan bridge|harbour [--OPTION VALUE ...]
 *
 * Plans one transfer with the library's defaults (config/crane.ini) overridden by the options,
 * and prints the per-tick profile as CSV or a JSON summary. Invalid input of any kind exits with
 * status 2, prints nothing on stdout and one line on stderr naming the parameter and its range.
 * The whole profile is computed and checked before the first byte goes to stdout. A plan that
 * breaks a limit (amplitude or setpoint rate) is refused the same way, naming the limit: at an
 * explicit --tc as well as with --tc auto.
 */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "craneopt/planner.h"
#include "crane_plan_args.h"
#ifdef CRANE_PLAN_RUNTIME_CHECKS
#include "craneruntime/config.h"
#include "craneruntime/plan.h"
#include "craneruntime/program.h"
#endif

#define MAX_ROWS 2000000L
#define CHECK_INTERVALS 2000
#define TC_TOLERANCE 1e-3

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

/* Utilisation of a limit (amplitude or set rate) by the peaks; -1 when it does not apply or is unset. */
static double limit_use(const crane_plan_args_t *a, const crane_peaks_t *pk, crane_limit_t lim)
{
    double u = -1.0;
    if (crane_limit_applies(a->machine.kind, lim)) {
        if ((int32_t)lim < (int32_t)CRANE_LIMIT_COUNT) {
            u = pk->value[lim] / a->limits.max[lim];
        } else {
            const int32_t r = (int32_t)lim - (int32_t)CRANE_LIMIT_RATE_FIRST;
            u = (a->rates.max[r] > 0.0) ? (pk->rate[r] / a->rates.max[r]) : -1.0;
        }
    }
    return u;
}

static void print_json(const crane_plan_args_t *a, const crane_trajectory_t *tr, const crane_peaks_t *pk,
                       crane_limit_t binding, double utilisation, double cost, uint32_t search_checks,
                       const crane_lift_result_t *lr)
{
    const crane_machine_kind_t kind = a->machine.kind;
    crane_plan_option_t opts[CRANE_PLAN_MAX_OPTIONS];
    crane_plan_args_t copy = *a;
    const size_t n = crane_plan_options(&copy, opts, CRANE_PLAN_MAX_OPTIONS);
    double tau = 0.0;
    (void)crane_trajectory_tau(tr, &tau);
    (void)printf("{\n  \"machine\": \"%s\",\n  \"direction\": \"%s\",\n", (kind == CRANE_MACHINE_BRIDGE) ? "bridge" : "harbour",
                 (a->request.direction == CRANE_DIRECTION_TO_HOPPER) ? "transfer" : "return");
    (void)printf("  \"tc\": %.17g,\n  \"tc_auto\": %s,\n  \"tau\": %.17g,\n  \"J\": %.17g,\n", tr->request.tc,
                 a->tc_auto ? "true" : "false", tau, cost);
    (void)printf("  \"programme\": \"%s\",\n", (tr->programme == CRANE_PROGRAMME_SMOOTH) ? "smooth" : "paper");
    if (a->scan_period > 0.0) {
        /* the runtime's checks at its scan period decided the plan (and, with --tc auto, the search) */
        (void)printf("  \"runtime_checks\": {\"scan_period\": %.17g, \"margin\": %.17g, \"search_candidates\": %u},\n",
                     a->scan_period, a->margin, (unsigned)search_checks);
    }
    (void)printf("  \"lift\": \"%s\",\n  \"lift_fraction\": %.17g,\n  \"lift_window\": [%.17g, %.17g],\n",
                 (tr->lift == CRANE_LIFT_OVERLAP) ? "overlap" : ((tr->lift == CRANE_LIFT_CRUISE) ? "cruise" : "paper"),
                 lr->lift_fraction, lr->lift_start, lr->lift_end);
    if ((a->time_unit != 0.0) || a->time_unit_auto || (a->lift == CRANE_LIFT_CRUISE)) {
        /* the shape options in use: the plan's time unit and cruise lift (absent otherwise: today's JSON) */
        (void)printf("  \"time_unit\": %.17g,\n  \"cruise_blend\": %.17g,\n  \"cruise_speed\": %.17g,\n",
                     1.0 / tr->unit_inv, tr->blend / tr->lift_end, tr->cruise_speed);
        (void)printf("  \"shape_basis\": \"the coefficients' modes take s/time_unit and T/time_unit in place of s and T;"
                     " lift cruise: z' = cruise_speed*P(t/t_a) on [0, t_a], cruise_speed to t_b - t_a, mirrored to t_b,"
                     " t_a = cruise_blend*t_b, P = 10u^3 - 15u^4 + 6u^5 (paper) or 35u^4 - 84u^5 + 70u^6 - 20u^7"
                     " (smooth) (docs/MATH.md)\",\n");
    }
    (void)printf("  \"binding\": \"%s\",\n", lr->binding);
    (void)printf("  \"obstacles\": [");
    for (int32_t k = 0; k < a->obstacles.count; k++) {
        (void)printf("%s\"%s\"", (k == 0) ? "" : ", ", a->obstacle_names[k]);
    }
    (void)printf("],\n  \"obstacle_margin\": %.17g,\n  \"obstacle_polygons\": [", (double)a->obstacles.clearance);
    for (int32_t k = 0; k < a->obstacles.count; k++) {
        const crane_polygon_t *pg = &a->obstacles.polygon[k];
        (void)printf("%s\n    {\"name\": \"%s\", \"points\": [", (k == 0) ? "" : ",", a->obstacle_names[k]);
        for (int32_t i = 0; i < pg->count; i++) {
            (void)printf("%s[%.17g, %.17g]", (i == 0) ? "" : ", ", (double)pg->x[i], (double)pg->z[i]);
        }
        (void)printf("]}");
    }
    (void)printf("%s],\n", (a->obstacles.count > 0) ? "\n  " : "");
    if (a->obstacles.count > 0) {
        (void)printf("  \"clearance\": {\"value\": %.17g, \"time\": %.17g, \"x\": %.17g, \"z\": %.17g, \"obstacle\": \"%s\"},\n",
                     lr->clearance.value, lr->clearance.time, lr->clearance.x, lr->clearance.z,
                     (lr->clearance.obstacle >= 0) ? a->obstacle_names[lr->clearance.obstacle] : "");
    } else {
        (void)printf("  \"clearance\": null,\n");
    }
    if (tr->programme == CRANE_PROGRAMME_SMOOTH) {
        (void)printf("  \"coefficients\": {\n    \"basis\": \"x = x0 + xk*(1/2 + c1*sig + c3*sig^3 + d*sinh(s)/cosh(T)"
                     " + Re[(wr + i wi) sinh(r s)]/cosh(a T)), s = t - T, sig = s/T, T = tc/2, r = (1 + i)/sqrt(2),"
                     " a = 1/sqrt(2); z = z0 + zk*(35 u^4 - 84 u^5 + 70 u^6 - 20 u^7), u = t/tau"
                     " (transfer; return by time reversal)\",\n");
        (void)printf("    \"c1\": %.17g, \"c3\": %.17g, \"d\": %.17g, \"wr\": %.17g, \"wi\": %.17g, \"T\": %.17g\n  },\n",
                     tr->c1, tr->c3, tr->d, tr->wr, tr->wi, tr->half);
    } else {
    (void)printf("  \"coefficients\": {\n    \"basis\": \"x = x0 + xk*(1/2 + c1*sig + c3*sig^3 + Re[(wr + i wi) sinh(r s)]/cosh(a T)),"
                 " s = t - T, sig = s/T, T = tc/2, r = sqrt(3)/2 + i/2, a = sqrt(3)/2; z = z0 + zk*(10 u^3 - 15 u^4 + 6 u^5),"
                 " u = t/tau (transfer; return by time reversal)\",\n");
    (void)printf("    \"c1\": %.17g, \"c3\": %.17g, \"wr\": %.17g, \"wi\": %.17g, \"T\": %.17g\n  },\n", tr->c1, tr->c3,
                 tr->wr, tr->wi, tr->half);
    }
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
    (void)printf("\n  },\n  \"setpoint_rates\": {\n");
    first = true;
    for (int32_t i = 0; i < (int32_t)CRANE_RATE_COUNT; i++) {
        const crane_limit_t lim = crane_rate_limit((crane_rate_t)i);
        if (crane_limit_applies(kind, lim)) {
            /* a rate limit of 0 is none: JSON has no infinity, so it is reported as null */
            (void)printf("%s    \"%s\": {\"value\": %.17g, \"time\": %.17g, \"limit\": ", first ? "" : ",\n",
                         crane_limit_name(lim), pk->rate[i], pk->rate_time[i]);
            if (a->rates.max[i] > 0.0) {
                (void)printf("%.17g}", a->rates.max[i]);
            } else {
                (void)printf("null}");
            }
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

/* A rate limit of 0 is none (lib's convention); the runtime's per-scan check takes it as unbounded. */
static double rate_or_none(double r)
{
    return (r > 0.0) ? r : INFINITY;
}

#ifdef CRANE_PLAN_RUNTIME_CHECKS
/*
 * --scan-period: the runtime's own phase-entry checks (craneruntime/plan.h) on this plan request,
 * with the runtime's control law as far as crane-plan knows it (the paper's feedforward, no
 * friction feedforward, no feedback), the transfer's first tick as after the handover, from a
 * zero hold value. --tc auto: the runtime's search; an explicit --tc: its acceptance check.
 */
static int runtime_checks(crane_plan_args_t *a, uint32_t *checks)
{
    static crane_program_config_t cfg;
    static crane_rt_plan_t plan;
    static crane_rt_law_t law;
    crane_rt_supervision_t sv;
    crane_program_outputs_t last;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    int32_t detail = -1;
    double lo = 0.0;
    double hi = 0.0;
    int rc = 0;
    const double jib = rate_or_none(a->rates.max[CRANE_RATE_JIB_TORQUE]);
    const double lever = rate_or_none(a->rates.max[CRANE_RATE_LEVER_TORQUE]);
    (void)memset(&cfg, 0, sizeof(cfg));
    (void)memset(&sv, 0, sizeof(sv));
    (void)memset(&last, 0, sizeof(last));
    if ((crane_config_range("runtime", "period", &lo, &hi) != CRANE_RT_OK) || !(a->scan_period >= lo) ||
        !(a->scan_period <= hi)) {
        char v[32];
        char r[128];
        (void)snprintf(v, sizeof v, "%g", a->scan_period);
        (void)snprintf(r, sizeof r, "[%g, %g] s (the runtime's [runtime] period), or 0", lo, hi);
        return crane_plan_usage_error(stderr, "--scan-period = %s: out of range, allowed range %s", v, r);
    }
    cfg.kind = a->machine.kind;
    cfg.transfer_machine = a->machine;
    cfg.return_machine = a->machine;
    cfg.limits = a->limits;
    cfg.period = a->scan_period;
    cfg.g = a->request.g;
    cfg.programme = a->programme;
    cfg.utilisation_margin = a->margin;
    cfg.force_rate = rate_or_none(a->rates.max[CRANE_RATE_DRIVE_FORCE]);
    cfg.torque_rate = fmin(jib, lever); /* the runtime has one torque rate for the jib and the lever */
    cfg.hoist_accel = rate_or_none(a->hoist_accel);
    cfg.reference = CRANE_REF_OPTIMAL;
    const crane_rt_phase_request_t rq = {a->request.direction, a->request.x0, a->request.z0,
                                         a->request.x0 + a->request.xk, a->request.z0 + a->request.zk,
                                         a->tc_auto ? CRANE_RT_TC_AUTO : a->request.tc, true};
    const crane_rt_machine_t *m = crane_rt_machine_of(cfg.kind);
    crane_rt_status_t st;
    if (a->tc_auto) {
        st = crane_rt_plan_shortest(&cfg, m, &cfg.transfer_machine, &sv, &last, &rq, &plan, checks, &d, &detail);
    } else {
        st = crane_rt_plan_phase(&cfg, m, &cfg.transfer_machine, &sv, &last, &rq, &plan, &law, &d, &detail);
    }
    if (st != CRANE_RT_OK) {
        char line[512];
        (void)snprintf(line, sizeof line,
                       "%s: refused by the runtime's checks at --scan-period %g s: %s = %.9g, allowed range [%.9g, %.9g]",
                       a->tc_auto ? "tc auto (no tc up to the longest passes)" : "plan",
                       a->scan_period, (d.field != NULL) ? d.field : "plan", d.value, d.min, d.max);
        crane_plan_fail_line(stderr, line);
        rc = CRANE_PLAN_EXIT_USAGE;
    } else {
        a->request.tc = plan.traj.request.tc;
    }
    return rc;
}
#endif

int main(int argc, char **argv)
{
    crane_plan_args_t a;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    crane_trajectory_t tr;
    if ((argc >= 2) && ((strcmp(argv[1], "--help") == 0) || (strcmp(argv[1], "-h") == 0))) {
        crane_plan_help(stdout);
        return 0;
    }
    int rc = crane_plan_parse(argc, argv, &a, stderr);
    if (rc != 0) {
        return rc;
    }
    crane_status_t st = crane_limits_validate(&a.machine, &a.limits, &d);
    if (st == CRANE_OK) {
        st = crane_rate_limits_validate(&a.rates, &d);
    }
    if (st != CRANE_OK) {
        return crane_plan_report(&a, "parameters", st, &d, stderr);
    }
    /* --limits report studies the maths of any transfer: the obstacles' shapes are still checked,
     * an end point within an obstacle is only reported (as a negative clearance) */
    st = crane_obstacles_validate(&a.obstacles, a.report_violation ? NULL : &a.request, &d);
    if (st != CRANE_OK) {
        return crane_plan_report_obstacles(&a, st, &d, stderr);
    }
    double utilisation = 0.0;
    crane_limit_t binding = CRANE_LIMIT_SUSPENSION_SPEED;
    uint32_t search_checks = 0U;
    crane_lift_result_t lr;
    (void)memset(&lr, 0, sizeof(lr));
    lr.lift_fraction = 0.5;
    lr.clearance.value = 1e30;
    lr.clearance.obstacle = -1;
    const bool shaped = (a.time_unit != 0.0) || a.time_unit_auto || (a.lift == CRANE_LIFT_CRUISE);
    if (a.time_unit_auto && !a.tc_auto) {
        return crane_plan_usage_error(stderr, "--time-unit auto: only with --tc auto%s%s", "", "");
    }
    if ((a.lift == CRANE_LIFT_CRUISE) && !a.tc_auto && ((a.lift_fraction == 0.0) || (a.cruise_blend == 0.0))) {
        return crane_plan_usage_error(stderr, "--lift cruise: an explicit --tc needs --lift-fraction and --cruise-blend%s%s", "", "");
    }
    if (shaped && (a.scan_period != 0.0)) {
        return crane_plan_usage_error(stderr, "--scan-period: %s%s",
                                      "the runtime plans without the shape options; drop --time-unit, --lift cruise", "");
    }
    if (a.tc_auto && (a.lift_fraction != 0.0)) {
        return crane_plan_usage_error(stderr, "--lift-fraction: only with an explicit --tc (--tc auto chooses the window)%s%s", "", "");
    }
    if ((a.scan_period != 0.0) || (a.hoist_accel != 0.0)) {
#ifdef CRANE_PLAN_RUNTIME_CHECKS
        if (a.scan_period == 0.0) {
            return crane_plan_usage_error(stderr, "--max-hoist-accel: needs --scan-period (the runtime's check)%s%s",
                                          "", "");
        }
        if (a.lift == CRANE_LIFT_OVERLAP) {
            return crane_plan_usage_error(stderr, "--scan-period: %s%s",
                                          "the runtime plans the paper's lift window; drop --lift overlap", "");
        }
        rc = runtime_checks(&a, &search_checks);
        if (rc != 0) {
            return rc;
        }
#else
        return crane_plan_usage_error(stderr, "--scan-period, --max-hoist-accel: %s%s",
                                      "this crane-plan was built without the runtime (CRANE_WITH_RUNTIME=OFF)", "");
#endif
    } else if (a.tc_auto) {
        /* the margin: the search keeps every limit scaled by it (1: lib's own margin only) */
        crane_limits_t lim = a.limits;
        crane_rate_limits_t rates = a.rates;
        for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_COUNT; i++) {
            lim.max[i] *= a.margin;
        }
        for (int32_t i = 0; i < (int32_t)CRANE_RATE_COUNT; i++) {
            rates.max[i] *= a.margin;
        }
        if (shaped) {
            static const double UNITS[CRANE_TIME_UNIT_CHOICES] = CRANE_PLAN_TIME_UNITS;
            crane_shape_options_t so;
            (void)memset(&so, 0, sizeof so);
            for (int32_t k = 0; k < CRANE_TIME_UNIT_CHOICES; k++) {
                so.time_unit[k] = a.time_unit_auto ? UNITS[k] : ((k == 0) ? a.time_unit : 0.0);
            }
            so.cruise_speed = a.cruise_speed;
            st = crane_plan_shortest_shape(&a.machine, &a.request, a.programme, a.lift, &lim, &rates, &a.obstacles, &so,
                                           a.tc_min, a.tc_max, TC_TOLERANCE, CHECK_INTERVALS, &lr, &d);
        } else {
            st = crane_plan_shortest_lift(&a.machine, &a.request, a.programme, a.lift, &lim, &rates, &a.obstacles,
                                          a.tc_min, a.tc_max, TC_TOLERANCE, CHECK_INTERVALS, &lr, &d);
        }
        if (st != CRANE_OK) {
            return crane_plan_report(&a, "tc auto", st, &d, stderr);
        }
        a.request.tc = lr.result.tc;
        a.lift = lr.lift; /* the paper's lift can win the overlap's search */
    } else if (((a.lift == CRANE_LIFT_OVERLAP) || (a.lift == CRANE_LIFT_CRUISE)) && (a.lift_fraction != 0.0)) {
        lr.lift_fraction = a.lift_fraction; /* checked below like the paper's window */
        lr.cruise_blend = a.cruise_blend;
        lr.time_unit = a.time_unit;
    } else if ((a.lift == CRANE_LIFT_OVERLAP) && !a.report_violation) {
        /* the first window of the search's grid that keeps every limit (with the search's margin)
         * at this tc; the paper's window is checked below as it always was */
        st = crane_plan_lift_at(&a.machine, &a.request, a.programme, a.lift, &a.limits, &a.rates, &a.obstacles,
                                CHECK_INTERVALS, &lr, &d);
        if (st != CRANE_OK) {
            return crane_plan_report(&a, "plan", st, &d, stderr);
        }
        a.lift = lr.lift;
    } else {
        lr.lift_fraction = 0.5;
    }
    if (shaped) {
        /* the search's choice, or the explicit options */
        const crane_shape_t shape = {a.tc_auto ? lr.time_unit : a.time_unit, lr.cruise_blend};
        st = crane_trajectory_solve_shape(&a.request, a.programme, a.lift, lr.lift_fraction, &shape, &tr, &d);
    } else {
        st = crane_trajectory_solve_lift(&a.request, a.programme, a.lift, lr.lift_fraction, &tr, &d);
    }
    if (st != CRANE_OK) {
        return crane_plan_report(&a, "trajectory", st, &d, stderr);
    }
    crane_peaks_t peaks;
    st = crane_plan_peaks(&a.machine, &tr, CHECK_INTERVALS, &peaks, &d);
    if (st != CRANE_OK) {
        return crane_plan_report(&a, "plan", st, &d, stderr);
    }
    for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_ALL_COUNT; i++) {
        const double u = limit_use(&a, &peaks, (crane_limit_t)i);
        if (u > utilisation) {
            utilisation = u;
            binding = (crane_limit_t)i;
        }
    }
    if (!a.tc_auto && !a.report_violation && (a.scan_period == 0.0)) {
        /* the check the runtime makes at phase entry: a plan beyond a limit is not a plan */
        st = crane_plan_check_obstacles(&a.machine, &tr, &a.limits, &a.rates, &a.obstacles, CHECK_INTERVALS,
                                        &lr.clearance, &d);
        if (st != CRANE_OK) {
            return crane_plan_report(&a, "plan", st, &d, stderr);
        }
        lr.binding = crane_limit_name(binding);
    }
    if (lr.binding == NULL) {
        lr.binding = crane_limit_name(binding); /* the runtime's checks decided (--scan-period) */
    }
    if (a.report_violation || a.tc_auto || (a.scan_period != 0.0)) {
        crane_real_t bound = 0.0;
        (void)crane_path_clearance(&tr, &a.obstacles, CHECK_INTERVALS, &lr.clearance, &bound, NULL);
    }
    if (a.report_violation) {
        lr.binding = crane_limit_name(binding);
    }
    (void)crane_trajectory_tau(&tr, &lr.tau);
    lr.lift_start = (tr.request.direction == CRANE_DIRECTION_TO_HOPPER) ? 0.0 : (tr.request.tc - tr.lift_end);
    lr.lift_end = (tr.request.direction == CRANE_DIRECTION_TO_HOPPER) ? tr.lift_end : tr.request.tc;
    const long rows = row_count(a.request.tc, a.dt);
    if (rows > MAX_ROWS) {
        char lo[32];
        (void)snprintf(lo, sizeof lo, "%ld", rows);
        return crane_plan_usage_error(stderr, "--dt: %s rows exceed the output limit; use a larger --dt%s", lo, "");
    }
    /* First pass: every tick must evaluate, so that an error never leaves partial output. */
    crane_setpoint_t sp;
    for (long k = 0; k < rows; k++) {
        const double t = row_time(k, rows, a.request.tc, a.dt);
        st = crane_machine_eval(&a.machine, &tr, t, (k == (rows - 1)) ? CRANE_SIDE_LEFT : CRANE_SIDE_RIGHT, &sp, &d);
        if (st != CRANE_OK) {
            char what[64];
            (void)snprintf(what, sizeof what, "at t = %.6g s", t);
            return crane_plan_report(&a, what, st, &d, stderr);
        }
    }
    if (a.json) {
        double cost = 0.0;
        (void)crane_trajectory_cost(&tr, &cost);
        print_json(&a, &tr, &peaks, binding, utilisation, cost, search_checks, &lr);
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
