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

/** One phase to plan. */
typedef struct {
    crane_direction_t direction;
    double x0;          /**< start of the payload [m] */
    double z0;
    double xe;          /**< end of the payload [m] */
    double ze;
    double tc;          /**< [s] */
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

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_PLAN_H */
