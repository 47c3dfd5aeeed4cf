/*
 * The bridge crane (craneruntime/machine.h): a trolley on a girder (force setpoint F_d) and a hoist.
 * Control law: the paper's feedforward with the trolley's travel resistance, the LQR/Kalman tracking
 * feedback on the trolley and rope angle ([control] feedback = on, feedback.c), or a classic
 * reference (trapezoid, ZV, ZVD: shaper.c) followed by a trolley position servo (servo.c).
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "craneruntime/machine.h"
#include "craneruntime/servo.h"
#include "craneruntime/wire_limits.h"

/* Both phases run on one girder: the trolley height is one value. The friction-aware hold relies on
 * the trolley's Coulomb friction to hold it: a trolley configured without one is refused. */
static crane_rt_status_t bridge_config_check(const crane_program_config_t *cfg, crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if (fabs(cfg->transfer_machine.bridge.zt - cfg->return_machine.bridge.zt) > 0.0) {
        st = crane_rt_fail(diag, "bridge.zt", cfg->return_machine.bridge.zt, cfg->transfer_machine.bridge.zt,
                           cfg->transfer_machine.bridge.zt);
    } else if (cfg->discharge_friction_aware && !(cfg->friction_coeff > 0.0)) {
        st = crane_rt_fail(diag, "control.friction_coeff (needed by control.discharge_hold = friction_aware)",
                           cfg->friction_coeff, 1e-6, 0.1);
    } else {
        /* consistent */
    }
    return st;
}

/* P = C + l (-sin psi, -cos psi), the suspension point C the trolley at the girder height. */
static crane_rt_status_t bridge_payload(const crane_program_config_t *cfg, const crane_axis_input_t *axes,
                                        double psi, double *x, double *z)
{
    crane_rt_status_t st = CRANE_RT_OK;
    const double l = axes[CRANE_AXIS_HOIST].position;
    const double cx = axes[CRANE_AXIS_TROLLEY].position;
    const double cz = cfg->transfer_machine.bridge.zt;
    *x = cx - (l * sin(psi));
    *z = cz - (l * cos(psi));
    if ((isfinite(*x) == 0) || (isfinite(*z) == 0)) {
        st = CRANE_RT_E_PLAN;
    }
    return st;
}

/* The classic reference of a planned phase: from the measured trolley (a classic move starts where
 * the trolley is, whatever the payload does) to the paper's trolley end point (the payload at rest
 * under it); the design rope length is the mean of the planned start and end rope lengths. */
static crane_rt_status_t bridge_prepare(const crane_program_config_t *cfg, const crane_machine_t *params,
                                        const crane_axis_input_t *meas, const bool *seen, crane_rt_plan_t *plan,
                                        crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if (cfg->reference != CRANE_REF_OPTIMAL) {
        crane_setpoint_t s0;
        crane_setpoint_t s1;
        const double tc = plan->traj.request.tc;
        if ((crane_machine_eval(params, &plan->traj, 0.0, CRANE_SIDE_RIGHT, &s0, diag) != CRANE_OK) ||
            (crane_machine_eval(params, &plan->traj, tc, CRANE_SIDE_LEFT, &s1, diag) != CRANE_OK)) {
            st = CRANE_RT_E_PLAN;
        } else {
            const double x0 = seen[CRANE_AXIS_TROLLEY] ? meas[CRANE_AXIS_TROLLEY].position : s0.bridge.rope.xi[0];
            st = crane_shaped_move_init(&plan->move, cfg->reference, x0, s1.bridge.rope.xi[0], tc,
                                        0.5 * (s0.bridge.rope.l[0] + s1.bridge.rope.l[0]), cfg->g, diag);
        }
    }
    return st;
}

/*
 * Trolley travel resistance the feedforward must supply (docs/CONTROL.md "Friction feedforward"):
 * Coulomb (coefficient times the wheel load (m1 + m) g) plus viscous, on the reference speed, so
 * the measured speed's noise never reaches it. The Coulomb sign is a linear ramp over
 * +-FRICTION_V_RAMP: the reference starts from rest, a step would ask for a rate the drive does
 * not need (the trolley sticks until the force passes the breakaway level anyway).
 */
#define FRICTION_V_RAMP 0.01
static double friction_ff(const crane_program_config_t *cfg, const crane_machine_t *params, double v_ref)
{
    const double wheel_load = (params->bridge.m1 + params->bridge.m) * cfg->g;
    const double s = fmax(-1.0, fmin(1.0, v_ref / FRICTION_V_RAMP));
    return (cfg->friction_coeff * wheel_load * s) + (cfg->friction_viscous * v_ref);
}

/*
 * One tick: the paper's path, or with a classic reference the shaped trolley move with the
 * rigid-body feedforward (m1 + m) a plus the friction while the hoist keeps the planned rope path,
 * so only the horizontal method differs between references.
 */
static crane_status_t bridge_eval(const crane_program_config_t *cfg, const crane_machine_t *params,
                                  const crane_rt_plan_t *plan, double t, crane_program_outputs_t *out,
                                  crane_fb_ref_t *ref)
{
    crane_setpoint_t sp;
    crane_diag_t diag;
    crane_status_t st = crane_machine_eval(params, &plan->traj, t, CRANE_SIDE_RIGHT, &sp, &diag);
    if (st == CRANE_OK) {
        crane_rt_payload_outputs(cfg, &sp, &sp.bridge.rope, out);
        out->effort[CRANE_AXIS_TROLLEY] = sp.bridge.Fd;
        if (ref != NULL) {
            ref->xi = sp.bridge.rope.xi[0];
            ref->xi_dot = sp.bridge.rope.xi[1];
            ref->psi = sp.payload.psi[0];
            ref->psi_dot = sp.payload.psi[1];
            ref->phi = 0.0;
            ref->phi_dot = 0.0;
            ref->theta = 0.0;
            ref->theta_dot = 0.0;
        }
        if (cfg->reference != CRANE_REF_OPTIMAL) {
            double x = 0.0;
            double v = 0.0;
            double a = 0.0;
            if (crane_shaped_move_eval(&plan->move, t, &x, &v, &a) != CRANE_RT_OK) {
                st = CRANE_E_NOT_FINITE;
            } else {
                out->effort[CRANE_AXIS_TROLLEY] = ((params->bridge.m1 + params->bridge.m) * a) + friction_ff(cfg, params, v);
                out->ref_x = x;
                out->ref_psi = 0.0;
                if (ref != NULL) {
                    ref->xi = x;
                    ref->xi_dot = v;
                    ref->psi = 0.0;
                    ref->psi_dot = 0.0;
                }
            }
        } else {
            out->effort[CRANE_AXIS_TROLLEY] += friction_ff(cfg, params, sp.bridge.rope.xi[1]);
        }
    }
    return st;
}

/* The feedback's gain table of a planned phase: the trolley mass, the nominal payload mass, the
 * drive force limit as the force scale, over the phase's planned rope range. */
static crane_rt_status_t bridge_finish(const crane_program_config_t *cfg, const crane_machine_t *params,
                                       const crane_rt_plan_t *plan, double lmin, double lmax, crane_rt_law_t *law)
{
    crane_rt_status_t st = CRANE_RT_OK;
    (void)plan;
    if (cfg->feedback.enabled) {
        crane_fb_table_t table;
        crane_fb_model_t mdl;
        mdl.g = cfg->g;
        mdl.l = lmin;
        mdl.period = cfg->period;
        mdl.m1 = params->bridge.m1;
        mdl.m = params->bridge.m;
        mdl.f_scale = fmin(cfg->limits.max[CRANE_LIMIT_DRIVE_FORCE], CRANE_WIRE_FORCE_MAX);
        st = crane_fb_table_build(&cfg->feedback, &mdl, lmin, lmax, &table);
        if (st == CRANE_RT_OK) {
            law->fb.table = table;
        }
    }
    return st;
}

/*
 * The friction-aware DISCHARGE hold (docs/CONTROL.md "Discharge hold"). At the hopper the trolley
 * stands still and its Coulomb friction holds it against the swinging payload (m g psi is ~200 N at
 * 0.1 deg against a Coulomb level of ~1.6 kN). The servo hold's correction cannot move the stuck
 * trolley; its model has no friction, so it grows until the trolley slips, and the slips pump the
 * sway (the stick-slip hunting). This hold brakes by the friction instead: the correction is faded
 * out by the program's weight (ramped in after the arrival and out before the return, so no step),
 * and the feedback's record of its own input is the faded one, so the observer predicts with the
 * force the drive really got and the loop resumes from it at the return.
 */
static double hold_fade(const crane_rt_law_t *law, double df)
{
    return (1.0 - law->hold_weight) * df;
}

/*
 * The bridge integral (docs/CONTROL.md "Bridge integral action"): a steady force on the payload F_w
 * (wind; a friction or mass error acts alike) holds the rope at psi_w = -F_w / (m g) with the trolley
 * l psi_w upwind of the payload. The LQR alone resists that angle (its angle weight), so the payload
 * stays off the target (18 cm under 1 kN at the 17 m rope, the shipped tuning). The integral moves
 * the LQR's equilibrium instead of fighting it: an angle offset delta (fb.i_pos) shifts the reference (xi + l delta,
 * psi + delta: the payload's target unchanged) and feeds forward the rope's pull m g delta on the
 * trolley, and delta integrates the measured payload position error e_p = e_xi - l e_psi:
 * delta' = -wi e_p / l, so it settles where e_p = 0, at delta = psi_w. Anti-windup: delta stands
 * still while the total force is at the drive limit and the error would push it further, and
 * m g |delta| never exceeds the limit (crane_fb_integral_step). delta starts at 0 with each phase.
 */
static double bridge_integral(const crane_program_config_t *cfg, const crane_machine_t *params, crane_rt_law_t *law,
                              const crane_axis_input_t *meas, double effort)
{
    const double l = meas[CRANE_AXIS_HOIST].position;
    const double ep = (meas[CRANE_AXIS_TROLLEY].position - law->ref.xi) -
                      (l * (meas[CRANE_AXIS_ROPESENS].position - law->ref.psi));
    /* a rope length of 0 makes e non-finite: crane_fb_integral_step then does not integrate */
    const double e = -(cfg->feedback.bridge_integral_bandwidth * ep) / l;
    return crane_fb_integral_step(&law->fb.i_pos, e, cfg->period, params->bridge.m * cfg->g, effort,
                                  law->fb.table.f_scale);
}

/*
 * Per tick (docs/CONTROL.md). Classic references: a trolley position servo (the speed/position loop
 * a drive would close), critically damped at servo_bandwidth on the rigid mass m1 + m; no sway
 * term. The paper's path: the tracking feedback when on; off, nothing is touched and the outputs
 * stay bit-identical to the feedforward. The sum goes through the program's limit and rate checks
 * like any setpoint; nothing is clamped here.
 */
static void bridge_correct(const crane_program_config_t *cfg, const crane_machine_t *params, crane_rt_law_t *law,
                           const crane_axis_input_t *meas, crane_program_outputs_t *out)
{
    const crane_axis_input_t *tr = &meas[CRANE_AXIS_TROLLEY];
    if (cfg->reference != CRANE_REF_OPTIMAL) {
        const double mass = params->bridge.m1 + params->bridge.m;
        const double df = hold_fade(law, crane_fb_servo(mass, cfg->servo_bandwidth, law->ref.xi - tr->position,
                                                        law->ref.xi_dot - tr->velocity));
        out->effort[CRANE_AXIS_TROLLEY] += df;
        out->fb_correction = df;
    } else if (cfg->feedback.enabled) {
        crane_fb_ref_t r = law->ref;
        double fd = 0.0;
        double df;
        if (cfg->feedback.bridge_integral) {
            /* the equilibrium the integral has found so far (bridge_integral) */
            r.xi += meas[CRANE_AXIS_HOIST].position * law->fb.i_pos;
            r.psi += law->fb.i_pos;
            fd = params->bridge.m * cfg->g * law->fb.i_pos;
        }
        df = crane_fb_step(&law->fb, &cfg->feedback, cfg->period, &r, tr->position, tr->velocity,
                           meas[CRANE_AXIS_ROPESENS].position, meas[CRANE_AXIS_HOIST].position);
        if (cfg->feedback.bridge_integral) {
            (void)bridge_integral(cfg, params, law, meas, out->effort[CRANE_AXIS_TROLLEY] + df + fd);
            df += fd;
        }
        df = hold_fade(law, df);
        if (law->hold_weight > 0.0) {
            law->fb.u_prev = hold_fade(law, law->fb.u_prev); /* the input applied (crane_fb_step) */
        }
        out->effort[CRANE_AXIS_TROLLEY] += df;
        out->fb_correction = df;
    } else {
        /* feedforward only */
    }
}

const crane_rt_machine_t crane_rt_machine_bridge = {
    .name = "bridge",
    .axis = {
        [CRANE_AXIS_TROLLEY] = {.required = true, .drive = true, .effort = true, .static_load = false,
                                .limit = CRANE_LIMIT_DRIVE_FORCE, .wire_max = CRANE_WIRE_FORCE_MAX,
                                .rate = CRANE_RT_RATE_FORCE},
        [CRANE_AXIS_SLEW] = {.required = false, .drive = false, .effort = false, .static_load = false,
                             .limit = CRANE_LIMIT_JIB_TORQUE, .wire_max = 0.0, .rate = CRANE_RT_RATE_TORQUE},
        [CRANE_AXIS_LUFF] = {.required = false, .drive = false, .effort = false, .static_load = false,
                             .limit = CRANE_LIMIT_LEVER_TORQUE, .wire_max = 0.0, .rate = CRANE_RT_RATE_TORQUE},
        [CRANE_AXIS_HOIST] = {.required = true, .drive = true, .effort = false, .static_load = false,
                              .limit = CRANE_LIMIT_HOIST_SPEED, .wire_max = 0.0, .rate = CRANE_RT_RATE_FORCE},
        [CRANE_AXIS_ROPESENS] = {.required = true, .drive = false, .effort = false, .static_load = false,
                                 .limit = CRANE_LIMIT_ROPE_ANGLE, .wire_max = 0.0, .rate = CRANE_RT_RATE_FORCE},
    },
    .payload_needs = 1U << (uint32_t)CRANE_AXIS_HOIST,
    .closed_loop = false,
    .sway_feedback = true,
    .classic_references = true,
    .feedback_refusal = "control.feedback",
    .config_check = &bridge_config_check,
    .payload = &bridge_payload,
    .prepare = &bridge_prepare,
    .eval = &bridge_eval,
    .finish = &bridge_finish,
    .correct = &bridge_correct,
};
