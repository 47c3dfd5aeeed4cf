/*
 * Phase planning (craneruntime/plan.h). Pure: no I/O; the plan under construction lives on the
 * stack and replaces the program's only when every check passed.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "craneruntime/plan.h"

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

crane_rt_status_t crane_rt_plan_phase(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                      const crane_machine_t *params, const crane_rt_supervision_t *sv,
                                      const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq,
                                      crane_rt_plan_t *plan, crane_rt_law_t *law, crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    crane_trajectory_request_t req;
    crane_rt_plan_t next;
    const double tc = rq->tc;
    (void)memset(&next.move, 0, sizeof(next.move));
    req.x0 = rq->x0;
    req.z0 = rq->z0;
    req.xk = rq->xe - rq->x0;
    req.zk = rq->ze - rq->z0;
    req.tc = tc;
    req.g = cfg->g;
    req.direction = rq->direction;
    if (crane_trajectory_solve(&req, &next.traj, diag) != CRANE_OK) {
        st = CRANE_RT_E_PLAN;
    } else if (crane_plan_check(params, &next.traj, &cfg->limits, CHECK_INTERVALS, NULL, diag) != CRANE_OK) {
        st = CRANE_RT_E_PLAN;
    } else if ((machine->prepare != NULL) &&
               (machine->prepare(cfg, params, sv->meas, sv->meas_seen, &next, diag) != CRANE_RT_OK)) {
        st = CRANE_RT_E_PLAN;
    } else {
        crane_program_outputs_t prev = *last;
        crane_program_outputs_t cur = *last;
        const double ticks = ceil(tc / cfg->period);
        uint32_t k = 0U;
        double lmin = INFINITY;
        double lmax = -INFINITY;
        while ((st == CRANE_RT_OK) && ((double)k <= ticks)) {
            const double t = (double)k * cfg->period;
            int32_t axis = -1;
            if (machine->eval(cfg, params, &next, t, &cur, NULL) != CRANE_OK) {
                st = CRANE_RT_E_PLAN;
                plan_diag(diag, "eval", t, 0.0, tc);
            } else {
                const crane_cause_t c = crane_rt_check_outputs(cfg, machine, &cur, &prev, true,
                                                               rq->handover && (k == 0U), &axis);
                if (c != CRANE_CAUSE_NONE) {
                    st = CRANE_RT_E_PLAN;
                    plan_diag(diag, (c == CRANE_CAUSE_SETPOINT_RATE) ? "rate_limit" : "wire_limit", t,
                              (double)axis, tc);
                }
            }
            lmin = fmin(lmin, cur.hoist_length);
            lmax = fmax(lmax, cur.hoist_length);
            prev = cur;
            k++;
        }
        if ((st == CRANE_RT_OK) && (machine->finish != NULL) &&
            (machine->finish(cfg, params, &next, lmin, lmax, law) != CRANE_RT_OK)) {
            st = CRANE_RT_E_PLAN;
            plan_diag(diag, "feedback", lmin, -1.0, lmax);
        }
    }
    if (st == CRANE_RT_OK) {
        *plan = next;
    }
    return st;
}
