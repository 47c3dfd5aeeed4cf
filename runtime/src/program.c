/*
 * The PLC program: cycle-phase state machine, safety reactions, setpoint generation
 * (see craneruntime/program.h). Pure: no I/O, no clock, no heap.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "craneruntime/program.h"
#include "craneruntime/wire_limits.h"
#include "rt_checks.h"

#define CHECK_INTERVALS 2000        /* crane_plan_check grid (see craneopt/planner.h) */
#define RATE_SLACK 1.000001         /* relative slack on the rate limits (rounding only) */
#define STATUSWORD_FAULT 0x0008U    /* CiA 402 statusword bit 3 */
#define NMT_OPERATIONAL 5U

const char *crane_phase_name(crane_phase_t phase)
{
    static const char *const PHASE_NAMES[CRANE_PHASE_COUNT] = {
        "WAIT_HANDOVER", "TRANSFER_TO_HOPPER", "DISCHARGE", "RETURN_TO_VESSEL",
        "HANDBACK", "SAFE_STOP", "FAULT"};
    const char *name = "INVALID";
    if ((phase >= CRANE_PHASE_WAIT_HANDOVER) && (phase < CRANE_PHASE_COUNT)) {
        name = PHASE_NAMES[phase];
    }
    return name;
}

const char *crane_cause_name(crane_cause_t cause)
{
    static const char *const CAUSE_NAMES[CRANE_CAUSE_COUNT] = {
        "none", "feedback_missing", "drive_fault", "heartbeat_lost", "setpoint_limit",
        "setpoint_rate", "status_missing", "bus_off", "operator_stop", "plan_error",
        "overrun", "internal"};
    const char *name = "invalid";
    if ((cause >= CRANE_CAUSE_NONE) && (cause < CRANE_CAUSE_COUNT)) {
        name = CAUSE_NAMES[cause];
    }
    return name;
}

bool crane_program_axis_required(crane_machine_kind_t kind, crane_axis_t axis)
{
    bool req = false;
    if ((axis == CRANE_AXIS_HOIST) || (axis == CRANE_AXIS_ROPESENS)) {
        req = true;
    } else if (axis == CRANE_AXIS_TROLLEY) {
        req = (kind == CRANE_MACHINE_BRIDGE);
    } else if ((axis == CRANE_AXIS_SLEW) || (axis == CRANE_AXIS_LUFF)) {
        req = (kind == CRANE_MACHINE_HARBOUR);
    } else {
        req = false;
    }
    return req;
}

bool crane_program_axis_is_drive(crane_machine_kind_t kind, crane_axis_t axis)
{
    return (axis != CRANE_AXIS_ROPESENS) && crane_program_axis_required(kind, axis);
}

crane_rt_status_t crane_rt_fail(crane_diag_t *diag, const char *field, double value, double lo, double hi)
{
    if (diag != NULL) {
        diag->field = field;
        diag->value = value;
        diag->min = lo;
        diag->max = hi;
    }
    return CRANE_RT_E_CONFIG;
}

bool crane_rt_in_range(double v, double lo, double hi)
{
    return (isfinite(v) != 0) && (v >= lo) && (v <= hi);
}

crane_rt_status_t crane_program_config_check(const crane_program_config_t *cfg, crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if (cfg == NULL) {
        st = CRANE_RT_E_NULL;
    } else if ((cfg->kind != CRANE_MACHINE_BRIDGE) && (cfg->kind != CRANE_MACHINE_HARBOUR)) {
        st = crane_rt_fail(diag, "machine.kind", (double)cfg->kind, 0.0, 1.0);
    } else if ((cfg->transfer_machine.kind != cfg->kind) || (cfg->return_machine.kind != cfg->kind)) {
        st = crane_rt_fail(diag, "machine.kind", (double)cfg->transfer_machine.kind, (double)cfg->kind,
                  (double)cfg->kind);
    } else if (crane_limits_validate(&cfg->transfer_machine, &cfg->limits, diag) != CRANE_OK) {
        st = CRANE_RT_E_CONFIG;
    } else if (crane_machine_validate(&cfg->return_machine, diag) != CRANE_OK) {
        st = CRANE_RT_E_CONFIG;
    } else if (!crane_rt_in_range(cfg->period, 0.001, 0.020)) {
        st = crane_rt_fail(diag, "runtime.period", cfg->period, 0.001, 0.020);
    } else if (!crane_rt_in_range(cfg->transfer_tc, CRANE_TC_MIN, CRANE_TC_MAX)) {
        st = crane_rt_fail(diag, "cycle.transfer_tc", cfg->transfer_tc, CRANE_TC_MIN, CRANE_TC_MAX);
    } else if (!crane_rt_in_range(cfg->return_tc, CRANE_TC_MIN, CRANE_TC_MAX)) {
        st = crane_rt_fail(diag, "cycle.return_tc", cfg->return_tc, CRANE_TC_MIN, CRANE_TC_MAX);
    } else if ((cfg->feedback_timeout_cycles < 1U) || (cfg->feedback_timeout_cycles > 100U)) {
        st = crane_rt_fail(diag, "safety.feedback_timeout_cycles", (double)cfg->feedback_timeout_cycles, 1.0, 100.0);
    } else if ((cfg->ramp_cycles < 1U) || (cfg->ramp_cycles > 10000U)) {
        st = crane_rt_fail(diag, "safety.ramp_cycles", (double)cfg->ramp_cycles, 1.0, 10000.0);
    } else if (cfg->feedback.enabled && (crane_fb_config_check(&cfg->feedback, diag) != CRANE_RT_OK)) {
        st = CRANE_RT_E_CONFIG;
    } else if (cfg->feedback.enabled && (cfg->kind != CRANE_MACHINE_BRIDGE)) {
        /* the harbour crane's sway feedback (J^T mapping, equivalent sheave mass) has an unstable
         * internal mode with the shipped observer tuning (docs/CONTROL.md): refused, not offered */
        st = crane_rt_fail(diag, "control.feedback (bridge only; harbour: joint servo)", 1.0, 0.0, 0.0);
    } else if ((cfg->reference != CRANE_REF_OPTIMAL) && (cfg->reference != CRANE_REF_TRAPEZOID) &&
               (cfg->reference != CRANE_REF_ZV) && (cfg->reference != CRANE_REF_ZVD)) {
        st = crane_rt_fail(diag, "control.reference", (double)cfg->reference, 0.0, (double)CRANE_REF_ZVD);
    } else if ((cfg->reference != CRANE_REF_OPTIMAL) &&
               ((cfg->kind != CRANE_MACHINE_BRIDGE) || cfg->feedback.enabled)) {
        /* the classic references are trolley moves with their own servo, not a tracking reference */
        st = crane_rt_fail(diag, "control.reference (bridge, feedback = off only)", (double)cfg->reference,
                           0.0, 0.0);
    } else if (((cfg->reference != CRANE_REF_OPTIMAL) || (cfg->kind == CRANE_MACHINE_HARBOUR)) &&
               !crane_rt_in_range(cfg->servo_bandwidth, 0.1, 100.0)) {
        st = crane_rt_fail(diag, "control.servo_bandwidth", cfg->servo_bandwidth, 0.1, 100.0);
    } else if (!crane_rt_in_range(cfg->friction_coeff, 0.0, 0.1)) {
        st = crane_rt_fail(diag, "control.friction_coeff", cfg->friction_coeff, 0.0, 0.1);
    } else if (!crane_rt_in_range(cfg->friction_viscous, 0.0, 1.0e6)) {
        st = crane_rt_fail(diag, "control.friction_viscous", cfg->friction_viscous, 0.0, 1.0e6);
    } else {
        /* Cross-field: the safe-stop ramp must itself respect the rate limits, from any value the
         * limits allow, or the reaction would violate what it protects. */
        const double ramp_time = (double)cfg->ramp_cycles * cfg->period;
        if (cfg->kind == CRANE_MACHINE_BRIDGE) {
            const double fmax = fmin(cfg->limits.max[CRANE_LIMIT_DRIVE_FORCE], CRANE_WIRE_FORCE_MAX);
            if ((cfg->force_rate * ramp_time) < fmax) {
                st = crane_rt_fail(diag, "safety.ramp_cycles", (double)cfg->ramp_cycles,
                          ceil(fmax / (cfg->force_rate * cfg->period)), 10000.0);
            }
        } else {
            const double tmax = fmax(fmin(cfg->limits.max[CRANE_LIMIT_JIB_TORQUE], CRANE_WIRE_TORQUE_MAX),
                                     fmin(cfg->limits.max[CRANE_LIMIT_LEVER_TORQUE], CRANE_WIRE_TORQUE_MAX));
            if ((cfg->torque_rate * ramp_time) < tmax) {
                st = crane_rt_fail(diag, "safety.ramp_cycles", (double)cfg->ramp_cycles,
                          ceil(tmax / (cfg->torque_rate * cfg->period)), 10000.0);
            }
        }
        if (st == CRANE_RT_OK) {
            const double vmax = fmin(cfg->limits.max[CRANE_LIMIT_HOIST_SPEED], CRANE_WIRE_HOIST_SPEED_MAX);
            if ((cfg->hoist_accel * ramp_time) < vmax) {
                st = crane_rt_fail(diag, "safety.ramp_cycles", (double)cfg->ramp_cycles,
                          ceil(vmax / (cfg->hoist_accel * cfg->period)), 10000.0);
            }
        }
        if ((st == CRANE_RT_OK) && (fabs(cfg->transfer_machine.bridge.zt - cfg->return_machine.bridge.zt) > 0.0)) {
            st = crane_rt_fail(diag, "bridge.zt", cfg->return_machine.bridge.zt, cfg->transfer_machine.bridge.zt,
                      cfg->transfer_machine.bridge.zt);
        }
    }
    return st;
}

/* ---- geometry ----------------------------------------------------------------------------- */

crane_rt_status_t crane_program_payload_from_feedback(const crane_program_config_t *cfg,
                                                      const crane_axis_input_t *axes, double psi,
                                                      double *x, double *z)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((cfg == NULL) || (axes == NULL) || (x == NULL) || (z == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        const double l = axes[CRANE_AXIS_HOIST].position;
        double cx = 0.0;
        double cz = 0.0;
        if (cfg->kind == CRANE_MACHINE_BRIDGE) {
            cx = axes[CRANE_AXIS_TROLLEY].position;
            cz = cfg->transfer_machine.bridge.zt;
        } else {
            /* harbour.h: B = A + l1 (-cos phi, sin phi); C = B + l2 (-sin theta, -cos theta) */
            const crane_harbour_params_t *h = &cfg->transfer_machine.harbour;
            const double phi = axes[CRANE_AXIS_SLEW].position;
            const double th = axes[CRANE_AXIS_LUFF].position;
            cx = h->x_A - (h->l1 * cos(phi)) - (h->l2 * sin(th));
            cz = h->z_A + (h->l1 * sin(phi)) - (h->l2 * cos(th));
        }
        /* P = C + l (-sin psi, -cos psi) */
        *x = cx - (l * sin(psi));
        *z = cz - (l * cos(psi));
        if ((isfinite(*x) == 0) || (isfinite(*z) == 0)) {
            st = CRANE_RT_E_PLAN;
        }
    }
    return st;
}

/* ---- setpoints ---------------------------------------------------------------------------- */

/* The drive setpoints of one evaluated tick. */
static void setpoint_to_outputs(crane_machine_kind_t kind, const crane_setpoint_t *sp,
                                crane_program_outputs_t *out)
{
    out->ref_x = sp->payload.x[0];
    out->ref_z = sp->payload.z[0];
    out->ref_psi = sp->payload.psi[0];
    out->hoist_mode = CRANE_WIRE_HOIST_LENGTH;
    if (kind == CRANE_MACHINE_BRIDGE) {
        out->trolley_force = sp->bridge.Fd;
        out->slew_torque = 0.0;
        out->luff_torque = 0.0;
        out->hoist_length = sp->bridge.rope.l[0];
        out->hoist_speed = sp->bridge.rope.l[1];
    } else {
        out->trolley_force = 0.0;
        out->slew_torque = sp->harbour.M_A;
        out->luff_torque = sp->harbour.M_B;
        out->hoist_length = sp->harbour.rope.l[0];
        out->hoist_speed = sp->harbour.rope.l[1];
    }
}

/* Reference of one evaluated tick for the feedback law. */
static void setpoint_to_ref(crane_machine_kind_t kind, const crane_setpoint_t *sp, crane_fb_ref_t *ref)
{
    const crane_rope_state_t *r = (kind == CRANE_MACHINE_BRIDGE) ? &sp->bridge.rope : &sp->harbour.rope;
    ref->xi = r->xi[0];
    ref->xi_dot = r->xi[1];
    ref->psi = sp->payload.psi[0];
    ref->psi_dot = sp->payload.psi[1];
    ref->phi = (kind == CRANE_MACHINE_HARBOUR) ? sp->harbour.phi[0] : 0.0;
    ref->phi_dot = (kind == CRANE_MACHINE_HARBOUR) ? sp->harbour.phi[1] : 0.0;
    ref->theta = (kind == CRANE_MACHINE_HARBOUR) ? sp->harbour.theta[0] : 0.0;
    ref->theta_dot = (kind == CRANE_MACHINE_HARBOUR) ? sp->harbour.theta[1] : 0.0;
}

/*
 * The per-tick feedback law (docs/CONTROL.md): reference (p->fb_ref, this tick's) and the last
 * valid measurement in, the correction added to the feedforward. Off: nothing is touched, the
 * outputs stay bit-identical to the feedforward. The sum goes through the program's limit and
 * rate checks like any setpoint; nothing is clamped here.
 */
static void apply_sway_feedback(crane_program_t *p, crane_program_outputs_t *out)
{
    const crane_axis_input_t *m = p->meas;
    const double l = m[CRANE_AXIS_HOIST].position;
    const double psi = m[CRANE_AXIS_ROPESENS].position;
    if (p->cfg.kind == CRANE_MACHINE_BRIDGE) {
        const double df = crane_fb_step(&p->fb, &p->cfg.feedback, p->cfg.period, &p->fb_ref,
                                        m[CRANE_AXIS_TROLLEY].position, m[CRANE_AXIS_TROLLEY].velocity, psi, l);
        out->trolley_force += df;
        out->fb_correction = df;
    } else {
        /* harbour: the sheave C is the suspension point; dM = J^T [dF, 0] */
        const crane_harbour_params_t *h = &p->cfg.transfer_machine.harbour;
        const double phi = m[CRANE_AXIS_SLEW].position;
        const double th = m[CRANE_AXIS_LUFF].position;
        const double cx = h->x_A - (h->l1 * cos(phi)) - (h->l2 * sin(th));
        const double cxd = (h->l1 * sin(phi) * m[CRANE_AXIS_SLEW].velocity) -
                           (h->l2 * cos(th) * m[CRANE_AXIS_LUFF].velocity);
        const double df = crane_fb_step(&p->fb, &p->cfg.feedback, p->cfg.period, &p->fb_ref, cx, cxd, psi, l);
        double dma = 0.0;
        double dmb = 0.0;
        crane_fb_harbour_torques(h, phi, th, df, &dma, &dmb);
        out->slew_torque += dma;
        out->luff_torque += dmb;
        out->fb_correction = df;
    }
}

static void apply_feedback_law(crane_program_t *p, crane_program_outputs_t *out)
{
    const crane_axis_input_t *m = p->meas;
    if (p->cfg.reference != CRANE_REF_OPTIMAL) {
        /* classic references: a trolley position servo (the speed/position loop a drive would
         * close), critically damped at servo_bandwidth on the rigid mass m1 + m; no sway term. */
        const double mass = p->active_machine->bridge.m1 + p->active_machine->bridge.m;
        const double df = crane_fb_servo(mass, p->cfg.servo_bandwidth, p->fb_ref.xi - m[CRANE_AXIS_TROLLEY].position,
                                         p->fb_ref.xi_dot - m[CRANE_AXIS_TROLLEY].velocity);
        out->trolley_force += df;
        out->fb_correction = df;
    } else {
        if (p->cfg.kind == CRANE_MACHINE_HARBOUR) {
            /* harbour: the jib and lever servo always -- the jib is statically unstable under
             * torque control (the gravity moment falls as it luffs out); sway feedback on top */
            double dma = 0.0;
            double dmb = 0.0;
            crane_fb_harbour_joint_servo(&p->active_machine->harbour, p->cfg.servo_bandwidth, &p->fb_ref,
                                         m[CRANE_AXIS_SLEW].position, m[CRANE_AXIS_SLEW].velocity,
                                         m[CRANE_AXIS_LUFF].position, m[CRANE_AXIS_LUFF].velocity, &dma, &dmb);
            out->slew_torque += dma;
            out->luff_torque += dmb;
        }
        if (p->cfg.feedback.enabled) {
            apply_sway_feedback(p, out);
        }
    }
}

/* Absolute limits (drive limit and wire range, the smaller) and rate limits of one output set.
 * check_rate_torque: false for the first tick after a manual handover (bumpless transfer of the
 * static torque is the drive's job). Returns the cause and the axis in *axis. */
static crane_cause_t check_outputs(const crane_program_config_t *cfg, const crane_program_outputs_t *o,
                                   const crane_program_outputs_t *prev, bool check_rate,
                                   bool check_rate_torque, int32_t *axis)
{
    crane_cause_t c = CRANE_CAUSE_NONE;
    const double dt = cfg->period;
    const double fmax = fmin(cfg->limits.max[CRANE_LIMIT_DRIVE_FORCE], CRANE_WIRE_FORCE_MAX);
    const double amax = fmin(cfg->limits.max[CRANE_LIMIT_JIB_TORQUE], CRANE_WIRE_TORQUE_MAX);
    const double bmax = fmin(cfg->limits.max[CRANE_LIMIT_LEVER_TORQUE], CRANE_WIRE_TORQUE_MAX);
    const double vmax = fmin(cfg->limits.max[CRANE_LIMIT_HOIST_SPEED], CRANE_WIRE_HOIST_SPEED_MAX);
    *axis = -1;
    if ((cfg->kind == CRANE_MACHINE_BRIDGE) && !crane_rt_in_range(o->trolley_force, -fmax, fmax)) {
        c = CRANE_CAUSE_SETPOINT_LIMIT;
        *axis = (int32_t)CRANE_AXIS_TROLLEY;
    } else if ((cfg->kind == CRANE_MACHINE_HARBOUR) && !crane_rt_in_range(o->slew_torque, -amax, amax)) {
        c = CRANE_CAUSE_SETPOINT_LIMIT;
        *axis = (int32_t)CRANE_AXIS_SLEW;
    } else if ((cfg->kind == CRANE_MACHINE_HARBOUR) && !crane_rt_in_range(o->luff_torque, -bmax, bmax)) {
        c = CRANE_CAUSE_SETPOINT_LIMIT;
        *axis = (int32_t)CRANE_AXIS_LUFF;
    } else if (!crane_rt_in_range(o->hoist_speed, -vmax, vmax) ||
               !crane_rt_in_range(o->hoist_length, CRANE_WIRE_HOIST_LENGTH_MIN, CRANE_WIRE_HOIST_LENGTH_MAX)) {
        c = CRANE_CAUSE_SETPOINT_LIMIT;
        *axis = (int32_t)CRANE_AXIS_HOIST;
    } else if (check_rate) {
        if (fabs(o->trolley_force - prev->trolley_force) > (cfg->force_rate * dt * RATE_SLACK)) {
            c = CRANE_CAUSE_SETPOINT_RATE;
            *axis = (int32_t)CRANE_AXIS_TROLLEY;
        } else if (check_rate_torque &&
                   (fabs(o->slew_torque - prev->slew_torque) > (cfg->torque_rate * dt * RATE_SLACK))) {
            c = CRANE_CAUSE_SETPOINT_RATE;
            *axis = (int32_t)CRANE_AXIS_SLEW;
        } else if (check_rate_torque &&
                   (fabs(o->luff_torque - prev->luff_torque) > (cfg->torque_rate * dt * RATE_SLACK))) {
            c = CRANE_CAUSE_SETPOINT_RATE;
            *axis = (int32_t)CRANE_AXIS_LUFF;
        } else if (fabs(o->hoist_speed - prev->hoist_speed) > (cfg->hoist_accel * dt * RATE_SLACK)) {
            c = CRANE_CAUSE_SETPOINT_RATE;
            *axis = (int32_t)CRANE_AXIS_HOIST;
        } else {
            c = CRANE_CAUSE_NONE;
        }
    } else {
        c = CRANE_CAUSE_NONE;
    }
    return c;
}

/*
 * Trolley travel resistance the feedforward must supply (docs/CONTROL.md "Friction feedforward"):
 * Coulomb (coefficient times the wheel load (m1 + m) g) plus viscous, on the reference speed, so
 * the measured speed's noise never reaches it. The Coulomb sign is a linear ramp over
 * +-FRICTION_V_RAMP: the reference starts from rest, a step would ask for a rate the drive does
 * not need (the trolley sticks until the force passes the breakaway level anyway).
 */
#define FRICTION_V_RAMP 0.01
static double friction_ff(const crane_program_config_t *cfg, const crane_machine_t *machine, double v_ref)
{
    const double wheel_load = (machine->bridge.m1 + machine->bridge.m) * cfg->g;
    const double s = fmax(-1.0, fmin(1.0, v_ref / FRICTION_V_RAMP));
    return (cfg->friction_coeff * wheel_load * s) + (cfg->friction_viscous * v_ref);
}

/*
 * One tick of a planned phase: evaluate, convert, feedback law hook. move != NULL (a classic
 * reference, bridge): the trolley follows the shaped move instead of the paper's path, with the
 * rigid-body feedforward (m1 + m) a plus the friction, and the hoist keeps the planned rope path,
 * so only the horizontal method differs between references.
 */
static crane_status_t eval_tick(const crane_program_config_t *cfg, const crane_machine_t *machine,
                                const crane_trajectory_t *traj, const crane_shaped_move_t *move, double t,
                                crane_program_outputs_t *out, crane_fb_ref_t *ref)
{
    crane_setpoint_t sp;
    crane_diag_t diag;
    crane_status_t st = crane_machine_eval(machine, traj, t, CRANE_SIDE_RIGHT, &sp, &diag);
    if (st == CRANE_OK) {
        setpoint_to_outputs(cfg->kind, &sp, out);
        if (ref != NULL) {
            setpoint_to_ref(cfg->kind, &sp, ref);
        }
        if (cfg->kind == CRANE_MACHINE_BRIDGE) {
            if (move != NULL) {
                double x = 0.0;
                double v = 0.0;
                double a = 0.0;
                if (crane_shaped_move_eval(move, t, &x, &v, &a) != CRANE_RT_OK) {
                    st = CRANE_E_NOT_FINITE;
                } else {
                    out->trolley_force = ((machine->bridge.m1 + machine->bridge.m) * a) + friction_ff(cfg, machine, v);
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
                out->trolley_force += friction_ff(cfg, machine, sp.bridge.rope.xi[1]);
            }
        }
    }
    return st;
}

/* The classic reference of the phase, or NULL for the paper's path. */
static const crane_shaped_move_t *shaped_move(const crane_program_t *p)
{
    return (p->cfg.reference != CRANE_REF_OPTIMAL) ? &p->move : NULL;
}

/*
 * The feedback's gain table of a planned phase: the machine's nominal payload mass, the phase's
 * planned rope range [lmin, lmax]. Bridge: the trolley mass and the drive force limit as the force
 * scale. Harbour: the sheave's equivalent mass at the phase's end pose (docs/CONTROL.md).
 */
static crane_rt_status_t feedback_table(const crane_program_config_t *cfg, const crane_machine_t *machine,
                                        const crane_trajectory_t *traj, double lmin, double lmax,
                                        crane_fb_table_t *table)
{
    crane_rt_status_t st = CRANE_RT_OK;
    crane_fb_model_t mdl;
    mdl.g = cfg->g;
    mdl.l = lmin;
    mdl.period = cfg->period;
    if (cfg->kind == CRANE_MACHINE_BRIDGE) {
        mdl.m1 = machine->bridge.m1;
        mdl.m = machine->bridge.m;
        mdl.f_scale = fmin(cfg->limits.max[CRANE_LIMIT_DRIVE_FORCE], CRANE_WIRE_FORCE_MAX);
    } else {
        crane_setpoint_t sp;
        crane_diag_t diag;
        if (crane_machine_eval(machine, traj, traj->request.tc, CRANE_SIDE_LEFT, &sp, &diag) != CRANE_OK) {
            st = CRANE_RT_E_PLAN;
        } else {
            mdl.m1 = crane_fb_harbour_equiv_mass(&machine->harbour, sp.harbour.phi[0], sp.harbour.theta[0]);
            mdl.m = machine->harbour.m;
            mdl.f_scale = (mdl.m1 + mdl.m) * cfg->limits.max[CRANE_LIMIT_SUSPENSION_ACCEL];
        }
    }
    if (st == CRANE_RT_OK) {
        st = crane_fb_table_build(&cfg->feedback, &mdl, lmin, lmax, table);
    }
    return st;
}

/*
 * Phase entry: solve once, check the limits on the planner's grid, then check every value that will
 * actually be sent (the tick grid k * period, right-hand limits) against the absolute and rate
 * limits, starting from the value sent last. A failure is a planning error; nothing is clamped.
 */
/* The classic reference of a planned phase: from the measured trolley (a classic move starts where
 * the trolley is, whatever the payload does) to the paper's trolley end point (the payload at rest
 * under it); the design rope length is the mean of the planned start and end rope lengths. */
static crane_rt_status_t classic_move(const crane_program_t *p, const crane_machine_t *machine,
                                      const crane_trajectory_t *traj, crane_shaped_move_t *move, crane_diag_t *diag)
{
    crane_setpoint_t s0;
    crane_setpoint_t s1;
    crane_rt_status_t st = CRANE_RT_OK;
    const double tc = traj->request.tc;
    if ((crane_machine_eval(machine, traj, 0.0, CRANE_SIDE_RIGHT, &s0, diag) != CRANE_OK) ||
        (crane_machine_eval(machine, traj, tc, CRANE_SIDE_LEFT, &s1, diag) != CRANE_OK)) {
        st = CRANE_RT_E_PLAN;
    } else {
        const double x0 = p->meas_seen[CRANE_AXIS_TROLLEY] ? p->meas[CRANE_AXIS_TROLLEY].position : s0.bridge.rope.xi[0];
        st = crane_shaped_move_init(move, p->cfg.reference, x0, s1.bridge.rope.xi[0], tc,
                                    0.5 * (s0.bridge.rope.l[0] + s1.bridge.rope.l[0]), p->cfg.g, diag);
    }
    return st;
}

static crane_rt_status_t plan_phase(crane_program_t *p, const crane_machine_t *machine,
                                    crane_direction_t dir, double x0, double z0, double xe, double ze,
                                    double tc, bool handover, crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    crane_trajectory_request_t rq;
    crane_trajectory_t traj;
    crane_shaped_move_t move_data;
    crane_shaped_move_t *move = NULL;
    (void)memset(&move_data, 0, sizeof(move_data));
    if (p->cfg.reference != CRANE_REF_OPTIMAL) {
        move = &move_data;
    }
    rq.x0 = x0;
    rq.z0 = z0;
    rq.xk = xe - x0;
    rq.zk = ze - z0;
    rq.tc = tc;
    rq.g = p->cfg.g;
    rq.direction = dir;
    if (crane_trajectory_solve(&rq, &traj, diag) != CRANE_OK) {
        st = CRANE_RT_E_PLAN;
    } else if (crane_plan_check(machine, &traj, &p->cfg.limits, CHECK_INTERVALS, NULL, diag) != CRANE_OK) {
        st = CRANE_RT_E_PLAN;
    } else if ((p->cfg.reference != CRANE_REF_OPTIMAL) && (classic_move(p, machine, &traj, &move_data, diag) != CRANE_RT_OK)) {
        st = CRANE_RT_E_PLAN;
    } else {
        crane_program_outputs_t prev = p->last;
        crane_program_outputs_t cur = p->last;
        const double ticks = ceil(tc / p->cfg.period);
        uint32_t k = 0U;
        double lmin = INFINITY;
        double lmax = -INFINITY;
        while ((st == CRANE_RT_OK) && ((double)k <= ticks)) {
            const double t = (double)k * p->cfg.period;
            int32_t axis = -1;
            if (eval_tick(&p->cfg, machine, &traj, move, t, &cur, NULL) != CRANE_OK) {
                st = CRANE_RT_E_PLAN;
                if (diag != NULL) {
                    diag->field = "eval";
                    diag->value = t;
                    diag->min = 0.0;
                    diag->max = tc;
                }
            } else {
                const crane_cause_t c = check_outputs(&p->cfg, &cur, &prev, true, !(handover && (k == 0U)), &axis);
                if (c != CRANE_CAUSE_NONE) {
                    st = CRANE_RT_E_PLAN;
                    if (diag != NULL) {
                        diag->field = (c == CRANE_CAUSE_SETPOINT_RATE) ? "rate_limit" : "wire_limit";
                        diag->value = t;
                        diag->min = (double)axis;
                        diag->max = tc;
                    }
                }
            }
            lmin = fmin(lmin, cur.hoist_length);
            lmax = fmax(lmax, cur.hoist_length);
            prev = cur;
            k++;
        }
        if ((st == CRANE_RT_OK) && p->cfg.feedback.enabled) {
            crane_fb_table_t table;
            if (feedback_table(&p->cfg, machine, &traj, lmin, lmax, &table) != CRANE_RT_OK) {
                st = CRANE_RT_E_PLAN;
                if (diag != NULL) {
                    diag->field = "feedback";
                    diag->value = lmin;
                    diag->min = -1.0;
                    diag->max = lmax;
                }
            } else {
                p->fb.table = table;
            }
        }
    }
    if (st == CRANE_RT_OK) {
        p->traj = traj;
        p->active_machine = machine;
        if (move != NULL) {
            p->move = *move;
        }
    }
    return st;
}

/* ---- state machine ------------------------------------------------------------------------ */

static void event_phase(crane_program_outputs_t *out, crane_phase_t from, crane_phase_t to,
                        crane_cause_t cause, int32_t detail, const char *text)
{
    out->event.phase_changed = true;
    out->event.from = from;
    out->event.to = to;
    out->event.cause = cause;
    out->event.detail = detail;
    out->event.text = text;
}

static void enter(crane_program_t *p, crane_program_outputs_t *out, crane_phase_t to, crane_cause_t cause,
                  int32_t detail, const char *text)
{
    /* the active hold needs a closed loop: the sway feedback, or the harbour crane's joint servo
     * (its jib would otherwise be braked while still moving from the servo's tracking lag) */
    const bool hold = (to == CRANE_PHASE_HANDBACK) && (p->phase == CRANE_PHASE_RETURN_TO_VESSEL) &&
                      (p->cfg.feedback.enabled || (p->cfg.kind == CRANE_MACHINE_HARBOUR)) &&
                      (p->cfg.feedback.hold_cycles > 0U);
    const crane_phase_t from = p->phase;
    event_phase(out, p->phase, to, cause, detail, text);
    p->phase = to;
    p->entry_cycle = p->cycle;
    p->hold_active = hold;
    p->hold_cycles_used = hold ? p->cfg.feedback.hold_cycles : 0U;
    if ((to == CRANE_PHASE_SAFE_STOP) || (to == CRANE_PHASE_FAULT)) {
        p->cause = cause;
        p->stop_from = p->last;
        p->reset_pending = false;
    } else if (to == CRANE_PHASE_HANDBACK) {
        /* the brake-in of the manual hold starts from these outputs: the active hold's, or, without
         * one, the phase's rest values at tc (the last tick sent is F_d(tc-), the paper's force
         * still decelerating, which must not be held or ramped at standstill) */
        p->stop_from = p->last;
        if ((from == CRANE_PHASE_RETURN_TO_VESSEL) && !hold) {
            crane_program_outputs_t rest = p->last;
            if (eval_tick(&p->cfg, p->active_machine, &p->traj, shaped_move(p), p->traj.request.tc, &rest, NULL) ==
                CRANE_OK) {
                p->stop_from = rest;
            }
        }
    } else {
        /* no latched outputs */
    }
}

static void trip(crane_program_t *p, crane_program_outputs_t *out, crane_cause_t cause, int32_t detail,
                 const char *text)
{
    const crane_phase_t to = ((cause == CRANE_CAUSE_OVERRUN) || (cause == CRANE_CAUSE_INTERNAL))
                                 ? CRANE_PHASE_FAULT : CRANE_PHASE_SAFE_STOP;
    enter(p, out, to, cause, detail, text);
}

static double t_phase_of(const crane_program_t *p)
{
    const uint64_t ticks = p->cycle - p->entry_cycle;
    return (double)ticks * p->cfg.period;
}

static bool is_auto(crane_phase_t ph)
{
    return (ph == CRANE_PHASE_TRANSFER_TO_HOPPER) || (ph == CRANE_PHASE_DISCHARGE) ||
           (ph == CRANE_PHASE_RETURN_TO_VESSEL);
}

static bool is_stopped(crane_phase_t ph)
{
    return (ph == CRANE_PHASE_SAFE_STOP) || (ph == CRANE_PHASE_FAULT);
}

/* Drives under automatic control: the automatic phases and HANDBACK's active hold. */
static bool is_active(const crane_program_t *p)
{
    return is_auto(p->phase) || ((p->phase == CRANE_PHASE_HANDBACK) && p->hold_active);
}

/* Supervision of every required node; returns the first trigger of this cycle (or NONE). */
static crane_cause_t supervise(crane_program_t *p, const crane_program_inputs_t *in, int32_t *detail)
{
    crane_cause_t c = CRANE_CAUSE_NONE;
    uint32_t a;
    *detail = -1;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        const crane_axis_t ax = (crane_axis_t)a;
        if (crane_program_axis_required(p->cfg.kind, ax)) {
            const crane_axis_input_t *fb = &in->axis[a];
            const crane_node_input_t *nd = &in->node[a];
            const bool fb_ok = fb->valid && (isfinite(fb->position) != 0) && (isfinite(fb->velocity) != 0);
            p->missing[a] = fb_ok ? 0U : (p->missing[a] + 1U);
            if (fb_ok) {
                p->meas[a] = *fb;
                p->meas_seen[a] = true;
            }
            p->hb_missing[a] = nd->heartbeat ? 0U : (p->hb_missing[a] + 1U);
            if (crane_program_axis_is_drive(p->cfg.kind, ax)) {
                p->status_missing[a] = nd->received ? 0U : (p->status_missing[a] + 1U);
                if (nd->received) {
                    p->drive_fault[a] = ((nd->status_word & STATUSWORD_FAULT) != 0U) || (nd->error_code != 0U);
                }
                if (nd->emcy) {
                    p->drive_fault[a] = true;
                }
            }
            if (c == CRANE_CAUSE_NONE) {
                if (p->drive_fault[a]) {
                    c = CRANE_CAUSE_DRIVE_FAULT;
                    *detail = (int32_t)a;
                } else if (p->missing[a] >= p->cfg.feedback_timeout_cycles) {
                    c = CRANE_CAUSE_FEEDBACK_MISSING;
                    *detail = (int32_t)a;
                } else if ((p->hb_missing[a] >= p->cfg.heartbeat_timeout_cycles) ||
                           (nd->heartbeat && (nd->nmt_state != NMT_OPERATIONAL))) {
                    c = CRANE_CAUSE_HEARTBEAT_LOST;
                    *detail = (int32_t)a;
                } else if (crane_program_axis_is_drive(p->cfg.kind, ax) &&
                           (p->status_missing[a] >= p->cfg.status_timeout_cycles)) {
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

/* Communication healthy this cycle: every required feedback fresh, heartbeats and statuses in time. */
static bool comm_healthy(const crane_program_t *p)
{
    bool ok = true;
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        if (crane_program_axis_required(p->cfg.kind, (crane_axis_t)a)) {
            if ((p->missing[a] != 0U) || (p->hb_missing[a] >= p->cfg.heartbeat_timeout_cycles) ||
                (crane_program_axis_is_drive(p->cfg.kind, (crane_axis_t)a) &&
                 (p->status_missing[a] >= p->cfg.status_timeout_cycles))) {
                ok = false;
            }
        }
    }
    return ok;
}

static bool drives_fault_free(const crane_program_t *p)
{
    bool ok = true;
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        if (crane_program_axis_is_drive(p->cfg.kind, (crane_axis_t)a) && p->drive_fault[a]) {
            ok = false;
        }
    }
    return ok;
}

/* Holding outputs: drives disabled, brakes closed, zero force/torque, hoist holds. */
static void outputs_hold(const crane_program_t *p, crane_program_outputs_t *out, uint8_t mode)
{
    out->mode = mode;
    out->enable = false;
    out->brake_release = false;
    out->trolley_force = 0.0;
    out->slew_torque = 0.0;
    out->luff_torque = 0.0;
    out->hoist_mode = CRANE_WIRE_HOIST_HOLD;
    out->hoist_speed = 0.0;
    out->hoist_length = p->meas_seen[CRANE_AXIS_HOIST] ? p->meas[CRANE_AXIS_HOIST].position : 0.0;
    if (!crane_rt_in_range(out->hoist_length, CRANE_WIRE_HOIST_LENGTH_MIN, CRANE_WIRE_HOIST_LENGTH_MAX)) {
        out->hoist_length = 0.0;
    }
}

static double ramp(double v0, uint32_t k, uint32_t n);

/*
 * HANDBACK's manual hold, cycle k of it: the brakes fall in first, under the held torque, and the
 * torque is ramped out only once they have closed (brake_delay_cycles, then ramp_cycles), as in
 * SAFE_STOP -- torque off and brake on at the same instant lets a loaded jib sag until the brake
 * grips, and the payload swings from that jolt. Axes held at zero just ramp. Then the plain hold.
 */
static void outputs_brake_in(const crane_program_t *p, crane_program_outputs_t *out, uint32_t k)
{
    const uint32_t r = p->cfg.ramp_cycles;
    const uint32_t b = p->cfg.brake_delay_cycles;
    const crane_program_outputs_t *s = &p->stop_from;
    outputs_hold(p, out, CRANE_WIRE_MODE_MANUAL);
    if (k < (r + b)) {
        const crane_axis_t ax[3] = {CRANE_AXIS_TROLLEY, CRANE_AXIS_SLEW, CRANE_AXIS_LUFF};
        const double v0[3] = {s->trolley_force, s->slew_torque, s->luff_torque};
        double v[3] = {0.0, 0.0, 0.0};
        for (uint32_t i = 0U; i < 3U; i++) {
            if (p->cfg.hold[ax[i]] == CRANE_HOLD_BRAKE) {
                v[i] = (k < b) ? v0[i] : ramp(v0[i], k - b, r);
            } else {
                v[i] = ramp(v0[i], k, r);
            }
        }
        out->enable = true;
        out->trolley_force = v[0];
        out->slew_torque = v[1];
        out->luff_torque = v[2];
        out->hoist_length = s->hoist_length;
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

/* The SAFE_STOP / FAULT sequence, k cycles after the trigger (docs/RUNTIME.md):
 *   [0, R)          'zero' axes and the hoist speed ramp to 0; 'brake' axes keep their torque
 *   [R, R+B)        brakes close (BrakeRelease 0, hoist HOLD); 'brake' axes keep their torque
 *   [R+B, R+B+R)    'brake' axes ramp to 0 (only when there is one)
 *   after           drives disabled: the holding state. */
static uint32_t stop_done_cycle(const crane_program_config_t *cfg)
{
    bool any_brake = false;
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        if (crane_program_axis_is_drive(cfg->kind, (crane_axis_t)a) && (a != (uint32_t)CRANE_AXIS_HOIST) &&
            (cfg->hold[a] == CRANE_HOLD_BRAKE)) {
            any_brake = true;
        }
    }
    return cfg->ramp_cycles + cfg->brake_delay_cycles + (any_brake ? cfg->ramp_cycles : 0U);
}

static double stop_axis(const crane_program_config_t *cfg, crane_axis_t ax, double v0, uint32_t k)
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

static void outputs_stop(const crane_program_t *p, crane_program_outputs_t *out)
{
    const uint32_t k = (uint32_t)(p->cycle - p->entry_cycle);
    const uint32_t r = p->cfg.ramp_cycles;
    const crane_program_outputs_t *s = &p->stop_from;
    if (k >= stop_done_cycle(&p->cfg)) {
        outputs_hold(p, out, CRANE_WIRE_MODE_DISABLED);
        out->hoist_length = s->hoist_length;
    } else {
        out->mode = CRANE_WIRE_MODE_AUTOMATIC;
        out->enable = true;
        out->brake_release = (k < r);
        out->trolley_force = stop_axis(&p->cfg, CRANE_AXIS_TROLLEY, s->trolley_force, k);
        out->slew_torque = stop_axis(&p->cfg, CRANE_AXIS_SLEW, s->slew_torque, k);
        out->luff_torque = stop_axis(&p->cfg, CRANE_AXIS_LUFF, s->luff_torque, k);
        out->hoist_length = s->hoist_length;
        if (k < r) {
            out->hoist_mode = CRANE_WIRE_HOIST_SPEED;
            out->hoist_speed = ramp(s->hoist_speed, k, r);
        } else {
            out->hoist_mode = CRANE_WIRE_HOIST_HOLD;
            out->hoist_speed = 0.0;
        }
    }
}

static bool axes_at_rest(const crane_program_t *p)
{
    bool rest = true;
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_ROPESENS; a++) {
        if (crane_program_axis_required(p->cfg.kind, (crane_axis_t)a) &&
            (fabs(p->meas[a].velocity) > p->cfg.rest_speed)) {
            rest = false;
        }
    }
    return rest;
}

static void reject(crane_program_outputs_t *out, const char *text)
{
    out->event.rejected = true;
    out->event.text = text;
}

/* WAIT_HANDOVER: the start command, checked and planned. */
static void handle_start(crane_program_t *p, const crane_program_inputs_t *in, crane_program_outputs_t *out)
{
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    const crane_operator_cmd_t *c = &in->cmd;
    if (!comm_healthy(p) || !drives_fault_free(p)) {
        reject(out, "start rejected: feedback, heartbeat or drive status not healthy");
    } else if (!in->rope_angle_valid) {
        reject(out, "start rejected: rope angle not valid");
    } else if (c->end_point >= CRANE_END_POINTS) {
        reject(out, "start rejected: end point index outside 0..2");
    } else if (!axes_at_rest(p)) {
        reject(out, "start rejected: machine not at rest");
    } else if ((isfinite(c->x0) == 0) || (isfinite(c->z0) == 0) ||
               (fabs(c->x0 - p->meas_x) > p->cfg.start_tolerance) ||
               (fabs(c->z0 - p->meas_z) > p->cfg.start_tolerance)) {
        reject(out, "start rejected: declared start point differs from the measured one");
    } else if (plan_phase(p, &p->cfg.transfer_machine, CRANE_DIRECTION_TO_HOPPER, p->meas_x, p->meas_z,
                          p->cfg.hopper_x, p->cfg.hopper_z, p->cfg.transfer_tc, true, &diag) != CRANE_RT_OK) {
        reject(out, "start rejected: planning error (limit or workspace), see diag");
        out->event.detail = (int32_t)diag.min;
    } else {
        p->end_point = c->end_point;
        crane_fb_reset(&p->fb);
        enter(p, out, CRANE_PHASE_TRANSFER_TO_HOPPER, CRANE_CAUSE_NONE, (int32_t)c->end_point, "start");
    }
}

/* DISCHARGE: ramp from the transfer's rest value (full grab) to the return machine's rest value
 * (empty grab) over the dwell, so the static torques follow the opening grab without a step. */
static crane_status_t outputs_discharge(crane_program_t *p, crane_program_outputs_t *out)
{
    crane_program_outputs_t full = *out;
    crane_program_outputs_t empty = *out;
    const double tc = p->traj.request.tc;
    crane_status_t st = eval_tick(&p->cfg, &p->cfg.transfer_machine, &p->traj, shaped_move(p), tc, &full, &p->fb_ref);
    if (st == CRANE_OK) {
        st = eval_tick(&p->cfg, &p->cfg.return_machine, &p->traj, shaped_move(p), tc, &empty, NULL);
    }
    if (st == CRANE_OK) {
        const uint32_t k = (uint32_t)(p->cycle - p->entry_cycle);
        const uint32_t n = (p->cfg.dwell_cycles > 0U) ? p->cfg.dwell_cycles : 1U;
        const uint32_t k1 = k + 1U;
        double f = (double)k1 / (double)n;
        if (f > 1.0) {
            f = 1.0;
        }
        *out = full;
        out->trolley_force = full.trolley_force + (f * (empty.trolley_force - full.trolley_force));
        out->slew_torque = full.slew_torque + (f * (empty.slew_torque - full.slew_torque));
        out->luff_torque = full.luff_torque + (f * (empty.luff_torque - full.luff_torque));
    }
    return st;
}

static void outputs_auto_common(crane_program_outputs_t *out)
{
    out->mode = CRANE_WIRE_MODE_AUTOMATIC;
    out->enable = true;
    out->brake_release = true;
}

crane_rt_status_t crane_program_init(crane_program_t *program, const crane_program_config_t *cfg,
                                     crane_diag_t *diag)
{
    crane_rt_status_t st = crane_program_config_check(cfg, diag);
    if ((st == CRANE_RT_OK) && (program == NULL)) {
        st = CRANE_RT_E_NULL;
    }
    if (st == CRANE_RT_OK) {
        (void)memset(program, 0, sizeof(*program));
        program->cfg = *cfg;
        program->phase = CRANE_PHASE_WAIT_HANDOVER;
        program->active_machine = &program->cfg.transfer_machine;
        outputs_hold(program, &program->last, CRANE_WIRE_MODE_MANUAL);
    }
    return st;
}

/* Final guard: every value finite and within the wire range (a program bug otherwise). */
static bool outputs_sane(const crane_program_outputs_t *o)
{
    return crane_rt_in_range(o->trolley_force, -CRANE_WIRE_FORCE_MAX, CRANE_WIRE_FORCE_MAX) &&
           crane_rt_in_range(o->slew_torque, -CRANE_WIRE_TORQUE_MAX, CRANE_WIRE_TORQUE_MAX) &&
           crane_rt_in_range(o->luff_torque, -CRANE_WIRE_TORQUE_MAX, CRANE_WIRE_TORQUE_MAX) &&
           crane_rt_in_range(o->hoist_speed, -CRANE_WIRE_HOIST_SPEED_MAX, CRANE_WIRE_HOIST_SPEED_MAX) &&
           crane_rt_in_range(o->hoist_length, CRANE_WIRE_HOIST_LENGTH_MIN, CRANE_WIRE_HOIST_LENGTH_MAX);
}

/* The automatic phases' own outputs; returns a trigger when the tick cannot be produced safely. */
static crane_cause_t run_auto(crane_program_t *p, crane_program_outputs_t *out, int32_t *detail)
{
    crane_cause_t c = CRANE_CAUSE_NONE;
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    const uint64_t ticks = p->cycle - p->entry_cycle;
    const double t = (double)ticks * p->cfg.period;
    *detail = -1;
    if ((p->phase == CRANE_PHASE_TRANSFER_TO_HOPPER) && (t >= p->traj.request.tc)) {
        enter(p, out, CRANE_PHASE_DISCHARGE, CRANE_CAUSE_NONE, -1, "arrived at hopper");
    } else if ((p->phase == CRANE_PHASE_DISCHARGE) &&
               ((p->cycle - p->entry_cycle) >= (uint64_t)p->cfg.dwell_cycles)) {
        /* A closed loop (the sway feedback, or the harbour crane's joint servo): the return starts
         * at the reference the loop held (the hopper point), so the reference is continuous and a
         * swinging or wind-blown payload gives no step in the error (for the joint servo, a joint
         * error of l sin(psi) through the inverse kinematics: a torque step beyond the rate limit).
         * Open loop: from the measured payload, as the paper's method does. */
        const bool fb = p->cfg.feedback.enabled || (p->cfg.kind == CRANE_MACHINE_HARBOUR);
        const double x0 = fb ? p->cfg.hopper_x : p->meas_x;
        const double z0 = fb ? p->cfg.hopper_z : p->meas_z;
        if (plan_phase(p, &p->cfg.return_machine, CRANE_DIRECTION_TO_VESSEL, x0, z0,
                       p->cfg.end_x[p->end_point], p->cfg.end_z[p->end_point], p->cfg.return_tc, false,
                       &diag) != CRANE_RT_OK) {
            c = CRANE_CAUSE_PLAN_ERROR;
            *detail = (int32_t)diag.min;
        } else {
            enter(p, out, CRANE_PHASE_RETURN_TO_VESSEL, CRANE_CAUSE_NONE, (int32_t)p->end_point,
                  "return planned");
        }
    } else if ((p->phase == CRANE_PHASE_RETURN_TO_VESSEL) && (t >= p->traj.request.tc)) {
        enter(p, out, CRANE_PHASE_HANDBACK, CRANE_CAUSE_NONE, -1, "arrived at vessel");
    } else if ((p->phase == CRANE_PHASE_HANDBACK) && p->hold_active &&
               ((p->cycle - p->entry_cycle) >= (uint64_t)p->hold_cycles_used)) {
        p->hold_active = false; /* the active hold ends; HANDBACK's manual hold follows */
        p->stop_from = p->last;
    } else {
        c = CRANE_CAUSE_NONE;
    }
    if ((c == CRANE_CAUSE_NONE) && is_active(p)) {
        const double tp = t_phase_of(p);
        crane_status_t st = CRANE_OK;
        outputs_auto_common(out);
        if (p->phase == CRANE_PHASE_DISCHARGE) {
            st = outputs_discharge(p, out);
        } else if (p->phase == CRANE_PHASE_HANDBACK) {
            /* active hold: the return's end point at rest */
            st = eval_tick(&p->cfg, p->active_machine, &p->traj, shaped_move(p), p->traj.request.tc, out, &p->fb_ref);
        } else {
            st = eval_tick(&p->cfg, p->active_machine, &p->traj, shaped_move(p), tp, out, &p->fb_ref);
        }
        if (st != CRANE_OK) {
            c = CRANE_CAUSE_INTERNAL;
        } else {
            apply_feedback_law(p, out);
            const bool handover = (p->phase == CRANE_PHASE_TRANSFER_TO_HOPPER) && (p->cycle == p->entry_cycle);
            c = check_outputs(&p->cfg, out, &p->last, true, !handover, detail);
            if ((c == CRANE_CAUSE_NONE) && !outputs_sane(out)) {
                c = CRANE_CAUSE_INTERNAL;
            }
        }
    }
    return c;
}

crane_rt_status_t crane_program_step(crane_program_t *program, const crane_program_inputs_t *in,
                                     crane_program_outputs_t *out)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((program == NULL) || (out == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if (in == NULL) {
        /* no inputs: the only safe thing is the holding output */
        outputs_hold(program, out, CRANE_WIRE_MODE_DISABLED);
        st = CRANE_RT_E_NULL;
    } else {
        crane_program_t *p = program;
        int32_t detail = -1;
        bool produced = false;
        crane_cause_t trig;
        (void)memset(out, 0, sizeof(*out));
        out->event.from = p->phase;
        out->event.to = p->phase;
        out->event.detail = -1;
        out->event.text = "";
        trig = supervise(p, in, &detail);
        if (p->meas_seen[CRANE_AXIS_HOIST]) {
            const double psi = p->meas_seen[CRANE_AXIS_ROPESENS] ? p->meas[CRANE_AXIS_ROPESENS].position : 0.0;
            double x = 0.0;
            double z = 0.0;
            if (crane_program_payload_from_feedback(&p->cfg, p->meas, psi, &x, &z) == CRANE_RT_OK) {
                p->meas_x = x;
                p->meas_z = z;
            }
        }
        if (in->overrun_fault && (p->phase != CRANE_PHASE_FAULT)) {
            trip(p, out, CRANE_CAUSE_OVERRUN, -1, "consecutive overruns");
        } else if ((in->cmd.kind == CRANE_CMD_STOP) && !is_stopped(p->phase)) {
            trip(p, out, CRANE_CAUSE_OPERATOR_STOP, -1, "operator stop");
        } else if (is_active(p) && (trig != CRANE_CAUSE_NONE)) {
            trip(p, out, trig, detail, crane_cause_name(trig));
        } else if (is_active(p)) {
            crane_program_outputs_t tick = *out;
            const crane_cause_t c = run_auto(p, &tick, &detail);
            produced = true;
            if (c != CRANE_CAUSE_NONE) {
                trip(p, out, c, detail, crane_cause_name(c));
            } else {
                *out = tick;
            }
        } else if (p->phase == CRANE_PHASE_WAIT_HANDOVER) {
            if (in->cmd.kind == CRANE_CMD_START) {
                handle_start(p, in, out);
            } else if (in->cmd.kind == CRANE_CMD_RESET) {
                reject(out, "reset ignored: not stopped");
            } else {
                /* waiting */
            }
        } else if (p->phase == CRANE_PHASE_HANDBACK) {
            /* the manual hold lasts handback, at least until the brake-in is complete */
            const uint64_t manual = (uint64_t)p->cfg.handback_cycles;
            const uint64_t brake_in = (uint64_t)p->cfg.ramp_cycles + (uint64_t)p->cfg.brake_delay_cycles;
            if ((p->cycle - p->entry_cycle) >= ((uint64_t)p->hold_cycles_used + ((manual > brake_in) ? manual : brake_in))) {
                enter(p, out, CRANE_PHASE_WAIT_HANDOVER, CRANE_CAUSE_NONE, -1, "handed back to manual");
            }
        } else {
            /* SAFE_STOP / FAULT: restart only by an explicit command, once holding is reached */
            const bool done = (p->cycle - p->entry_cycle) >= (uint64_t)stop_done_cycle(&p->cfg);
            if (in->cmd.kind == CRANE_CMD_RESET) {
                if (!done) {
                    reject(out, "reset rejected: holding action not yet reached");
                } else if (!comm_healthy(p)) {
                    reject(out, "reset rejected: feedback or heartbeat missing");
                } else {
                    uint32_t a;
                    p->reset_pending = true;
                    p->reset_cycle = p->cycle;
                    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
                        p->drive_fault[a] = false;
                    }
                    out->fault_reset = true;
                }
            } else if (p->reset_pending) {
                if ((trig == CRANE_CAUSE_NONE) && drives_fault_free(p) && comm_healthy(p)) {
                    p->reset_pending = false;
                    p->cause = CRANE_CAUSE_NONE;
                    enter(p, out, CRANE_PHASE_HANDBACK, CRANE_CAUSE_NONE, -1, "reset");
                } else if ((p->cycle - p->reset_cycle) > (uint64_t)p->cfg.reset_timeout_cycles) {
                    p->reset_pending = false;
                    reject(out, "reset failed: drives still faulted");
                } else {
                    /* waiting for fault-free statuses */
                }
            } else {
                /* holding */
            }
        }
        /* outputs of the (possibly new) phase */
        if (is_stopped(p->phase)) {
            const bool fr = out->fault_reset;
            outputs_stop(p, out);
            out->fault_reset = fr;
        } else if (p->phase == CRANE_PHASE_WAIT_HANDOVER) {
            outputs_hold(p, out, CRANE_WIRE_MODE_MANUAL);
        } else if ((p->phase == CRANE_PHASE_HANDBACK) && !p->hold_active) {
            outputs_brake_in(p, out, (uint32_t)(p->cycle - p->entry_cycle) - p->hold_cycles_used);
        } else if (!produced) {
            /* entered an automatic phase this cycle: its first tick, t = 0 */
            crane_program_outputs_t tick = *out;
            const crane_cause_t c = run_auto(p, &tick, &detail);
            if (c != CRANE_CAUSE_NONE) {
                trip(p, out, c, detail, crane_cause_name(c));
                outputs_stop(p, out);
            } else {
                tick.event = out->event;
                *out = tick;
            }
        } else {
            /* automatic phase, outputs already produced by run_auto */
        }
        if (!outputs_sane(out)) {
            /* cannot happen: every path above produces checked values; keep the guard anyway */
            outputs_hold(p, out, CRANE_WIRE_MODE_DISABLED);
            st = CRANE_RT_E_STATE;
        }
        out->phase = (uint8_t)p->phase;
        out->tick = (uint16_t)(p->cycle & 0xFFFFU);
        out->t_phase = t_phase_of(p);
        out->meas_x = p->meas_x;
        out->meas_z = p->meas_z;
        p->last = *out;
        p->cycle++;
    }
    return st;
}
