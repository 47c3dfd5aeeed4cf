/*
 * What the machine descriptors share (craneruntime/machine.h): effort limits and the payload and
 * hoist outputs of lib's setpoint. Below every descriptor, so a descriptor never calls another.
 */
#include <math.h>
#include <stddef.h>

#include "craneruntime/machine.h"
#include "craneruntime/wire_limits.h"

double crane_rt_effort_limit(const crane_program_config_t *cfg, const crane_rt_axis_desc_t *axis)
{
    return fmin(cfg->limits.max[axis->limit], axis->wire_max);
}

double crane_rt_effort_rate(const crane_program_config_t *cfg, const crane_rt_axis_desc_t *axis)
{
    return (axis->rate == CRANE_RT_RATE_FORCE) ? cfg->force_rate : cfg->torque_rate;
}

void crane_rt_payload_outputs(const crane_program_config_t *cfg, const crane_setpoint_t *sp,
                              const crane_rope_state_t *rope, crane_program_outputs_t *out)
{
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        out->effort[a] = 0.0; /* the machine sets its own effort axes */
    }
    out->ref_x = sp->payload.x[0];
    out->ref_z = sp->payload.z[0];
    out->ref_psi = sp->payload.psi[0];
    out->hoist_mode = CRANE_WIRE_HOIST_LENGTH;
    out->hoist_length = rope->l[0];
    out->hoist_speed = rope->l[1];
    if (cfg->hoist_lag > 0.0) {
        /* the drive's speed loop lags its setpoint by hoist_lag: lead it by the planned acceleration,
         * so the rope follows the planned length through the blends (0: the planned speed, bit for bit) */
        out->hoist_speed += cfg->hoist_lag * rope->l[2];
    }
}
