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

crane_rt_status_t crane_rt_plan_phase(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                      const crane_machine_t *params, const crane_rt_supervision_t *sv,
                                      const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq,
                                      crane_rt_plan_t *plan, crane_rt_law_t *law, crane_diag_t *diag,
                                      int32_t *detail)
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
    *detail = -1;
    if ((crane_trajectory_solve(&req, &next.traj, diag) != CRANE_OK) ||
        (crane_plan_check(params, &next.traj, &cfg->limits, CHECK_INTERVALS, NULL, diag) != CRANE_OK) ||
        ((machine->prepare != NULL) &&
         (machine->prepare(cfg, params, sv->meas, sv->meas_seen, &next, diag) != CRANE_RT_OK))) {
        st = CRANE_RT_E_PLAN;
        *detail = (diag != NULL) ? (int32_t)diag->min : -1;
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
            lmin = fmin(lmin, cur.hoist_length);
            lmax = fmax(lmax, cur.hoist_length);
            prev = cur;
            k++;
        }
        if ((st == CRANE_RT_OK) && (machine->finish != NULL) &&
            (machine->finish(cfg, params, &next, lmin, lmax, law) != CRANE_RT_OK)) {
            st = CRANE_RT_E_PLAN;
            plan_diag(diag, "plan: feedback gain table over the rope length [m]", lmin, lmin, lmax);
            *detail = -1;
        }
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
