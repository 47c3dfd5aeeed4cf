/*
 * A perfect plant for the scan program's cost and footprint runs (deploy/scan_cost, the bare-metal
 * scan image of deploy/baremetal): healthy frames of every node, and every axis where the program's
 * reference of the coming tick puts it. A test harness, not part of the runtime. No heap, no I/O.
 */
#ifndef CRANE_PERFECT_PLANT_H
#define CRANE_PERFECT_PLANT_H

#include "craneruntime/program.h"

/** The machine at rest at the transfer's start (end point 0), as the planner puts it at t = 0. */
crane_status_t crane_plant_rest_pose(const crane_program_config_t *c, crane_program_inputs_t *in);

/** Healthy frames of every axis, no command; positions unchanged. */
void crane_plant_healthy(crane_program_inputs_t *in);

/** Before a scan: the axes at the reference of the tick about to be computed (zero speed when the
 *  drives are not under automatic control). */
void crane_plant_follow(const crane_program_t *p, crane_program_inputs_t *in);

/** A whole scan with the start command in WAIT_HANDOVER: inputs for the next crane_program_step. */
void crane_plant_inputs(const crane_program_t *p, crane_program_inputs_t *in);

#endif /* CRANE_PERFECT_PLANT_H */
