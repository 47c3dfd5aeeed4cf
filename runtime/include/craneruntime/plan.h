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

/**
 * lift = overlap: the lift windows one tc is tried with, in crane_plan_shortest_lift's order
 * (craneopt/planner.h): the programme's own (paper) lift, then t_b / tc = 1/2, 1/2 + 1/32, ..., 1.
 * The first window whose plan passes every check is the tc's.
 */
#define CRANE_RT_LIFT_WINDOWS 18U

/**
 * The per-scan budget of the planning state (crane_rt_plan_step): one step, i.e. one scan, does
 * one of: (a) at most CRANE_RT_PLAN_STEP_SOLVES candidate solves (each with the law's prepare) and
 * at most CRANE_RT_PLAN_STEP_TICKS ticks of their tick checks together (a failing candidate usually
 * fails at its first ticks, the next one follows in the same step); (b) lib's grid check of one
 * candidate (CHECK_INTERVALS = 2000 evaluations; with lift = overlap the obstacles' clearance at
 * the same grid too, and the candidate's solve: a window usually fails here, before its ticks);
 * (c) the law's finish (its gain table). A passing candidate of tc takes
 * ceil((tc / period + 1) / CRANE_RT_PLAN_STEP_TICKS) + 1 steps, the finish one more.
 * docs/RUNTIME.md "Planning state" gives the instructions measured.
 */
#define CRANE_RT_PLAN_STEP_TICKS 500U
#define CRANE_RT_PLAN_STEP_SOLVES 8U

/** The planner's grid check of a candidate (crane_plan_check, crane_plan_check_obstacles): intervals. */
#define CRANE_RT_PLAN_INTERVALS 2000

/**
 * lift = cruise: the cruise arc's speed as a share of the hoist speed limit (lib's default,
 * crane_shape_options_t.cruise_speed). A tc's windows are the programme's own lift, then lib's cruise
 * grid: blend shares t_a / t_b = 0.05, 0.05 + 0.45/16, ..., 0.5 (CRANE_RT_LIFT_WINDOWS - 1 lifts,
 * crane_plan_shortest_shape), up to the first whose window is cut to tc.
 */
#define CRANE_RT_CRUISE_SPEED 0.95

/**
 * [cycle] time_unit = auto: the smooth programme's cost time units theta [s] tried, in this order;
 * each is a whole tc search, the shortest cycle wins (the first listed on a tie). The same list as
 * crane-plan --time-unit auto's (CRANE_PLAN_TIME_UNITS, tools/crane-plan/crane_plan_args.h; a test
 * compares them).
 */
#define CRANE_RT_TIME_UNITS {0.8, 1.0}
#define CRANE_RT_TIME_UNITS_COUNT 2U

/** Where the planning state is (crane_rt_plan_search_t). */
typedef enum {
    CRANE_RT_PLAN_IDLE = 0,    /**< no search (never begun, or its result taken) */
    CRANE_RT_PLAN_RUNNING = 1, /**< steps left: the phase waits ("planning") */
    CRANE_RT_PLAN_DONE = 2,    /**< the plan is in *plan, the law's table built */
    CRANE_RT_PLAN_FAILED = 3   /**< no plan: diag and detail say why */
} crane_rt_plan_state_t;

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
 * The resumable planning state of one phase (PLC style: no heap, no recursion, a bounded amount of
 * work per scan). Treat as private; the fields below are read by the tests and the status only.
 */
typedef struct {
    crane_rt_plan_state_t state;
    crane_rt_phase_request_t rq;
    const crane_machine_t *params;
    crane_program_outputs_t last;  /**< the value sent last when the search began (the first tick's) */
    bool bisect;                   /**< tc = auto: the bisection has begun (the geometric scan passed) */
    uint32_t n;                    /**< tc = auto: the tc index of the geometric scan */
    uint32_t lo;                   /**< ... the last failing index, the first passing one (0: none) */
    uint32_t hi;
    uint32_t n_max;
    uint32_t index;                /**< the tc index of the candidate under check */
    uint32_t window;               /**< its lift window (0: the programme's own lift) */
    uint32_t part;                 /**< its next piece of work: solve, ticks, grid check; finish */
    uint32_t tick;                 /**< next tick of its tick check */
    crane_program_outputs_t prev;  /**< the tick check's previous and current value */
    crane_program_outputs_t cur;
    double l0;                     /**< its rope range so far [m] */
    double l1;
    crane_rt_plan_t cand;
    crane_rt_plan_t best;          /**< the plan of the shortest passing tc so far */
    double lmin;                   /**< its rope range [m] */
    double lmax;
    uint32_t checks;               /**< tc values decided, this unit (tc = auto: <= CRANE_RT_TC_AUTO_CHECKS) */
    uint32_t unit;                 /**< the time unit searched (index of CRANE_RT_TIME_UNITS; 0 with one) */
    bool found;                    /**< a unit's search has passed: top is its plan */
    crane_rt_plan_t top;           /**< the shortest plan over the units searched so far */
    double top_lmin;               /**< its rope range [m] */
    double top_lmax;
    uint32_t candidates;           /**< (tc, window) candidates solved */
    uint32_t steps;                /**< steps taken */
    uint32_t step_ticks;           /**< the last step's work: ticks evaluated, solves, grid checks */
    uint32_t step_solves;
    uint32_t step_grids;
    crane_diag_t diag;             /**< FAILED: why (as crane_rt_plan_phase's) */
    int32_t detail;
} crane_rt_plan_search_t;

/**
 * Begins the planning of one phase over several scans: rq->tc = CRANE_RT_TC_AUTO searches the
 * shortest tc exactly as crane_rt_plan_shortest does (the same tc found); with cfg->lift = overlap
 * or cruise, each tc is tried with the CRANE_RT_LIFT_WINDOWS windows and crane.ini's obstacles (lib's
 * crane_plan_check_obstacles: the guaranteed clearance of the path, its sway included); with
 * cfg->time_unit = CRANE_RT_TIME_UNIT_AUTO the search runs once per CRANE_RT_TIME_UNITS entry. *last and
 * *rq are copied. No work is done here: each crane_rt_plan_step does one step of the budget.
 */
crane_rt_status_t crane_rt_plan_begin(crane_rt_plan_search_t *search, const crane_machine_t *params,
                                      const crane_program_outputs_t *last, const crane_rt_phase_request_t *rq);

/**
 * One step (one scan's budget, CRANE_RT_PLAN_STEP_TICKS). Returns the state after the step:
 * RUNNING (call again next scan), DONE (*plan and the law's table replaced; the state then is
 * IDLE again for the next phase), FAILED (search->diag, search->detail say why; *plan untouched).
 */
crane_rt_plan_state_t crane_rt_plan_step(crane_rt_plan_search_t *search, const crane_program_config_t *cfg,
                                         const crane_rt_machine_t *machine, const crane_rt_supervision_t *sv,
                                         crane_rt_plan_t *plan, crane_rt_law_t *law);

/** Phases that plan over several scans (crane_rt_plan_begin): tc = auto, or crane_rt_plan_shaped. The
 *  others plan in their entry scan (crane_rt_plan_phase), as they always have. */
bool crane_rt_plan_incremental(const crane_program_config_t *cfg, double tc);

/** lift = overlap or cruise, or a cost time unit set ([cycle] time_unit other than 1 s): planned by the
 *  planning state only (crane_rt_plan_phase steps it to its end; crane_rt_plan_shortest ignores them). */
bool crane_rt_plan_shaped(const crane_program_config_t *cfg);

/** The tc of index n of the CRANE_RT_TC_AUTO_STEP grid [s]: the double nearest to n / 100. */
double crane_rt_plan_tc_of_index(uint32_t n);

/** The diagnosis of the sent value (cur; prev the one before) of axis that failed the check c. */
void crane_rt_plan_limit_diag(crane_diag_t *diag, const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                              crane_cause_t c, uint32_t axis, const crane_program_outputs_t *cur,
                              const crane_program_outputs_t *prev);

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
