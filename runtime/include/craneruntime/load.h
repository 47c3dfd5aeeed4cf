/*
 * craneruntime/load.h - the payload mass from the load cell (RopeLoad, can/crane.dbc) and its
 * supervision (docs/RUNTIME.md "Load supervision"). Part of the safety supervision layer; pure:
 * no I/O, no clock, no heap.
 *
 * Per scan, the rope force F of a valid frame gives one mass sample
 *     m_k = F cos(psi) / (g - l'')
 * (psi the measured rope angle: the rope's vertical component carries the payload; l'' the hoist
 * acceleration, the difference of two scans' rope speeds, positive paying out: a lowering payload
 * accelerating downwards unloads the rope). The estimate is the mean of the last N samples
 * ([cycle] load_window_cycles), offered only when all N were taken with the machine at rest, so a
 * transfer's sway or the grab's closing never enters it. With 200 N rms noise the mean of N = 50
 * samples scatters by 200/sqrt(50) = 28 N, 3 kg.
 * Supervision (only with cfg->load.supervise):
 *   silent: no valid frame for feedback_timeout_cycles scans          -> CRANE_CAUSE_LOAD_CELL
 *   stuck:  the same reading for stuck_cycles scans while not at rest -> CRANE_CAUSE_LOAD_CELL
 *   change: in TRANSFER_TO_HOPPER the moving mean differs from the handover's estimate by more
 *           than change_tolerance x the rated mass                    -> CRANE_CAUSE_LOAD_CHANGE
 */
#ifndef CRANERUNTIME_LOAD_H
#define CRANERUNTIME_LOAD_H

#include <stdbool.h>
#include <stdint.h>

#include "craneruntime/program_types.h"
#include "craneruntime/supervision.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_LOAD_WINDOW_MAX 500U  /**< the longest averaging window [scans] */

/** Estimator and supervision state. Treat as private. */
typedef struct {
    double sample[CRANE_LOAD_WINDOW_MAX]; /**< ring of mass samples [kg] */
    uint32_t head;                        /**< next slot */
    uint32_t filled;                      /**< samples in the ring, up to the window */
    uint32_t rest_run;                    /**< consecutive samples taken at rest */
    uint32_t silent;                      /**< scans without a valid frame */
    uint32_t same;                        /**< scans of an unchanged reading while moving */
    double last_force;                    /**< [N] */
    bool seen;                            /**< a valid frame has arrived once */
    double last_hoist_speed;              /**< [m/s] */
    bool speed_seen;
    double handover_mass;                 /**< [kg] the estimate the transfer started with */
} crane_load_t;

/** Checks the load configuration (only when supervised or measured). */
crane_rt_status_t crane_load_config_check(const crane_program_config_t *cfg, crane_diag_t *diag);

/** The rated mass: crane.ini m of the machine (the full grab). */
double crane_load_rated_mass(const crane_program_config_t *cfg);

/** One scan: the sample of this scan's frame, then silent / stuck. transfer: TRANSFER_TO_HOPPER,
 *  when the change is supervised. Returns the trigger (NONE when not supervised). */
crane_cause_t crane_load_update(crane_load_t *ld, const crane_program_config_t *cfg,
                                const crane_rt_supervision_t *sv, const crane_program_inputs_t *in, bool at_rest,
                                bool transfer);

/** The estimate [kg] when the window is full of samples at rest; false otherwise. */
bool crane_load_estimate(const crane_load_t *ld, const crane_program_config_t *cfg, double *mass);

/** The cell is live (neither silent nor stuck) but its estimate is not ready yet: a start may
 *  wait for it ([cycle] load_wait). False when not supervised. */
bool crane_load_weighing(const crane_load_t *ld, const crane_program_config_t *cfg);

/** The moving mean of the window [kg] (0 without a sample): telemetry and the change check. */
double crane_load_mean(const crane_load_t *ld, const crane_program_config_t *cfg);

/**
 * The start check: the estimate is ready and at most overload_factor x the rated mass. On success
 * *mass is the estimate and the transfer's reference for the change check; on refusal *text says
 * why and *diag names the limit. waited: the start has waited [cycle] load_wait for the estimate
 * (the refusal's text names the wait).
 */
crane_rt_status_t crane_load_check_start(crane_load_t *ld, const crane_program_config_t *cfg, bool waited,
                                         double *mass, const char **text, crane_diag_t *diag);

/** The event text and diagnosis of a load trigger (LOAD_CHANGE, LOAD_CELL). */
void crane_load_trip_text(const crane_load_t *ld, const crane_program_config_t *cfg, crane_cause_t cause,
                          const char **text, crane_diag_t *diag);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_LOAD_H */
