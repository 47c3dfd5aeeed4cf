/*
 * Safety supervision of the scan program (craneruntime/supervision.h): node timeouts, drive
 * faults, output checks, the holding outputs and the stop / brake-in ramps. Pure: no I/O.
 */
#include <math.h>
#include <stddef.h>

#include "craneruntime/supervision.h"
#include "craneruntime/wire_limits.h"

#define RATE_SLACK 1.000001         /* relative slack on the rate limits (rounding only) */
#define STATUSWORD_FAULT 0x0008U    /* CiA 402 statusword bit 3 */
#define NMT_OPERATIONAL 5U

crane_cause_t crane_rt_supervise(crane_rt_supervision_t *sv, const crane_rt_machine_t *machine,
                                 const crane_program_config_t *cfg, const crane_program_inputs_t *in,
                                 int32_t *detail)
{
    crane_cause_t c = CRANE_CAUSE_NONE;
    uint32_t a;
    *detail = -1;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        const crane_rt_axis_desc_t *ax = &machine->axis[a];
        if (ax->required) {
            const crane_axis_input_t *fb = &in->axis[a];
            const crane_node_input_t *nd = &in->node[a];
            const bool fb_ok = fb->valid && (isfinite(fb->position) != 0) && (isfinite(fb->velocity) != 0);
            sv->missing[a] = fb_ok ? 0U : (sv->missing[a] + 1U);
            if (fb_ok) {
                sv->meas[a] = *fb;
                sv->meas_seen[a] = true;
            }
            sv->hb_missing[a] = nd->heartbeat ? 0U : (sv->hb_missing[a] + 1U);
            if (ax->drive) {
                sv->status_missing[a] = nd->received ? 0U : (sv->status_missing[a] + 1U);
                if (nd->received) {
                    sv->drive_fault[a] = ((nd->status_word & STATUSWORD_FAULT) != 0U) || (nd->error_code != 0U);
                }
                if (nd->emcy || nd->cia402_timeout) {
                    sv->drive_fault[a] = true;
                }
            } else {
                /* a node without a status frame (the rope sensor): its EMCY with an error code trips
                 * on the scan that reads it, as a drive's does (named drive_fault, detail its axis) */
                sv->drive_fault[a] = nd->emcy;
            }
            if (c == CRANE_CAUSE_NONE) {
                if (sv->drive_fault[a]) {
                    c = CRANE_CAUSE_DRIVE_FAULT;
                    *detail = (int32_t)a;
                } else if (sv->missing[a] >= cfg->feedback_timeout_cycles) {
                    c = CRANE_CAUSE_FEEDBACK_MISSING;
                    *detail = (int32_t)a;
                } else if ((sv->hb_missing[a] >= cfg->heartbeat_timeout_cycles) ||
                           (nd->heartbeat && (nd->nmt_state != NMT_OPERATIONAL))) {
                    c = CRANE_CAUSE_HEARTBEAT_LOST;
                    *detail = (int32_t)a;
                } else if (ax->drive && (sv->status_missing[a] >= cfg->status_timeout_cycles)) {
                    c = CRANE_CAUSE_STATUS_MISSING;
                    *detail = (int32_t)a;
                } else {
                    c = CRANE_CAUSE_NONE;
                }
            }
        }
    }
    if ((c == CRANE_CAUSE_NONE) && in->bus_off) {
        c = CRANE_CAUSE_BUS_OFF;
    }
    return c;
}

bool crane_rt_comm_healthy(const crane_rt_supervision_t *sv, const crane_rt_machine_t *machine,
                           const crane_program_config_t *cfg)
{
    bool ok = true;
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        const crane_rt_axis_desc_t *ax = &machine->axis[a];
        if (ax->required) {
            if ((sv->missing[a] != 0U) || (sv->hb_missing[a] >= cfg->heartbeat_timeout_cycles) ||
                (ax->drive && (sv->status_missing[a] >= cfg->status_timeout_cycles))) {
                ok = false;
            }
        }
    }
    return ok;
}

bool crane_rt_drives_fault_free(const crane_rt_supervision_t *sv, const crane_rt_machine_t *machine)
{
    bool ok = true;
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        if (machine->axis[a].required && machine->axis[a].drive && sv->drive_fault[a]) {
            ok = false;
        }
    }
    return ok;
}

bool crane_rt_axes_at_rest(const crane_rt_supervision_t *sv, const crane_rt_machine_t *machine,
                           const crane_program_config_t *cfg)
{
    bool rest = true;
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_ROPESENS; a++) {
        if (machine->axis[a].required && (fabs(sv->meas[a].velocity) > cfg->rest_speed)) {
            rest = false;
        }
    }
    return rest;
}

crane_cause_t crane_rt_check_outputs(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                     const crane_program_outputs_t *o, const crane_program_outputs_t *prev,
                                     bool check_rate, bool handover, int32_t *axis)
{
    crane_cause_t c = CRANE_CAUSE_NONE;
    const double dt = cfg->period;
    const bool hoist = machine->axis[CRANE_AXIS_HOIST].drive;
    const double vmax = fmin(cfg->limits.max[CRANE_LIMIT_HOIST_SPEED], CRANE_WIRE_HOIST_SPEED_MAX);
    uint32_t a;
    *axis = -1;
    for (a = 0U; (a < (uint32_t)CRANE_AXIS_COUNT) && (c == CRANE_CAUSE_NONE); a++) {
        const crane_rt_axis_desc_t *ax = &machine->axis[a];
        if (ax->effort) {
            const double lim = crane_rt_effort_limit(cfg, ax);
            if (!crane_rt_in_range(o->effort[a], -lim, lim)) {
                c = CRANE_CAUSE_SETPOINT_LIMIT;
                *axis = (int32_t)a;
            }
        }
    }
    if ((c == CRANE_CAUSE_NONE) && hoist &&
        (!crane_rt_in_range(o->hoist_speed, -vmax, vmax) ||
         !crane_rt_in_range(o->hoist_length, CRANE_WIRE_HOIST_LENGTH_MIN, CRANE_WIRE_HOIST_LENGTH_MAX))) {
        c = CRANE_CAUSE_SETPOINT_LIMIT;
        *axis = (int32_t)CRANE_AXIS_HOIST;
    }
    if ((c == CRANE_CAUSE_NONE) && check_rate) {
        for (a = 0U; (a < (uint32_t)CRANE_AXIS_COUNT) && (c == CRANE_CAUSE_NONE); a++) {
            const crane_rt_axis_desc_t *ax = &machine->axis[a];
            if (ax->effort && !(handover && ax->static_load) &&
                (fabs(o->effort[a] - prev->effort[a]) > (crane_rt_effort_rate(cfg, ax) * dt * RATE_SLACK))) {
                c = CRANE_CAUSE_SETPOINT_RATE;
                *axis = (int32_t)a;
            }
        }
        if ((c == CRANE_CAUSE_NONE) && hoist &&
            (fabs(o->hoist_speed - prev->hoist_speed) > (cfg->hoist_accel * dt * RATE_SLACK))) {
            c = CRANE_CAUSE_SETPOINT_RATE;
            *axis = (int32_t)CRANE_AXIS_HOIST;
        }
    }
    return c;
}

bool crane_rt_outputs_sane(const crane_rt_machine_t *machine, const crane_program_outputs_t *o)
{
    bool ok = crane_rt_in_range(o->hoist_speed, -CRANE_WIRE_HOIST_SPEED_MAX, CRANE_WIRE_HOIST_SPEED_MAX) &&
              crane_rt_in_range(o->hoist_length, CRANE_WIRE_HOIST_LENGTH_MIN, CRANE_WIRE_HOIST_LENGTH_MAX);
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        /* an axis without an effort setpoint must carry exactly zero */
        const double lim = machine->axis[a].effort ? machine->axis[a].wire_max : 0.0;
        if (!crane_rt_in_range(o->effort[a], -lim, lim)) {
            ok = false;
        }
    }
    return ok;
}

void crane_rt_outputs_hold(const crane_rt_supervision_t *sv, crane_program_outputs_t *out, uint8_t mode)
{
    uint32_t a;
    out->mode = mode;
    out->enable = false;
    out->brake_release = false;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        out->effort[a] = 0.0;
    }
    out->hoist_mode = CRANE_WIRE_HOIST_HOLD;
    out->hoist_speed = 0.0;
    out->hoist_length = sv->meas_seen[CRANE_AXIS_HOIST] ? sv->meas[CRANE_AXIS_HOIST].position : 0.0;
    if (!crane_rt_in_range(out->hoist_length, CRANE_WIRE_HOIST_LENGTH_MIN, CRANE_WIRE_HOIST_LENGTH_MAX)) {
        out->hoist_length = 0.0;
    }
}

static double ramp(double v0, uint32_t k, uint32_t n)
{
    /* k = 0 is the first reduced step; k >= n - 1 gives 0 */
    const uint32_t k1 = k + 1U;
    double f = 1.0 - ((double)k1 / (double)n);
    if (f < 0.0) {
        f = 0.0;
    }
    return v0 * f;
}

/*
 * HANDBACK's manual hold, cycle k of it: the brakes fall in first, under the held torque, and the
 * torque is ramped out only once they have closed (brake_delay_cycles, then ramp_cycles), as in
 * SAFE_STOP -- torque off and brake on at the same instant lets a loaded jib sag until the brake
 * grips, and the payload swings from that jolt. Axes held at zero just ramp. Then the plain hold.
 */
void crane_rt_outputs_brake_in(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                               const crane_rt_supervision_t *sv, const crane_program_outputs_t *from,
                               crane_program_outputs_t *out, uint32_t k)
{
    const uint32_t r = cfg->ramp_cycles;
    const uint32_t b = cfg->brake_delay_cycles;
    crane_rt_outputs_hold(sv, out, CRANE_WIRE_MODE_MANUAL);
    if (k < (r + b)) {
        uint32_t a;
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            if (machine->axis[a].effort) {
                const double v0 = from->effort[a];
                if (cfg->hold[a] == CRANE_HOLD_BRAKE) {
                    out->effort[a] = (k < b) ? v0 : ramp(v0, k - b, r);
                } else {
                    out->effort[a] = ramp(v0, k, r);
                }
            }
        }
        out->enable = true;
        out->hoist_length = from->hoist_length;
    }
}

/* The SAFE_STOP / FAULT sequence, k cycles after the trigger (docs/RUNTIME.md):
 *   [0, R)          'zero' axes and the hoist speed ramp to 0; 'brake' axes keep their torque
 *   [R, R+B)        brakes close (BrakeRelease 0, hoist HOLD); 'brake' axes keep their torque
 *   [R+B, R+B+R)    'brake' axes ramp to 0 (only when there is one)
 *   after           drives disabled: the holding state. */
uint32_t crane_rt_stop_done_cycle(const crane_program_config_t *cfg, const crane_rt_machine_t *machine)
{
    bool any_brake = false;
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        if (machine->axis[a].effort && (cfg->hold[a] == CRANE_HOLD_BRAKE)) {
            any_brake = true;
        }
    }
    return cfg->ramp_cycles + cfg->brake_delay_cycles + (any_brake ? cfg->ramp_cycles : 0U);
}

static double stop_axis(const crane_program_config_t *cfg, uint32_t ax, double v0, uint32_t k)
{
    const uint32_t r = cfg->ramp_cycles;
    const uint32_t b = cfg->brake_delay_cycles;
    double v = 0.0;
    if (cfg->hold[ax] == CRANE_HOLD_BRAKE) {
        v = (k < (r + b)) ? v0 : ramp(v0, k - (r + b), r);
    } else {
        v = ramp(v0, k, r);
    }
    return v;
}

void crane_rt_outputs_stop(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                           const crane_rt_supervision_t *sv, const crane_program_outputs_t *from,
                           crane_program_outputs_t *out, uint32_t k)
{
    const uint32_t r = cfg->ramp_cycles;
    if (k >= crane_rt_stop_done_cycle(cfg, machine)) {
        crane_rt_outputs_hold(sv, out, CRANE_WIRE_MODE_DISABLED);
        out->hoist_length = from->hoist_length;
    } else {
        uint32_t a;
        out->mode = CRANE_WIRE_MODE_AUTOMATIC;
        out->enable = true;
        out->brake_release = (k < r);
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            out->effort[a] = machine->axis[a].effort ? stop_axis(cfg, a, from->effort[a], k) : 0.0;
        }
        out->hoist_length = from->hoist_length;
        if (k < r) {
            out->hoist_mode = CRANE_WIRE_HOIST_SPEED;
            out->hoist_speed = ramp(from->hoist_speed, k, r);
        } else {
            out->hoist_mode = CRANE_WIRE_HOIST_HOLD;
            out->hoist_speed = 0.0;
        }
    }
}
