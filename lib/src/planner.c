/*
 * Phase-entry planning and the per-tick setpoint for either machine (see craneopt/planner.h).
 */
#include <math.h>
#include <stddef.h>

#include "craneopt/planner.h"
#include "internal.h"

#define SCAN_STEPS 32      /* geometric scan points between tc_min and tc_max */
#define BISECT_MAX 64      /* bisection iterations at most (tolerance ends it sooner) */

static const char *const LIMIT_NAMES[CRANE_LIMIT_ALL_COUNT] = {
    "suspension_speed", "suspension_accel", "drive_force",      "jib_torque",      "lever_torque",
    "rope_angle",       "hoist_speed",      "drive_force_rate", "jib_torque_rate", "lever_torque_rate"};

crane_limit_t crane_rate_limit(crane_rate_t rate)
{
    static const crane_limit_t RATE_LIMITS[CRANE_RATE_COUNT] = {CRANE_LIMIT_DRIVE_FORCE_RATE, CRANE_LIMIT_JIB_TORQUE_RATE,
                                                                CRANE_LIMIT_LEVER_TORQUE_RATE};
    crane_limit_t limit = CRANE_LIMIT_ALL_COUNT;
    if ((uint32_t)rate < (uint32_t)CRANE_RATE_COUNT) {
        limit = RATE_LIMITS[rate];
    }
    return limit;
}

const char *crane_limit_name(crane_limit_t limit)
{
    const char *name = "unknown_limit";
    if ((uint32_t)limit < (uint32_t)CRANE_LIMIT_ALL_COUNT) { /* one unsigned test: enums may be unsigned (-fshort-enums) */
        name = LIMIT_NAMES[limit];
    }
    return name;
}

bool crane_limit_applies(crane_machine_kind_t kind, crane_limit_t limit)
{
    bool applies = true;
    if ((limit == CRANE_LIMIT_DRIVE_FORCE) || (limit == CRANE_LIMIT_DRIVE_FORCE_RATE)) {
        applies = (kind == CRANE_MACHINE_BRIDGE);
    } else if ((limit == CRANE_LIMIT_JIB_TORQUE) || (limit == CRANE_LIMIT_LEVER_TORQUE) ||
               (limit == CRANE_LIMIT_JIB_TORQUE_RATE) || (limit == CRANE_LIMIT_LEVER_TORQUE_RATE)) {
        applies = (kind == CRANE_MACHINE_HARBOUR);
    } else {
        applies = ((uint32_t)limit < (uint32_t)CRANE_LIMIT_COUNT);
    }
    return applies;
}

crane_status_t crane_machine_validate(const crane_machine_t *machine, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if (machine == NULL) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else if (machine->kind == CRANE_MACHINE_BRIDGE) {
        st = crane_bridge_params_validate(&machine->bridge, diag);
    } else if (machine->kind == CRANE_MACHINE_HARBOUR) {
        st = crane_harbour_params_validate(&machine->harbour, diag);
    } else {
        st = crane_fail(CRANE_E_RANGE, diag, "machine", (crane_real_t)machine->kind, CRANE_R(0.0), CRANE_R(1.0));
    }
    return st;
}

crane_status_t crane_limits_validate(const crane_machine_t *machine, const crane_limits_t *limits,
                                     crane_diag_t *diag)
{
    crane_status_t st = crane_machine_validate(machine, diag);
    if ((st == CRANE_OK) && (limits == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    }
    for (int32_t i = 0; (i < (int32_t)CRANE_LIMIT_COUNT) && (st == CRANE_OK); i++) {
        const crane_limit_t lim = (crane_limit_t)i;
        if (crane_limit_applies(machine->kind, lim)) {
            st = crane_check_range(LIMIT_NAMES[i], limits->max[i], CRANE_R(1e-9), CRANE_R(1e12), diag);
        }
    }
    return st;
}

crane_status_t crane_rate_limits_validate(const crane_rate_limits_t *rates, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if (rates == NULL) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    }
    for (int32_t i = 0; (i < (int32_t)CRANE_RATE_COUNT) && (st == CRANE_OK); i++) {
        st = crane_check_range(LIMIT_NAMES[crane_rate_limit((crane_rate_t)i)], rates->max[i], CRANE_R(0.0),
                               CRANE_RATE_LIMIT_MAX, diag);
    }
    return st;
}

crane_status_t crane_machine_eval(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                  crane_real_t t, crane_side_t side, crane_setpoint_t *out, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((machine == NULL) || (out == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        st = crane_trajectory_eval(trajectory, t, side, &out->payload, diag);
    }
    if (st == CRANE_OK) {
        if (machine->kind == CRANE_MACHINE_BRIDGE) {
            st = crane_bridge_eval(&machine->bridge, &out->payload, &out->bridge, diag);
        } else if (machine->kind == CRANE_MACHINE_HARBOUR) {
            crane_rope_state_t rope;
            st = crane_harbour_rope_level(&machine->harbour, &out->payload, &rope, diag);
            if (st == CRANE_OK) {
                st = crane_harbour_eval(&machine->harbour, &out->payload, &rope, &out->harbour, diag);
            }
        } else {
            st = crane_fail(CRANE_E_RANGE, diag, "machine", (crane_real_t)machine->kind, CRANE_R(0.0), CRANE_R(1.0));
        }
    }
    return st;
}

/* The limited quantities of one tick, indexed by crane_limit_t (0 where not applicable). */
static void limited_values(const crane_machine_t *machine, const crane_setpoint_t *sp,
                           crane_real_t v[CRANE_LIMIT_COUNT])
{
    const crane_rope_state_t *rope =
        (machine->kind == CRANE_MACHINE_BRIDGE) ? &sp->bridge.rope : &sp->harbour.rope;
    v[CRANE_LIMIT_SUSPENSION_SPEED] = CRANE_FABS(rope->xi[1]);
    v[CRANE_LIMIT_SUSPENSION_ACCEL] = CRANE_FABS(rope->xi[2]);
    v[CRANE_LIMIT_DRIVE_FORCE] = (machine->kind == CRANE_MACHINE_BRIDGE) ? CRANE_FABS(sp->bridge.Fd) : CRANE_R(0.0);
    v[CRANE_LIMIT_JIB_TORQUE] = (machine->kind == CRANE_MACHINE_HARBOUR) ? CRANE_FABS(sp->harbour.M_A) : CRANE_R(0.0);
    v[CRANE_LIMIT_LEVER_TORQUE] = (machine->kind == CRANE_MACHINE_HARBOUR) ? CRANE_FABS(sp->harbour.M_B) : CRANE_R(0.0);
    v[CRANE_LIMIT_ROPE_ANGLE] = CRANE_FABS(sp->payload.psi[0]);
    v[CRANE_LIMIT_HOIST_SPEED] = CRANE_FABS(rope->l[1]);
}

/* The rate-limited drive setpoints of one tick, indexed by crane_rate_t (0 where not applicable). */
static void drive_values(const crane_machine_t *machine, const crane_setpoint_t *sp, crane_real_t d[CRANE_RATE_COUNT])
{
    const bool bridge = (machine->kind == CRANE_MACHINE_BRIDGE);
    d[CRANE_RATE_DRIVE_FORCE] = bridge ? sp->bridge.Fd : CRANE_R(0.0);
    d[CRANE_RATE_JIB_TORQUE] = bridge ? CRANE_R(0.0) : sp->harbour.M_A;
    d[CRANE_RATE_LEVER_TORQUE] = bridge ? CRANE_R(0.0) : sp->harbour.M_B;
}

/* Updates the peaks with the tick at (t, side); drives (optional) receives its drive setpoints. */
static crane_status_t peak_at(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                              crane_real_t t, crane_side_t side, crane_peaks_t *peaks,
                              crane_real_t drives[CRANE_RATE_COUNT], crane_diag_t *diag)
{
    crane_setpoint_t sp;
    crane_status_t st = crane_machine_eval(machine, trajectory, t, side, &sp, diag);
    if ((st == CRANE_OK) && (drives != NULL)) {
        drive_values(machine, &sp, drives);
    }
    if (st == CRANE_OK) {
        crane_real_t v[CRANE_LIMIT_COUNT];
        limited_values(machine, &sp, v);
        for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_COUNT; i++) {
            if (v[i] > peaks->value[i]) {
                peaks->value[i] = v[i];
                peaks->time[i] = t;
            }
        }
    }
    return st;
}

/* One side of a joint, inside the smooth piece next to it: which joint and which way. */
typedef struct {
    int32_t joint;          /* 0, tau or tc: index into the joint times */
    crane_real_t direction; /* +1: the piece after the joint, -1: the one before */
} joint_side_t;


/* The one-sided setpoint rate at a joint, where a continuous setpoint's |rate| may peak: the grid's
 * difference quotient misses such a peak by O(dt) (an interior one only by O(dt^2)). Richardson's
 * extrapolation of two one-sided quotients over dt/16 and dt/32 leaves an O(dt^2/512) error, far
 * inside CRANE_LIMIT_MARGIN; a step at the joint itself is the grid's (peak.rate above). */
static crane_status_t joint_rates(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                  const joint_side_t *js, const crane_real_t joints[3], crane_real_t dt,
                                  crane_peaks_t *peaks, crane_diag_t *diag)
{
    const crane_real_t t0 = joints[js->joint];
    const crane_real_t h = dt / CRANE_R(16.0);
    const crane_side_t side = (js->direction > CRANE_R(0.0)) ? CRANE_SIDE_RIGHT : CRANE_SIDE_LEFT;
    crane_setpoint_t sp0;
    crane_setpoint_t sp1;
    crane_setpoint_t sp2;
    crane_status_t st = crane_machine_eval(machine, trajectory, t0, side, &sp0, diag);
    if (st == CRANE_OK) {
        st = crane_machine_eval(machine, trajectory, t0 + (js->direction * h), CRANE_SIDE_RIGHT, &sp1, diag);
    }
    if (st == CRANE_OK) {
        st = crane_machine_eval(machine, trajectory, t0 + (js->direction * CRANE_R(0.5) * h), CRANE_SIDE_RIGHT, &sp2, diag);
    }
    if (st == CRANE_OK) {
        crane_real_t d0[CRANE_RATE_COUNT];
        crane_real_t d1[CRANE_RATE_COUNT];
        crane_real_t d2[CRANE_RATE_COUNT];
        drive_values(machine, &sp0, d0);
        drive_values(machine, &sp1, d1);
        drive_values(machine, &sp2, d2);
        for (int32_t i = 0; i < (int32_t)CRANE_RATE_COUNT; i++) {
            const crane_real_t coarse = (d1[i] - d0[i]) / h;
            const crane_real_t fine = (d2[i] - d0[i]) / (CRANE_R(0.5) * h);
            const crane_real_t rate = CRANE_FABS((CRANE_R(2.0) * fine) - coarse);
            if (rate > peaks->rate[i]) {
                peaks->rate[i] = rate;
                peaks->rate_time[i] = t0;
            }
        }
    }
    return st;
}

crane_status_t crane_plan_peaks(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                int32_t intervals, crane_peaks_t *peaks, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((machine == NULL) || (trajectory == NULL) || (peaks == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else if ((intervals < CRANE_CHECK_INTERVALS_MIN) || (intervals > CRANE_CHECK_INTERVALS_MAX)) {
        st = crane_fail(CRANE_E_RANGE, diag, "intervals", (crane_real_t)intervals,
                        (crane_real_t)CRANE_CHECK_INTERVALS_MIN, (crane_real_t)CRANE_CHECK_INTERVALS_MAX);
    } else {
        st = crane_machine_validate(machine, diag);
    }
    if (st == CRANE_OK) {
        const crane_real_t tc = trajectory->request.tc;
        crane_real_t tau = trajectory->half;
        (void)crane_trajectory_tau(trajectory, &tau); /* the lift's joint: tc/2 for the paper's lift */
        const crane_real_t joints[3] = {CRANE_R(0.0), tau, tc};
        const crane_real_t dt = tc / (crane_real_t)intervals;
        crane_real_t prev[CRANE_RATE_COUNT];
        crane_real_t cur[CRANE_RATE_COUNT];
        for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_COUNT; i++) {
            peaks->value[i] = CRANE_R(0.0);
            peaks->time[i] = CRANE_R(0.0);
        }
        for (int32_t i = 0; i < (int32_t)CRANE_RATE_COUNT; i++) {
            peaks->rate[i] = CRANE_R(0.0);
            peaks->rate_time[i] = CRANE_R(0.0);
        }
        {
            /* the rest value held before the transfer: the first tick's step starts from it */
            crane_setpoint_t rest;
            st = crane_machine_eval(machine, trajectory, CRANE_R(0.0), CRANE_SIDE_LEFT, &rest, diag);
            if (st == CRANE_OK) {
                drive_values(machine, &rest, prev);
            }
        }
        for (int32_t k = 0; (k <= intervals) && (st == CRANE_OK); k++) {
            const crane_real_t t = tc * ((crane_real_t)k / (crane_real_t)intervals);
            st = peak_at(machine, trajectory, t, CRANE_SIDE_RIGHT, peaks, cur, diag);
            for (int32_t i = 0; (i < (int32_t)CRANE_RATE_COUNT) && (st == CRANE_OK); i++) {
                const crane_real_t rate = CRANE_FABS(cur[i] - prev[i]) / dt;
                if (rate > peaks->rate[i]) {
                    peaks->rate[i] = rate;
                    peaks->rate_time[i] = t;
                }
                prev[i] = cur[i];
            }
        }
        for (int32_t j = 0; (j < 3) && (st == CRANE_OK); j++) {
            st = peak_at(machine, trajectory, joints[j], CRANE_SIDE_LEFT, peaks, NULL, diag);
            if (st == CRANE_OK) {
                st = peak_at(machine, trajectory, joints[j], CRANE_SIDE_RIGHT, peaks, NULL, diag);
            }
        }
        static const joint_side_t JOINT_SIDES[4] = {
            {0, CRANE_R(1.0)}, {1, -CRANE_R(1.0)}, {1, CRANE_R(1.0)}, {2, -CRANE_R(1.0)}};
        for (int32_t j = 0; (j < 4) && (st == CRANE_OK); j++) {
            st = joint_rates(machine, trajectory, &JOINT_SIDES[j], joints, dt, peaks, diag);
        }
    }
    return st;
}

/* Most utilised applicable limit, and its utilisation peak / limit; rates (optional) adds the
 * set rate limits (a rate limit of 0 is none). */
static crane_limit_t most_utilised(const crane_machine_t *machine, const crane_peaks_t *peaks,
                                   const crane_limits_t *limits, const crane_rate_limits_t *rates,
                                   crane_real_t *utilisation)
{
    crane_limit_t best = CRANE_LIMIT_SUSPENSION_SPEED;
    crane_real_t best_u = -CRANE_R(1.0);
    for (int32_t i = 0; i < (int32_t)CRANE_LIMIT_COUNT; i++) {
        if (crane_limit_applies(machine->kind, (crane_limit_t)i)) {
            const crane_real_t u = peaks->value[i] / limits->max[i];
            if (u > best_u) {
                best_u = u;
                best = (crane_limit_t)i;
            }
        }
    }
    for (int32_t i = 0; (rates != NULL) && (i < (int32_t)CRANE_RATE_COUNT); i++) {
        const crane_limit_t lim = crane_rate_limit((crane_rate_t)i);
        if (crane_limit_applies(machine->kind, lim) && (rates->max[i] > CRANE_R(0.0))) {
            const crane_real_t u = peaks->rate[i] / rates->max[i];
            if (u > best_u) {
                best_u = u;
                best = lim;
            }
        }
    }
    *utilisation = best_u;
    return best;
}

/* Checks one trajectory against limits scaled by `scale`; fills peaks and the binding limit. */
static crane_status_t check_scaled(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                   const crane_limits_t *limits, const crane_rate_limits_t *rates, crane_real_t scale,
                                   int32_t intervals, crane_peaks_t *peaks, crane_limit_t *binding,
                                   crane_real_t *utilisation, crane_diag_t *diag)
{
    crane_status_t st = crane_plan_peaks(machine, trajectory, intervals, peaks, diag);
    if (st == CRANE_OK) {
        const crane_limit_t b = most_utilised(machine, peaks, limits, rates, utilisation);
        *binding = b;
        if ((*utilisation > scale) && ((int32_t)b < (int32_t)CRANE_LIMIT_COUNT)) {
            st = crane_fail(CRANE_E_INFEASIBLE, diag, LIMIT_NAMES[b], peaks->value[b], CRANE_R(0.0),
                            limits->max[b] * scale);
        } else if (*utilisation > scale) {
            /* a rate limit binds (most_utilised returns one only when rates is given) */
            const int32_t r = (int32_t)b - (int32_t)CRANE_LIMIT_RATE_FIRST;
            st = crane_fail(CRANE_E_INFEASIBLE, diag, LIMIT_NAMES[b], peaks->rate[r], CRANE_R(0.0),
                            rates->max[r] * scale);
        } else {
            /* feasible */
        }
    }
    return st;
}

crane_status_t crane_plan_check(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                const crane_limits_t *limits, int32_t intervals, crane_limit_t *binding,
                                crane_diag_t *diag)
{
    return crane_plan_check_rates(machine, trajectory, limits, NULL, intervals, binding, diag);
}

crane_status_t crane_plan_check_rates(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                      const crane_limits_t *limits, const crane_rate_limits_t *rates,
                                      int32_t intervals, crane_limit_t *binding, crane_diag_t *diag)
{
    crane_status_t st = crane_limits_validate(machine, limits, diag);
    if ((st == CRANE_OK) && (rates != NULL)) {
        st = crane_rate_limits_validate(rates, diag);
    }
    if ((st == CRANE_OK) && (trajectory == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    }
    if (st == CRANE_OK) {
        crane_peaks_t peaks;
        crane_limit_t b = CRANE_LIMIT_SUSPENSION_SPEED;
        crane_real_t u = CRANE_R(0.0);
        st = check_scaled(machine, trajectory, limits, rates, CRANE_R(1.0), intervals, &peaks, &b, &u, diag);
        if (binding != NULL) {
            *binding = b;
        }
    }
    return st;
}

/* Feasibility of one tc: CRANE_OK feasible, CRANE_E_INFEASIBLE not, any other code is an error.
 * A path the rope or the crane's workspace cannot follow (DOMAIN, UNREACHABLE, SINGULAR_POSE) at a
 * short tc is treated as infeasible too: it gets gentler as tc grows. */
#define LIFT_GRID 17  /* lift windows tried per tc by the overlap search: t_b/tc = 1/2 .. 1 in steps of 1/32 */
#define LIFT_STEPS 16 /* LIFT_GRID - 1 */

/* The search's fixed inputs besides the tc tried. */
typedef struct {
    const crane_machine_t *machine;
    const crane_trajectory_request_t *request;
    crane_programme_t programme;
    crane_lift_t lift;
    const crane_limits_t *limits;
    const crane_rate_limits_t *rates;
    const crane_obstacles_t *obstacles; /* NULL: none */
    int32_t intervals;
    crane_real_t time_unit;    /* the smooth programme's cost time unit [s]; 0 = 1 s (crane_shape_options_t) */
    crane_real_t cruise_speed; /* CRANE_LIFT_CRUISE: share of the hoist speed limit; 0 otherwise */
} search_t;

/* One tc and one lift window: the limits with the margin, then the obstacles' guaranteed clearance. */
static crane_status_t feasible_window(const search_t *sr, crane_real_t tc, crane_lift_t lift, crane_real_t fraction,
                                      crane_real_t blend, crane_lift_result_t *res, crane_diag_t *diag)
{
    crane_trajectory_request_t rq = *sr->request;
    crane_trajectory_t tr;
    rq.tc = tc;
    /* no shape option (time unit 0, no cruise): crane_trajectory_solve_lift's path */
    const crane_shape_t shape = {sr->time_unit, blend};
    crane_status_t st = crane_trajectory_solve_shape(&rq, sr->programme, lift, fraction, &shape, &tr, diag);
    if ((st == CRANE_E_RANGE) && (sr->time_unit > CRANE_R(0.0)) && ((tc / sr->time_unit) < CRANE_SMOOTH_TC_MIN)) {
        /* a tc too short for the time unit's conditioning (tc / theta >= CRANE_SMOOTH_TC_MIN): like a
         * slack rope, infeasible here, not an error of the search */
        st = CRANE_E_INFEASIBLE;
    }
    if (st == CRANE_OK) {
        st = check_scaled(sr->machine, &tr, sr->limits, sr->rates, CRANE_R(1.0) - CRANE_LIMIT_MARGIN, sr->intervals,
                          &res->result.peaks, &res->result.binding, &res->result.utilisation, diag);
        /* a valid request whose evaluation leaves a machine's sanity range (a rope acceleration of
         * 1e4 m/s^2 at a far too short tc and window) is infeasible, like a slack rope */
        if (st == CRANE_E_RANGE) {
            st = CRANE_E_INFEASIBLE;
        }
    }
    res->clearance.value = CRANE_R(1e30);
    res->clearance.time = CRANE_R(0.0);
    res->clearance.x = rq.x0;
    res->clearance.z = rq.z0;
    res->clearance.obstacle = -1;
    if ((st == CRANE_OK) && (sr->obstacles != NULL) && (sr->obstacles->count > 0)) {
        crane_real_t bound = CRANE_R(0.0);
        st = crane_path_clearance(&tr, sr->obstacles, sr->intervals, &res->clearance, &bound, diag);
        if ((st == CRANE_OK) && (bound < CRANE_R(0.0))) {
            st = crane_fail(CRANE_E_INFEASIBLE, diag, "obstacle_clearance", bound, CRANE_R(0.0), CRANE_R(1e30));
        }
    }
    if ((st == CRANE_E_DOMAIN) || (st == CRANE_E_UNREACHABLE) || (st == CRANE_E_SINGULAR_POSE)) {
        st = CRANE_E_INFEASIBLE;
    }
    if (st == CRANE_OK) {
        res->result.tc = tc;
        res->lift = lift;
        res->lift_fraction = fraction;
        res->tau = tr.lift_end;
        (void)crane_trajectory_tau(&tr, &res->tau);
        res->lift_start = (rq.direction == CRANE_DIRECTION_TO_HOPPER) ? CRANE_R(0.0) : (tc - tr.lift_end);
        res->lift_end = (rq.direction == CRANE_DIRECTION_TO_HOPPER) ? tr.lift_end : tc;
        res->binding = crane_limit_name(res->result.binding);
        res->time_unit = sr->time_unit;
        res->cruise_blend = (lift == CRANE_LIFT_CRUISE) ? blend : CRANE_R(0.0);
        res->cruise_speed = tr.cruise_speed;
    }
    return st;
}

#define BLEND_GRID 17  /* cruise lifts tried per tc: t_a / t_b = 0.05 .. 0.5 in steps of 0.45/16 */
#define BLEND_STEPS 16 /* BLEND_GRID - 1 */

/* The cruise lifts of one tc, shortest window first: v_c = cruise_speed x the hoist limit, the window
 * t_b = |zk| / (v_c (1 - beta)) for the blend share beta of the grid; a window longer than tc is cut
 * to tc (v_c then falls with it), and the grid stops there. */
static crane_status_t feasible_cruise(const search_t *sr, crane_real_t tc, crane_lift_result_t *res, crane_diag_t *diag)
{
    const crane_real_t vc = sr->limits->max[CRANE_LIMIT_HOIST_SPEED] * sr->cruise_speed;
    const crane_real_t dz = CRANE_FABS(sr->request->zk);
    crane_status_t st = CRANE_E_INFEASIBLE;
    bool cut = false;
    for (int32_t k = 0; (k < BLEND_GRID) && (st == CRANE_E_INFEASIBLE) && !cut; k++) {
        crane_real_t beta = CRANE_R(0.05) + (CRANE_R(0.45) * ((crane_real_t)k / (crane_real_t)BLEND_STEPS));
        crane_real_t tb = dz / (vc * (CRANE_R(1.0) - beta));
        const crane_real_t shortest = CRANE_LIFT_FRACTION_MIN * tc;
        if (tb >= tc) {
            tb = tc;
            cut = true;
        } else if (tb < shortest) {
            tb = shortest;
        } else {
            /* on the grid */
        }
        if (tb != (dz / (vc * (CRANE_R(1.0) - beta)))) {
            /* the speed v_c over a window of its own: the blend share that keeps zk */
            beta = CRANE_FMIN(CRANE_CRUISE_BLEND_MAX, CRANE_R(1.0) - (dz / (vc * tb)));
        }
        if (beta >= CRANE_CRUISE_BLEND_MIN) {
            st = feasible_window(sr, tc, CRANE_LIFT_CRUISE, tb / tc, beta, res, (cut || (k == BLEND_STEPS)) ? diag : NULL);
        }
    }
    return st;
}

/* One tc: the paper's lift; for the overlap, the paper's lift first, then the first feasible window
 * of the grid (diag: the last one's failure). */
static crane_status_t feasible_at(const search_t *sr, crane_real_t tc, crane_lift_result_t *res, crane_diag_t *diag)
{
    crane_status_t st = feasible_window(sr, tc, CRANE_LIFT_PAPER, CRANE_R(0.5), CRANE_R(0.0), res,
                                        (sr->lift == CRANE_LIFT_PAPER) ? diag : NULL);
    for (int32_t k = 0; (sr->lift == CRANE_LIFT_OVERLAP) && (k < LIFT_GRID) && (st == CRANE_E_INFEASIBLE); k++) {
        const crane_real_t fraction = CRANE_R(0.5) + (CRANE_R(0.5) * ((crane_real_t)k / (crane_real_t)LIFT_STEPS));
        st = feasible_window(sr, tc, CRANE_LIFT_OVERLAP, fraction, CRANE_R(0.0), res, (k == LIFT_STEPS) ? diag : NULL);
    }
    if ((sr->lift == CRANE_LIFT_CRUISE) && (st == CRANE_E_INFEASIBLE)) {
        st = feasible_cruise(sr, tc, res, diag);
    }
    return st;
}

static crane_status_t search(const search_t *sr, crane_real_t tc_min, crane_real_t tc_max, crane_real_t tolerance,
                             crane_lift_result_t *result, crane_diag_t *diag)
{
    crane_status_t st = crane_limits_validate(sr->machine, sr->limits, diag);
    if ((st == CRANE_OK) && (sr->rates != NULL)) {
        st = crane_rate_limits_validate(sr->rates, diag);
    }
    if ((st == CRANE_OK) && (sr->programme != CRANE_PROGRAMME_PAPER) && (sr->programme != CRANE_PROGRAMME_SMOOTH)) {
        st = crane_fail(CRANE_E_RANGE, diag, "programme", (crane_real_t)sr->programme, CRANE_R(0.0), CRANE_R(1.0));
    }
    if ((st == CRANE_OK) && (sr->lift != CRANE_LIFT_PAPER) && (sr->lift != CRANE_LIFT_OVERLAP) &&
        !((sr->lift == CRANE_LIFT_CRUISE) && (sr->cruise_speed > CRANE_R(0.0)))) {
        st = crane_fail(CRANE_E_RANGE, diag, "lift", (crane_real_t)sr->lift, CRANE_R(0.0), CRANE_R(1.0));
    }
    if ((st == CRANE_OK) && ((sr->request == NULL) || (result == NULL))) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    }
    if ((st == CRANE_OK) && (sr->obstacles != NULL)) {
        st = crane_obstacles_validate(sr->obstacles, sr->request, diag);
    }
    if (st == CRANE_OK) {
        const crane_real_t lowest = (sr->programme == CRANE_PROGRAMME_SMOOTH) ? CRANE_SMOOTH_TC_MIN : CRANE_TC_MIN;
        st = crane_check_range("tc_min", tc_min, lowest, CRANE_TC_MAX, diag);
    }
    if (st == CRANE_OK) {
        st = crane_check_range("tc_max", tc_max, tc_min, CRANE_TC_MAX, diag);
    }
    if (st == CRANE_OK) {
        st = crane_check_range("tolerance", tolerance, CRANE_TC_TOLERANCE_MIN, CRANE_R(10.0), diag);
    }
    crane_lift_result_t best;
    if (st == CRANE_OK) {
        /* tc_max must be feasible, or nothing is: report the limit that binds there. */
        st = feasible_at(sr, tc_max, &best, diag);
    }
    if (st == CRANE_OK) {
        /* Geometric scan upwards: the first feasible point brackets the shortest tc with the
         * infeasible one before it. */
        crane_real_t lo = tc_min;
        crane_real_t hi = tc_max;
        const crane_real_t ratio = CRANE_POW(tc_max / tc_min, CRANE_R(1.0) / (crane_real_t)SCAN_STEPS);
        bool bracketed = false;
        crane_real_t prev = tc_min;
        for (int32_t k = 0; (k <= SCAN_STEPS) && !bracketed && (st == CRANE_OK); k++) {
            const crane_real_t tc = (k == SCAN_STEPS) ? tc_max : (tc_min * CRANE_POW(ratio, (crane_real_t)k));
            crane_lift_result_t r;
            const crane_status_t f = feasible_at(sr, tc, &r, NULL);
            if (f == CRANE_OK) {
                bracketed = true;
                best = r;
                hi = tc;
                lo = prev;
            } else if (f != CRANE_E_INFEASIBLE) {
                st = feasible_at(sr, tc, &r, diag);
            } else {
                prev = tc;
            }
        }
        if (bracketed && (hi > tc_min)) {
            /* halvings needed to bring the bracket below the tolerance, computed up front so the
             * loop has an integer bound */
            const crane_real_t halvings = CRANE_CEIL(CRANE_LOG2((hi - lo) / tolerance));
            const int32_t steps = (halvings < (crane_real_t)BISECT_MAX) ? (int32_t)CRANE_FMAX(halvings, CRANE_R(0.0)) : BISECT_MAX;
            for (int32_t k = 0; (k < steps) && (st == CRANE_OK); k++) {
                const crane_real_t mid = CRANE_R(0.5) * (lo + hi);
                crane_lift_result_t r;
                const crane_status_t f = feasible_at(sr, mid, &r, NULL);
                if (f == CRANE_OK) {
                    hi = mid;
                    best = r;
                } else if (f == CRANE_E_INFEASIBLE) {
                    lo = mid;
                } else {
                    st = feasible_at(sr, mid, &r, diag);
                }
            }
        }
    }
    if (st == CRANE_OK) {
        *result = best;
    }
    return st;
}

crane_status_t crane_plan_shortest_tc(const crane_machine_t *machine,
                                      const crane_trajectory_request_t *request,
                                      const crane_limits_t *limits, crane_real_t tc_min, crane_real_t tc_max,
                                      crane_real_t tolerance, int32_t intervals, crane_tc_result_t *result,
                                      crane_diag_t *diag)
{
    return crane_plan_shortest_tc_programme(machine, request, CRANE_PROGRAMME_PAPER, limits, NULL, tc_min, tc_max,
                                            tolerance, intervals, result, diag);
}

crane_status_t crane_plan_shortest_tc_programme(const crane_machine_t *machine,
                                                const crane_trajectory_request_t *request,
                                                crane_programme_t programme, const crane_limits_t *limits,
                                                const crane_rate_limits_t *rates, crane_real_t tc_min,
                                                crane_real_t tc_max, crane_real_t tolerance, int32_t intervals,
                                                crane_tc_result_t *result, crane_diag_t *diag)
{
    const search_t sr = {machine, request, programme, CRANE_LIFT_PAPER, limits, rates, NULL, intervals, CRANE_R(0.0), CRANE_R(0.0)};
    crane_lift_result_t r;
    crane_status_t st = CRANE_OK;
    if (result == NULL) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        st = search(&sr, tc_min, tc_max, tolerance, &r, diag);
    }
    if (st == CRANE_OK) {
        /* cppcheck-suppress uninitStructMember ; search() fills r whenever it returns CRANE_OK, the only path that reads it */
        *result = r.result;
    }
    return st;
}

/* The binding limit of a search result: what the same window breaks one tolerance sooner. */
static void search_binding(const search_t *sr, crane_real_t tolerance, crane_real_t tc_min, crane_lift_result_t *res)
{
    const crane_real_t sooner = res->result.tc - tolerance;
    if (sooner >= tc_min) {
        crane_lift_result_t tmp;
        crane_diag_t d = {NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0)};
        const crane_status_t f = feasible_window(sr, sooner, res->lift, res->lift_fraction, res->cruise_blend, &tmp, &d);
        if ((f == CRANE_E_INFEASIBLE) && (d.field != NULL)) {
            res->binding = d.field;
        }
    }
}

crane_status_t crane_plan_check_obstacles(const crane_machine_t *machine, const crane_trajectory_t *trajectory,
                                          const crane_limits_t *limits, const crane_rate_limits_t *rates,
                                          const crane_obstacles_t *obstacles, int32_t intervals,
                                          crane_clearance_t *clearance, crane_diag_t *diag)
{
    crane_status_t st = crane_plan_check_rates(machine, trajectory, limits, rates, intervals, NULL, diag);
    if ((st == CRANE_OK) && ((obstacles == NULL) || (clearance == NULL))) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    }
    if (st == CRANE_OK) {
        st = crane_obstacles_validate(obstacles, &trajectory->request, diag);
    }
    if (st == CRANE_OK) {
        crane_real_t bound = CRANE_R(0.0);
        st = crane_path_clearance(trajectory, obstacles, intervals, clearance, &bound, diag);
        if ((st == CRANE_OK) && (obstacles->count > 0) && (bound < CRANE_R(0.0))) {
            st = crane_fail(CRANE_E_INFEASIBLE, diag, "obstacle_clearance", bound, CRANE_R(0.0), CRANE_R(1e30));
        }
    }
    return st;
}

crane_status_t crane_plan_lift_at(const crane_machine_t *machine, const crane_trajectory_request_t *request,
                                 crane_programme_t programme, crane_lift_t lift, const crane_limits_t *limits,
                                 const crane_rate_limits_t *rates, const crane_obstacles_t *obstacles, int32_t intervals,
                                 crane_lift_result_t *result, crane_diag_t *diag)
{
    const search_t sr = {machine, request, programme, lift, limits, rates, obstacles, intervals, CRANE_R(0.0), CRANE_R(0.0)};
    crane_status_t st = crane_limits_validate(machine, limits, diag);
    if ((st == CRANE_OK) && (rates != NULL)) {
        st = crane_rate_limits_validate(rates, diag);
    }
    if ((st == CRANE_OK) && ((request == NULL) || (result == NULL))) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    }
    if ((st == CRANE_OK) && (obstacles != NULL)) {
        st = crane_obstacles_validate(obstacles, request, diag);
    }
    if (st == CRANE_OK) {
        st = feasible_at(&sr, request->tc, result, diag);
    }
    return st;
}

crane_status_t crane_plan_shortest_lift(const crane_machine_t *machine, const crane_trajectory_request_t *request,
                                        crane_programme_t programme, crane_lift_t lift, const crane_limits_t *limits,
                                        const crane_rate_limits_t *rates, const crane_obstacles_t *obstacles,
                                        crane_real_t tc_min, crane_real_t tc_max, crane_real_t tolerance,
                                        int32_t intervals, crane_lift_result_t *result, crane_diag_t *diag)
{
    const search_t sr = {machine, request, programme, lift, limits, rates, obstacles, intervals, CRANE_R(0.0), CRANE_R(0.0)};
    crane_status_t st = search(&sr, tc_min, tc_max, tolerance, result, diag);
    if (st == CRANE_OK) {
        /* the binding limit: the one the same window breaks a tolerance sooner (the most utilised
         * one when that is still feasible, or at tc_min) */
        search_binding(&sr, tolerance, tc_min, result);
    }
    return st;
}

crane_status_t crane_plan_shortest_shape(const crane_machine_t *machine, const crane_trajectory_request_t *request,
                                         crane_programme_t programme, crane_lift_t lift, const crane_limits_t *limits,
                                         const crane_rate_limits_t *rates, const crane_obstacles_t *obstacles,
                                         const crane_shape_options_t *options, crane_real_t tc_min, crane_real_t tc_max,
                                         crane_real_t tolerance, int32_t intervals, crane_lift_result_t *result,
                                         crane_diag_t *diag)
{
    search_t sr = {machine, request, programme, lift, limits, rates, obstacles, intervals, CRANE_R(0.0), CRANE_R(0.0)};
    crane_status_t st = CRANE_OK;
    int32_t units = 0;
    for (int32_t k = 0; (options != NULL) && (k < CRANE_TIME_UNIT_CHOICES) && (st == CRANE_OK); k++) {
        const crane_real_t th = options->time_unit[k];
        if (th != CRANE_R(0.0)) {
            /* the weights belong to the smooth programme's cost: the paper's is the seed paper's own */
            const crane_real_t hi = (programme == CRANE_PROGRAMME_SMOOTH) ? CRANE_TIME_UNIT_MAX : CRANE_R(0.0);
            const crane_real_t lo = (programme == CRANE_PROGRAMME_SMOOTH) ? CRANE_TIME_UNIT_MIN : CRANE_R(0.0);
            st = crane_check_range("time_unit", th, lo, hi, diag);
            units++;
        }
    }
    if ((st == CRANE_OK) && (options != NULL)) {
        st = crane_check_range("cruise_speed", options->cruise_speed, CRANE_R(0.0), CRANE_R(1.0), diag);
    }
    if ((st == CRANE_OK) && (lift == CRANE_LIFT_CRUISE)) {
        sr.cruise_speed = ((options != NULL) && (options->cruise_speed > CRANE_R(0.0))) ? options->cruise_speed : CRANE_R(0.95);
    } else if ((st == CRANE_OK) && (lift != CRANE_LIFT_PAPER) && (lift != CRANE_LIFT_OVERLAP)) {
        st = crane_fail(CRANE_E_RANGE, diag, "lift", (crane_real_t)lift, CRANE_R(0.0), CRANE_R(2.0));
    } else {
        /* the window lifts */
    }
    if ((st == CRANE_OK) && (units == 0)) {
        st = search(&sr, tc_min, tc_max, tolerance, result, diag);
        if (st == CRANE_OK) {
            search_binding(&sr, tolerance, tc_min, result);
        }
    } else if ((st == CRANE_OK) && (result == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else if (st == CRANE_OK) {
        /* one search per time unit; the shortest cycle wins (the first listed on a tie) */
        bool found = false;
        crane_status_t last = CRANE_E_INFEASIBLE;
        crane_real_t best_unit = CRANE_R(0.0);
        for (int32_t k = 0; k < CRANE_TIME_UNIT_CHOICES; k++) {
            if (options->time_unit[k] != CRANE_R(0.0)) {
                crane_lift_result_t r;
                sr.time_unit = options->time_unit[k];
                last = search(&sr, tc_min, tc_max, tolerance, &r, found ? NULL : diag);
                if ((last == CRANE_OK) && (!found || (r.result.tc < result->result.tc))) {
                    *result = r;
                    best_unit = sr.time_unit;
                    found = true;
                } else if ((last != CRANE_OK) && (last != CRANE_E_INFEASIBLE)) {
                    st = last;
                } else {
                    /* infeasible with this unit, or not shorter */
                }
            }
        }
        if ((st == CRANE_OK) && !found) {
            st = last;
        }
        if ((st == CRANE_OK) && found) {
            sr.time_unit = best_unit;
            search_binding(&sr, tolerance, tc_min, result);
        }
    } else {
        /* invalid options */
    }
    return st;
}
