/*
 * crane-scan-cost - runs the scan program (crane_runtime_scan) through automatic cycles of one
 * machine against a perfect plant (every axis where the program's reference put it), for the
 * per-scan cost in docs/DEPLOYMENT.md. Under callgrind every crane_program_step is its own dump,
 * labelled with the phase it ran in and whether it planned a phase:
 *
 *   valgrind --tool=callgrind --callgrind-out-file=DIR/cg.out \
 *       build/bin/crane-scan-cost --machine bridge --feedback on
 *   python3 deploy/scan_cost/scan_cost_report.py DIR
 *
 * Without valgrind it just runs (a smoke test of the cycle). The configuration is the shipped
 * config/runtime.ini and config/crane.ini, with [machine] kind and [control] feedback replaced.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <valgrind/callgrind.h>

#include "craneruntime/config.h"
#include "craneruntime/program.h"
#include "perfect_plant.h"

#define TEXT_MAX 65536U

static crane_runtime_config_t g_cfg;
static crane_config_errors_t g_err;
static crane_program_t g_prog;
static char g_runtime_text[TEXT_MAX];
static char g_crane_text[TEXT_MAX];

static int read_text(const char *path, char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    size_t n = 0U;
    if (f == NULL) {
        return -1;
    }
    n = fread(buf, 1U, cap - 1U, f);
    buf[n] = '\0';
    (void)fclose(f);
    return (n < (cap - 1U)) ? 0 : -1;
}

/* Replaces the value of "key = ..." (first occurrence at a line start) in text. */
static int set_key(char *text, const char *key, const char *value)
{
    char *p = text;
    const size_t kl = strlen(key);
    while (p != NULL) {
        if ((strncmp(p, key, kl) == 0) && ((p[kl] == ' ') || (p[kl] == '='))) {
            char *eol = strchr(p, '\n');
            char tail[TEXT_MAX];
            (void)snprintf(tail, sizeof(tail), "%s", (eol != NULL) ? eol : "");
            (void)snprintf(p, TEXT_MAX - (size_t)(p - text), "%s = %s%s", key, value, tail);
            return 0;
        }
        p = strchr(p, '\n');
        if (p != NULL) {
            p++;
        }
    }
    return -1;
}

int main(int argc, char **argv)
{
    const char *machine = "bridge";
    const char *feedback = NULL;
    const char *dir = CRANE_SOURCE_DIR "/config";
    uint32_t cycles = 1U;
    char path[512];
    crane_program_inputs_t in;
    crane_program_outputs_t out;
    crane_diag_t diag = {NULL, 0.0, 0.0, 0.0};
    uint32_t done = 0U;
    uint64_t k;
    for (int i = 1; i < argc; i++) {
        if ((strcmp(argv[i], "--machine") == 0) && ((i + 1) < argc)) {
            machine = argv[++i];
        } else if ((strcmp(argv[i], "--feedback") == 0) && ((i + 1) < argc)) {
            feedback = argv[++i];
        } else if ((strcmp(argv[i], "--config-dir") == 0) && ((i + 1) < argc)) {
            dir = argv[++i];
        } else if ((strcmp(argv[i], "--cycles") == 0) && ((i + 1) < argc)) {
            cycles = (uint32_t)strtoul(argv[++i], NULL, 10);
        } else {
            (void)fprintf(stderr, "usage: crane-scan-cost [--machine bridge|harbour] [--feedback on|off] "
                                  "[--cycles N] [--config-dir DIR]\n");
            return 2;
        }
    }
    (void)snprintf(path, sizeof(path), "%s/runtime.ini", dir);
    if (read_text(path, g_runtime_text, TEXT_MAX) != 0) {
        (void)fprintf(stderr, "crane-scan-cost: cannot read %s\n", path);
        return 2;
    }
    (void)snprintf(path, sizeof(path), "%s/crane.ini", dir);
    if ((read_text(path, g_crane_text, TEXT_MAX) != 0) || (set_key(g_runtime_text, "kind", machine) != 0) ||
        ((feedback != NULL) && (set_key(g_runtime_text, "feedback", feedback) != 0))) {
        (void)fprintf(stderr, "crane-scan-cost: cannot read %s or set kind / feedback\n", path);
        return 2;
    }
    if (crane_config_load_strings(g_runtime_text, g_crane_text, &g_cfg, &g_err) != CRANE_RT_OK) {
        (void)fprintf(stderr, "crane-scan-cost: configuration: %s\n", (g_err.count > 0U) ? g_err.text[0] : "?");
        return 2;
    }
    if (crane_program_init(&g_prog, &g_cfg.program, &diag) != CRANE_RT_OK) {
        (void)fprintf(stderr, "crane-scan-cost: %s = %g, allowed [%g, %g]\n", (diag.field != NULL) ? diag.field : "?",
                      diag.value, diag.min, diag.max);
        return 2;
    }
    (void)memset(&in, 0, sizeof(in));
    if (crane_plant_rest_pose(&g_cfg.program, &in) != CRANE_OK) {
        (void)fprintf(stderr, "crane-scan-cost: no start pose for this machine\n");
        return 2;
    }
    for (k = 0U; (k < 1000000U) && (done < cycles); k++) {
        const crane_phase_t before = g_prog.phase;
        char label[64];
        crane_plant_inputs(&g_prog, &in);
        CALLGRIND_ZERO_STATS;
        (void)crane_program_step(&g_prog, &in, &out);
        /* label: the phase the scan ran in, "+entry" when it solved a phase's plan */
        (void)snprintf(label, sizeof(label), "scan %s%s", crane_phase_name(before),
                       (out.event.phase_changed && ((out.event.to == CRANE_PHASE_TRANSFER_TO_HOPPER) ||
                                                    (out.event.to == CRANE_PHASE_RETURN_TO_VESSEL))) ? "+entry" : "");
        CALLGRIND_DUMP_STATS_AT(label);
        if (out.event.rejected || (g_prog.cause != CRANE_CAUSE_NONE)) {
            (void)fprintf(stderr, "crane-scan-cost: cycle %llu: %s (%s)\n", (unsigned long long)k, out.event.text,
                          crane_cause_name(g_prog.cause));
            return 1;
        }
        if (out.event.phase_changed && (out.event.to == CRANE_PHASE_WAIT_HANDOVER)) {
            done++;
        }
    }
    (void)printf("crane-scan-cost: %s, %u automatic cycle(s), %llu scans, phase %s\n", g_prog.machine->name,
                 (unsigned)done, (unsigned long long)k, crane_phase_name(g_prog.phase));
    return (done == cycles) ? 0 : 1;
}
