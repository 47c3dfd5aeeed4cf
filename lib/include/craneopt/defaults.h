/*
 * craneopt/defaults.h - the default machines: the seed paper's unloading bridge and a documented
 * level-luffing harbour crane, with their drive limits and example transfers.
 *
 * The values come from config/crane.ini (each with its source or rationale there), compiled in at
 * build time, so the library, the runtime's configuration and the simulated plant share one crane
 * description.
 */
#ifndef CRANEOPT_DEFAULTS_H
#define CRANEOPT_DEFAULTS_H

#include "craneopt/planner.h"
#include "craneopt/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Fills the default machine of `kind`, its limits and its example transfer (vessel -> hopper). */
crane_status_t crane_default_machine(crane_machine_kind_t kind, crane_machine_t *machine,
                                     crane_limits_t *limits, crane_trajectory_request_t *example);

/** Fills the default obstacles of `kind` (crane.ini's [MACHINE.obstacles]: coaming, hopper_rim, clearance). */
crane_status_t crane_default_obstacles(crane_machine_kind_t kind, crane_obstacles_t *obstacles);

#ifdef __cplusplus
}
#endif

#endif /* CRANEOPT_DEFAULTS_H */
