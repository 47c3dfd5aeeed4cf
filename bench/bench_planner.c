/*
 * bench_planner: cost of the two operations the runtime performs.
 *
 *   bench_planner solve N   N phase-entry solves (crane_trajectory_solve)
 *   bench_planner tick N    N scan-cycle ticks for the bridge (crane_machine_eval =
 *                           crane_trajectory_eval + crane_bridge_eval)
 *   bench_planner solve-smooth N, tick-smooth N   the same for the smooth programme
 *                           (crane_trajectory_solve_programme, CRANE_PROGRAMME_SMOOTH)
 *   bench_planner tick-overlap N   N bridge ticks of the smooth programme with the overlapping lift
 *   bench_planner search-overlap N N phase-entry searches of the shortest cycle with the overlapping
 *                           lift and crane.ini's obstacles (crane_plan_shortest_lift: smooth programme,
 *                           2000 check intervals, 1 ms tolerance, as crane-plan --tc auto)
 *   bench_planner solve-shape N    N smooth solves with the cost's time unit 0.8 s (crane_trajectory_solve_shape)
 *   bench_planner tick-cruise N    N bridge ticks of the smooth programme, time unit 0.8 s, cruise lift
 *   bench_planner search-cruise N  as search-overlap, with the cruise lift and the time units of
 *                           crane-plan --time-unit auto (crane_plan_shortest_shape)
 *
 * Prints "<mode> N ns_per_op" (CLOCK_MONOTONIC). Each result goes into a volatile sink so the work
 * cannot be optimised away; the inputs vary per iteration so no call can be hoisted. With N = 0 the
 * program does everything except the loop: bench/bench_planner.py runs it under callgrind with N and
 * with 0 and divides the difference by N (instructions per operation).
 */
#define _POSIX_C_SOURCE 200809L /* clock_gettime under -std=c11 */

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "craneopt/defaults.h"
#include "craneopt/planner.h"

/* the time units crane-plan --time-unit auto tries (tools/crane-plan/crane_plan_args.h) */
#include "../tools/crane-plan/crane_plan_args.h"
#define BENCH_TIME_UNITS CRANE_PLAN_TIME_UNITS

static volatile double sink;

static double now_ns(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return ((double)ts.tv_sec * 1e9) + (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        (void)fprintf(stderr, "usage: bench_planner solve|tick|solve-smooth|tick-smooth|tick-overlap|search-overlap|solve-shape|tick-cruise|search-cruise N\n");
        return 2;
    }
    char *end = NULL;
    const long n = strtol(argv[2], &end, 10);
    if ((end == argv[2]) || (*end != '\0') || (n < 0)) {
        (void)fprintf(stderr, "bench_planner: N = '%s' is not a non-negative integer\n", argv[2]);
        return 2;
    }
    crane_machine_t machine;
    crane_limits_t limits;
    crane_trajectory_request_t rq;
    crane_trajectory_t tr;
    const bool smooth = (strcmp(argv[1], "solve-smooth") == 0) || (strcmp(argv[1], "tick-smooth") == 0);
    const crane_programme_t programme = smooth ? CRANE_PROGRAMME_SMOOTH : CRANE_PROGRAMME_PAPER;
    if ((crane_default_machine(CRANE_MACHINE_BRIDGE, &machine, &limits, &rq) != CRANE_OK) ||
        (crane_trajectory_solve_programme(&rq, programme, &tr, NULL) != CRANE_OK)) {
        (void)fprintf(stderr, "bench_planner: default bridge example does not solve\n");
        return 1;
    }
    double acc = 0.0;
    double t0 = 0.0;
    double t1 = 0.0;
    if (strcmp(argv[1], "solve-smooth") == 0) {
        t0 = now_ns();
        for (long i = 0; i < n; i++) {
            rq.tc = 20.0 + (1e-3 * (double)(i & 1023));
            if (crane_trajectory_solve_programme(&rq, CRANE_PROGRAMME_SMOOTH, &tr, NULL) != CRANE_OK) {
                return 1;
            }
            acc += tr.c1;
        }
        t1 = now_ns();
    } else if (strcmp(argv[1], "solve") == 0) {
        t0 = now_ns();
        for (long i = 0; i < n; i++) {
            rq.tc = 20.0 + (1e-3 * (double)(i & 1023)); /* a different system every time */
            if (crane_trajectory_solve(&rq, &tr, NULL) != CRANE_OK) {
                return 1;
            }
            acc += tr.c1;
        }
        t1 = now_ns();
    } else if (strcmp(argv[1], "search-overlap") == 0) {
        crane_obstacles_t obstacles;
        crane_lift_result_t res;
        (void)crane_default_obstacles(CRANE_MACHINE_BRIDGE, &obstacles);
        t0 = now_ns();
        for (long i = 0; i < n; i++) {
            rq.xk = 9.0 + (1e-3 * (double)(i & 7));
            if (crane_plan_shortest_lift(&machine, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_OVERLAP, &limits, NULL,
                                         &obstacles, 2.0, 120.0, 1e-3, 2000, &res, NULL) != CRANE_OK) {
                return 1;
            }
            acc += res.result.tc;
        }
        t1 = now_ns();
    } else if (strcmp(argv[1], "solve-shape") == 0) {
        const crane_shape_t shape = {0.8, 0.0};
        t0 = now_ns();
        for (long i = 0; i < n; i++) {
            rq.tc = 20.0 + (1e-3 * (double)(i & 1023));
            if (crane_trajectory_solve_shape(&rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_PAPER, 0.5, &shape, &tr, NULL) != CRANE_OK) {
                return 1;
            }
            acc += tr.c1;
        }
        t1 = now_ns();
    } else if (strcmp(argv[1], "search-cruise") == 0) {
        crane_obstacles_t obstacles;
        crane_lift_result_t res;
        const crane_shape_options_t options = {BENCH_TIME_UNITS, 0.0};
        (void)crane_default_obstacles(CRANE_MACHINE_BRIDGE, &obstacles);
        t0 = now_ns();
        for (long i = 0; i < n; i++) {
            rq.xk = 9.0 + (1e-3 * (double)(i & 7));
            if (crane_plan_shortest_shape(&machine, &rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_CRUISE, &limits, NULL,
                                          &obstacles, &options, 2.0, 120.0, 1e-3, 2000, &res, NULL) != CRANE_OK) {
                return 1;
            }
            acc += res.result.tc;
        }
        t1 = now_ns();
    } else if (strcmp(argv[1], "tick-cruise") == 0) {
        crane_setpoint_t sp;
        const crane_shape_t shape = {0.8, 0.33125};
        rq.tc = 9.33;
        if (crane_trajectory_solve_shape(&rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_CRUISE, 0.675, &shape, &tr, NULL) != CRANE_OK) {
            return 1;
        }
        const double dt = rq.tc / 4096.0;
        t0 = now_ns();
        for (long i = 0; i < n; i++) {
            const double t = dt * (double)(i & 4095);
            if (crane_machine_eval(&machine, &tr, t, CRANE_SIDE_RIGHT, &sp, NULL) != CRANE_OK) {
                return 1;
            }
            acc += sp.bridge.Fd;
        }
        t1 = now_ns();
    } else if (strcmp(argv[1], "tick-overlap") == 0) {
        crane_setpoint_t sp;
        rq.tc = 11.32;
        if (crane_trajectory_solve_lift(&rq, CRANE_PROGRAMME_SMOOTH, CRANE_LIFT_OVERLAP, 0.875, &tr, NULL) != CRANE_OK) {
            return 1;
        }
        const double dt = rq.tc / 4096.0;
        t0 = now_ns();
        for (long i = 0; i < n; i++) {
            const double t = dt * (double)(i & 4095);
            if (crane_machine_eval(&machine, &tr, t, CRANE_SIDE_RIGHT, &sp, NULL) != CRANE_OK) {
                return 1;
            }
            acc += sp.bridge.Fd;
        }
        t1 = now_ns();
    } else if ((strcmp(argv[1], "tick") == 0) || (strcmp(argv[1], "tick-smooth") == 0)) {
        crane_setpoint_t sp;
        const double dt = rq.tc / 4096.0;
        t0 = now_ns();
        for (long i = 0; i < n; i++) {
            const double t = dt * (double)(i & 4095); /* sweeps the transfer, both halves */
            if (crane_machine_eval(&machine, &tr, t, CRANE_SIDE_RIGHT, &sp, NULL) != CRANE_OK) {
                return 1;
            }
            acc += sp.bridge.Fd;
        }
        t1 = now_ns();
    } else {
        (void)fprintf(stderr, "bench_planner: unknown mode '%s' (solve, tick, solve-smooth, tick-smooth, tick-overlap, search-overlap, solve-shape, tick-cruise, search-cruise)\n", argv[1]);
        return 2;
    }
    sink = acc;
    (void)printf("%s %ld %.3f\n", argv[1], n, (n > 0) ? ((t1 - t0) / (double)n) : 0.0);
    return 0;
}
