/*
 * libFuzzer target: crane-plan's argument handling (tools/crane-plan/crane_plan_args.c) and the
 * library's validation-or-report path behind it, as crane-plan's main runs them.
 *
 * Input: the arguments after argv[0], separated by NUL bytes ("bridge\0--xk\0009" is
 * crane-plan bridge --xk 9). At most 64 arguments.
 *
 * Properties (a violation aborts: libFuzzer reports it as a crash):
 *   P1 no crash, no sanitizer report;
 *   P2 the parser returns 0 or 2; 2 comes with exactly one line "crane-plan: ..." on the error
 *      stream, 0 with nothing there;
 *   P3 after an acceptance, dt is within [1e-4, 1] and every numeric option finite; the library's
 *      limits validation and (for a fixed tc) the trajectory solve and the tick check of main either
 *      succeed or end in crane_plan_report: status 2 and again exactly one line;
 *   P4 nothing is ever written to the output stream by the parser or the reporter.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crane_plan_args.h"
#include "craneopt/planner.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define MAX_ARGS 64
#define ERRBUF 8192

#include "fuzz_check.h"

static char g_err[ERRBUF];

/* Exactly one line: "crane-plan: " + at least one character + '\n', no other newline. */
static void check_one_line(FILE *err, const char *where)
{
    CHECK(fflush(err) == 0, "flush");
    const long n = ftell(err);
    CHECK((n > 0) && (n < ERRBUF), "%s: %ld bytes on stderr", where, n);
    g_err[n] = '\0';
    CHECK(strncmp(g_err, "crane-plan: ", 12) == 0, "%s: line without the program name: %s", where, g_err);
    CHECK(n > 13, "%s: empty message", where);
    CHECK(g_err[n - 1] == '\n', "%s: line not terminated: %s", where, g_err);
    CHECK(memchr(g_err, '\n', (size_t)n - 1U) == NULL, "%s: more than one line: %s", where, g_err);
}

static void check_silent(FILE *err, const char *where)
{
    CHECK(fflush(err) == 0, "flush");
    CHECK(ftell(err) == 0, "%s: stderr written on success: %s", where, g_err);
}

static int run(int argc, char **argv)
{
    crane_plan_args_t a;
    memset(g_err, 0, sizeof g_err);
    FILE *err = fmemopen(g_err, ERRBUF - 1, "w");
    CHECK(err != NULL, "fmemopen");
    const int rc = crane_plan_parse(argc, argv, &a, err);
    CHECK((rc == 0) || (rc == CRANE_PLAN_EXIT_USAGE), "parse returned %d", rc);
    if (rc != 0) {
        check_one_line(err, "parse");
        (void)fclose(err);
        return 0;
    }
    check_silent(err, "parse");
    CHECK((a.dt >= CRANE_PLAN_DT_MIN) && (a.dt <= CRANE_PLAN_DT_MAX), "dt %g accepted", a.dt);
    crane_plan_option_t opts[CRANE_PLAN_MAX_OPTIONS];
    const size_t n = crane_plan_options(&a, opts, CRANE_PLAN_MAX_OPTIONS);
    for (size_t i = 0; i < n; i++) {
        CHECK(isfinite(*opts[i].target), "--%s = %g accepted", opts[i].name, *opts[i].target);
    }
    CHECK(isfinite(a.request.tc), "tc");
    CHECK(a.machine.harbour.g == a.request.g, "harbour g not the request's g");

    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    CHECK((a.programme == CRANE_PROGRAMME_PAPER) || (a.programme == CRANE_PROGRAMME_SMOOTH), "programme %d",
          (int)a.programme);
    crane_status_t st = crane_limits_validate(&a.machine, &a.limits, &d);
    if (st == CRANE_OK) {
        st = crane_rate_limits_validate(&a.rates, &d);
    }
    const char *stage = "parameters";
    crane_trajectory_t tr;
    if ((st == CRANE_OK) && !a.tc_auto) {
        /* main's fixed-tc path, with a coarse tick check instead of every output row */
        stage = "trajectory";
        st = crane_trajectory_solve_programme(&a.request, a.programme, &tr, &d);
        if (st == CRANE_OK) {
            crane_peaks_t peaks;
            stage = "plan";
            st = crane_plan_peaks(&a.machine, &tr, 64, &peaks, &d);
        }
        if ((st == CRANE_OK) && !a.report_violation) {
            st = crane_plan_check_rates(&a.machine, &tr, &a.limits, &a.rates, 64, NULL, &d);
        }
        if (st == CRANE_OK) {
            crane_setpoint_t sp;
            stage = "at t";
            for (int k = 0; (k <= 16) && (st == CRANE_OK); k++) {
                const double t = a.request.tc * (double)k / 16.0;
                st = crane_machine_eval(&a.machine, &tr, t, (k == 16) ? CRANE_SIDE_LEFT : CRANE_SIDE_RIGHT, &sp, &d);
            }
        }
    }
    if (st != CRANE_OK) {
        const int rrc = crane_plan_report(&a, stage, st, &d, err);
        CHECK(rrc == CRANE_PLAN_EXIT_USAGE, "report returned %d", rrc);
        check_one_line(err, stage);
    } else {
        check_silent(err, "library");
    }
    (void)fclose(err);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *buf = malloc(size + 1U);
    char *argv[MAX_ARGS + 2];
    int argc = 1;
    if (buf == NULL) {
        return 0;
    }
    memcpy(buf, data, size);
    buf[size] = '\0';
    argv[0] = "crane-plan";
    if (size > 0U) {
        size_t start = 0;
        for (size_t i = 0; (i <= size) && (argc <= MAX_ARGS); i++) {
            if (buf[i] == '\0') {
                argv[argc] = &buf[start];
                argc++;
                start = i + 1U;
            }
        }
    }
    argv[argc] = NULL;
    (void)run(argc, argv);
    free(buf);
    return 0;
}
