/*
 * The scan program's configuration checks and the one place that chooses the machine descriptor
 * from the configured kind (craneruntime/program.h). Every other module reads the descriptor.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "craneruntime/program.h"
#include "craneruntime/wire_limits.h"

const crane_rt_machine_t *crane_rt_machine_of(crane_machine_kind_t kind)
{
    const crane_rt_machine_t *m = NULL;
    if (kind == CRANE_MACHINE_BRIDGE) {
        m = &crane_rt_machine_bridge;
    } else if (kind == CRANE_MACHINE_HARBOUR) {
        m = &crane_rt_machine_harbour;
    } else {
        m = NULL;
    }
    return m;
}

bool crane_program_axis_required(crane_machine_kind_t kind, crane_axis_t axis)
{
    const crane_rt_machine_t *m = crane_rt_machine_of(kind);
    return (m != NULL) && ((uint32_t)axis < (uint32_t)CRANE_AXIS_COUNT) && m->axis[axis].required;
}

/* Cross-field: the safe-stop ramp must itself respect the rate limits, from any value the limits
 * allow, or the reaction would violate what it protects. Per rate limit, the largest effort limit
 * it applies to; then the hoist. */
static crane_rt_status_t ramp_check(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                    crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    const double ramp_time = (double)cfg->ramp_cycles * cfg->period;
    const crane_rt_rate_t rates[2] = {CRANE_RT_RATE_FORCE, CRANE_RT_RATE_TORQUE};
    uint32_t r;
    for (r = 0U; (r < 2U) && (st == CRANE_RT_OK); r++) {
        bool any = false;
        double lim = 0.0;
        double rate = 0.0;
        uint32_t a;
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            const crane_rt_axis_desc_t *ax = &machine->axis[a];
            if (ax->effort && (ax->rate == rates[r])) {
                lim = any ? fmax(lim, crane_rt_effort_limit(cfg, ax)) : crane_rt_effort_limit(cfg, ax);
                rate = crane_rt_effort_rate(cfg, ax);
                any = true;
            }
        }
        if (any && ((rate * ramp_time) < lim)) {
            st = crane_rt_fail(diag, "safety.ramp_cycles", (double)cfg->ramp_cycles, ceil(lim / (rate * cfg->period)),
                               10000.0);
        }
    }
    if ((st == CRANE_RT_OK) && machine->axis[CRANE_AXIS_HOIST].drive) {
        const double vmax = fmin(cfg->limits.max[CRANE_LIMIT_HOIST_SPEED], CRANE_WIRE_HOIST_SPEED_MAX);
        if ((cfg->hoist_accel * ramp_time) < vmax) {
            st = crane_rt_fail(diag, "safety.ramp_cycles", (double)cfg->ramp_cycles,
                               ceil(vmax / (cfg->hoist_accel * cfg->period)), 10000.0);
        }
    }
    return st;
}

/* The shortest phase time the programme solves (the smooth one's 5x5 conditioning, trajectory.h). */
static double tc_min_of(const crane_program_config_t *cfg)
{
    return (cfg->programme == CRANE_PROGRAMME_SMOOTH) ? CRANE_SMOOTH_TC_MIN : CRANE_TC_MIN;
}

/* A configured phase time: auto (plan.c searches it), or one the programme solves. */
static bool tc_ok(const crane_program_config_t *cfg, double tc)
{
    return (tc == CRANE_RT_TC_AUTO) || crane_rt_in_range(tc, tc_min_of(cfg), CRANE_TC_MAX);
}

/* lift = overlap: the obstacles' shapes, and no obstacle covering the hopper or an end point (the
 * transfer's start is measured: the phase entry checks it). lib's diag names "obstacle[k]....". */
static crane_rt_status_t obstacles_check(const crane_program_config_t *cfg, crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    uint32_t i;
    for (i = 0U; (i < CRANE_END_POINTS) && (st == CRANE_RT_OK); i++) {
        const crane_trajectory_request_t rq = {cfg->end_x[i], cfg->end_z[i], cfg->hopper_x - cfg->end_x[i],
                                               cfg->hopper_z - cfg->end_z[i], CRANE_TC_MAX, cfg->g,
                                               CRANE_DIRECTION_TO_HOPPER};
        if (crane_obstacles_validate(&cfg->obstacles, &rq, diag) != CRANE_OK) {
            st = CRANE_RT_E_CONFIG;
        }
    }
    return st;
}

crane_rt_status_t crane_rt_program_config_check(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                                crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((cfg == NULL) || (machine == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if ((machine->payload == NULL) || (machine->eval == NULL) || (machine->feedback_refusal == NULL)) {
        /* a descriptor without its kinematics cannot run (machine.h) */
        st = crane_rt_fail(diag, "machine descriptor (payload, eval, feedback_refusal)", 0.0, 1.0, 1.0);
    } else if ((cfg->transfer_machine.kind != cfg->kind) || (cfg->return_machine.kind != cfg->kind)) {
        st = crane_rt_fail(diag, "machine.kind", (double)cfg->transfer_machine.kind, (double)cfg->kind,
                           (double)cfg->kind);
    } else if (crane_limits_validate(&cfg->transfer_machine, &cfg->limits, diag) != CRANE_OK) {
        st = CRANE_RT_E_CONFIG;
    } else if (crane_machine_validate(&cfg->return_machine, diag) != CRANE_OK) {
        st = CRANE_RT_E_CONFIG;
    } else if (!crane_rt_in_range(cfg->period, 0.001, 0.020)) {
        st = crane_rt_fail(diag, "runtime.period", cfg->period, 0.001, 0.020);
    } else if ((cfg->programme != CRANE_PROGRAMME_PAPER) && (cfg->programme != CRANE_PROGRAMME_SMOOTH)) {
        st = crane_rt_fail(diag, "cycle.programme", (double)cfg->programme, 0.0, (double)CRANE_PROGRAMME_SMOOTH);
    } else if (!tc_ok(cfg, cfg->transfer_tc)) {
        st = crane_rt_fail(diag, "cycle.transfer_tc", cfg->transfer_tc, tc_min_of(cfg), CRANE_TC_MAX);
    } else if (!tc_ok(cfg, cfg->return_tc)) {
        st = crane_rt_fail(diag, "cycle.return_tc", cfg->return_tc, tc_min_of(cfg), CRANE_TC_MAX);
    } else if (((cfg->transfer_tc == CRANE_RT_TC_AUTO) || (cfg->return_tc == CRANE_RT_TC_AUTO)) &&
               (!crane_rt_in_range(cfg->utilisation_margin, 0.0, 1.0) || (cfg->utilisation_margin <= 0.0))) {
        /* the configuration's own range (schema.toml) is narrower; here: a fraction of a limit at all */
        st = crane_rt_fail(diag, "cycle.utilisation_margin", cfg->utilisation_margin, 0.0, 1.0);
    } else if ((cfg->feedback_timeout_cycles < 1U) || (cfg->feedback_timeout_cycles > 100U)) {
        st = crane_rt_fail(diag, "safety.feedback_timeout_cycles", (double)cfg->feedback_timeout_cycles, 1.0, 100.0);
    } else if ((cfg->ramp_cycles < 1U) || (cfg->ramp_cycles > 10000U)) {
        st = crane_rt_fail(diag, "safety.ramp_cycles", (double)cfg->ramp_cycles, 1.0, 10000.0);
    } else if (cfg->feedback.enabled && (crane_fb_config_check(&cfg->feedback, diag) != CRANE_RT_OK)) {
        st = CRANE_RT_E_CONFIG;
    } else if (cfg->feedback.enabled && !machine->sway_feedback) {
        st = crane_rt_fail(diag, machine->feedback_refusal, 1.0, 0.0, 0.0);
    } else if ((cfg->reference != CRANE_REF_OPTIMAL) && (cfg->reference != CRANE_REF_TRAPEZOID) &&
               (cfg->reference != CRANE_REF_ZV) && (cfg->reference != CRANE_REF_ZVD)) {
        st = crane_rt_fail(diag, "control.reference", (double)cfg->reference, 0.0, (double)CRANE_REF_ZVD);
    } else if ((cfg->reference != CRANE_REF_OPTIMAL) && (!machine->classic_references || cfg->feedback.enabled)) {
        /* the classic references are trolley moves with their own servo, not a tracking reference */
        st = crane_rt_fail(diag, "control.reference (bridge, feedback = off only)", (double)cfg->reference,
                           0.0, 0.0);
    } else if (((cfg->reference != CRANE_REF_OPTIMAL) || machine->closed_loop) &&
               !crane_rt_in_range(cfg->servo_bandwidth, 0.1, 100.0)) {
        st = crane_rt_fail(diag, "control.servo_bandwidth", cfg->servo_bandwidth, 0.1, 100.0);
    } else if (!crane_rt_in_range(cfg->friction_coeff, 0.0, 0.1)) {
        st = crane_rt_fail(diag, "control.friction_coeff", cfg->friction_coeff, 0.0, 0.1);
    } else if (!crane_rt_in_range(cfg->friction_viscous, 0.0, 1.0e6)) {
        st = crane_rt_fail(diag, "control.friction_viscous", cfg->friction_viscous, 0.0, 1.0e6);
    } else if (!crane_rt_in_range(cfg->hoist_lag, 0.0, 1.0)) {
        st = crane_rt_fail(diag, "control.hoist_lag", cfg->hoist_lag, 0.0, 1.0);
    } else if (crane_load_config_check(cfg, diag) != CRANE_RT_OK) {
        st = CRANE_RT_E_CONFIG;
    } else if ((cfg->lift != CRANE_LIFT_PAPER) && (cfg->lift != CRANE_LIFT_OVERLAP) &&
               (cfg->lift != CRANE_LIFT_CRUISE)) {
        st = crane_rt_fail(diag, "cycle.lift", (double)cfg->lift, 0.0, (double)CRANE_LIFT_CRUISE);
    } else if ((cfg->time_unit != 0.0) && (cfg->time_unit != CRANE_RT_TIME_UNIT_AUTO) &&
               !crane_rt_in_range(cfg->time_unit, CRANE_TIME_UNIT_MIN, CRANE_TIME_UNIT_MAX)) {
        st = crane_rt_fail(diag, "cycle.time_unit", cfg->time_unit, CRANE_TIME_UNIT_MIN, CRANE_TIME_UNIT_MAX);
    } else if ((cfg->time_unit != 0.0) && (cfg->programme != CRANE_PROGRAMME_SMOOTH)) {
        /* the weights belong to the smooth programme's cost: the paper's is the seed paper's own */
        st = crane_rt_fail(diag, "cycle.time_unit (programme = smooth only)", cfg->time_unit, 1.0, 1.0);
    } else if ((cfg->lift != CRANE_LIFT_PAPER) && (obstacles_check(cfg, diag) != CRANE_RT_OK)) {
        st = CRANE_RT_E_CONFIG;
    } else {
        st = ramp_check(cfg, machine, diag);
        if ((st == CRANE_RT_OK) && (machine->config_check != NULL)) {
            st = machine->config_check(cfg, diag);
        }
    }
    return st;
}

crane_rt_status_t crane_program_config_check(const crane_program_config_t *cfg, crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if (cfg == NULL) {
        st = CRANE_RT_E_NULL;
    } else if (crane_rt_machine_of(cfg->kind) == NULL) {
        st = crane_rt_fail(diag, "machine.kind", (double)cfg->kind, 0.0, 1.0);
    } else {
        st = crane_rt_program_config_check(cfg, crane_rt_machine_of(cfg->kind), diag);
    }
    return st;
}

crane_rt_status_t crane_program_payload_from_feedback(const crane_program_config_t *cfg,
                                                      const crane_axis_input_t *axes, double psi,
                                                      double *x, double *z)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((cfg == NULL) || (axes == NULL) || (x == NULL) || (z == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if (crane_rt_machine_of(cfg->kind) == NULL) {
        st = CRANE_RT_E_CONFIG;
    } else {
        st = crane_rt_machine_of(cfg->kind)->payload(cfg, axes, psi, x, z);
    }
    return st;
}

const char *crane_phase_name(crane_phase_t phase)
{
    static const char *const PHASE_NAMES[CRANE_PHASE_COUNT] = {
        "WAIT_HANDOVER", "TRANSFER_TO_HOPPER", "DISCHARGE", "RETURN_TO_VESSEL",
        "HANDBACK", "SAFE_STOP", "FAULT"};
    const char *name = "INVALID";
    if ((uint32_t)phase < (uint32_t)CRANE_PHASE_COUNT) { /* a negative value wraps beyond the table */
        name = PHASE_NAMES[phase];
    }
    return name;
}

const char *crane_cause_name(crane_cause_t cause)
{
    static const char *const CAUSE_NAMES[CRANE_CAUSE_COUNT] = {
        "none", "feedback_missing", "drive_fault", "heartbeat_lost", "setpoint_limit",
        "setpoint_rate", "status_missing", "bus_off", "operator_stop", "plan_error",
        "overrun", "internal", "load_change", "load_cell"};
    const char *name = "invalid";
    if ((uint32_t)cause < (uint32_t)CRANE_CAUSE_COUNT) {
        name = CAUSE_NAMES[cause];
    }
    return name;
}

crane_rt_status_t crane_rt_program_init_machine(crane_program_t *program, const crane_program_config_t *cfg,
                                                const crane_rt_machine_t *machine, crane_diag_t *diag)
{
    crane_rt_status_t st = crane_rt_program_config_check(cfg, machine, diag);
    if ((st == CRANE_RT_OK) && (cfg->start_window_cycles > CRANE_RT_START_WINDOW_MAX)) {
        /* the ring's size */
        st = crane_rt_fail(diag, "cycle.start_window [scans]", (double)cfg->start_window_cycles, 0.0,
                           (double)CRANE_RT_START_WINDOW_MAX);
    }
    if ((st == CRANE_RT_OK) && (program == NULL)) {
        st = CRANE_RT_E_NULL;
    }
    if (st == CRANE_RT_OK) {
        (void)memset(program, 0, sizeof(*program));
        program->cfg = *cfg;
        program->machine = machine;
        program->phase = CRANE_PHASE_WAIT_HANDOVER;
        program->active_machine = &program->cfg.transfer_machine;
        crane_rt_outputs_hold(&program->sv, &program->last, CRANE_WIRE_MODE_MANUAL);
    }
    return st;
}

crane_rt_status_t crane_program_init(crane_program_t *program, const crane_program_config_t *cfg,
                                     crane_diag_t *diag)
{
    crane_rt_status_t st = crane_program_config_check(cfg, diag);
    if (st == CRANE_RT_OK) {
        st = crane_rt_program_init_machine(program, cfg, crane_rt_machine_of(cfg->kind), diag);
    }
    return st;
}

/* ---- the handover window ([cycle] start_window) ---------------------------------------------- */

/* One scan's payload into the window while the drives are at rest; any scan not at rest, or without
 * a payload, empties it, so a full window always is start_window of consecutive scans at rest. */
void crane_rt_window_update(crane_program_t *p, bool payload_ok)
{
    const uint32_t n = p->cfg.start_window_cycles;
    if (n == 0U) {
        /* off: the last sample */
    } else if (!payload_ok || !crane_rt_axes_at_rest(&p->sv, p->machine, &p->cfg)) {
        p->win_count = 0U;
        p->win_next = 0U;
    } else {
        p->win_x[p->win_next] = p->meas_x;
        p->win_z[p->win_next] = p->meas_z;
        p->win_next = ((p->win_next + 1U) < n) ? (p->win_next + 1U) : 0U;
        if (p->win_count < n) {
            p->win_count++;
        }
    }
}

/* The payload estimate: the mean over the full window (summed afresh, so no running-sum drift);
 * false while the window is not full. With the window off, the last sample. */
bool crane_rt_payload_estimate(const crane_program_t *p, double *x, double *z)
{
    const uint32_t n = p->cfg.start_window_cycles;
    bool ok = true;
    if (n == 0U) {
        *x = p->meas_x;
        *z = p->meas_z;
    } else if (p->win_count < n) {
        ok = false;
    } else {
        double sx = 0.0;
        double sz = 0.0;
        uint32_t i;
        for (i = 0U; i < n; i++) {
            sx += p->win_x[i];
            sz += p->win_z[i];
        }
        *x = sx / (double)n;
        *z = sz / (double)n;
    }
    return ok;
}
