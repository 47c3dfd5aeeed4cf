/*
 * The start's admission in WAIT_HANDOVER (craneruntime/program.h crane_rt_start_admit): the
 * conditions a start command must meet before its transfer is planned, and the start's wait for
 * the load cell's mass estimate ([cycle] load_wait, docs/RUNTIME.md "The start's wait for the load
 * cell"): the operator presses start, the controller weighs the grab at rest, then moves. Part of
 * the sequencer; pure: no I/O, no clock, no heap.
 */
#include <math.h>
#include <stddef.h>

#include "craneruntime/load.h"
#include "craneruntime/program.h"

static void refuse(crane_program_outputs_t *out, const char *text)
{
    out->event.rejected = true;
    out->event.text = text;
}

/* The wait may (go on) wait: a wait is configured and, once begun, has scans left. */
static bool wait_left(const crane_program_t *p)
{
    bool left = false;
    if (!p->start_wait) {
        left = p->cfg.load.wait_cycles > 0U;
    } else {
        left = (p->cycle - p->start_wait_cycle) < (uint64_t)p->cfg.load.wait_cycles;
    }
    return left;
}

/* The load cell's part: admitted with the estimate, waiting for it, or refused naming the cell. */
static crane_rt_admit_t admit_load(crane_program_t *p, const crane_operator_cmd_t *cmd, crane_program_outputs_t *out,
                                   double *mass)
{
    crane_rt_admit_t a = CRANE_RT_ADMIT_OK;
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    const char *text = "";
    if (!p->cfg.load.supervise) {
        *mass = 0.0; /* no load cell: the configured masses */
    } else if (crane_load_weighing(&p->load, &p->cfg) && wait_left(p)) {
        a = CRANE_RT_ADMIT_WAIT;
        if (!p->start_wait) {
            p->start_wait = true;
            p->start_wait_cycle = p->cycle;
            out->event.waiting = true;
            out->event.text = "start: weighing the grab at rest (load cell, up to cycle.load_wait)";
        }
        p->start_cmd = *cmd; /* a repeated start replaces the command, not the wait's beginning */
    } else if (crane_load_check_start(&p->load, &p->cfg, p->start_wait, mass, &text, &diag) != CRANE_RT_OK) {
        /* overload, the cell silent or stuck, or no estimate (within the wait): the event names the limit */
        a = CRANE_RT_ADMIT_REFUSED;
        refuse(out, text);
        out->event.why = diag;
    } else {
        /* the estimate: the transfer's mass */
    }
    return a;
}

crane_rt_admit_t crane_rt_start_admit(crane_program_t *p, const crane_operator_cmd_t *cmd, bool rope_angle_valid,
                                      crane_program_outputs_t *out, double *x0, double *z0, double *mass)
{
    crane_rt_admit_t a = CRANE_RT_ADMIT_REFUSED;
    if ((p != NULL) && (cmd != NULL) && (out != NULL) && (x0 != NULL) && (z0 != NULL) && (mass != NULL)) {
        bool estimated = false;
        *x0 = p->meas_x;
        *z0 = p->meas_z;
        *mass = 0.0;
        estimated = crane_rt_payload_estimate(p, x0, z0);
        if (!crane_rt_comm_healthy(&p->sv, p->machine, &p->cfg) || !crane_rt_drives_fault_free(&p->sv, p->machine)) {
            refuse(out, "start rejected: feedback, heartbeat or drive status not healthy");
        } else if (!rope_angle_valid) {
            refuse(out, "start rejected: rope angle not valid");
        } else if (cmd->end_point >= CRANE_END_POINTS) {
            refuse(out, "start rejected: end point index outside 0..2");
        } else if (!crane_rt_axes_at_rest(&p->sv, p->machine, &p->cfg)) {
            refuse(out, "start rejected: machine not at rest");
        } else if (!estimated) {
            refuse(out, "start rejected: machine not at rest over the start window (cycle.start_window)");
        } else if ((isfinite(cmd->x0) == 0) || (isfinite(cmd->z0) == 0) ||
                   (fabs(cmd->x0 - *x0) > p->cfg.start_tolerance) || (fabs(cmd->z0 - *z0) > p->cfg.start_tolerance)) {
            refuse(out, "start rejected: declared start point differs from the measured one");
        } else {
            a = admit_load(p, cmd, out, mass);
        }
        if (a != CRANE_RT_ADMIT_WAIT) {
            p->start_wait = false; /* admitted or refused: the wait is over */
        }
    }
    return a;
}
