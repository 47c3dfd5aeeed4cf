/*
 * craneruntime/executive.h - the cyclic executive: clock, real-time setup, signals, statistics,
 * the two time bases, the command sources. Scan order per cycle: read inputs, run the program,
 * write outputs, publish telemetry.
 */
#ifndef CRANERUNTIME_EXECUTIVE_H
#define CRANERUNTIME_EXECUTIVE_H

#include <stdbool.h>
#include <stdint.h>

#include "craneruntime/canmap.h"
#include "craneruntime/config.h"
#include "craneruntime/program.h"
#include "craneruntime/telemetry.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_EXEC_SCRIPT_MAX 2048U /**< command script lines: a start per automatic cycle of the 1000-cycle soak */
#define CRANE_EXEC_HIST_BINS 20000U   /**< 1 us bins of the wake-up latency histogram */

typedef struct {
    uint64_t cycle;
    crane_operator_cmd_t cmd;
} crane_script_entry_t;

typedef struct {
    uint64_t cycles;
    uint64_t overruns;
    uint32_t consecutive_overruns;
    uint64_t lockstep_timeouts;
    uint64_t peer_errors;      /**< memory bus: cycles in which the peer could not send its frames */
    double exec_min_us;
    double exec_max_us;
    double exec_sum_us;
    double wake_max_us;
    double wake_sum_us;
    uint32_t hist[CRANE_EXEC_HIST_BINS]; /**< wake-up latency, bin = floor(us); last = overflow */
} crane_exec_stats_t;

typedef struct {
    const char *config_path;
    const char *interface;     /**< overrides [can] interface; "memory" = in-process peer (memory_peer.h) */
    const char *peer_log;      /**< memory bus: the peer's per-automatic-cycle CSV log */
    const char *commands_path; /**< scripted commands "CYCLE start X0 Z0 IDX" / reset / stop */
    const char *stats_json;    /**< write the statistics here at exit */
    const char *hist_path;     /**< write the wake-up latency histogram ("us count" lines) here */
    int32_t timebase;          /**< -1 = configured, else crane_timebase_t */
    double period;             /**< 0 = configured */
    uint64_t max_cycles;       /**< 0 = until a signal */
    bool no_lcm;
    bool stdin_commands;
    bool quiet;
} crane_exec_options_t;

/** Runs the runtime until max_cycles or SIGINT/SIGTERM (safe stop first). Returns a process exit code. */
int32_t crane_exec_run(const crane_runtime_config_t *cfg, const crane_exec_options_t *opt);

/** Parses one command line ("start X0 Z0 IDX", "reset", "stop"); false when invalid. */
bool crane_exec_parse_command(const char *line, crane_operator_cmd_t *cmd);

/** Percentile (0..1) of the wake-up latency histogram [us]. */
double crane_exec_percentile(const crane_exec_stats_t *st, double q);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_EXECUTIVE_H */
