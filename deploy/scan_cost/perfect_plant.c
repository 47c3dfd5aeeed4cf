/*
 * The perfect plant of the scan program's cost and footprint runs (perfect_plant.h).
 */
#include <string.h>

#include "perfect_plant.h"

/* The machine at rest at the transfer's start, as the planner would put it at t = 0. */
crane_status_t crane_plant_rest_pose(const crane_program_config_t *c, crane_program_inputs_t *in)
{
    crane_trajectory_request_t rq;
    crane_trajectory_t tr;
    crane_setpoint_t sp;
    crane_diag_t d;
    rq.x0 = c->end_x[0];
    rq.z0 = c->end_z[0];
    rq.xk = c->hopper_x - rq.x0;
    rq.zk = c->hopper_z - rq.z0;
    /* the pose at t = 0 is the same for every tc; tc = auto has none before the phase entry */
    rq.tc = (c->transfer_tc == CRANE_RT_TC_AUTO) ? 20.0 : c->transfer_tc;
    rq.g = c->g;
    rq.direction = CRANE_DIRECTION_TO_HOPPER;
    crane_status_t st = crane_trajectory_solve(&rq, &tr, &d);
    if (st == CRANE_OK) {
        st = crane_machine_eval(&c->transfer_machine, &tr, 0.0, CRANE_SIDE_RIGHT, &sp, &d);
    }
    if (st != CRANE_OK) {
        /* no pose */
    } else if (c->kind == CRANE_MACHINE_BRIDGE) {
        in->axis[CRANE_AXIS_TROLLEY].position = sp.bridge.rope.xi[0];
        in->axis[CRANE_AXIS_HOIST].position = sp.bridge.rope.l[0];
    } else {
        in->axis[CRANE_AXIS_SLEW].position = sp.harbour.phi[0];
        in->axis[CRANE_AXIS_LUFF].position = sp.harbour.theta[0];
        in->axis[CRANE_AXIS_HOIST].position = sp.harbour.rope.l[0];
    }
    return st;
}

/* Healthy frames of every axis; the positions stay as they are. */
void crane_plant_healthy(crane_program_inputs_t *in)
{
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        in->axis[a].valid = true;
        in->node[a].received = true;
        in->node[a].status_word = 0x0237U;
        in->node[a].error_code = 0U;
        in->node[a].emcy = false;
        in->node[a].heartbeat = true;
        in->node[a].nmt_state = 5U;
    }
    in->rope_angle_valid = true;
    in->cmd.kind = CRANE_CMD_NONE;
}

/* A perfect plant: before each scan, every axis where the reference of the tick about to be
 * computed puts it (so the tracking feedback sees no error), by the machine's own kinematics. */
void crane_plant_follow(const crane_program_t *p, crane_program_inputs_t *in)
{
    const crane_phase_t ph = p->phase;
    const bool moving = (ph == CRANE_PHASE_TRANSFER_TO_HOPPER) || (ph == CRANE_PHASE_RETURN_TO_VESSEL);
    const bool holding = (ph == CRANE_PHASE_DISCHARGE) || ((ph == CRANE_PHASE_HANDBACK) && p->hold_active);
    if (moving || holding) {
        crane_program_outputs_t o = p->last;
        crane_fb_ref_t r;
        const double t = moving ? ((double)(p->cycle - p->entry_cycle) * p->cfg.period) : p->plan.traj.request.tc;
        (void)memset(&r, 0, sizeof(r));
        (void)p->machine->eval(&p->cfg, p->active_machine, &p->plan, t, &o, &r);
        in->axis[CRANE_AXIS_TROLLEY].position = r.xi;
        in->axis[CRANE_AXIS_TROLLEY].velocity = r.xi_dot;
        in->axis[CRANE_AXIS_SLEW].position = r.phi;
        in->axis[CRANE_AXIS_SLEW].velocity = r.phi_dot;
        in->axis[CRANE_AXIS_LUFF].position = r.theta;
        in->axis[CRANE_AXIS_LUFF].velocity = r.theta_dot;
        in->axis[CRANE_AXIS_HOIST].position = o.hoist_length;
        in->axis[CRANE_AXIS_HOIST].velocity = o.hoist_speed;
        in->axis[CRANE_AXIS_ROPESENS].position = r.psi;
    } else {
        uint32_t a;
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            in->axis[a].velocity = 0.0;
        }
    }
}

void crane_plant_inputs(const crane_program_t *p, crane_program_inputs_t *in)
{
    crane_plant_healthy(in);
    crane_plant_follow(p, in);
    if ((p->phase == CRANE_PHASE_WAIT_HANDOVER) && ((p->cycle - p->entry_cycle) >= 5U)) {
        in->cmd.kind = CRANE_CMD_START;
        in->cmd.x0 = p->meas_x;
        in->cmd.z0 = p->meas_z;
        in->cmd.end_point = 0U;
    }
}
