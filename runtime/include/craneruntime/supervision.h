/*
 * craneruntime/supervision.h - the scan program's safety supervision (docs/RUNTIME.md): node
 * timeouts and drive faults of the machine's required axes, the checks every output passes before
 * it is sent (limits, rates, finiteness), and the holding outputs with their stop and brake-in
 * ramps. Machine-independent: what an axis is comes from the machine descriptor.
 */
#ifndef CRANERUNTIME_SUPERVISION_H
#define CRANERUNTIME_SUPERVISION_H

#include <stdbool.h>
#include <stdint.h>

#include "craneruntime/machine.h"
#include "craneruntime/program_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Supervision state of every axis. Treat as private. */
typedef struct {
    uint32_t missing[CRANE_AXIS_COUNT];
    uint32_t status_missing[CRANE_AXIS_COUNT];
    uint32_t hb_missing[CRANE_AXIS_COUNT];
    bool drive_fault[CRANE_AXIS_COUNT];
    crane_axis_input_t meas[CRANE_AXIS_COUNT]; /**< last valid measurement per axis */
    bool meas_seen[CRANE_AXIS_COUNT];
} crane_rt_supervision_t;

/** Counts this cycle's frames of every required node; returns the first trigger (or NONE) and its
 *  axis in *detail. Keeps the last valid measurement of each axis. */
crane_cause_t crane_rt_supervise(crane_rt_supervision_t *sv, const crane_rt_machine_t *machine,
                                 const crane_program_config_t *cfg, const crane_program_inputs_t *in,
                                 int32_t *detail);

/** Every required feedback fresh, heartbeats and statuses in time. */
bool crane_rt_comm_healthy(const crane_rt_supervision_t *sv, const crane_rt_machine_t *machine,
                           const crane_program_config_t *cfg);

bool crane_rt_drives_fault_free(const crane_rt_supervision_t *sv, const crane_rt_machine_t *machine);

/** Every required axis (the rope sensor aside) slower than rest_speed. */
bool crane_rt_axes_at_rest(const crane_rt_supervision_t *sv, const crane_rt_machine_t *machine,
                           const crane_program_config_t *cfg);

/**
 * Absolute limits (drive limit and wire range, the smaller) and rate limits of one output set
 * against the previous one. handover: the first tick after the manual handover, when the rate of a
 * static-load axis is not checked. Returns the cause and the axis in *axis.
 */
crane_cause_t crane_rt_check_outputs(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                                     const crane_program_outputs_t *o, const crane_program_outputs_t *prev,
                                     bool check_rate, bool handover, int32_t *axis);

/** Final guard: every value finite and within the wire range (a program bug otherwise). */
bool crane_rt_outputs_sane(const crane_rt_machine_t *machine, const crane_program_outputs_t *o);

/** Holding outputs: drives disabled, brakes closed, zero effort, the hoist holds where it is. */
void crane_rt_outputs_hold(const crane_rt_supervision_t *sv, crane_program_outputs_t *out, uint8_t mode);

/** HANDBACK's manual hold, cycle k of it, from the outputs in *from (docs/RUNTIME.md). */
void crane_rt_outputs_brake_in(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                               const crane_rt_supervision_t *sv, const crane_program_outputs_t *from,
                               crane_program_outputs_t *out, uint32_t k);

/** Cycles after the trigger until SAFE_STOP / FAULT has reached the holding state. */
uint32_t crane_rt_stop_done_cycle(const crane_program_config_t *cfg, const crane_rt_machine_t *machine);

/** The SAFE_STOP / FAULT sequence, k cycles after the trigger, from the outputs in *from. */
void crane_rt_outputs_stop(const crane_program_config_t *cfg, const crane_rt_machine_t *machine,
                           const crane_rt_supervision_t *sv, const crane_program_outputs_t *from,
                           crane_program_outputs_t *out, uint32_t k);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_SUPERVISION_H */
