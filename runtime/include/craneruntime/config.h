/*
 * craneruntime/config.h - the runtime's configuration: config/runtime.ini plus the one crane
 * description it names (config/crane.ini), parsed with inih, validated strictly here.
 *
 * Strict: unknown sections and keys, duplicate keys, a value that is not a number, a unit that is
 * not the key's, a value outside its range and cross-field inconsistencies are errors. Every error
 * names the file, the line, the key and the allowed range (docs/CONFIG.md lists every key, generated
 * from config/schema.toml, the one schema runtime/src/config.c's key table is generated from).
 * Numbers may carry their unit after a space ("0.010 s", "10 ms", "60000 N"); without one the
 * key's SI unit is meant. [control] (the tracking feedback) is described in docs/CONTROL.md.
 */
#ifndef CRANERUNTIME_CONFIG_H
#define CRANERUNTIME_CONFIG_H

#include <stdbool.h>
#include <stdint.h>

#include "craneruntime/cia402_master.h"
#include "craneruntime/program.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_CFG_PATH_MAX 256U
#define CRANE_CFG_NAME_MAX 64U
#define CRANE_CFG_ERRORS_MAX 16U
#define CRANE_CFG_ERROR_LEN 320U

typedef enum {
    CRANE_TIMEBASE_REALTIME = 0, /**< clock_nanosleep on an accumulated deadline */
    CRANE_TIMEBASE_LOCKSTEP = 1  /**< each cycle completes when its feedback set has arrived */
} crane_timebase_t;

typedef struct {
    crane_program_config_t program;
    crane_timebase_t timebase;
    double lockstep_timeout;          /**< [s] wait for one cycle's feedback set */
    int32_t rt_priority;              /**< SCHED_FIFO priority 1..99, 0 = do not ask */
    uint32_t overrun_fault_cycles;    /**< N consecutive overruns -> FAULT */
    uint32_t heartbeat_cycles;        /**< our heartbeat period in cycles */
    char can_interface[16];
    bool operator_commands;           /**< [can] operator_commands: OperatorCommand 0x187 is a command source */
    bool nmt_master;                  /**< [can] nmt_master: the NMT boot sequence and heartbeat consumer */
    double nmt_boot_timeout;          /**< [s] [can] nmt_boot_timeout */
    bool emcy_producer;               /**< [can] emcy_producer: EmcyCtrl 0x081 on safety reactions */
    bool cia402;                      /**< [can] profile = cia402: the drives as CiA 402 drives */
    uint32_t cia402_boot_cycles;      /**< [can] cia402_boot_timeout in scans (>= 1) */
    uint32_t cia402_enable_cycles;    /**< [can] cia402_enable_cycles */
    crane_cia402_scale_t cia402_scale[CRANE_AXIS_COUNT]; /**< the torque drives' ([*_drive] of crane.ini); others 0 */
    bool sdo_config;                  /**< [can] sdo_config: the SDO configuration of the nodes at boot */
    double sdo_timeout;               /**< [s] [can] sdo_timeout: per SDO request */
    uint32_t node_id[(uint32_t)CRANE_AXIS_COUNT + 1U]; /**< [0..4] axes, [5] controller */
    char lcm_url[CRANE_CFG_PATH_MAX]; /**< "" = $LCM_DEFAULT_URL, then LCM's default */
    char telemetry_channel[CRANE_CFG_NAME_MAX];
    char events_channel[CRANE_CFG_NAME_MAX];
    char command_channel[CRANE_CFG_NAME_MAX];
    char crane_file[CRANE_CFG_PATH_MAX];
} crane_runtime_config_t;

typedef struct {
    uint32_t count;                   /**< errors found (may exceed the stored ones) */
    char text[CRANE_CFG_ERRORS_MAX][CRANE_CFG_ERROR_LEN];
} crane_config_errors_t;

/**
 * Loads runtime.ini (and the crane file named by [machine] crane, relative to runtime.ini's
 * directory). Returns CRANE_RT_OK or CRANE_RT_E_CONFIG with every error in *errors. A file that
 * cannot be read gives one error naming it and what to do, not one per key it would have held.
 * The parser's state lives on this call's stack (about 90 kB, at start-up only).
 */
crane_rt_status_t crane_config_load(const char *path, crane_runtime_config_t *cfg,
                                    crane_config_errors_t *errors);

/**
 * The allowed range of a numeric key of runtime.ini (config/schema.toml), so that other inputs of the
 * same value (the command line's --period) need not restate it. CRANE_RT_E_CONFIG for an unknown or
 * non-numeric key.
 */
crane_rt_status_t crane_config_range(const char *section, const char *name, double *min, double *max);

/** Same from strings (unit tests): runtime text, crane text; names are used in messages. */
crane_rt_status_t crane_config_load_strings(const char *runtime_text, const char *crane_text,
                                            crane_runtime_config_t *cfg, crane_config_errors_t *errors);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_CONFIG_H */
