/*
 * The cyclic executive (craneruntime/executive.h).
 *
 * Real time: wake-up by clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) on an accumulated
 * deadline (deadline += period, never "now + period", so errors do not accumulate). A cycle that
 * ends after the next deadline is an overrun: counted, the missed deadlines are skipped (no
 * back-to-back catch-up cycles), and N consecutive overruns fault the program.
 * Lock-step: after writing SYNC k the executive waits (poll, lockstep_timeout) until the
 * feedback set of cycle k has arrived; a timeout is counted and the cycle's missing frames go to
 * the program's safety reaction. The program's time is cycle * period in both time bases.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h> /* cppcheck-suppress misra-c2012-21.5 ; SIGINT/SIGTERM start the safe stop (issue 4), the handler only counts */
#include <stdio.h>  /* cppcheck-suppress misra-c2012-21.6 ; diagnostics and the statistics file, outside the control path */
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sched.h>
#include <time.h>   /* cppcheck-suppress misra-c2012-21.10 ; clock_nanosleep(CLOCK_MONOTONIC) is the executive's clock */
#include <unistd.h>

#include "craneruntime/executive.h"
#include "craneruntime/memory_peer.h"
#include "craneruntime/nmt_master.h"
#include "craneruntime/scan_cycle.h"
#include "craneruntime/sd_notify.h"
#define NS_PER_S 1000000000LL
static volatile sig_atomic_t g_signals = 0;
/* The executive's state lives in static storage: no heap after initialisation. */
static crane_exec_stats_t g_stats;
static crane_program_t g_program;
static crane_canmap_t g_map;
static crane_telemetry_t g_tel;
static crane_script_entry_t g_script[CRANE_EXEC_SCRIPT_MAX];
static uint32_t g_script_len;
static crane_sd_notifier_t g_sd; /* systemd notification socket, when run as a Type=notify service */
static crane_nmt_master_t g_nmt; /* [can] nmt_master / emcy_producer (nmt_master.h) */
static void on_signal(int sig)
{
    (void)sig;
    g_signals++;
}

static int64_t now_ns(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return ((int64_t)ts.tv_sec * NS_PER_S) + (int64_t)ts.tv_nsec;
}

static double us_since(int64_t t0)
{
    const int64_t d = now_ns() - t0;
    return (double)d * 1e-3;
}

static void sleep_until(int64_t t)
{
    struct timespec ts;
    int rc;
    const int64_t sec = t / NS_PER_S;
    ts.tv_sec = (time_t)sec;
    ts.tv_nsec = (long)(t % NS_PER_S);
    do {
        rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
    } while ((rc == EINTR) && (g_signals == 0));
}

/* Only blanks left: a command with trailing text ("start 0 0 1.7", "stop now") is rejected, not
 * half read (as is a start point that is not finite). */
static bool only_blanks(const char *s)
{
    return s[strspn(s, " \t\r\n")] == '\0';
}

bool crane_exec_parse_command(const char *line, crane_operator_cmd_t *cmd)
{
    bool ok = false;
    if ((line != NULL) && (cmd != NULL)) {
        char word[16];
        double x0 = 0.0;
        double z0 = 0.0;
        int idx = 0;
        int used = 0;
        (void)memset(cmd, 0, sizeof(*cmd));
        if (sscanf(line, " %15s%n", word, &used) == 1) {
            const char *rest = &line[used];
            int end = 0;
            if ((strcmp(word, "start") == 0) && (sscanf(rest, "%lf %lf %d%n", &x0, &z0, &idx, &end) == 3) &&
                (idx >= 0) && only_blanks(&rest[end]) && (isfinite(x0) != 0) && (isfinite(z0) != 0)) {
                cmd->kind = CRANE_CMD_START;
                cmd->x0 = x0;
                cmd->z0 = z0;
                cmd->end_point = (uint32_t)idx;
                ok = true;
            } else if ((strcmp(word, "reset") == 0) && only_blanks(rest)) {
                cmd->kind = CRANE_CMD_RESET;
                ok = true;
            } else if ((strcmp(word, "stop") == 0) && only_blanks(rest)) {
                cmd->kind = CRANE_CMD_STOP;
                ok = true;
            } else {
                ok = false;
            }
        }
    }
    return ok;
}

static bool load_script(const char *path)
{
    bool ok = true;
    FILE *f = fopen(path, "r");
    g_script_len = 0U;
    if (f == NULL) {
        (void)fprintf(stderr, "crane-runtime: %s: cannot open\n", path);
        ok = false;
    } else {
        char line[256];
        int32_t lineno = 0;
        while (ok && (fgets(line, (int)sizeof(line), f) != NULL)) {
            char *rest = NULL;
            unsigned long long cyc;
            lineno++;
            if ((line[0] == '#') || (line[0] == '\n')) {
                continue; /* cppcheck-suppress misra-c2012-15.5 ; a comment line of the command script is skipped before it is parsed */
            }
            errno = 0;
            cyc = strtoull(line, &rest, 10);
            /* cppcheck-suppress misra-c2012-22.10 ; errno is zeroed before strtoull and tested right after it */
            if ((errno != 0) || (rest == line) || (g_script_len >= CRANE_EXEC_SCRIPT_MAX) ||
                !crane_exec_parse_command(rest, &g_script[g_script_len].cmd)) {
                (void)fprintf(stderr, "crane-runtime: %s:%d: expected 'CYCLE start X0 Z0 IDX|reset|stop' "
                                      "(at most %u lines)\n", path, (int)lineno, (unsigned)CRANE_EXEC_SCRIPT_MAX);
                ok = false;
            } else {
                g_script[g_script_len].cycle = (uint64_t)cyc;
                g_script_len++;
            }
        }
        (void)fclose(f);
    }
    return ok;
}

/* Non-blocking line reader on stdin. */
static bool stdin_command(crane_operator_cmd_t *cmd)
{
    static char buf[256];
    static size_t len = 0U;
    bool got = false;
    char c;
    ssize_t n = read(STDIN_FILENO, &c, 1U);
    while ((n == 1) && !got) {
        if (c == '\n') {
            buf[len] = '\0';
            got = crane_exec_parse_command(buf, cmd);
            if (!got) {
                (void)fprintf(stderr, "crane-runtime: stdin: ignored '%s' (start X0 Z0 IDX | reset | stop)\n", buf);
            }
            len = 0U;
        } else if (len < (sizeof(buf) - 1U)) {
            buf[len] = c;
            len++;
        } else {
            len = 0U;
        }
        if (!got) {
            n = read(STDIN_FILENO, &c, 1U);
        }
    }
    return got;
}

/* PM QoS: while the runtime runs, ask for CPU wake-up latency 0 (no deep idle states), as cyclictest
 * does; the request holds while the file stays open (closed by the kernel at exit). */
static void pm_qos_request(bool quiet)
{
    static int pm_qos_fd = -1; /* kept open for the process's lifetime: that is the request */
    const int32_t zero = 0;
    pm_qos_fd = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
    if ((pm_qos_fd < 0) || (write(pm_qos_fd, &zero, sizeof(zero)) != (ssize_t)sizeof(zero))) {
        if (!quiet) {
            (void)fprintf(stderr, "crane-runtime: note: /dev/cpu_dma_latency not writable; CPU idle states stay on\n");
        }
    }
}

static void rt_setup(int32_t priority, bool quiet)
{
    bool warned = false;
    if (priority > 0) {
        struct sched_param sp;
        (void)memset(&sp, 0, sizeof(sp));
        sp.sched_priority = priority;
        errno = 0;
        if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
            (void)fprintf(stderr, "crane-runtime: warning: SCHED_FIFO %d not permitted (%s); running with "
                                  "the default scheduler, mlockall not attempted\n", (int)priority, strerror(errno));
            warned = true;
        }
    }
    if (!warned && (priority > 0) && (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)) {
        (void)fprintf(stderr, "crane-runtime: warning: mlockall not permitted (%s)\n", strerror(errno));
    }
    if (!warned && (priority > 0)) {
        pm_qos_request(quiet);
    }
    if (!quiet && !warned && (priority > 0)) {
        (void)fprintf(stderr, "crane-runtime: SCHED_FIFO priority %d, memory locked, PM QoS 0 us\n", (int)priority);
    }
}

double crane_exec_percentile(const crane_exec_stats_t *st, double q)
{
    double v = 0.0;
    if ((st != NULL) && (st->cycles > 0U)) {
        uint64_t total = 0U;
        uint64_t acc = 0U;
        uint32_t i;
        uint64_t target;
        for (i = 0U; i < CRANE_EXEC_HIST_BINS; i++) {
            total += st->hist[i];
        }
        target = (uint64_t)ceil(q * (double)total);
        if (target < 1U) {
            target = 1U;
        }
        for (i = 0U; (i < CRANE_EXEC_HIST_BINS) && (acc < target); i++) {
            acc += st->hist[i];
            v = (double)i;
        }
    }
    return v;
}

static void write_stats(const char *path, const crane_runtime_config_t *cfg, double period)
{
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        (void)fprintf(stderr, "crane-runtime: %s: cannot write statistics\n", path);
    } else {
        const double n = (g_stats.cycles > 0U) ? (double)g_stats.cycles : 1.0;
        char nmt_text[96];
        crane_nmt_event_text(&g_nmt.last_event, nmt_text, (uint32_t)sizeof(nmt_text));
        (void)fprintf(f,
                      "{\"cycles\": %llu, \"period_s\": %.6f, \"timebase\": \"%s\", \"overruns\": %llu, "
                      "\"lockstep_timeouts\": %llu, \"exec_min_us\": %.3f, \"exec_max_us\": %.3f, "
                      "\"exec_mean_us\": %.3f, \"wake_mean_us\": %.3f, \"wake_p50_us\": %.0f, "
                      "\"wake_p99_us\": %.0f, \"wake_p999_us\": %.0f, \"wake_max_us\": %.3f, "
                      "\"final_phase\": \"%s\", \"cause\": \"%s\", \"e2e_errors\": %llu, \"missing\": %llu, "
                      "\"rx_frames\": %llu, \"tx_frames\": %llu, \"tx_errors\": %llu, "
                      "\"telemetry_published\": %lld, \"telemetry_failures\": %llu, \"events\": %lld, "
                      "\"peer_errors\": %llu, \"nmt_events\": %llu, \"nmt_event\": \"%s\", \"emcy_sent\": %llu}\n",
                      (unsigned long long)g_stats.cycles, period,
                      (cfg->timebase == CRANE_TIMEBASE_LOCKSTEP) ? "lockstep" : "realtime",
                      (unsigned long long)g_stats.overruns, (unsigned long long)g_stats.lockstep_timeouts,
                      g_stats.exec_min_us, g_stats.exec_max_us, g_stats.exec_sum_us / n, g_stats.wake_sum_us / n,
                      crane_exec_percentile(&g_stats, 0.5), crane_exec_percentile(&g_stats, 0.99),
                      crane_exec_percentile(&g_stats, 0.999), g_stats.wake_max_us,
                      crane_phase_name(g_program.phase), crane_cause_name(g_program.cause),
                      (unsigned long long)g_map.counters.e2e_errors, (unsigned long long)g_map.counters.missing,
                      (unsigned long long)g_map.counters.rx_frames, (unsigned long long)g_map.counters.tx_frames,
                      (unsigned long long)g_map.counters.tx_errors, (long long)g_tel.seq,
                      (unsigned long long)g_tel.failures, (long long)g_tel.event_seq,
                      (unsigned long long)g_stats.peer_errors, (unsigned long long)g_nmt.events, nmt_text,
                      (unsigned long long)g_nmt.emcy_sent);
        (void)fclose(f);
    }
}

static void write_hist(const char *path)
{
    FILE *f = fopen(path, "w");
    if (f == NULL) {
        (void)fprintf(stderr, "crane-runtime: %s: cannot write the histogram\n", path);
    } else {
        uint32_t i;
        for (i = 0U; i < CRANE_EXEC_HIST_BINS; i++) {
            if (g_stats.hist[i] != 0U) {
                (void)fprintf(f, "%u %u\n", (unsigned)i, (unsigned)g_stats.hist[i]);
            }
        }
        (void)fclose(f);
    }
}

/* The host sources of one scan, read every scan in a fixed order (--commands script, stdin, LCM)
 * and merged by the scan's rule (crane_canmap_merge_command): a stop of any source wins, else the
 * first source's command; a dropped command is counted. The scan then merges the result with the
 * bus's OperatorCommand by the same rule (crane_rt_scan_cycle). */
static void next_command(const crane_exec_options_t *opt, uint64_t cycle, crane_operator_cmd_t *cmd)
{
    uint32_t i;
    crane_operator_cmd_t c;
    (void)memset(cmd, 0, sizeof(*cmd));
    for (i = 0U; i < g_script_len; i++) {
        if (g_script[i].cycle == cycle) {
            *cmd = g_script[i].cmd; /* two lines for one cycle: the later one */
        }
    }
    if (opt->stdin_commands && stdin_command(&c) && crane_canmap_merge_command(cmd, &c)) {
        g_map.op.superseded++;
    }
    if (crane_telemetry_poll_command(&g_tel, &c) && crane_canmap_merge_command(cmd, &c)) {
        g_map.op.superseded++;
    }
}

/* A rejected OperatorCommand frame says why, once per frame (the counters keep the total). */
static void log_operator_rejects(const crane_exec_options_t *opt, uint64_t cycle, uint64_t *seen)
{
    if (g_map.op.rejected != *seen) {
        if (!opt->quiet) {
            (void)fprintf(stderr, "crane-runtime: cycle %llu: OperatorCommand 0x187 rejected (%llu so far): %s%s%s, "
                                  "not executed\n",
                          (unsigned long long)cycle, (unsigned long long)g_map.op.rejected,
                          crane_can_strerror(g_map.op.last_reason), (g_map.op.last_signal != NULL) ? " " : "",
                          (g_map.op.last_signal != NULL) ? g_map.op.last_signal : "");
        }
        *seen = g_map.op.rejected;
    }
    const char *why = crane_canmap_cia402_news(&g_map); /* a drive refusing its CiA 402 state: once */
    if ((why != NULL) && !opt->quiet) { (void)fprintf(stderr, "crane-runtime: cycle %llu: %s\n", (unsigned long long)cycle, why); }
}

static void log_event(const crane_exec_options_t *opt, uint64_t cycle, const crane_program_outputs_t *out)
{
    if (!opt->quiet && (out->event.phase_changed || out->event.rejected || out->event.planning || out->event.waiting)) {
        char text[256];
        crane_telemetry_event_text(&out->event, text, sizeof(text));
        (void)fprintf(stderr, "crane-runtime: cycle %llu: %s%s -> %s (%s, detail %d) %s\n",
                      (unsigned long long)cycle, out->event.rejected ? "[rejected] " : "",
                      crane_phase_name(out->event.from), crane_phase_name(out->event.to),
                      crane_cause_name(out->event.cause), (int)out->event.detail, text);
    }
}

/* systemd service integration (deploy/systemd/crane-runtime.service): READY after the first healthy
 * scan cycle, WATCHDOG=1 only from healthy cycles (no overrun, not FAULT) at a quarter of
 * WatchdogSec, STOPPING at the safe stop, and the phase as STATUS. A stalled or faulted loop stops
 * petting, systemd restarts the service, and the drives' own watchdog brakes in between. */
static void service_notify(uint64_t cycle, uint64_t pet_cycles, bool healthy, bool phase_changed)
{
    if (crane_sd_enabled(&g_sd)) {
        static bool ready = false;
        static uint64_t last_pet = 0U;
        if (healthy && !ready) {
            (void)crane_sd_ready(&g_sd);
            ready = true;
        }
        if (healthy && (pet_cycles > 0U) && ((cycle - last_pet) >= pet_cycles)) {
            (void)crane_sd_watchdog(&g_sd);
            last_pet = cycle;
        }
        if (phase_changed || (cycle == 0U)) {
            (void)crane_sd_status(&g_sd, crane_phase_name(g_program.phase));
        }
    }
}

int32_t crane_exec_run(const crane_runtime_config_t *cfg_in, const crane_exec_options_t *opt)
{
    int32_t rc = 0;
    static crane_runtime_config_t cfg;
    static crane_can_port_t port;
    static crane_memory_peer_t peer; /* the other node of the memory bus (--interface memory) */
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    crane_can_filter_t filters[9];
    uint32_t n_filters = 0U;
    bool memory = false;
    cfg = *cfg_in;
    if (opt->period > 0.0) {
        cfg.program.period = opt->period;
    }
    if (opt->timebase >= 0) {
        cfg.timebase = (crane_timebase_t)opt->timebase;
    }
    if (opt->interface != NULL) {
        (void)snprintf(cfg.can_interface, sizeof(cfg.can_interface), "%s", opt->interface);
    }
    memory = (strcmp(cfg.can_interface, "memory") == 0);
    (void)memset(&g_stats, 0, sizeof(g_stats));
    g_stats.exec_min_us = 1e30;
    if ((opt->commands_path != NULL) && !load_script(opt->commands_path)) {
        rc = 2;
    } else if (crane_program_init(&g_program, &cfg.program, &diag) != CRANE_RT_OK) {
        (void)fprintf(stderr, "crane-runtime: configuration: %s = %g, allowed [%g, %g]\n",
                      (diag.field != NULL) ? diag.field : "?", diag.value, diag.min, diag.max);
        rc = 2;
    } else if ((opt->peer_log != NULL) && !memory) {
        (void)fprintf(stderr, "crane-runtime: --peer-log needs --interface memory\n");
        rc = 2;
    } else if (crane_nmt_filters(g_program.machine, cfg.nmt_master && cfg.sdo_config, filters, 9U, &n_filters) != CRANE_RT_OK) {
        rc = 1;
    } else if ((memory ? crane_can_port_open_memory(&port, filters, n_filters)
                       : crane_can_port_open(&port, cfg.can_interface, filters, n_filters)) != CRANE_CAN_OK) {
        (void)fprintf(stderr, "crane-runtime: cannot open CAN interface %s\n", cfg.can_interface);
        rc = 1;
    } else if (cfg.nmt_master && ((crane_nmt_init(&g_nmt, &port, g_program.machine, cfg.nmt_boot_timeout,
                                                  cfg.program.heartbeat_timeout_cycles) != CRANE_RT_OK) ||
                                  (crane_nmt_set_sdo_cia402(&g_nmt, cfg.cia402) != CRANE_RT_OK) ||
                                  (crane_nmt_boot_run(&g_nmt, cfg.sdo_config, cfg.sdo_timeout, cfg.emcy_producer) != CRANE_RT_OK))) {
        (void)crane_can_port_close(&port); /* the refusal names the node (crane_nmt_boot_run) */
        rc = 1;
    } else if (memory && (crane_memory_peer_init(&peer, &cfg.program, opt->peer_log) != CRANE_RT_OK)) {
        (void)fprintf(stderr, "crane-runtime: memory peer: cannot start (log %s)\n",
                      (opt->peer_log != NULL) ? opt->peer_log : "none");
        (void)crane_can_port_close(&port);
        rc = 2;
    } else {
        (void)crane_canmap_init(&g_map, &port, g_program.machine, cfg.heartbeat_cycles);
        (void)crane_canmap_set_operator_commands(&g_map, cfg.operator_commands);
        (void)crane_canmap_set_cia402(&g_map, cfg.cia402, cfg.cia402_scale, cfg.cia402_boot_cycles, cfg.cia402_enable_cycles);
        (void)memset(&g_tel, 0, sizeof(g_tel));
        if (!opt->no_lcm) {
            if (crane_telemetry_open(&g_tel, cfg.lcm_url, cfg.telemetry_channel, cfg.events_channel,
                                     cfg.command_channel) != CRANE_RT_OK) {
                (void)fprintf(stderr, "crane-runtime: warning: LCM could not be opened; telemetry is counted "
                                      "as failed, control continues\n");
            }
        }
        if (opt->stdin_commands) {
            (void)fcntl(STDIN_FILENO, F_SETFL, fcntl(STDIN_FILENO, F_GETFL) | O_NONBLOCK);
        }
        (void)signal(SIGINT, &on_signal);
        (void)signal(SIGTERM, &on_signal);
        if (cfg.timebase == CRANE_TIMEBASE_REALTIME) {
            rt_setup(cfg.rt_priority, opt->quiet);
        }
        (void)crane_sd_open(&g_sd, true); /* not a service: stays disabled */
        {
            const uint64_t wd_usec = crane_sd_watchdog_usec();
            const double period_us = cfg.program.period * 1e6;
            const uint64_t pet_cycles = (wd_usec > 0U) ? (uint64_t)fmax(1.0, floor(((double)wd_usec / 4.0) / period_us)) : 0U;
            const int64_t period_ns = (int64_t)llround(cfg.program.period * 1e9);
            const int64_t ls_timeout_ns = (int64_t)llround(cfg.lockstep_timeout * 1e9);
            int64_t deadline = now_ns() + period_ns;
            bool running = true;
            bool stopping = false;
            uint64_t stop_cycles = 0U;
            const uint64_t stop_needed = ((uint64_t)cfg.program.ramp_cycles * 2U) +
                                         (uint64_t)cfg.program.brake_delay_cycles + 2U;
            uint64_t cycle = 0U;
            uint64_t op_rejects_seen = 0U;
            while (running) {
                crane_program_inputs_t in;
                crane_program_outputs_t out;
                crane_rt_scan_extra_t extra;
                crane_telemetry_sample_t s;
                int64_t t0;
                double wake_us = 0.0;
                double exec_us;
                if (cfg.timebase == CRANE_TIMEBASE_REALTIME) {
                    sleep_until(deadline);
                    t0 = now_ns();
                    const int64_t late = t0 - deadline;
                    wake_us = fmax(0.0, (double)late * 1e-3); /* early: 0 */
                } else {
                    t0 = now_ns();
                }
                /* 1. the memory bus's peer answers the last SYNC */
                if (memory && (crane_memory_peer_step(&peer, &port, cycle) != CRANE_RT_OK)) {
                    g_stats.peer_errors++;
                }
                next_command(opt, cycle, &extra.cmd);
                if ((g_signals > 0) && !stopping) {
                    stopping = true;
                    extra.cmd.kind = CRANE_CMD_STOP;
                    if (crane_sd_enabled(&g_sd)) {
                        (void)crane_sd_stopping(&g_sd);
                    }
                    if (!opt->quiet) {
                        (void)fprintf(stderr, "crane-runtime: signal: safe stop, then exit\n");
                    }
                }
                extra.overrun_fault = (g_stats.consecutive_overruns >= cfg.overrun_fault_cycles);
                /* 2. the scan: CAN inputs, the program, CAN outputs */
                (void)crane_rt_scan_cycle(&g_map, &g_program, &extra, &in, &out);
                crane_nmt_after_scan(&g_nmt, &g_map, &in, &out, cycle, (cfg.nmt_master ? CRANE_NMT_CONSUME : 0U) |
                                     (cfg.emcy_producer ? CRANE_NMT_EMCY : 0U) | (opt->quiet ? CRANE_NMT_QUIET : 0U));
                /* 3. publish telemetry */
                (void)memset(&s, 0, sizeof(s));
                s.cycle = cycle;
                s.wall_ns = t0;
                s.t = (double)cycle * cfg.program.period;
                s.cause = g_program.cause;
                s.inputs = &in;
                s.outputs = &out;
                s.e2e_errors = g_map.counters.e2e_errors;
                s.rx_rejected = g_map.counters.rx_rejected;
                s.missing = g_map.counters.missing;
                s.lockstep_timeouts = g_stats.lockstep_timeouts;
                s.tx_errors = g_map.counters.tx_errors;
                s.wake_latency_us = wake_us;
                s.wake_max_us = fmax(g_stats.wake_max_us, wake_us);
                s.exec_min_us = g_stats.exec_min_us;
                s.exec_max_us = g_stats.exec_max_us;
                s.exec_mean_us = (g_stats.cycles > 0U) ? (g_stats.exec_sum_us / (double)g_stats.cycles) : 0.0;
                s.exec_us = us_since(t0);
                s.overruns = g_stats.overruns;
                if (!opt->no_lcm) {
                    crane_telemetry_publish(&g_tel, &s);
                    if (out.event.phase_changed || out.event.rejected || out.event.planning || out.event.waiting) {
                        crane_telemetry_event(&g_tel, cycle, s.t, &out.event, g_program.cause);
                    }
                }
                log_event(opt, cycle, &out);
                log_operator_rejects(opt, cycle, &op_rejects_seen);
                service_notify(cycle, pet_cycles,
                               (g_stats.consecutive_overruns == 0U) && (g_program.phase != CRANE_PHASE_FAULT),
                               out.event.phase_changed);
                /* statistics */
                exec_us = us_since(t0);
                g_stats.cycles++;
                g_stats.exec_min_us = fmin(g_stats.exec_min_us, exec_us);
                g_stats.exec_max_us = fmax(g_stats.exec_max_us, exec_us);
                g_stats.exec_sum_us += exec_us;
                g_stats.wake_max_us = fmax(g_stats.wake_max_us, wake_us);
                g_stats.wake_sum_us += wake_us;
                g_stats.hist[(wake_us < ((double)CRANE_EXEC_HIST_BINS - 1.0)) ? (uint32_t)wake_us : (CRANE_EXEC_HIST_BINS - 1U)]++;
                cycle++;
                if (stopping) {
                    stop_cycles++;
                    if ((stop_cycles >= stop_needed) || (g_signals > 1)) {
                        running = false;
                    }
                } else if ((opt->max_cycles > 0U) && (cycle >= opt->max_cycles)) {
                    running = false;
                } else {
                    /* continue */
                }
                /* next deadline / lock-step wait */
                if (cfg.timebase == CRANE_TIMEBASE_REALTIME) {
                    const int64_t t_end = now_ns();
                    deadline += period_ns;
                    if (t_end > deadline) {
                        g_stats.overruns++;
                        g_stats.consecutive_overruns++;
                        while (deadline <= t_end) {
                            deadline += period_ns; /* skip, never catch up back to back */
                        }
                    } else {
                        g_stats.consecutive_overruns = 0U;
                    }
                } else if (running) {
                    /* while stopping, a lost peer must not stretch the shutdown: wait one period */
                    const int64_t limit = now_ns() + (stopping ? period_ns : ls_timeout_ns);
                    bool complete = crane_canmap_feedback_complete(&g_map);
                    if (memory) {
                        complete = true;
                    }
                    while (!complete && (g_signals <= 1)) {
                        const int64_t left = limit - now_ns();
                        bool readable = false;
                        if (left <= 0) {
                            break;
                        }
                        (void)crane_can_port_poll(&port, (int32_t)((left / 1000000LL) + 1LL), &readable);
                        (void)crane_canmap_drain(&g_map);
                        complete = crane_canmap_feedback_complete(&g_map);
                    }
                    if (!complete) {
                        g_stats.lockstep_timeouts++;
                    }
                } else {
                    /* done */
                }
            }
        }
        if (!opt->quiet) {
            (void)fprintf(stderr,
                          "crane-runtime: %llu cycles, phase %s (cause %s), exec min/mean/max %.1f/%.1f/%.1f us, "
                          "wake-up p99 %.0f us max %.1f us, overruns %llu, lock-step timeouts %llu, "
                          "E2E errors %llu, missing %llu, telemetry %lld sent / %llu failed\n",
                          (unsigned long long)g_stats.cycles, crane_phase_name(g_program.phase),
                          crane_cause_name(g_program.cause), g_stats.exec_min_us,
                          g_stats.exec_sum_us / ((g_stats.cycles > 0U) ? (double)g_stats.cycles : 1.0),
                          g_stats.exec_max_us, crane_exec_percentile(&g_stats, 0.99), g_stats.wake_max_us,
                          (unsigned long long)g_stats.overruns, (unsigned long long)g_stats.lockstep_timeouts,
                          (unsigned long long)g_map.counters.e2e_errors, (unsigned long long)g_map.counters.missing,
                          (long long)g_tel.seq, (unsigned long long)g_tel.failures);
        }
        crane_sd_close(&g_sd);
        if (opt->stats_json != NULL) {
            write_stats(opt->stats_json, &cfg, cfg.program.period);
        }
        if (opt->hist_path != NULL) {
            write_hist(opt->hist_path);
        }
        crane_telemetry_close(&g_tel);
        if (memory) {
            (void)crane_memory_peer_close(&peer);
        }
        (void)crane_can_port_close(&port);
    }
    return rc;
}
