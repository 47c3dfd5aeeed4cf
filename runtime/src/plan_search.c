/*
 * The planning state (craneruntime/plan.h, docs/RUNTIME.md "Planning state"): plan.c's search, one
 * bounded step per scan, with the lift windows of lift = overlap and cruise and the smooth
 * programme's cost time units. Pure: no I/O.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "craneruntime/plan.h"
#include "craneruntime/wire_limits.h"

/* The sent value of axis that failed its limit or rate check, with the limit, for the diagnosis (plan.c's
 * one-shot search and the planning state: here, below both). */
void crane_rt_plan_limit_diag(crane_diag_t *diag, const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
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
        (void)crane_rt_fail(diag, "plan: setpoint", 0.0, 0.0, 0.0);
    } else if ((c == CRANE_CAUSE_SETPOINT_RATE) && (axis == (uint32_t)CRANE_AXIS_HOIST)) {
        (void)crane_rt_fail(diag, "plan: hoist acceleration [m/s^2]", (cur->hoist_speed - prev->hoist_speed) / dt,
                            -cfg->hoist_accel, cfg->hoist_accel);
    } else if (c == CRANE_CAUSE_SETPOINT_RATE) {
        const double r = crane_rt_effort_rate(cfg, &machine->axis[axis]);
        (void)crane_rt_fail(diag, RATE[axis], (cur->effort[axis] - prev->effort[axis]) / dt, -r, r);
    } else if ((axis == (uint32_t)CRANE_AXIS_HOIST) && !crane_rt_in_range(cur->hoist_speed, -vmax, vmax)) {
        (void)crane_rt_fail(diag, "plan: hoist speed [m/s]", cur->hoist_speed, -vmax, vmax);
    } else if (axis == (uint32_t)CRANE_AXIS_HOIST) {
        (void)crane_rt_fail(diag, "plan: hoist length [m]", cur->hoist_length, CRANE_WIRE_HOIST_LENGTH_MIN,
                            CRANE_WIRE_HOIST_LENGTH_MAX);
    } else {
        const double lim = crane_rt_effort_limit(cfg, &machine->axis[axis]);
        (void)crane_rt_fail(diag, EFFORT[axis], cur->effort[axis], -lim, lim);
    }
}

double crane_rt_plan_tc_of_index(uint32_t n)
{
    return (double)n / (1.0 / CRANE_RT_TC_AUTO_STEP); /* n / 100: the double nearest to the decimal tc */
}

/* a candidate's next piece of work (crane_rt_plan_search_t.part) */
#define PART_SOLVE ((uint32_t)0U)
#define PART_TICKS ((uint32_t)1U)
#define PART_GRID ((uint32_t)2U)
#define PART_FINISH ((uint32_t)3U)

/* ---- the planning state: the same search, one bounded step per scan ----------------------------- */

bool crane_rt_plan_shaped(const crane_program_config_t *cfg)
{
    return (cfg != NULL) && ((cfg->lift != CRANE_LIFT_PAPER) || (cfg->time_unit != 0.0));
}

bool crane_rt_plan_incremental(const crane_program_config_t *cfg, double tc)
{
    return (cfg != NULL) && ((tc == CRANE_RT_TC_AUTO) || crane_rt_plan_shaped(cfg));
}

/* The time units one phase is searched with: CRANE_RT_TIME_UNITS (time_unit = auto), else one. */
static uint32_t unit_count(const crane_program_config_t *cfg)
{
    return (cfg->time_unit == CRANE_RT_TIME_UNIT_AUTO) ? CRANE_RT_TIME_UNITS_COUNT : 1U;
}

/* The smooth programme's cost time unit of the search's current unit [s] (0: the unit weights). */
static double search_unit(const crane_rt_plan_search_t *s, const crane_program_config_t *cfg)
{
    static const double UNITS[CRANE_RT_TIME_UNITS_COUNT] = CRANE_RT_TIME_UNITS;
    return (cfg->time_unit == CRANE_RT_TIME_UNIT_AUTO) ? UNITS[s->unit % CRANE_RT_TIME_UNITS_COUNT] : cfg->time_unit;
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
    return (s->rq.tc == CRANE_RT_TC_AUTO) ? crane_rt_plan_tc_of_index(s->index) : s->rq.tc;
}

/* The tc search of one time unit from its start: the geometric scan from the programme's shortest. */
static void search_reset(crane_rt_plan_search_t *s, const crane_program_config_t *cfg)
{
    s->bisect = false;
    s->checks = 0U;
    s->hi = 0U;
    s->window = 0U;
    s->part = PART_SOLVE;
    s->lmin = INFINITY;
    s->lmax = -INFINITY;
    if (s->rq.tc == CRANE_RT_TC_AUTO) {
        const double tc_min = (cfg->programme == CRANE_PROGRAMME_SMOOTH) ? CRANE_SMOOTH_TC_MIN : CRANE_TC_MIN;
        s->n = (uint32_t)ceil((tc_min / CRANE_RT_TC_AUTO_STEP) - 1e-6);
        s->lo = s->n - 1U; /* below the programme's shortest: not solvable */
        s->index = s->n;
    }
}

/*
 * lift = cruise, window w >= 1 of the tc under check: lib's cruise grid (crane_plan_shortest_shape) in
 * its own expressions. Blend share beta = 0.05 + 0.45 k / 16 (k = w - 1) at the cruise speed
 * v_c = CRANE_RT_CRUISE_SPEED x the hoist limit; window t_b = |zk| / (v_c (1 - beta)), at least
 * CRANE_LIFT_FRACTION_MIN tc; a window longer than tc is cut to tc and is the tc's last (*cut); off the
 * grid, the blend share that keeps v_c. False: no such lift (its blend share below CRANE_CRUISE_BLEND_MIN).
 */
static bool cruise_window(const crane_rt_plan_search_t *s, const crane_program_config_t *cfg, uint32_t w,
                          double *fraction, double *beta, bool *cut)
{
    const double tc = search_tc(s);
    const double vc = fmin(cfg->limits.max[CRANE_LIMIT_HOIST_SPEED], CRANE_WIRE_HOIST_SPEED_MAX) * CRANE_RT_CRUISE_SPEED;
    const double dz = fabs(s->rq.ze - s->rq.z0);
    const double k = (double)w - 1.0;
    const double shortest = CRANE_LIFT_FRACTION_MIN * tc;
    double b = 0.05 + (0.45 * (k / ((double)CRANE_RT_LIFT_WINDOWS - 2.0)));
    const double on_grid = dz / (vc * (1.0 - b));
    double tb = on_grid;
    *cut = false;
    if (tb >= tc) {
        tb = tc;
        *cut = true;
    } else if (tb < shortest) {
        tb = shortest;
    } else {
        /* on the grid */
    }
    if (tb != on_grid) {
        b = fmin(CRANE_CRUISE_BLEND_MAX, 1.0 - (dz / (vc * tb)));
    }
    *fraction = tb / tc;
    *beta = b;
    return b >= CRANE_CRUISE_BLEND_MIN;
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
    if ((cfg->lift == CRANE_LIFT_CRUISE) || (cfg->time_unit != 0.0)) {
        /* the shape options: window 0 is the programme's own lift, as lib's search tries it first */
        crane_shape_t shape = {search_unit(s, cfg), 0.0};
        double fraction = 0.5;
        bool cut = false;
        crane_lift_t lift = CRANE_LIFT_PAPER;
        if ((s->window > 0U) && (cfg->lift == CRANE_LIFT_CRUISE)) {
            lift = CRANE_LIFT_CRUISE;
            (void)cruise_window(s, cfg, s->window, &fraction, &shape.cruise_blend, &cut);
        } else if ((s->window > 0U) && (cfg->lift == CRANE_LIFT_OVERLAP)) {
            lift = CRANE_LIFT_OVERLAP;
            fraction = 0.5 + (0.5 * (((double)s->window - 1.0) / ((double)CRANE_RT_LIFT_WINDOWS - 2.0)));
        } else {
            /* the programme's own lift */
        }
        st = crane_trajectory_solve_shape(&req, cfg->programme, lift, fraction, &shape, &s->cand.traj, diag);
    } else if (cfg->lift == CRANE_LIFT_OVERLAP) {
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
            (void)crane_rt_fail(diag, "plan: eval at t [s]", t, 0.0, tc);
            s->detail = 0;
        } else {
            const crane_cause_t c = crane_rt_check_outputs(cfg, machine, &s->cur, &s->prev, true,
                                                           s->rq.handover && (s->tick == 0U), &axis);
            if (c != CRANE_CAUSE_NONE) {
                ok = false;
                crane_rt_plan_limit_diag(diag, cfg, machine, c, (uint32_t)axis, &s->cur, &s->prev);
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

/* lib's grid check: the limits (and, lift = overlap or cruise, the obstacles' clearance). */
static bool search_grid(crane_rt_plan_search_t *s, const crane_program_config_t *cfg, crane_diag_t *diag)
{
    crane_status_t st;
    s->step_grids++;
    if (cfg->lift != CRANE_LIFT_PAPER) {
        crane_clearance_t clearance;
        st = crane_plan_check_obstacles(s->params, &s->cand.traj, &cfg->limits, NULL, &cfg->obstacles,
                                        CRANE_RT_PLAN_INTERVALS, &clearance, diag);
    } else {
        st = crane_plan_check(s->params, &s->cand.traj, &cfg->limits, CRANE_RT_PLAN_INTERVALS, NULL, diag);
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

/* A candidate failed: the next window of the same tc (lift = cruise: the next lift on lib's grid, none
 * after a cut one), or the tc fails. cfg: the candidates' (scaled) configuration. */
static void search_reject(crane_rt_plan_search_t *s, const crane_program_config_t *cfg)
{
    bool next = false;
    if ((cfg->lift == CRANE_LIFT_OVERLAP) && ((s->window + 1U) < CRANE_RT_LIFT_WINDOWS)) {
        s->window++;
        next = true;
    } else if (cfg->lift == CRANE_LIFT_CRUISE) {
        double fraction = 0.0;
        double beta = 0.0;
        bool cut = false;
        uint32_t w = s->window;
        if (w > 0U) {
            (void)cruise_window(s, cfg, w, &fraction, &beta, &cut);
        }
        while (!next && !cut && ((w + 1U) < CRANE_RT_LIFT_WINDOWS)) {
            w++;
            next = cruise_window(s, cfg, w, &fraction, &beta, &cut);
        }
        s->window = next ? w : s->window;
    } else {
        /* the paper lift: one window */
    }
    if (next) {
        s->part = PART_SOLVE;
    } else {
        search_advance(s, false);
    }
}

/* One time unit's search is over (found: s->best is its plan): s->top keeps the shortest cycle over
 * the units (the first listed on a tie, as lib's search). True when no unit is left: the finish (or
 * the failure) follows; otherwise the next unit's search begins. */
static bool search_unit_end(crane_rt_plan_search_t *s, const crane_program_config_t *cfg, bool found)
{
    bool last = true;
    if (s->unit < unit_count(cfg)) {
        if (found && (!s->found || (s->best.traj.request.tc < s->top.traj.request.tc))) {
            s->top = s->best;
            s->top_lmin = s->lmin;
            s->top_lmax = s->lmax;
            s->found = true;
        }
        s->unit++;
        /* an explicit tc: the first unit whose plan passes is as short as any other */
        last = (s->unit >= unit_count(cfg)) || (found && (s->rq.tc != CRANE_RT_TC_AUTO));
        if (!last) {
            search_reset(s, cfg);
        }
    }
    return last;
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
        const bool grid_first = (cfg->lift != CRANE_LIFT_PAPER);
        search_config(s, cfg, &scaled);
        if (s->steps == 0U) {
            search_reset(s, cfg);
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
                    search_reject(s, &scaled);
                } else if (!search_grid(s, &scaled, diag)) {
                    search_reject(s, &scaled);
                } else {
                    s->part = PART_TICKS;
                }
            } else if ((s->part == PART_SOLVE) && !grid_first && (s->step_solves < CRANE_RT_PLAN_STEP_SOLVES) &&
                       (room > 0U)) {
                if (!search_solve(s, &scaled, machine, sv, diag)) {
                    s->detail = (int32_t)diag->min;
                    search_reject(s, &scaled);
                } else if (!search_ticks(s, &scaled, machine, room, diag, &done)) {
                    search_reject(s, &scaled);
                } else {
                    s->part = done ? PART_GRID : PART_TICKS;
                }
            } else if ((s->part == PART_TICKS) && (room > 0U)) {
                if (!search_ticks(s, &scaled, machine, room, diag, &done)) {
                    search_reject(s, &scaled);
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
                    search_reject(s, &scaled);
                }
            } else if ((s->part == PART_FINISH) && fresh) {
                more = false;
                if (!search_unit_end(s, cfg, true)) {
                    /* the next time unit's search, from the next step */
                } else if ((machine->finish != NULL) &&
                           (machine->finish(cfg, s->params, &s->top, s->top_lmin, s->top_lmax, law) != CRANE_RT_OK)) {
                    (void)crane_rt_fail(&s->diag, "plan: feedback gain table over the rope length [m]", s->top_lmin,
                                        s->top_lmin, s->top_lmax);
                    s->detail = -1;
                    s->state = CRANE_RT_PLAN_FAILED;
                } else {
                    *plan = s->top;
                    s->state = CRANE_RT_PLAN_DONE;
                }
            } else {
                more = false; /* this step's budget is spent: the rest next scan */
            }
            more = more && (s->state == CRANE_RT_PLAN_RUNNING);
        }
        if ((s->state == CRANE_RT_PLAN_FAILED) && (s->unit < unit_count(cfg))) {
            /* this unit found no tc: the next unit, or the finish of an earlier unit's plan */
            const bool last = search_unit_end(s, cfg, false);
            if (!last || s->found) {
                s->state = CRANE_RT_PLAN_RUNNING;
            }
            if (last && s->found) {
                s->part = PART_FINISH;
                s->unit = unit_count(cfg);
            }
        }
        result = s->state;
        if (result != CRANE_RT_PLAN_RUNNING) {
            s->state = (result == CRANE_RT_PLAN_DONE) ? CRANE_RT_PLAN_IDLE : CRANE_RT_PLAN_FAILED;
        }
    }
    return result;
}

