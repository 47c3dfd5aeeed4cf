/*
 * Phase planning (craneruntime/plan.h). Pure: no I/O; the plan under construction lives on the
 * stack and replaces the program's only when every check passed.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "craneruntime/plan.h"
#include "craneruntime/wire_limits.h"

#define CHECK_INTERVALS 2000        /* crane_plan_check grid (see craneopt/planner.h) */

static void plan_diag(crane_diag_t *diag, const char *field, double value, double lo, double hi)
{
    if (diag != NULL) {
        diag->field = field;
        diag->value = value;
        diag->min = lo;
        diag->max = hi;
    }
}

/* The sent value of axis that failed its limit or rate check, with the limit, for the diagnosis. */
static void limit_diag(crane_diag_t *diag, const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                       crane_cause_t c, uint32_t axis, const crane_program_outputs_t *cur,
                       const crane_program_outputs_t *prev)
{
    static const char *const EFFORT[CRANE_AXIS_COUNT] = {"plan: trolley force [N]", "plan: slew torque [N m]",
                                                         "plan: luff torque [N m]", "", ""};
    static const char *const RATE[CRANE_AXIS_COUNT] = {"plan: trolley force rate [N/s]",
                                                       "plan: slew torque rate [N m/s]",
                                                       "plan: luff torque rate [N m/s]", "", ""};
    const double dt = cfg->period;
    const double vmax = fmin(cfg->limits.max[CRANE_LIMIT_HOIST_SPEED], CRANE_WIRE_HOIST_SPEED_MAX);
    if (axis >= (uint32_t)CRANE_AXIS_COUNT) {
        plan_diag(diag, "plan: setpoint", 0.0, 0.0, 0.0);
    } else if ((c == CRANE_CAUSE_SETPOINT_RATE) && (axis == (uint32_t)CRANE_AXIS_HOIST)) {
        plan_diag(diag, "plan: hoist acceleration [m/s^2]", (cur->hoist_speed - prev->hoist_speed) / dt,
                  -cfg->hoist_accel, cfg->hoist_accel);
    } else if (c == CRANE_CAUSE_SETPOINT_RATE) {
        const double r = crane_rt_effort_rate(cfg, &machine->axis[axis]);
        plan_diag(diag, RATE[axis], (cur->effort[axis] - prev->effort[axis]) / dt, -r, r);
    } else if ((axis == (uint32_t)CRANE_AXIS_HOIST) && !crane_rt_in_range(cur->hoist_speed, -vmax, vmax)) {
        plan_diag(diag, "plan: hoist speed [m/s]", cur->hoist_speed, -vmax, vmax);
    } else if (axis == (uint32_t)CRANE_AXIS_HOIST) {
        plan_diag(diag, "plan: hoist length [m]", cur->hoist_length, CRANE_WIRE_HOIST_LENGTH_MIN,
                  CRANE_WIRE_HOIST_LENGTH_MAX);
    } else {
        const double lim = crane_rt_effort_limit(cfg, &machine->axis[axis]);
        plan_diag(diag, EFFORT[axis], cur->effort[axis], -lim, lim);
    }
}

/* The tc of grid index n (tc = auto). */
static double tc_of_index(uint32_t n)
{
    return (double)n / (1.0 / CRANE_RT_TC_AUTO_STEP); /* n / 100: the double nearest to the decimal tc */
}

/* Every value the scan will send (ticks k * period from the value sent last): limits, DBC ranges,
 * per-scan rates; the first failure ends it. The planned rope range goes to *lmin, *lmax. */
static crane_rt_status_t tick_check(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                    const crane_machine_t *params, const crane_program_outputs_t *last,
                                    const crane_rt_phase_request_t *rq, double tc, const crane_rt_plan_t *next,
                                    double *lmin, double *lmax, crane_diag_t *diag, int32_t *detail)
{
    crane_rt_status_t st = CRANE_RT_OK;
    crane_program_outputs_t prev = *last;
    crane_program_outputs_t cur = *last;
    const double ticks = ceil(tc / cfg->period);
    uint32_t k = 0U;
    while ((st == CRANE_RT_OK) && ((double)k <= ticks)) {
        const double t = (double)k * cfg->period;
        int32_t axis = -1;
        if (machine->eval(cfg, params, next, t, &cur, NULL) != CRANE_OK) {
            st = CRANE_RT_E_PLAN;
            plan_diag(diag, "plan: eval at t [s]", t, 0.0, tc);
            *detail = 0;
        } else {
            const crane_cause_t c = crane_rt_check_outputs(cfg, machine, &cur, &prev, true,
                                                           rq->handover && (k == 0U), &axis);
            if (c != CRANE_CAUSE_NONE) {
                st = CRANE_RT_E_PLAN;
                limit_diag(diag, cfg, machine, c, (uint32_t)axis, &cur, &prev);
                *detail = axis;
            }
        }
        *lmin = fmin(*lmin, cur.hoist_length);
        *lmax = fmax(*lmax, cur.hoist_length);
        prev = cur;
        k++;
    }
    return st;
}

/*
 * One candidate plan at tc, with every check the phase entry makes before it commits: lib's solve
 * and its grid check of the amplitude limits (sway, speeds, accelerations, drive limits, the reach),
 * the law's prepare, then tick_check. ticks_first (the tc search): the same checks with the tick
 * check before lib's grid check, which always runs to its end: a failing candidate usually fails
 * at one of its first ticks (the verdict is the same, only the diagnosis may name another limit).
 */
static crane_rt_status_t plan_candidate(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                        const crane_machine_t *params, const crane_rt_supervision_t *sv,
                                        const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq,
                                        double tc, bool ticks_first, crane_rt_plan_t *next, double *lmin,
                                        double *lmax, crane_diag_t *diag, int32_t *detail)
{
    crane_rt_status_t st = CRANE_RT_OK;
    crane_trajectory_request_t req;
    (void)memset(&next->move, 0, sizeof(next->move));
    req.x0 = rq->x0;
    req.z0 = rq->z0;
    req.xk = rq->xe - rq->x0;
    req.zk = rq->ze - rq->z0;
    req.tc = tc;
    req.g = cfg->g;
    req.direction = rq->direction;
    *detail = -1;
    *lmin = INFINITY;
    *lmax = -INFINITY;
    if ((crane_trajectory_solve_programme(&req, cfg->programme, &next->traj, diag) != CRANE_OK) ||
        (!ticks_first && (crane_plan_check(params, &next->traj, &cfg->limits, CHECK_INTERVALS, NULL, diag) != CRANE_OK)) ||
        ((machine->prepare != NULL) &&
         (machine->prepare(cfg, params, sv->meas, sv->meas_seen, next, diag) != CRANE_RT_OK))) {
        st = CRANE_RT_E_PLAN;
        *detail = (diag != NULL) ? (int32_t)diag->min : -1;
    } else {
        st = tick_check(cfg, machine, params, last, rq, tc, next, lmin, lmax, diag, detail);
        if ((st == CRANE_RT_OK) && ticks_first &&
            (crane_plan_check(params, &next->traj, &cfg->limits, CHECK_INTERVALS, NULL, diag) != CRANE_OK)) {
            st = CRANE_RT_E_PLAN;
            *detail = (diag != NULL) ? (int32_t)diag->min : -1;
        }
    }
    return st;
}

/*
 * tc = auto: the shortest tc on the CRANE_RT_TC_AUTO_STEP grid whose candidate passes every check with each
 * limit scaled by the utilisation margin (drive, speed, acceleration, sway limits; the per-scan
 * force, torque and hoist rates). A geometric scan doubles tc from the programme's shortest until
 * a candidate passes, then bisection between the last failing and the first passing index: the
 * tc found passes and tc - CRANE_RT_TC_AUTO_STEP was checked and failed (or lies below the programme's
 * shortest). At most CRANE_RT_TC_AUTO_CHECKS candidates (plan.h); *best is the plan at the tc found.
 */
static crane_rt_status_t plan_shortest(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                       const crane_machine_t *params, const crane_rt_supervision_t *sv,
                                       const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq,
                                       crane_rt_plan_t *best, double *lmin, double *lmax, uint32_t *checks,
                                       crane_diag_t *diag, int32_t *detail)
{
    crane_program_config_t scaled = *cfg;
    crane_rt_plan_t cand;
    const double m = cfg->utilisation_margin;
    const double tc_min = (cfg->programme == CRANE_PROGRAMME_SMOOTH) ? CRANE_SMOOTH_TC_MIN : CRANE_TC_MIN;
    const uint32_t n_max = (uint32_t)floor((CRANE_TC_MAX / CRANE_RT_TC_AUTO_STEP) + 1e-6);
    uint32_t n = (uint32_t)ceil((tc_min / CRANE_RT_TC_AUTO_STEP) - 1e-6);
    uint32_t lo = n - 1U; /* below the programme's shortest: not solvable */
    uint32_t hi = 0U;
    bool more = true;
    uint32_t i;
    *checks = 0U;
    for (i = 0U; i < (uint32_t)CRANE_LIMIT_COUNT; i++) {
        scaled.limits.max[i] = cfg->limits.max[i] * m;
    }
    scaled.force_rate = cfg->force_rate * m;
    scaled.torque_rate = cfg->torque_rate * m;
    scaled.hoist_accel = cfg->hoist_accel * m;
    while (more && (*checks < CRANE_RT_TC_AUTO_CHECKS)) {
        double l0 = 0.0;
        double l1 = 0.0;
        (*checks)++;
        if (plan_candidate(&scaled, machine, params, sv, last, rq, tc_of_index(n), true, &cand, &l0, &l1, diag,
                           detail) == CRANE_RT_OK) {
            hi = n;
            *best = cand;
            *lmin = l0;
            *lmax = l1;
            more = false;
        } else if (n >= n_max) {
            more = false; /* infeasible up to CRANE_TC_MAX: diag says why at tc_max */
        } else {
            lo = n;
            n = (n > (n_max / 2U)) ? n_max : (2U * n);
        }
    }
    while ((hi > 0U) && ((hi - lo) > 1U) && (*checks < CRANE_RT_TC_AUTO_CHECKS)) {
        const uint32_t mid = lo + ((hi - lo) / 2U);
        double l0 = 0.0;
        double l1 = 0.0;
        crane_diag_t d;
        int32_t det = -1;
        (*checks)++;
        if (plan_candidate(&scaled, machine, params, sv, last, rq, tc_of_index(mid), true, &cand, &l0, &l1, &d,
                           &det) == CRANE_RT_OK) {
            hi = mid;
            *best = cand;
            *lmin = l0;
            *lmax = l1;
        } else {
            lo = mid;
        }
    }
    return (hi > 0U) ? CRANE_RT_OK : CRANE_RT_E_PLAN;
}

crane_rt_status_t crane_rt_plan_shortest(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                         const crane_machine_t *params, const crane_rt_supervision_t *sv,
                                         const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq,
                                         crane_rt_plan_t *plan, uint32_t *checks, crane_diag_t *diag,
                                         int32_t *detail)
{
    double lmin = 0.0;
    double lmax = 0.0;
    return plan_shortest(cfg, machine, params, sv, last, rq, plan, &lmin, &lmax, checks, diag, detail);
}

static crane_rt_status_t plan_overlap_now(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                          const crane_machine_t *params, const crane_rt_supervision_t *sv,
                                          const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq,
                                          crane_rt_plan_t *plan, crane_rt_law_t *law, crane_diag_t *diag,
                                          int32_t *detail);

crane_rt_status_t crane_rt_plan_phase(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                      const crane_machine_t *params, const crane_rt_supervision_t *sv,
                                      const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq,
                                      crane_rt_plan_t *plan, crane_rt_law_t *law, crane_diag_t *diag,
                                      int32_t *detail)
{
    crane_rt_status_t st = CRANE_RT_OK;
    crane_rt_plan_t next;
    double lmin = INFINITY;
    double lmax = -INFINITY;
    uint32_t checks = 0U;
    if (cfg->lift == CRANE_LIFT_OVERLAP) {
        st = plan_overlap_now(cfg, machine, params, sv, last, rq, &next, law, diag, detail);
    } else if (rq->tc == CRANE_RT_TC_AUTO) {
        st = plan_shortest(cfg, machine, params, sv, last, rq, &next, &lmin, &lmax, &checks, diag, detail);
    } else {
        st = plan_candidate(cfg, machine, params, sv, last, rq, rq->tc, false, &next, &lmin, &lmax, diag, detail);
    }
    if ((st == CRANE_RT_OK) && (cfg->lift != CRANE_LIFT_OVERLAP) && (machine->finish != NULL) &&
        (machine->finish(cfg, params, &next, lmin, lmax, law) != CRANE_RT_OK)) {
        st = CRANE_RT_E_PLAN;
        plan_diag(diag, "plan: feedback gain table over the rope length [m]", lmin, lmin, lmax);
        *detail = -1;
    }
    if (st == CRANE_RT_OK) {
        *plan = next;
    }
    return st;
}

const crane_machine_t *crane_rt_plan_params(const crane_program_config_t *cfg, const crane_machine_t *configured,
                                            bool measured, double mass, crane_machine_t *out)
{
    const crane_machine_t *params = configured;
    if ((cfg != NULL) && (configured != NULL) && (out != NULL) && measured && (isfinite(mass) != 0) && (mass > 0.0)) {
        *out = *configured;
        if (cfg->kind == CRANE_MACHINE_HARBOUR) {
            out->harbour.m = mass;
        } else {
            out->bridge.m = mass;
        }
        params = out;
    }
    return params;
}

/* ---- the planning state: the same search, one bounded step per scan ----------------------------- */

/* a candidate's next piece of work (crane_rt_plan_search_t.part) */
#define PART_SOLVE ((uint32_t)0U)
#define PART_TICKS ((uint32_t)1U)
#define PART_GRID ((uint32_t)2U)
#define PART_FINISH ((uint32_t)3U)

bool crane_rt_plan_incremental(const crane_program_config_t *cfg, double tc)
{
    return (cfg != NULL) && ((tc == CRANE_RT_TC_AUTO) || (cfg->lift == CRANE_LIFT_OVERLAP));
}

crane_rt_status_t crane_rt_plan_begin(crane_rt_plan_search_t *search, const crane_machine_t *params,
                                      const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((search == NULL) || (params == NULL) || (last == NULL) || (rq == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        (void)memset(search, 0, sizeof(*search));
        search->state = CRANE_RT_PLAN_RUNNING;
        search->rq = *rq;
        search->params = params;
        search->last = *last;
        search->n_max = (uint32_t)floor((CRANE_TC_MAX / CRANE_RT_TC_AUTO_STEP) + 1e-6);
        search->detail = -1;
        search->lmin = INFINITY;
        search->lmax = -INFINITY;
    }
    return st;
}

/* The configuration a candidate is checked with: tc = auto scales every limit by the margin, as
 * plan_shortest does; an explicit tc keeps them. */
static void search_config(const crane_rt_plan_search_t *s, const crane_program_config_t *cfg,
                          crane_program_config_t *scaled)
{
    *scaled = *cfg;
    if (s->rq.tc == CRANE_RT_TC_AUTO) {
        const double m = cfg->utilisation_margin;
        uint32_t i;
        for (i = 0U; i < (uint32_t)CRANE_LIMIT_COUNT; i++) {
            scaled->limits.max[i] = cfg->limits.max[i] * m;
        }
        scaled->force_rate = cfg->force_rate * m;
        scaled->torque_rate = cfg->torque_rate * m;
        scaled->hoist_accel = cfg->hoist_accel * m;
    }
}

static double search_tc(const crane_rt_plan_search_t *s)
{
    return (s->rq.tc == CRANE_RT_TC_AUTO) ? tc_of_index(s->index) : s->rq.tc;
}

/* Solves the candidate (tc index, window) and prepares the law; false: it failed. */
static bool search_solve(crane_rt_plan_search_t *s, const crane_program_config_t *cfg,
                         const crane_rt_machine_t *machine, const crane_rt_supervision_t *sv, crane_diag_t *diag)
{
    crane_trajectory_request_t req;
    crane_status_t st;
    req.x0 = s->rq.x0;
    req.z0 = s->rq.z0;
    req.xk = s->rq.xe - s->rq.x0;
    req.zk = s->rq.ze - s->rq.z0;
    req.tc = search_tc(s);
    req.g = cfg->g;
    req.direction = s->rq.direction;
    (void)memset(&s->cand.move, 0, sizeof(s->cand.move));
    if (cfg->lift == CRANE_LIFT_OVERLAP) {
        /* lib's fraction of window w, in its own expression (crane_plan_shortest_lift) */
        const crane_lift_t lift = (s->window == 0U) ? CRANE_LIFT_PAPER : CRANE_LIFT_OVERLAP;
        const double k = (s->window == 0U) ? 0.0 : ((double)s->window - 1.0);
        const double fraction = 0.5 + (0.5 * (k / ((double)CRANE_RT_LIFT_WINDOWS - 2.0)));
        st = crane_trajectory_solve_lift(&req, cfg->programme, lift, fraction, &s->cand.traj, diag);
    } else {
        st = crane_trajectory_solve_programme(&req, cfg->programme, &s->cand.traj, diag);
    }
    s->candidates++;
    s->step_solves++;
    s->detail = -1;
    s->tick = 0U;
    s->prev = s->last;
    s->cur = s->last;
    s->l0 = INFINITY;
    s->l1 = -INFINITY;
    return (st == CRANE_OK) &&
           ((machine->prepare == NULL) ||
            (machine->prepare(cfg, s->params, sv->meas, sv->meas_seen, &s->cand, diag) == CRANE_RT_OK));
}

/* At most room ticks of tick_check's loop, resumed at s->tick. Returns false
 * at a failure; *done when every tick passed. */
static bool search_ticks(crane_rt_plan_search_t *s, const crane_program_config_t *cfg,
                         const crane_rt_machine_t *machine, uint32_t room, crane_diag_t *diag, bool *done)
{
    const double tc = search_tc(s);
    const double ticks = ceil(tc / cfg->period);
    uint32_t n = 0U;
    bool ok = true;
    while (ok && ((double)s->tick <= ticks) && (n < room)) {
        const double t = (double)s->tick * cfg->period;
        int32_t axis = -1;
        if (machine->eval(cfg, s->params, &s->cand, t, &s->cur, NULL) != CRANE_OK) {
            ok = false;
            plan_diag(diag, "plan: eval at t [s]", t, 0.0, tc);
            s->detail = 0;
        } else {
            const crane_cause_t c = crane_rt_check_outputs(cfg, machine, &s->cur, &s->prev, true,
                                                           s->rq.handover && (s->tick == 0U), &axis);
            if (c != CRANE_CAUSE_NONE) {
                ok = false;
                limit_diag(diag, cfg, machine, c, (uint32_t)axis, &s->cur, &s->prev);
                s->detail = axis;
            }
        }
        s->l0 = fmin(s->l0, s->cur.hoist_length);
        s->l1 = fmax(s->l1, s->cur.hoist_length);
        s->prev = s->cur;
        s->tick++;
        n++;
    }
    s->step_ticks += n;
    *done = ok && ((double)s->tick > ticks);
    return ok;
}

/* lib's grid check: the limits (and, lift = overlap, the obstacles' clearance). */
static bool search_grid(crane_rt_plan_search_t *s, const crane_program_config_t *cfg, crane_diag_t *diag)
{
    crane_status_t st;
    s->step_grids++;
    if (cfg->lift == CRANE_LIFT_OVERLAP) {
        crane_clearance_t clearance;
        st = crane_plan_check_obstacles(s->params, &s->cand.traj, &cfg->limits, NULL, &cfg->obstacles,
                                        CHECK_INTERVALS, &clearance, diag);
    } else {
        st = crane_plan_check(s->params, &s->cand.traj, &cfg->limits, CHECK_INTERVALS, NULL, diag);
    }
    if (st != CRANE_OK) {
        s->detail = (diag != NULL) ? (int32_t)diag->min : -1;
    }
    return st == CRANE_OK;
}

/* A tc decided (pass: s->cand is its plan): plan_shortest's scan and bisection, one tc at a time. */
static void search_advance(crane_rt_plan_search_t *s, bool pass)
{
    s->window = 0U;
    s->part = PART_SOLVE;
    if (pass) {
        s->best = s->cand;
        s->lmin = s->l0;
        s->lmax = s->l1;
    }
    if (s->rq.tc != CRANE_RT_TC_AUTO) {
        s->part = PART_FINISH; /* an explicit tc: its windows only */
        s->state = pass ? CRANE_RT_PLAN_RUNNING : CRANE_RT_PLAN_FAILED;
    } else if (!s->bisect) {
        s->checks++;
        if (pass) {
            s->hi = s->n;
            s->bisect = true;
        } else if ((s->n >= s->n_max) || (s->checks >= CRANE_RT_TC_AUTO_CHECKS)) {
            s->state = CRANE_RT_PLAN_FAILED; /* infeasible up to CRANE_TC_MAX: diag says why at tc_max */
        } else {
            s->lo = s->n;
            s->n = (s->n > (s->n_max / 2U)) ? s->n_max : (2U * s->n);
        }
    } else {
        s->checks++;
        if (pass) {
            s->hi = s->index;
        } else {
            s->lo = s->index;
        }
    }
    if ((s->state == CRANE_RT_PLAN_RUNNING) && s->bisect) {
        if (((s->hi - s->lo) > 1U) && (s->checks < CRANE_RT_TC_AUTO_CHECKS)) {
            s->index = s->lo + ((s->hi - s->lo) / 2U);
        } else {
            s->part = PART_FINISH;
        }
    } else {
        s->index = s->n;
    }
}

/* A candidate failed: the next window of the same tc, or the tc fails. */
static void search_reject(crane_rt_plan_search_t *s, const crane_program_config_t *cfg)
{
    if ((cfg->lift == CRANE_LIFT_OVERLAP) && ((s->window + 1U) < CRANE_RT_LIFT_WINDOWS)) {
        s->window++;
        s->part = PART_SOLVE;
    } else {
        search_advance(s, false);
    }
}

crane_rt_plan_state_t crane_rt_plan_step(crane_rt_plan_search_t *search, const crane_program_config_t *cfg,
                                         const crane_rt_machine_t *machine, const crane_rt_supervision_t *sv,
                                         crane_rt_plan_t *plan, crane_rt_law_t *law)
{
    crane_rt_plan_state_t result = CRANE_RT_PLAN_FAILED;
    if ((search != NULL) && (cfg != NULL) && (machine != NULL) && (sv != NULL) && (plan != NULL) && (law != NULL) &&
        (search->state == CRANE_RT_PLAN_RUNNING)) {
        crane_rt_plan_search_t *s = search;
        crane_program_config_t scaled;
        crane_diag_t scratch = {NULL, 0.0, 0.0, 0.0};
        bool more = true;
        const bool grid_first = (cfg->lift == CRANE_LIFT_OVERLAP);
        search_config(s, cfg, &scaled);
        if ((s->steps == 0U) && (s->rq.tc == CRANE_RT_TC_AUTO)) {
            const double tc_min = (cfg->programme == CRANE_PROGRAMME_SMOOTH) ? CRANE_SMOOTH_TC_MIN : CRANE_TC_MIN;
            s->n = (uint32_t)ceil((tc_min / CRANE_RT_TC_AUTO_STEP) - 1e-6);
            s->lo = s->n - 1U; /* below the programme's shortest: not solvable */
            s->index = s->n;
        }
        s->steps++;
        s->step_ticks = 0U;
        s->step_solves = 0U;
        s->step_grids = 0U;
        while (more) {
            /* the bisection's failures keep the scan's diagnosis, as plan_shortest's do */
            crane_diag_t *diag = s->bisect ? &scratch : &s->diag;
            const bool fresh = (s->step_ticks == 0U) && (s->step_solves == 0U);
            const uint32_t room = CRANE_RT_PLAN_STEP_TICKS - s->step_ticks;
            bool done = false;
            if ((s->part == PART_SOLVE) && grid_first && fresh) {
                /* lift = overlap: lib's grid check first (a window fails at the obstacles, usually),
                 * in the step of its solve; then its ticks */
                more = false;
                if (!search_solve(s, &scaled, machine, sv, diag)) {
                    s->detail = (int32_t)diag->min;
                    search_reject(s, cfg);
                } else if (!search_grid(s, &scaled, diag)) {
                    search_reject(s, cfg);
                } else {
                    s->part = PART_TICKS;
                }
            } else if ((s->part == PART_SOLVE) && !grid_first && (s->step_solves < CRANE_RT_PLAN_STEP_SOLVES) &&
                       (room > 0U)) {
                if (!search_solve(s, &scaled, machine, sv, diag)) {
                    s->detail = (int32_t)diag->min;
                    search_reject(s, cfg);
                } else if (!search_ticks(s, &scaled, machine, room, diag, &done)) {
                    search_reject(s, cfg);
                } else {
                    s->part = done ? PART_GRID : PART_TICKS;
                }
            } else if ((s->part == PART_TICKS) && (room > 0U)) {
                if (!search_ticks(s, &scaled, machine, room, diag, &done)) {
                    search_reject(s, cfg);
                } else if (done && grid_first) {
                    search_advance(s, true);
                } else {
                    s->part = done ? PART_GRID : PART_TICKS;
                }
            } else if ((s->part == PART_GRID) && fresh) {
                more = false; /* a grid check is a step's whole budget */
                if (search_grid(s, &scaled, diag)) {
                    search_advance(s, true);
                } else {
                    search_reject(s, cfg);
                }
            } else if ((s->part == PART_FINISH) && fresh) {
                more = false;
                if ((machine->finish != NULL) &&
                    (machine->finish(cfg, s->params, &s->best, s->lmin, s->lmax, law) != CRANE_RT_OK)) {
                    plan_diag(&s->diag, "plan: feedback gain table over the rope length [m]", s->lmin, s->lmin,
                              s->lmax);
                    s->detail = -1;
                    s->state = CRANE_RT_PLAN_FAILED;
                } else {
                    *plan = s->best;
                    s->state = CRANE_RT_PLAN_DONE;
                }
            } else {
                more = false; /* this step's budget is spent: the rest next scan */
            }
            more = more && (s->state == CRANE_RT_PLAN_RUNNING);
        }
        result = s->state;
        if (result != CRANE_RT_PLAN_RUNNING) {
            s->state = (result == CRANE_RT_PLAN_DONE) ? CRANE_RT_PLAN_IDLE : CRANE_RT_PLAN_FAILED;
        }
    }
    return result;
}

/* lift = overlap in one call (crane_rt_plan_phase: tools and tests; the sequencer steps it): the
 * planning state's steps to the end. The steps are bounded: a tc has CRANE_RT_LIFT_WINDOWS windows,
 * the search CRANE_RT_TC_AUTO_CHECKS tcs, a candidate its ticks / CRANE_RT_PLAN_STEP_TICKS + 2 steps. */
static crane_rt_status_t plan_overlap_now(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                          const crane_machine_t *params, const crane_rt_supervision_t *sv,
                                          const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq,
                                          crane_rt_plan_t *plan, crane_rt_law_t *law, crane_diag_t *diag,
                                          int32_t *detail)
{
    crane_rt_plan_search_t search; /* on the caller's stack: a tool's or a test's call, never the scan's */
    crane_rt_plan_state_t state = CRANE_RT_PLAN_RUNNING;
    crane_rt_status_t st;
    (void)memset(&search, 0, sizeof(search));
    st = crane_rt_plan_begin(&search, params, last, rq);
    while ((st == CRANE_RT_OK) && (state == CRANE_RT_PLAN_RUNNING)) {
        state = crane_rt_plan_step(&search, cfg, machine, sv, plan, law);
    }
    if ((st == CRANE_RT_OK) && (state != CRANE_RT_PLAN_DONE)) {
        st = CRANE_RT_E_PLAN;
        if (diag != NULL) {
            *diag = search.diag;
        }
        *detail = search.detail;
    }
    return st;
}
