/*
 * The harbour crane (craneruntime/machine.h): a level-luffing jib (slew torque M_A about A), a
 * lever (luff torque M_B) carrying the rope sheave C, and a hoist. Control law: the paper's
 * feedforward plus the joint servo about the planned jib and lever angles (servo.c), always: the
 * jib is statically unstable under torque control (the gravity moment falls as it luffs out).
 * The sway feedback (the bridge's LQR) is not offered: with the J^T mapping and the sheave's
 * equivalent mass it has an unstable internal mode with the shipped observer tuning; the sway
 * cascade (harbour_sway = cascade) shapes the servo's reference instead (docs/CONTROL.md).
 */
#include <math.h>
#include <stddef.h>

#include "craneruntime/machine.h"
#include "craneruntime/servo.h"
#include "craneruntime/wire_limits.h"

/* integral_bandwidth below this share of servo_bandwidth (the joint loop's Routh bound is 2) */
#define CRANE_HARBOUR_INTEGRAL_RATIO 0.5

/* P = C + l (-sin psi, -cos psi), the sheave C from the jib and lever angles: craneopt/harbour.h,
 * B = A + l1 (-cos phi, sin phi), C = B + l2 (-sin theta, -cos theta). */
static crane_rt_status_t harbour_payload(const crane_program_config_t *cfg, const crane_axis_input_t *axes,
                                         double psi, double *x, double *z)
{
    crane_rt_status_t st = CRANE_RT_OK;
    const crane_harbour_params_t *h = &cfg->transfer_machine.harbour;
    const double l = axes[CRANE_AXIS_HOIST].position;
    const double phi = axes[CRANE_AXIS_SLEW].position;
    const double th = axes[CRANE_AXIS_LUFF].position;
    const double cx = h->x_A - (h->l1 * cos(phi)) - (h->l2 * sin(th));
    const double cz = h->z_A + (h->l1 * sin(phi)) - (h->l2 * cos(th));
    *x = cx - (l * sin(psi));
    *z = cz - (l * cos(psi));
    if ((isfinite(*x) == 0) || (isfinite(*z) == 0)) {
        st = CRANE_RT_E_PLAN;
    }
    return st;
}

/* The friction-aware DISCHARGE hold is the bridge trolley's (a Coulomb level of the configured
 * trolley friction); the joint servo's hold has no such level configured. */
static crane_rt_status_t harbour_config_check(const crane_program_config_t *cfg, crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if (cfg->discharge_friction_aware) {
        st = crane_rt_fail(diag, "control.discharge_hold = friction_aware (bridge only; harbour: servo)", 1.0, 0.0,
                           0.0);
    } else if (cfg->feedback.harbour_integral &&
               !(cfg->feedback.integral_bandwidth < (CRANE_HARBOUR_INTEGRAL_RATIO * cfg->servo_bandwidth))) {
        /* s^3 + 2 w s^2 + w^2 s + w^2 wi is stable for wi < 2 w; a margin of 4 */
        st = crane_rt_fail(diag, "control.integral_bandwidth (below servo_bandwidth / 2)",
                           cfg->feedback.integral_bandwidth, 0.0,
                           CRANE_HARBOUR_INTEGRAL_RATIO * cfg->servo_bandwidth);
    } else if (cfg->feedback.harbour_cascade &&
               !((cfg->feedback.sway_observer * cfg->period) < 1.0)) {
        st = crane_rt_fail(diag, "control.sway_observer (below 1 / period)", cfg->feedback.sway_observer, 0.0,
                           1.0 / cfg->period);
    } else {
        /* nothing else to check */
    }
    return st;
}

static crane_status_t harbour_eval(const crane_program_config_t *cfg, const crane_machine_t *params,
                                   const crane_rt_plan_t *plan, double t, crane_program_outputs_t *out,
                                   crane_fb_ref_t *ref)
{
    crane_setpoint_t sp;
    crane_diag_t diag;
    crane_status_t st = crane_machine_eval(params, &plan->traj, t, CRANE_SIDE_RIGHT, &sp, &diag);
    (void)cfg;
    if (st == CRANE_OK) {
        crane_rt_payload_outputs(cfg, &sp, &sp.harbour.rope, out);
        out->effort[CRANE_AXIS_SLEW] = sp.harbour.M_A;
        out->effort[CRANE_AXIS_LUFF] = sp.harbour.M_B;
        if (ref != NULL) {
            ref->xi = sp.harbour.rope.xi[0];
            ref->xi_dot = sp.harbour.rope.xi[1];
            ref->psi = sp.payload.psi[0];
            ref->psi_dot = sp.payload.psi[1];
            ref->phi = sp.harbour.phi[0];
            ref->phi_dot = sp.harbour.phi[1];
            ref->theta = sp.harbour.theta[0];
            ref->theta_dot = sp.harbour.theta[1];
        }
    }
    return st;
}

/* The joint servo about the reference, critically damped at servo_bandwidth; with [control]
 * harbour_sway = cascade its reference shaped by the sway loop, with harbour_integral = on integral
 * action against the drive limits (servo.c). Both off: the plain servo, as before. */
static void harbour_correct(const crane_program_config_t *cfg, const crane_machine_t *params, crane_rt_law_t *law,
                            const crane_axis_input_t *meas, crane_program_outputs_t *out)
{
    double dma = 0.0;
    double dmb = 0.0;
    if (cfg->feedback.harbour_cascade || cfg->feedback.harbour_integral) {
        const crane_harbour_meas_t hm = {
            .phi = meas[CRANE_AXIS_SLEW].position, .phi_dot = meas[CRANE_AXIS_SLEW].velocity,
            .theta = meas[CRANE_AXIS_LUFF].position, .theta_dot = meas[CRANE_AXIS_LUFF].velocity,
            .psi = meas[CRANE_AXIS_ROPESENS].position, .l = meas[CRANE_AXIS_HOIST].position};
        const double ff[2] = {out->effort[CRANE_AXIS_SLEW], out->effort[CRANE_AXIS_LUFF]};
        const double lim[2] = {crane_rt_effort_limit(cfg, &crane_rt_machine_harbour.axis[CRANE_AXIS_SLEW]),
                               crane_rt_effort_limit(cfg, &crane_rt_machine_harbour.axis[CRANE_AXIS_LUFF])};
        crane_fb_harbour_law(&params->harbour, &cfg->feedback, cfg->servo_bandwidth, cfg->period, &law->ref, &hm,
                             ff, lim, &law->fb.harbour, &dma, &dmb);
    } else {
        crane_fb_harbour_joint_servo(&params->harbour, cfg->servo_bandwidth, &law->ref,
                                     meas[CRANE_AXIS_SLEW].position, meas[CRANE_AXIS_SLEW].velocity,
                                     meas[CRANE_AXIS_LUFF].position, meas[CRANE_AXIS_LUFF].velocity, &dma, &dmb);
    }
    out->effort[CRANE_AXIS_SLEW] += dma;
    out->effort[CRANE_AXIS_LUFF] += dmb;
}

const crane_rt_machine_t crane_rt_machine_harbour = {
    .name = "harbour",
    .axis = {
        [CRANE_AXIS_TROLLEY] = {.required = false, .drive = false, .effort = false, .static_load = false,
                                .limit = CRANE_LIMIT_DRIVE_FORCE, .wire_max = 0.0, .rate = CRANE_RT_RATE_FORCE},
        [CRANE_AXIS_SLEW] = {.required = true, .drive = true, .effort = true, .static_load = true,
                             .limit = CRANE_LIMIT_JIB_TORQUE, .wire_max = CRANE_WIRE_TORQUE_MAX,
                             .rate = CRANE_RT_RATE_TORQUE},
        [CRANE_AXIS_LUFF] = {.required = true, .drive = true, .effort = true, .static_load = true,
                             .limit = CRANE_LIMIT_LEVER_TORQUE, .wire_max = CRANE_WIRE_TORQUE_MAX,
                             .rate = CRANE_RT_RATE_TORQUE},
        [CRANE_AXIS_HOIST] = {.required = true, .drive = true, .effort = false, .static_load = false,
                              .limit = CRANE_LIMIT_HOIST_SPEED, .wire_max = 0.0, .rate = CRANE_RT_RATE_FORCE},
        [CRANE_AXIS_ROPESENS] = {.required = true, .drive = false, .effort = false, .static_load = false,
                                 .limit = CRANE_LIMIT_ROPE_ANGLE, .wire_max = 0.0, .rate = CRANE_RT_RATE_FORCE},
    },
    .payload_needs = 1U << (uint32_t)CRANE_AXIS_HOIST,
    .closed_loop = true,
    .sway_feedback = false,
    .classic_references = false,
    .feedback_refusal = "control.feedback (bridge only; harbour: joint servo)",
    .config_check = &harbour_config_check,
    .payload = &harbour_payload,
    .prepare = NULL,
    .eval = &harbour_eval,
    .finish = NULL,
    .correct = &harbour_correct,
};
