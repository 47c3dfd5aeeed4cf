/*
 * The PLC program's sequencer: the cycle-phase state machine (craneruntime/program.h). The top
 * layer of the scan program: supervision, planning and the machine's control law sit below it and
 * are reached only through the machine descriptor. Pure: no I/O, no clock, no heap.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "craneruntime/plan.h"
#include "craneruntime/program.h"
#include "craneruntime/wire_limits.h"

/* One tick of the current plan by the machine's kinematics. */
static crane_status_t eval_tick(const crane_program_t *p, const crane_machine_t *params, double t,
                                crane_program_outputs_t *out, crane_fb_ref_t *ref)
{
    return p->machine->eval(&p->cfg, params, &p->plan, t, out, ref);
}

/* The law closes a loop: the sway feedback, or a machine whose law always does (a joint servo). */
static bool loop_closed(const crane_program_t *p)
{
    return p->cfg.feedback.enabled || p->machine->closed_loop;
}

/* One step of the planning state; *pending while it runs. DONE: the plan is the phase's. */
static crane_rt_status_t plan_resume(crane_program_t *p, crane_diag_t *diag, int32_t *detail, bool *pending)
{
    const crane_rt_plan_state_t s = crane_rt_plan_step(&p->search, &p->cfg, p->machine, &p->sv, &p->plan, &p->law);
    crane_rt_status_t st = CRANE_RT_OK;
    *pending = (s == CRANE_RT_PLAN_RUNNING);
    if (s == CRANE_RT_PLAN_DONE) {
        p->active_machine = p->search.params;
    } else if (s != CRANE_RT_PLAN_RUNNING) {
        *diag = p->search.diag;
        *detail = p->search.detail;
        st = CRANE_RT_E_PLAN;
    } else {
        /* planning: the phase waits */
    }
    return st;
}

/* last: the outputs the plan's first tick is checked against (limit and rate). tc = auto or lift =
 * overlap: the planning state begins and takes its first step (*pending while it runs, plan.h). */
static crane_rt_status_t plan_phase(crane_program_t *p, const crane_machine_t *params, crane_direction_t dir,
                                    double x0, double z0, double xe, double ze, double tc, bool handover,
                                    const crane_program_outputs_t *last, crane_diag_t *diag, int32_t *detail,
                                    bool *pending)
{
    const crane_rt_phase_request_t rq = {dir, x0, z0, xe, ze, tc, handover};
    crane_rt_status_t st = CRANE_RT_OK;
    *pending = false;
    if (crane_rt_plan_incremental(&p->cfg, tc)) {
        st = crane_rt_plan_begin(&p->search, params, last, &rq);
        if (st == CRANE_RT_OK) {
            st = plan_resume(p, diag, detail, pending);
        }
    } else {
        st = crane_rt_plan_phase(&p->cfg, p->machine, params, &p->sv, last, &rq, &p->plan, &p->law, diag, detail);
        if (st == CRANE_RT_OK) {
            p->active_machine = params;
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
    /* the active hold needs a closed loop (a joint servo's jib would otherwise be braked while
     * still moving from the servo's tracking lag) */
    const bool hold = (to == CRANE_PHASE_HANDBACK) && (p->phase == CRANE_PHASE_RETURN_TO_VESSEL) &&
                      loop_closed(p) && (p->cfg.feedback.hold_cycles > 0U);
    const crane_phase_t from = p->phase;
    event_phase(out, p->phase, to, cause, detail, text);
    p->phase = to;
    p->search.state = CRANE_RT_PLAN_IDLE; /* a stop or a fault ends a search; a planned phase has its plan */
    p->start_wait = false;                /* ... and a start's wait for the load cell */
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
            if (eval_tick(p, p->active_machine, p->plan.traj.request.tc, &rest, NULL) == CRANE_OK) {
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

static bool comm_healthy(const crane_program_t *p)
{
    return crane_rt_comm_healthy(&p->sv, p->machine, &p->cfg);
}

static bool drives_fault_free(const crane_program_t *p)
{
    return crane_rt_drives_fault_free(&p->sv, p->machine);
}

static void outputs_hold(const crane_program_t *p, crane_program_outputs_t *out, uint8_t mode)
{
    crane_rt_outputs_hold(&p->sv, out, mode);
}

static void outputs_stop(const crane_program_t *p, crane_program_outputs_t *out)
{
    crane_rt_outputs_stop(&p->cfg, p->machine, &p->sv, &p->stop_from, out, (uint32_t)(p->cycle - p->entry_cycle));
}

static void reject(crane_program_outputs_t *out, const char *text)
{
    out->event.rejected = true;
    out->event.text = text;
}

/* The transfer's plan: refused, still planning (the start waits), or the phase begins. */
static void start_planned(crane_program_t *p, crane_program_outputs_t *out, crane_rt_status_t st, bool pending,
                          const crane_diag_t *diag, int32_t detail)
{
    if (st != CRANE_RT_OK) {
        /* the executive and telemetry append why: field, value and allowed range */
        reject(out, "start rejected: planning error");
        out->event.detail = detail;
        out->event.why = *diag;
    } else if (pending) {
        /* planning: the phase waits (handle_planning) */
    } else {
        crane_fb_reset(&p->law.fb);
        enter(p, out, CRANE_PHASE_TRANSFER_TO_HOPPER, CRANE_CAUSE_NONE, (int32_t)p->end_point, "start");
    }
}

/* WAIT_HANDOVER: the start command (or the one waiting for the load cell), admitted and planned. */
static void handle_start(crane_program_t *p, const crane_operator_cmd_t *c, bool rope_angle_valid,
                         crane_program_outputs_t *out)
{
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    int32_t detail = -1;
    double mass = 0.0;
    double x0 = 0.0;
    double z0 = 0.0;
    if (crane_rt_start_admit(p, c, rope_angle_valid, out, &x0, &z0, &mass) == CRANE_RT_ADMIT_OK) {
        bool pending = false;
        const crane_rt_status_t st = plan_phase(p, crane_rt_plan_params(&p->cfg, &p->cfg.transfer_machine,
                                                                        p->cfg.load.measured, mass, &p->measured_transfer),
                                                CRANE_DIRECTION_TO_HOPPER, x0, z0, p->cfg.hopper_x, p->cfg.hopper_z,
                                                p->cfg.transfer_tc, true, &p->last, &diag, &detail, &pending);
        p->end_point = c->end_point;
        start_planned(p, out, st, pending, &diag, detail);
        out->event.planning = pending;
        out->event.text = pending ? "start: planning the transfer" : out->event.text;
    }
}

/* WAIT_HANDOVER while the transfer is planned: the start's conditions must go on holding. */
static void handle_planning(crane_program_t *p, crane_program_outputs_t *out)
{
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    int32_t detail = -1;
    bool pending = false;
    if (!comm_healthy(p) || !drives_fault_free(p) || !crane_rt_axes_at_rest(&p->sv, p->machine, &p->cfg)) {
        p->search.state = CRANE_RT_PLAN_IDLE;
        reject(out, "start rejected: health or rest lost while planning");
    } else {
        const crane_rt_status_t st = plan_resume(p, &diag, &detail, &pending);
        start_planned(p, out, st, pending, &diag, detail);
    }
}

/* DISCHARGE: ramp from the transfer's rest value (full grab) to the return machine's rest value
 * (empty grab) over the dwell, so the static efforts follow the opening grab without a step. */
static crane_status_t outputs_discharge(crane_program_t *p, crane_program_outputs_t *out)
{
    crane_program_outputs_t full = *out;
    crane_program_outputs_t empty = *out;
    const double tc = p->plan.traj.request.tc;
    crane_status_t st = eval_tick(p, p->active_machine, tc, &full, &p->law.ref); /* the transfer's */
    if (st == CRANE_OK) {
        st = eval_tick(p, &p->cfg.return_machine, tc, &empty, NULL);
    }
    if (st == CRANE_OK) {
        const uint32_t k = (uint32_t)(p->cycle - p->entry_cycle);
        const uint32_t n = (p->cfg.dwell_cycles > 0U) ? p->cfg.dwell_cycles : 1U;
        const uint32_t k1 = k + 1U;
        double f = (double)k1 / (double)n;
        uint32_t a;
        if (f > 1.0) {
            f = 1.0;
        }
        *out = full;
        for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
            out->effort[a] = full.effort[a] + (f * (empty.effort[a] - full.effort[a]));
        }
    }
    return st;
}

static void outputs_auto_common(crane_program_outputs_t *out)
{
    out->mode = CRANE_WIRE_MODE_AUTOMATIC;
    out->enable = true;
    out->brake_release = true;
}

/* Every axis the machine's kinematics needs has been measured once. */
static bool payload_known(const crane_program_t *p)
{
    bool known = true;
    uint32_t a;
    for (a = 0U; a < (uint32_t)CRANE_AXIS_COUNT; a++) {
        if (((p->machine->payload_needs >> a) & 1U) != 0U) {
            known = known && p->sv.meas_seen[a];
        }
    }
    return known;
}

/* The friction-aware standstill hold's share (0: the servo hold; the hold fades the machine's
 * correction out by it). DISCHARGE: ramped in over ramp_cycles after the arrival and out over the
 * dwell's last ramp_cycles, so the correction has no step at either boundary. Both standstill holds
 * take it:
 * DISCHARGE's dwell at the hopper and HANDBACK's active hold at the vessel, where the trolley's
 * Coulomb friction holds it against the swinging payload just the same and the servo hold hunts by
 * stick-slip (docs/CONTROL.md "The real cycle's empty return"). */
static double hold_weight(const crane_program_t *p)
{
    double w = 0.0;
    const bool dwell = (p->phase == CRANE_PHASE_DISCHARGE);
    const bool hold = (p->phase == CRANE_PHASE_HANDBACK) && p->hold_active;
    if ((dwell || hold) && p->cfg.discharge_friction_aware) {
        const double r = (p->cfg.ramp_cycles > 0U) ? (double)p->cfg.ramp_cycles : 1.0;
        const uint64_t ticks = p->cycle - p->entry_cycle;
        const double k = (double)ticks;
        if (dwell) {
            const double left = (double)p->cfg.dwell_cycles - k;
            w = fmax(0.0, fmin(1.0, fmin((k + 1.0) / r, left / r)));
        } else {
            /* HANDBACK: faded out from the arrival (the correction's last value, well inside a
             * rate step, is all that steps; a ramp-in lets the loop push the stuck trolley for a
             * second, which is what starts the hunting) and not faded back in, as the manual hold
             * takes the drive's torque out by the brake-in anyway */
            w = 1.0;
        }
    }
    return w;
}

/* The return's plan: a plan error (the caller trips), still planning, or the phase begins. */
static crane_cause_t return_planned(crane_program_t *p, crane_program_outputs_t *out, crane_rt_status_t st,
                                    bool pending, const crane_diag_t *diag)
{
    crane_cause_t c = CRANE_CAUSE_NONE;
    if (st != CRANE_RT_OK) {
        c = CRANE_CAUSE_PLAN_ERROR;
        out->event.why = *diag; /* carried to the event by the caller */
    } else if (!pending) {
        enter(p, out, CRANE_PHASE_RETURN_TO_VESSEL, CRANE_CAUSE_NONE, (int32_t)p->end_point, "return planned");
    } else {
        /* planning */
    }
    return c;
}

/* The automatic phases' own outputs; returns a trigger when the tick cannot be produced safely. */
static crane_cause_t run_auto(crane_program_t *p, crane_program_outputs_t *out, int32_t *detail)
{
    crane_cause_t c = CRANE_CAUSE_NONE;
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    const uint64_t ticks = p->cycle - p->entry_cycle;
    const double t = (double)ticks * p->cfg.period;
    *detail = -1;
    if ((p->phase == CRANE_PHASE_TRANSFER_TO_HOPPER) && (t >= p->plan.traj.request.tc)) {
        enter(p, out, CRANE_PHASE_DISCHARGE, CRANE_CAUSE_NONE, -1, "arrived at hopper");
    } else if ((p->phase == CRANE_PHASE_DISCHARGE) &&
               ((p->cycle - p->entry_cycle) >= (uint64_t)p->cfg.dwell_cycles)) {
        /* A closed loop (the sway feedback, or the harbour crane's joint servo): the return starts
         * at the reference the loop held (the hopper point), so the reference is continuous and a
         * swinging or wind-blown payload gives no step in the error (for the joint servo, a joint
         * error of l sin(psi) through the inverse kinematics: a torque step beyond the rate limit).
         * Open loop: from the measured payload, as the paper's method does. */
        const bool fb = loop_closed(p);
        bool pending = false;
        double x0 = fb ? p->cfg.hopper_x : p->meas_x;
        double z0 = fb ? p->cfg.hopper_z : p->meas_z;
        double mass = 0.0;
        crane_program_outputs_t last = p->last;
        const bool mass_known = !p->cfg.load.measured || crane_load_estimate(&p->load, &p->cfg, &mass);
        const crane_machine_t *params = crane_rt_plan_params(&p->cfg, &p->cfg.return_machine, p->cfg.load.measured,
                                                             mass, &p->measured_return);
        if (mass_known && (p->cfg.start_window_cycles > 0U)) {
            /* docs/CONTROL.md "Start state, DISCHARGE hold and setpoint chatter": open loop, the mean
             * payload over the dwell's last window; a closed loop's correction carries over into the
             * return unchanged, so its first tick is checked against the hold's feedforward. */
            if (!fb) {
                (void)crane_rt_payload_estimate(p, &x0, &z0);
            } else if (eval_tick(p, params, p->plan.traj.request.tc, &last, NULL) != CRANE_OK) {
                last = p->last;
            } else {
                /* last: the dwell's final feedforward (the ramp's end, the empty grab at rest) */
            }
        }
        if (p->search.state == CRANE_RT_PLAN_RUNNING) {
            /* the return is being planned: DISCHARGE's hold goes on (below) */
            const crane_rt_status_t st = plan_resume(p, &diag, detail, &pending); /* before pending is read */
            c = return_planned(p, out, st, pending, &diag);
        } else if (!mass_known) {
            /* the empty grab has not hung at rest for the window by the dwell's end */
            c = CRANE_CAUSE_PLAN_ERROR;
            out->event.why.field = "load: empty-grab mass not estimated by the dwell's end (cycle.dwell, cycle.load_window_cycles)";
            out->event.why.value = (double)p->load.rest_run;
            out->event.why.min = (double)p->cfg.load.window_cycles;
            out->event.why.max = (double)CRANE_LOAD_WINDOW_MAX;
        } else {
            const crane_rt_status_t st = plan_phase(p, params, CRANE_DIRECTION_TO_VESSEL, x0, z0,
                                                    p->cfg.end_x[p->end_point], p->cfg.end_z[p->end_point],
                                                    p->cfg.return_tc, false, &last, &diag, detail, &pending);
            c = return_planned(p, out, st, pending, &diag);
            out->event.planning = pending;
            out->event.text = pending ? "dwell over: planning the return" : out->event.text;
        }
    } else if ((p->phase == CRANE_PHASE_RETURN_TO_VESSEL) && (t >= p->plan.traj.request.tc)) {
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
            st = eval_tick(p, p->active_machine, p->plan.traj.request.tc, out, &p->law.ref);
        } else {
            st = eval_tick(p, p->active_machine, tp, out, &p->law.ref);
        }
        if (st != CRANE_OK) {
            c = CRANE_CAUSE_INTERNAL;
        } else {
            /* HANDBACK here is the active hold: its entry step and the cascade's fade (machine.c) */
            const bool hb = (p->phase == CRANE_PHASE_HANDBACK);
            crane_rt_hold_entry(hb ? p->machine->hold_entry_ticks : 0U, p->cycle - p->entry_cycle, p->ff_prev,
                                p->ff_entry, out->effort);
            crane_rt_hold_fade(hb ? p->hold_cycles_used : 0U, p->cycle - p->entry_cycle, p->cfg.period,
                               &p->law.sway_fade, &p->law.sway_fade_rate);
            p->law.hold_weight = hold_weight(p);
            if (p->machine->correct != NULL) {
                p->machine->correct(&p->cfg, p->active_machine, &p->law, p->sv.meas, out);
            }
            const bool handover = (p->phase == CRANE_PHASE_TRANSFER_TO_HOPPER) && (p->cycle == p->entry_cycle);
            c = crane_rt_check_outputs(&p->cfg, p->machine, out, &p->last, true, handover, detail);
            if ((c == CRANE_CAUSE_NONE) && !crane_rt_outputs_sane(p->machine, out)) {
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
        bool payload_ok = false;
        crane_cause_t trig;
        (void)memset(out, 0, sizeof(*out));
        out->event.from = p->phase;
        out->event.to = p->phase;
        out->event.detail = -1;
        out->event.text = "";
        trig = crane_rt_supervise(&p->sv, p->machine, &p->cfg, in, &detail);
        {
            const crane_cause_t lt = crane_load_update(&p->load, &p->cfg, &p->sv, in,
                                                       crane_rt_axes_at_rest(&p->sv, p->machine, &p->cfg),
                                                       p->phase == CRANE_PHASE_TRANSFER_TO_HOPPER);
            if ((trig == CRANE_CAUSE_NONE) && (lt != CRANE_CAUSE_NONE)) {
                trig = lt;
                detail = -1;
            }
        }
        if (payload_known(p)) {
            const double psi = p->sv.meas_seen[CRANE_AXIS_ROPESENS] ? p->sv.meas[CRANE_AXIS_ROPESENS].position : 0.0;
            double x = 0.0;
            double z = 0.0;
            if (p->machine->payload(&p->cfg, p->sv.meas, psi, &x, &z) == CRANE_RT_OK) {
                p->meas_x = x;
                p->meas_z = z;
                payload_ok = true;
            }
        }
        crane_rt_window_update(p, payload_ok);
        if (in->overrun_fault && (p->phase != CRANE_PHASE_FAULT)) {
            trip(p, out, CRANE_CAUSE_OVERRUN, -1, "consecutive overruns");
        } else if ((in->cmd.kind == CRANE_CMD_STOP) && !is_stopped(p->phase)) {
            trip(p, out, CRANE_CAUSE_OPERATOR_STOP, -1, "operator stop");
        } else if (is_active(p) && ((trig == CRANE_CAUSE_LOAD_CHANGE) || (trig == CRANE_CAUSE_LOAD_CELL))) {
            const char *text = crane_cause_name(trig);
            crane_diag_t why = {NULL, 0.0, 0.0, 0.0};
            crane_load_trip_text(&p->load, &p->cfg, trig, &text, &why);
            trip(p, out, trig, detail, text);
            out->event.why = why;
        } else if (is_active(p) && (trig != CRANE_CAUSE_NONE)) {
            trip(p, out, trig, detail, crane_cause_name(trig));
        } else if (is_active(p)) {
            crane_program_outputs_t tick = *out;
            const crane_cause_t c = run_auto(p, &tick, &detail);
            produced = true;
            if (c != CRANE_CAUSE_NONE) {
                trip(p, out, c, detail, crane_cause_name(c));
                out->event.why = tick.event.why;
            } else {
                *out = tick;
            }
        } else if (p->phase == CRANE_PHASE_WAIT_HANDOVER) {
            if (p->search.state == CRANE_RT_PLAN_RUNNING) {
                handle_planning(p, out); /* a command waits for the plan (a stop has tripped above) */
            } else if (in->cmd.kind == CRANE_CMD_START) {
                handle_start(p, &in->cmd, in->rope_angle_valid, out);
            } else if (p->start_wait) {
                const crane_operator_cmd_t c = p->start_cmd; /* the start waiting for the load cell */
                handle_start(p, &c, in->rope_angle_valid, out);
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
            const bool done = (p->cycle - p->entry_cycle) >= (uint64_t)crane_rt_stop_done_cycle(&p->cfg, p->machine);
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
                        p->sv.drive_fault[a] = false;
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
            crane_rt_outputs_brake_in(&p->cfg, p->machine, &p->sv, &p->stop_from, out,
                                      (uint32_t)(p->cycle - p->entry_cycle) - p->hold_cycles_used);
        } else if (!produced) {
            /* entered an automatic phase this cycle: its first tick, t = 0 */
            crane_program_outputs_t tick = *out;
            const crane_cause_t c = run_auto(p, &tick, &detail);
            if (c != CRANE_CAUSE_NONE) {
                trip(p, out, c, detail, crane_cause_name(c));
                out->event.why = tick.event.why;
                outputs_stop(p, out);
            } else {
                tick.event = out->event;
                *out = tick;
            }
        } else {
            /* automatic phase, outputs already produced by run_auto */
        }
        if (!crane_rt_outputs_sane(p->machine, out)) {
            /* cannot happen: every path above produces checked values; keep the guard anyway */
            outputs_hold(p, out, CRANE_WIRE_MODE_DISABLED);
            st = CRANE_RT_E_STATE;
        }
        out->phase = (uint8_t)p->phase;
        out->tick = (uint16_t)(p->cycle & 0xFFFFU);
        out->t_phase = t_phase_of(p);
        out->meas_x = p->meas_x;
        out->meas_z = p->meas_z;
        out->load_mass = p->cfg.load.supervise ? crane_load_mean(&p->load, &p->cfg) : 0.0;
        {
            double estimate = 0.0;
            out->load_mass_valid = crane_load_estimate(&p->load, &p->cfg, &estimate);
        }
        out->planning = (p->search.state == CRANE_RT_PLAN_RUNNING);
        p->last = *out;
        p->cycle++;
    }
    return st;
}
