/*
 * Phase planning (craneruntime/plan.h). Pure: no I/O; the plan under construction lives on the
 * stack and replaces the program's only when every check passed.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "craneruntime/plan.h"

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
            (void)crane_rt_fail(diag, "plan: eval at t [s]", t, 0.0, tc);
            *detail = 0;
        } else {
            const crane_cause_t c = crane_rt_check_outputs(cfg, machine, &cur, &prev, true,
                                                           rq->handover && (k == 0U), &axis);
            if (c != CRANE_CAUSE_NONE) {
                st = CRANE_RT_E_PLAN;
                crane_rt_plan_limit_diag(diag, cfg, machine, c, (uint32_t)axis, &cur, &prev);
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
        (!ticks_first && (crane_plan_check(params, &next->traj, &cfg->limits, CRANE_RT_PLAN_INTERVALS, NULL, diag) != CRANE_OK)) ||
        ((machine->prepare != NULL) &&
         (machine->prepare(cfg, params, sv->meas, sv->meas_seen, next, diag) != CRANE_RT_OK))) {
        st = CRANE_RT_E_PLAN;
        *detail = (diag != NULL) ? (int32_t)diag->min : -1;
    } else {
        st = tick_check(cfg, machine, params, last, rq, tc, next, lmin, lmax, diag, detail);
        if ((st == CRANE_RT_OK) && ticks_first &&
            (crane_plan_check(params, &next->traj, &cfg->limits, CRANE_RT_PLAN_INTERVALS, NULL, diag) != CRANE_OK)) {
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
        if (plan_candidate(&scaled, machine, params, sv, last, rq, crane_rt_plan_tc_of_index(n), true, &cand, &l0, &l1, diag,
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
        if (plan_candidate(&scaled, machine, params, sv, last, rq, crane_rt_plan_tc_of_index(mid), true, &cand, &l0, &l1, &d,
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
    if (crane_rt_plan_shaped(cfg)) {
        st = plan_overlap_now(cfg, machine, params, sv, last, rq, &next, law, diag, detail);
    } else if (rq->tc == CRANE_RT_TC_AUTO) {
        st = plan_shortest(cfg, machine, params, sv, last, rq, &next, &lmin, &lmax, &checks, diag, detail);
    } else {
        st = plan_candidate(cfg, machine, params, sv, last, rq, rq->tc, false, &next, &lmin, &lmax, diag, detail);
    }
    if ((st == CRANE_RT_OK) && !crane_rt_plan_shaped(cfg) && (machine->finish != NULL) &&
        (machine->finish(cfg, params, &next, lmin, lmax, law) != CRANE_RT_OK)) {
        st = CRANE_RT_E_PLAN;
        (void)crane_rt_fail(diag, "plan: feedback gain table over the rope length [m]", lmin, lmin, lmax);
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

/* lift = overlap or cruise, or a time unit, in one call (crane_rt_plan_phase: tools and tests; the sequencer steps it): the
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
