/*
 * craneruntime/scan_cycle.h - one scan cycle of crane-runtime, shared by the real-time executive,
 * the lock-step executive and the offline loop (tools/offline-loop): read the inputs (drain the
 * CAN port, take the cycle's inputs), run the program, write the outputs (setpoints, heartbeat,
 * SYNC). The callers keep only what is theirs: timing, polling, pipes, telemetry.
 */
#ifndef CRANERUNTIME_SCAN_CYCLE_H
#define CRANERUNTIME_SCAN_CYCLE_H

#include <stdbool.h>

#include "craneruntime/canmap.h"
#include "craneruntime/program.h"

#ifdef __cplusplus
extern "C" {
#endif

/** What the caller adds to the bus inputs of a cycle. */
typedef struct {
    crane_operator_cmd_t cmd;  /**< the host sources' operator command of this cycle (CRANE_CMD_NONE:
                                    none), merged with the bus's OperatorCommand by
                                    crane_canmap_merge_command (a stop wins, else this one) */
    bool overrun_fault;        /**< executive: N consecutive overruns */
} crane_rt_scan_extra_t;

/**
 * One scan: crane_canmap_drain, crane_canmap_take_inputs, the caller's command (merged with the
 * OperatorCommand frame of the scan) and overrun flag,
 * crane_program_step, crane_canmap_write. in / out receive the cycle's inputs and outputs (for
 * telemetry). Returns the first failure (CRANE_RT_E_IO of the port, or the program's status);
 * the outputs are written in any case.
 */
crane_rt_status_t crane_rt_scan_cycle(crane_canmap_t *map, crane_program_t *program,
                                      const crane_rt_scan_extra_t *extra, crane_program_inputs_t *in,
                                      crane_program_outputs_t *out);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_SCAN_CYCLE_H */
