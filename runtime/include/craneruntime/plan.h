/*
 * craneruntime/plan.h - phase planning of the scan program: at each phase entry, solve the payload
 * path once (lib/: crane_trajectory_solve), check it on the planner's grid (crane_plan_check), let
 * the machine's control law prepare its reference, then check every value that will actually be
 * sent (the tick grid k * period, right-hand limits) against the absolute and rate limits, starting
 * from the value sent last, and let the law finish (e.g. its gain table over the planned rope
 * range). A failure is a planning error; nothing is clamped.
 */
#ifndef CRANERUNTIME_PLAN_H
#define CRANERUNTIME_PLAN_H

#include <stdbool.h>

#include "craneruntime/machine.h"
#include "craneruntime/program_types.h"
#include "craneruntime/supervision.h"

#ifdef __cplusplus
extern "C" {
#endif

/** tc = auto (rq->tc == CRANE_RT_TC_AUTO): the grid of the search [s]; the tc found is a multiple. */
#define CRANE_RT_TC_AUTO_STEP 0.01
/**
 * tc = auto: the most candidate plans one search checks. The scan doubles tc from the programme's
 * shortest (1 s paper, 2 s smooth) to CRANE_TC_MAX (600 s): at most 11 candidates; the bisection
 * between the last failing and the first passing index then at most 15 (a bracket of <= 25600
 * steps), and the two together at most 25. The cost of a candidate is lib's grid check
 * (CHECK_INTERVALS evaluations) plus one evaluation per scan of the phase (docs/RUNTIME.md
 * "tc = auto" gives the instructions measured).
 */
#define CRANE_RT_TC_AUTO_CHECKS 26U

/** One phase to plan. */
typedef struct {
    crane_direction_t direction;
    double x0;          /**< start of the payload [m] */
    double z0;
    double xe;          /**< end of the payload [m] */
    double ze;
    double tc;          /**< [s]; CRANE_RT_TC_AUTO: the shortest safe tc (crane_rt_plan_shortest) */
    bool handover;      /**< the first tick follows the manual handover (static-load rates exempt) */
} crane_rt_phase_request_t;

/**
 * Plans one phase for the parameter set params (full or empty grab). On success *plan and the
 * law's table are replaced; on failure neither is touched, diag says what failed (field, value
 * and allowed range: lib's own diagnosis of the path, or the sent value beyond its limit or rate,
 * "eval" at the time t in [0, tc], "feedback" for the rope range [lmin, lmax]) and *detail the
 * axis of a limit or rate (lib's failures: its diag's min, as the event's detail has always been).
 */
crane_rt_status_t crane_rt_plan_phase(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                      const crane_machine_t *params, const crane_rt_supervision_t *sv,
                                      const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq,
                                      crane_rt_plan_t *plan, crane_rt_law_t *law, crane_diag_t *diag,
                                      int32_t *detail);

/**
 * The parameter set a phase is planned with: the configured one (cfg's transfer_machine, full
 * grab, or return_machine, empty grab), or, with [cycle] mass_source = measured, a copy of it with
 * the payload mass replaced by the load cell's estimate (the path, the limit check, the feedback's
 * model and gains, the friction and static-effort feedforward all take it from here). *out is the
 * storage of the copy; the result is configured or out.
 */
const crane_machine_t *crane_rt_plan_params(const crane_program_config_t *cfg, const crane_machine_t *configured,
                                            bool measured, double mass, crane_machine_t *out);

/**
 * tc = auto, the search alone (crane_rt_plan_phase runs it when rq->tc == CRANE_RT_TC_AUTO): the
 * shortest tc on the CRANE_RT_TC_AUTO_STEP grid whose plan passes every check of a phase entry
 * (lib's grid check of the limits, sway and reach; the law's prepare; every value sent at the scan
 * period from *last: limits, DBC ranges, per-scan force, torque and hoist rates), each limit scaled
 * by cfg->utilisation_margin. tc - CRANE_RT_TC_AUTO_STEP was checked and failed (or is below the
 * programme's shortest tc). *plan: the plan at the tc found (plan->traj.request.tc); *checks: the
 * candidates checked (<= CRANE_RT_TC_AUTO_CHECKS). The law's table is not built (crane_rt_plan_phase
 * does). Failure: no tc up to CRANE_TC_MAX passes; diag says why at the last candidate.
 */
crane_rt_status_t crane_rt_plan_shortest(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                         const crane_machine_t *params, const crane_rt_supervision_t *sv,
                                         const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq,
                                         crane_rt_plan_t *plan, uint32_t *checks, crane_diag_t *diag,
                                         int32_t *detail);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_PLAN_H */
