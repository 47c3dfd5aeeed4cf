/*
 * crane-runtime: the program that runs on a crane drive controller (docs/RUNTIME.md).
 *
 *   crane-runtime --config config/runtime.ini [--check-config] [--interface vcan0|memory]
 *                 [--timebase realtime|lockstep] [--period S] [--cycles N] [--commands FILE]
 *                 [--stdin-commands] [--no-lcm] [--stats-json FILE] [--hist FILE] [--peer-log FILE] [--quiet]
 *   crane-runtime --help | --version          (stdout, exit 0)
 * Exit status: 0 ok, 1 run-time error (CAN interface), 2 usage or configuration error (the message
 * names the bad option).
 */
#include <errno.h>
#include <stdio.h> /* cppcheck-suppress misra-c2012-21.6 ; the command-line front end reports on stderr */
#include <stdlib.h>
#include <string.h>

#include "craneruntime/config.h"
#include "craneruntime/executive.h"

#ifndef CRANE_VERSION
#define CRANE_VERSION "unknown"
#endif

static const char USAGE[] =
    "usage: crane-runtime --config FILE [--check-config] [--interface IF|memory]\n"
    "         [--timebase realtime|lockstep] [--period SECONDS] [--cycles N]\n"
    "         [--commands FILE] [--stdin-commands] [--no-lcm] [--stats-json FILE] [--hist FILE]\n"
    "         [--peer-log FILE] [--quiet] | --help | --version\n";

static const char COMMANDS[] =
    "commands (stdin, FILE lines prefixed by the cycle number, or LCM CRANE_COMMAND):\n"
    "  start X0 Z0 IDX   operator handover: declared start point [m], return end point 0..2\n"
    "  reset             explicit restart after SAFE_STOP / FAULT\n"
    "  stop              operator stop (SAFE_STOP)\n";

/* Errors: the usage on stderr. */
static void usage(void)
{
    (void)fprintf(stderr, "%s%s", USAGE, COMMANDS);
}

/* --help: every option with its default, the commands and the exit codes, on stdout. */
static void help(void)
{
    (void)printf("%s\n"
                 "crane-runtime: the PLC-style cyclic runtime of craneopt (docs/RUNTIME.md).\n\n"
                 "options (default in brackets):\n"
                 "  --config FILE        runtime.ini (required)\n"
                 "  --check-config       load and check the configuration, print a summary, exit [off]\n"
                 "  --interface IF       SocketCAN interface, or memory for the in-process bus\n"
                 "                       [the configuration's [can] interface]\n"
                 "  --timebase TB        realtime | lockstep [the configuration's [runtime] timebase]\n"
                 "  --period SECONDS     scan period, 0.001..0.020 [the configuration's [runtime] period]\n"
                 "  --cycles N           stop after N scans [0: until SIGINT/SIGTERM]\n"
                 "  --commands FILE      operator commands by cycle number [none]\n"
                 "  --stdin-commands     operator commands from stdin [off]\n"
                 "  --no-lcm             no LCM telemetry, events or commands [off: LCM on]\n"
                 "  --stats-json FILE    write the run's statistics as JSON at exit [none]\n"
                 "  --hist FILE          write the wake-up latency histogram at exit [none]\n"
                 "  --peer-log FILE      the memory peer's per-cycle log (needs --interface memory) [none]\n"
                 "  --quiet              no events or summary on stderr [off]\n"
                 "  --help               this text\n"
                 "  --version            the version\n\n"
                 "%s\n"
                 "exit status: 0 ok, 1 run-time error (CAN interface), 2 usage or configuration error\n",
                 USAGE, COMMANDS);
}

/* The options that take a value. */
static bool is_value_option(const char *a)
{
    static const char *const OPTS[] = {"--config", "--interface", "--commands", "--hist", "--peer-log",
                                       "--stats-json", "--timebase", "--period", "--cycles"};
    bool found = false;
    for (uint32_t k = 0U; k < (uint32_t)(sizeof(OPTS) / sizeof(OPTS[0])); k++) {
        if (strcmp(a, OPTS[k]) == 0) {
            found = true;
        }
    }
    return found;
}

static void print_errors(const crane_config_errors_t *errors)
{
    uint32_t k;
    const uint32_t n = (errors->count < CRANE_CFG_ERRORS_MAX) ? errors->count : CRANE_CFG_ERRORS_MAX;
    for (k = 0U; k < n; k++) { /* cppcheck-suppress knownConditionTrueFalse ; value flow assumes the zero-initialised static, the loader fills it */
        (void)fprintf(stderr, "crane-runtime: %s\n", errors->text[k]);
    }
    if (errors->count > n) { /* cppcheck-suppress knownConditionTrueFalse ; as above */
        (void)fprintf(stderr, "crane-runtime: ... %u more errors\n", (unsigned)(errors->count - n));
    }
}

int main(int argc, char **argv)
{
    int rc = 0;
    static crane_runtime_config_t cfg;
    static crane_config_errors_t errors;
    crane_exec_options_t opt;
    bool check_only = false;
    int i = 1;
    (void)memset(&opt, 0, sizeof(opt));
    opt.timebase = -1;
    while ((i < argc) && (rc == 0)) {
        const char *a = argv[i];
        const bool has_value = (i + 1) < argc;
        if ((strcmp(a, "--help") == 0) || (strcmp(a, "-h") == 0)) {
            rc = -1; /* done: help */
        } else if (strcmp(a, "--version") == 0) {
            rc = -2; /* done: version */
        } else if (strcmp(a, "--check-config") == 0) {
            check_only = true;
        } else if (strcmp(a, "--no-lcm") == 0) {
            opt.no_lcm = true;
        } else if (strcmp(a, "--stdin-commands") == 0) {
            opt.stdin_commands = true;
        } else if (strcmp(a, "--quiet") == 0) {
            opt.quiet = true;
        } else if ((strncmp(a, "--", 2) != 0) || !is_value_option(a)) {
            (void)fprintf(stderr, "crane-runtime: unknown option %s\n", a);
            rc = 2;
        } else if (!has_value) {
            (void)fprintf(stderr, "crane-runtime: %s needs a value\n", a);
            rc = 2;
        } else if (strcmp(a, "--config") == 0) {
            i++;
            opt.config_path = argv[i];
        } else if (strcmp(a, "--interface") == 0) {
            i++;
            opt.interface = argv[i];
        } else if (strcmp(a, "--commands") == 0) {
            i++;
            opt.commands_path = argv[i];
        } else if (strcmp(a, "--hist") == 0) {
            i++;
            opt.hist_path = argv[i];
        } else if (strcmp(a, "--peer-log") == 0) {
            i++;
            opt.peer_log = argv[i];
        } else if (strcmp(a, "--stats-json") == 0) {
            i++;
            opt.stats_json = argv[i];
        } else if (strcmp(a, "--timebase") == 0) {
            i++;
            if (strcmp(argv[i], "realtime") == 0) {
                opt.timebase = (int32_t)CRANE_TIMEBASE_REALTIME;
            } else if (strcmp(argv[i], "lockstep") == 0) {
                opt.timebase = (int32_t)CRANE_TIMEBASE_LOCKSTEP;
            } else {
                rc = 2;
            }
        } else if (strcmp(a, "--period") == 0) {
            char *end = NULL;
            i++;
            errno = 0;
            opt.period = strtod(argv[i], &end);
            /* cppcheck-suppress misra-c2012-22.10 ; errno is zeroed before strtod and tested right after it */
            if ((errno != 0) || (end == argv[i]) || (*end != '\0') || !(opt.period >= 0.001) || !(opt.period <= 0.020)) {
                (void)fprintf(stderr, "crane-runtime: --period %s: allowed [0.001, 0.020] s\n", argv[i]);
                rc = 2;
            }
        } else if (strcmp(a, "--cycles") == 0) {
            char *end = NULL;
            i++;
            errno = 0;
            opt.max_cycles = strtoull(argv[i], &end, 10);
            /* cppcheck-suppress misra-c2012-22.10 ; errno is zeroed before strtoull and tested right after it */
            if ((errno != 0) || (end == argv[i]) || (*end != '\0')) {
                rc = 2;
            }
        } else {
            rc = 2; /* is_value_option and this chain name the same options */
        }
        i++;
    }
    if ((rc == 0) && (opt.config_path == NULL)) {
        (void)fprintf(stderr, "crane-runtime: --config FILE is required\n");
        rc = 2;
    }
    if (rc == -1) {
        help();
        rc = 0;
    } else if (rc == -2) {
        (void)printf("crane-runtime %s\n", CRANE_VERSION);
        rc = 0;
    } else if (rc != 0) {
        usage();
    } else if (crane_config_load(opt.config_path, &cfg, &errors) != CRANE_RT_OK) {
        print_errors(&errors);
        rc = 2;
    } else if (check_only) {
        (void)printf("%s: ok (%s, period %.4f s, %s, CAN %s)\n", opt.config_path,
                     (crane_rt_machine_of(cfg.program.kind) != NULL) ? crane_rt_machine_of(cfg.program.kind)->name : "?",
                     cfg.program.period,
                     (cfg.timebase == CRANE_TIMEBASE_LOCKSTEP) ? "lockstep" : "realtime", cfg.can_interface);
    } else {
        rc = (int)crane_exec_run(&cfg, &opt);
    }
    return rc;
}
