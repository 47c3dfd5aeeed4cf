/*
 * craneruntime/telemetry.h - LCM telemetry (one message per cycle), events and the operator
 * command channel. A telemetry failure never stops control: it is counted.
 * URL: the configured one, else $LCM_DEFAULT_URL, else LCM's own default (liblcm reads it too).
 */
#ifndef CRANERUNTIME_TELEMETRY_H
#define CRANERUNTIME_TELEMETRY_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "craneruntime/program.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Per-cycle values that are not program outputs (executive and CAN counters). */
typedef struct {
    uint64_t cycle;
    int64_t wall_ns;
    double t;
    crane_cause_t cause;
    const crane_program_inputs_t *inputs;
    const crane_program_outputs_t *outputs;
    uint64_t e2e_errors;
    uint64_t rx_rejected;
    uint64_t missing;
    uint64_t lockstep_timeouts;
    uint64_t tx_errors;
    double exec_us;
    double exec_min_us;
    double exec_max_us;
    double exec_mean_us;
    double wake_latency_us;
    double wake_max_us;
    uint64_t overruns;
} crane_telemetry_sample_t;

typedef struct {
    void *lcm;                 /**< lcm_t *, NULL when telemetry is off or failed to open */
    void *cmd_sub;             /**< the command channel's subscription */
    const char *telemetry_channel;
    const char *events_channel;
    const char *command_channel;
    int64_t seq;
    int64_t event_seq;
    uint64_t failures;
    bool has_cmd;
    crane_operator_cmd_t cmd;
} crane_telemetry_t;

/** Opens LCM (url "" = default). A failure leaves telemetry off (counted per publish). */
crane_rt_status_t crane_telemetry_open(crane_telemetry_t *tel, const char *url, const char *telemetry_channel,
                                       const char *events_channel, const char *command_channel);
void crane_telemetry_publish(crane_telemetry_t *tel, const crane_telemetry_sample_t *s);
/** The event's text with what failed appended ("...: FIELD = VALUE, allowed [MIN, MAX]") when the
 *  program named it; the events channel and the executive's log line carry the same text. */
void crane_telemetry_event_text(const crane_program_event_t *ev, char *buf, size_t n);

void crane_telemetry_event(crane_telemetry_t *tel, uint64_t cycle, double t, const crane_program_event_t *ev,
                           crane_cause_t cause);
/** Non-blocking: takes one operator command received on the command channel, if any. */
bool crane_telemetry_poll_command(crane_telemetry_t *tel, crane_operator_cmd_t *cmd);
void crane_telemetry_close(crane_telemetry_t *tel);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_TELEMETRY_H */
