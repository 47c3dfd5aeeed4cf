/*
 * The planning state and [cycle] lift = overlap (craneruntime/plan.h, docs/RUNTIME.md "Planning
 * state"): the incremental search finds the one-shot search's tc and plan, bit for bit; every step
 * keeps the per-scan budget (evaluations counted by a descriptor that wraps the machine's); the
 * overlap lift's plan, sampled on a fine grid with its sway, clears every obstacle of crane.ini by
 * the margin and passes every check of a phase entry; a bad obstacle is refused naming its key; lift =
 * cruise with the smooth programme's time units finds a shorter cycle than overlap, as safely.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "craneruntime/config.h"
#include "craneruntime/plan.h"
#include "craneruntime/program.h"
#include "../../tools/crane-plan/crane_plan_args.h" /* CRANE_PLAN_TIME_UNITS: crane-plan's list */

#include "shipped_text.h"

static crane_runtime_config_t RCFG;
static crane_config_errors_t RERR;
static char RUNTIME_TEXT[TEXT_MAX];
static char CRANE_TEXT[TEXT_MAX];
static char EDITED[TEXT_MAX];
static char EDITED_CRANE[TEXT_MAX];

/* The shipped runtime.ini with kind, programme, lift and both tcs set; crane: the crane.ini text. The
 * end points are the tests' own, clear of crane.ini's obstacles by their margin (nearer the coaming
 * than the shipped ones, which test_shipped_end_points_clear loads). */
static crane_rt_status_t load_with(const char *kind, const char *programme, const char *lift, const char *tc,
                                   const char *crane)
{
    const char *cycle = strstr(RUNTIME_TEXT, "[cycle]\n");
    const char *safety = strstr(RUNTIME_TEXT, "[safety]\n");
    const char *runtime = strstr(RUNTIME_TEXT, "[runtime]");
    assert_non_null(cycle);
    assert_non_null(safety);
    assert_non_null(runtime);
    (void)snprintf(EDITED, sizeof(EDITED),
                   "[machine]\nkind = %s\ncrane = crane.ini\n%.*s[cycle]\nend_x0 = 0.0\nend_z0 = 0.0\n"
                   "end_x1 = 0.0\nend_z1 = -0.4\nend_x2 = -1.0\nend_z2 = -2.0\ntransfer_tc = %s\nreturn_tc = %s\n"
                   "programme = %s\nlift = %s\nempty_grab_mass = 5000.0\n%s",
                   kind, (int)(cycle - runtime), runtime, tc, tc, programme, lift, safety);
    const crane_rt_status_t st = crane_config_load_strings(EDITED, crane, &RCFG, &RERR);
    if ((st != CRANE_RT_OK) && (RERR.count > 0U)) {
        print_message("load: %s\n", RERR.text[0]);
    }
    return st;
}

static crane_rt_status_t load(const char *kind, const char *programme, const char *lift, const char *tc)
{
    return load_with(kind, programme, lift, tc, CRANE_TEXT);
}

/* Counts the law's evaluations (the tick checks) of each step. */
static const crane_rt_machine_t *COUNTED;
static uint32_t EVALS;
static crane_status_t counting_eval(const crane_program_config_t *cfg, const crane_machine_t *params,
                                    const crane_rt_plan_t *plan, double t, crane_program_outputs_t *out,
                                    crane_fb_ref_t *ref)
{
    EVALS++;
    return COUNTED->eval(cfg, params, plan, t, out, ref);
}

static crane_rt_law_t LAW;
static crane_rt_plan_search_t SEARCH;

/* The transfer from (0, 0) planned by the planning state; every step within the budget. */
static crane_rt_plan_state_t plan_stepwise(const crane_program_config_t *c, double tc, crane_rt_plan_t *plan,
                                           uint32_t *steps)
{
    crane_rt_machine_t m = *crane_rt_machine_of(c->kind);
    crane_rt_supervision_t sv;
    crane_program_outputs_t last;
    const crane_rt_phase_request_t rq = {CRANE_DIRECTION_TO_HOPPER, 0.0, 0.0, c->hopper_x, c->hopper_z, tc, true};
    crane_rt_plan_state_t st = CRANE_RT_PLAN_RUNNING;
    COUNTED = crane_rt_machine_of(c->kind);
    m.eval = &counting_eval;
    (void)memset(&sv, 0, sizeof(sv));
    (void)memset(&last, 0, sizeof(last));
    assert_int_equal(crane_rt_plan_begin(&SEARCH, &c->transfer_machine, &last, &rq), CRANE_RT_OK);
    *steps = 0U;
    while (st == CRANE_RT_PLAN_RUNNING) {
        EVALS = 0U;
        st = crane_rt_plan_step(&SEARCH, c, &m, &sv, plan, &LAW);
        (*steps)++;
        /* the per-scan budget: one kind of work, at most CRANE_RT_PLAN_STEP_TICKS evaluations of the law */
        assert_true(EVALS <= CRANE_RT_PLAN_STEP_TICKS);
        assert_true(SEARCH.step_ticks == EVALS);
        assert_true(SEARCH.step_solves <= CRANE_RT_PLAN_STEP_SOLVES);
        assert_true(SEARCH.step_grids <= 1U);
        assert_true((SEARCH.step_grids == 0U) || ((EVALS == 0U) && (SEARCH.step_solves <= ((c->lift != CRANE_LIFT_PAPER) ? 1U : 0U))));
        assert_true(*steps < 100000U);
    }
    assert_true(SEARCH.checks <= CRANE_RT_TC_AUTO_CHECKS);
    assert_true(SEARCH.candidates <= (CRANE_RT_TC_AUTO_CHECKS * CRANE_RT_LIFT_WINDOWS * CRANE_RT_TIME_UNITS_COUNT));
    return st;
}

/* Field by field (a struct's padding is not its value), each bit for bit. */
static void same_traj(const crane_trajectory_t *a, const crane_trajectory_t *b)
{
    const double fa[15] = {a->request.x0, a->request.z0, a->request.xk, a->request.zk, a->request.tc, a->request.g,
                           a->half, a->c1, a->c3, a->wr, a->wi, a->e2aT, a->d, a->e2T, a->lift_end};
    const double fb[15] = {b->request.x0, b->request.z0, b->request.xk, b->request.zk, b->request.tc, b->request.g,
                           b->half, b->c1, b->c3, b->wr, b->wi, b->e2aT, b->d, b->e2T, b->lift_end};
    assert_memory_equal(fa, fb, sizeof(fa));
    assert_int_equal(a->request.direction, b->request.direction);
    assert_int_equal(a->programme, b->programme);
    assert_int_equal(a->lift, b->lift);
    assert_true((a->unit_inv == b->unit_inv) && (a->half_unit == b->half_unit) && (a->blend == b->blend) &&
                (a->cruise_speed == b->cruise_speed));
}

/* tc = auto with lift = paper: the incremental search gives the one-shot search's plan, bit for bit. */
static void same_as_one_shot(const char *kind, const char *programme)
{
    crane_rt_supervision_t sv;
    crane_program_outputs_t last;
    crane_rt_plan_t one;
    crane_rt_plan_t inc;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    int32_t detail = -1;
    uint32_t checks = 0U;
    uint32_t steps = 0U;
    const crane_program_config_t *c = &RCFG.program;
    crane_rt_phase_request_t rq;
    assert_int_equal(load(kind, programme, "paper", "auto"), CRANE_RT_OK);
    rq = (crane_rt_phase_request_t){CRANE_DIRECTION_TO_HOPPER, 0.0, 0.0, c->hopper_x, c->hopper_z, CRANE_RT_TC_AUTO,
                                    true};
    (void)memset(&sv, 0, sizeof(sv));
    (void)memset(&last, 0, sizeof(last));
    (void)memset(&one, 0, sizeof(one));
    (void)memset(&inc, 0, sizeof(inc));
    assert_int_equal(crane_rt_plan_shortest(c, crane_rt_machine_of(c->kind), &c->transfer_machine, &sv, &last, &rq,
                                            &one, &checks, &d, &detail),
                     CRANE_RT_OK);
    assert_int_equal(plan_stepwise(c, CRANE_RT_TC_AUTO, &inc, &steps), CRANE_RT_PLAN_DONE);
    assert_true(inc.traj.request.tc == one.traj.request.tc);
    same_traj(&inc.traj, &one.traj);
    assert_int_equal(SEARCH.checks, checks);
    assert_int_equal(SEARCH.state, CRANE_RT_PLAN_IDLE);
    assert_true(steps > checks); /* spread over scans: at least one per candidate, plus the finish */
    print_message("%s %s: tc %.2f s, %u tc values, %u steps (scans)\n", kind, programme, one.traj.request.tc,
                  (unsigned)checks, (unsigned)steps);
}

static void test_same_bridge_paper(void **state)
{
    (void)state;
    same_as_one_shot("bridge", "paper");
}

static void test_same_bridge_smooth(void **state)
{
    (void)state;
    same_as_one_shot("bridge", "smooth");
}

static void test_same_harbour_paper(void **state)
{
    (void)state;
    same_as_one_shot("harbour", "paper");
}

static void test_same_harbour_smooth(void **state)
{
    (void)state;
    same_as_one_shot("harbour", "smooth");
}

/* The smallest clearance of the plan's payload path (the rope end, sway included) over n samples of
 * [0, tc] and the rest points, by crane.ini's obstacles; *where the time. */
static double sampled_clearance(const crane_rt_plan_t *plan, const crane_obstacles_t *obs, uint32_t n, double *where)
{
    double worst = INFINITY;
    uint32_t k;
    for (k = 0U; k <= n; k++) {
        const double t = plan->traj.request.tc * ((double)k / (double)n);
        crane_payload_state_t s;
        double c;
        assert_int_equal(crane_trajectory_eval(&plan->traj, t, CRANE_SIDE_RIGHT, &s, NULL), CRANE_OK);
        c = crane_obstacles_clearance(obs, s.x[0], s.z[0], NULL);
        if (c < worst) {
            worst = c;
            *where = t;
        }
    }
    return worst;
}

/* lift = overlap: the plan found (auto and the fixed tc of the shipped file) clears the obstacles on a
 * grid 10 times finer than lib's check, passes a phase entry's every check at its own tc (the tick
 * grid at the scan period: drive and rate limits, DBC ranges; lib's grid: sway, reach), and the
 * shortest tc is not longer than the paper lift's at the same limits. */
static void overlap(const char *kind, const char *programme)
{
    static const char *const TC[2] = {"auto", "20.0"};
    uint32_t i;
    for (i = 0U; i < 2U; i++) {
        crane_rt_plan_t plan;
        crane_rt_plan_t again;
        crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
        uint32_t steps = 0U;
        double where = 0.0;
        double clearance;
        crane_rt_supervision_t sv;
        crane_program_outputs_t last;
        int32_t detail = -1;
        crane_rt_phase_request_t rq;
        crane_program_config_t c;
        assert_int_equal(load(kind, programme, "overlap", TC[i]), CRANE_RT_OK);
        c = RCFG.program;
        assert_true(c.lift == CRANE_LIFT_OVERLAP);
        assert_true(c.obstacles.count == 2);
        assert_int_equal(plan_stepwise(&c, (i == 0U) ? CRANE_RT_TC_AUTO : 20.0, &plan, &steps), CRANE_RT_PLAN_DONE);
        clearance = sampled_clearance(&plan, &c.obstacles, 20000U, &where);
        print_message("%s %s overlap, tc %s: tc %.2f s, lift %s, window end %.3f s, clearance %.4f m at %.3f s, "
                      "%u steps\n", kind, programme, TC[i], plan.traj.request.tc,
                      (plan.traj.lift == CRANE_LIFT_OVERLAP) ? "overlap" : "paper", plan.traj.lift_end, clearance,
                      where, (unsigned)steps);
        assert_true(clearance >= 0.0);
        /* the phase entry's checks at the tc found, with the configured (unscaled) limits */
        rq = (crane_rt_phase_request_t){CRANE_DIRECTION_TO_HOPPER, 0.0, 0.0, c.hopper_x, c.hopper_z,
                                        plan.traj.request.tc, true};
        (void)memset(&sv, 0, sizeof(sv));
        (void)memset(&last, 0, sizeof(last));
        assert_int_equal(crane_rt_plan_phase(&c, crane_rt_machine_of(c.kind), &c.transfer_machine, &sv, &last, &rq,
                                             &again, &LAW, &d, &detail),
                         CRANE_RT_OK);
        if (i == 0U) {
            /* the paper lift is the first window of every tc: overlap's tc is never the longer one
             * (the paper lift alone at the same obstacles: lift = overlap with its first window only
             * is what lift = paper plans when it clears them) */
            crane_rt_plan_t paper;
            uint32_t s2 = 0U;
            assert_int_equal(load(kind, programme, "paper", "auto"), CRANE_RT_OK);
            assert_int_equal(plan_stepwise(&RCFG.program, CRANE_RT_TC_AUTO, &paper, &s2), CRANE_RT_PLAN_DONE);
            print_message("  lift = paper, no obstacles: tc %.2f s\n", paper.traj.request.tc);
            if (sampled_clearance(&paper, &c.obstacles, 20000U, &where) >= 0.0) {
                assert_true(plan.traj.request.tc <= paper.traj.request.tc);
            }
        }
    }
}

static void test_overlap_bridge_smooth(void **state)
{
    (void)state;
    overlap("bridge", "smooth");
}

static void test_overlap_harbour_smooth(void **state)
{
    (void)state;
    overlap("harbour", "smooth");
}

/* A start point inside an obstacle: every window fails, the refusal names lib's field. */
static void test_overlap_start_covered(void **state)
{
    crane_rt_supervision_t sv;
    crane_program_outputs_t last;
    crane_rt_plan_t plan;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    int32_t detail = -1;
    crane_rt_phase_request_t rq;
    const crane_program_config_t *c = &RCFG.program;
    (void)state;
    assert_int_equal(load("bridge", "smooth", "overlap", "auto"), CRANE_RT_OK);
    /* the coaming spans x 2.0 .. 2.6, z -4.0 .. -1.6: a start in the middle of its wall */
    rq = (crane_rt_phase_request_t){CRANE_DIRECTION_TO_HOPPER, 2.3, -3.0, c->hopper_x, c->hopper_z, 20.0, true};
    (void)memset(&sv, 0, sizeof(sv));
    (void)memset(&last, 0, sizeof(last));
    assert_int_equal(crane_rt_plan_phase(c, crane_rt_machine_of(c->kind), &c->transfer_machine, &sv, &last, &rq,
                                         &plan, &LAW, &d, &detail),
                     CRANE_RT_E_PLAN);
    assert_non_null(d.field);
    print_message("start in the coaming: %s = %g [%g, %g]\n", d.field, d.value, d.min, d.max);
    assert_non_null(strstr(d.field, "covers_start"));
}

/* crane.ini with the bridge's coaming line replaced. */
static crane_rt_status_t load_coaming(const char *coaming)
{
    const char *at = strstr(CRANE_TEXT, "\ncoaming = ");
    const char *eol;
    assert_non_null(at);
    eol = strchr(&at[1], '\n');
    assert_non_null(eol);
    (void)snprintf(EDITED_CRANE, sizeof(EDITED_CRANE), "%.*s\ncoaming = %s%s", (int)(at - CRANE_TEXT), CRANE_TEXT,
                   coaming, eol);
    return load_with("bridge", "smooth", "overlap", "auto", EDITED_CRANE);
}

static void expect_refused(const char *coaming, const char *what)
{
    assert_int_equal(load_coaming(coaming), CRANE_RT_E_CONFIG);
    print_message("coaming = %s: %s\n", coaming, RERR.text[0]);
    assert_non_null(strstr(RERR.text[0], "[bridge.obstacles] coaming"));
    assert_non_null(strstr(RERR.text[0], what));
}

/* The shipped runtime.ini, its own end points included, with [cycle] lift = cruise (and the tcs it
 * ships), on the shipped crane.ini: accepted for both machines. The reason, checked test-side: every
 * end point lies at least `clearance` from the coaming (distance from a point to the rectangle
 * spanned by the polygon's vertices, which is the coaming's shape). The coaming as shipped before
 * (inner face at x = 1.0, 1.0 m from the dig points at x = 0) is refused naming covers_start (an
 * end point is the start of the next transfer). */
static crane_rt_status_t load_shipped_cruise(const char *kind, const char *crane)
{
    char *at;
    (void)snprintf(EDITED, sizeof(EDITED), "%s", RUNTIME_TEXT);
    at = strstr(EDITED, "\nlift = paper");
    assert_non_null(at);
    (void)memcpy(&at[8], "cruise", 6U); /* "paper " -> "cruise": the line keeps its length */
    at = strstr(EDITED, "\nkind = bridge");
    assert_non_null(at);
    if (strcmp(kind, "harbour") == 0) {
        (void)memcpy(&at[8], "harbour", 7U); /* "bridge " -> "harbour" */
    }
    {
        const crane_rt_status_t st = crane_config_load_strings(EDITED, crane, &RCFG, &RERR);
        if ((st != CRANE_RT_OK) && (RERR.count > 0U)) {
            print_message("load: %s\n", RERR.text[0]);
        }
        return st;
    }
}

static double rect_distance(const crane_obstacles_t *o, uint32_t k, double x, double z)
{
    double x0 = 1e30;
    double x1 = -1e30;
    double z0 = 1e30;
    double z1 = -1e30;
    int32_t i;
    for (i = 0; i < o->polygon[k].count; i++) {
        x0 = fmin(x0, o->polygon[k].x[i]);
        x1 = fmax(x1, o->polygon[k].x[i]);
        z0 = fmin(z0, o->polygon[k].z[i]);
        z1 = fmax(z1, o->polygon[k].z[i]);
    }
    {
        const double dx = fmax(fmax(x0 - x, 0.0), x - x1);
        const double dz = fmax(fmax(z0 - z, 0.0), z - z1);
        return sqrt((dx * dx) + (dz * dz));
    }
}

static void test_shipped_end_points_clear(void **state)
{
    static const char *const kinds[2] = {"bridge", "harbour"};
    uint32_t m;
    (void)state;
    for (m = 0U; m < 2U; m++) {
        const crane_program_config_t *c = &RCFG.program;
        uint32_t e;
        assert_int_equal(load_shipped_cruise(kinds[m], CRANE_TEXT), CRANE_RT_OK);
        assert_true(c->lift == CRANE_LIFT_CRUISE);
        assert_true(c->obstacles.count >= 1);
        for (e = 0U; e < CRANE_END_POINTS; e++) {
            const double d = rect_distance(&c->obstacles, 0U, c->end_x[e], c->end_z[e]); /* [0]: the coaming */
            print_message("%s end point %u (%g, %g): %.3f m from the coaming, clearance %g m\n", kinds[m], e,
                          c->end_x[e], c->end_z[e], d, c->obstacles.clearance);
            assert_true(d >= c->obstacles.clearance);
        }
    }
    {
        const char *at = strstr(CRANE_TEXT, "\ncoaming = ");
        const char *eol;
        assert_non_null(at);
        eol = strchr(&at[1], '\n');
        assert_non_null(eol);
        (void)snprintf(EDITED_CRANE, sizeof(EDITED_CRANE), "%.*s\ncoaming = %s%s", (int)(at - CRANE_TEXT),
                       CRANE_TEXT, "\"1.0 -4.0, 1.6 -4.0, 1.6 -1.6, 1.0 -1.6, 1.0 -4.0\"", eol);
        assert_int_equal(load_shipped_cruise("bridge", EDITED_CRANE), CRANE_RT_E_CONFIG);
        assert_non_null(strstr(RERR.text[0], "covers_")); /* an end point is the start of the next transfer */
    }
}

/* Bad obstacles are refused with lift = overlap, each naming the key, lib's field and the limit;
 * lift = paper does not read them (its behaviour does not depend on them). */
static void test_bad_obstacles(void **state)
{
    (void)state;
    expect_refused("\"1.0 -4.0, 1.6 -4.0, 1.6 -1.6, 1.0 -1.6\"", "closed");
    expect_refused("\"1.0 -4.0, 1.6 -1.6, 1.6 -4.0, 1.0 -1.6, 1.0 -4.0\"", "self_intersecting");
    expect_refused("\"-1.0 -1.0, 1.0 -1.0, 1.0 1.0, -1.0 1.0, -1.0 -1.0\"", "covers_");
    expect_refused("\"1.0 -4.0, 1.6, 1.6 -1.6, 1.0 -4.0\"", "'x z'");
    expect_refused("\"0 0, 1 0, 2 0, 3 0, 4 0, 5 0, 6 0, 7 0, 8 0, 0 0\"", "at most 9");
    assert_int_equal(load_coaming("\"1.0 -4.0, 1.6 -4.0, 1.6 -1.6, 1.0 -4.0\""), CRANE_RT_OK); /* a triangle */
    assert_int_equal(load_coaming(""), CRANE_RT_OK);
    assert_true(RCFG.program.obstacles.count == 1);
    (void)snprintf(EDITED_CRANE, sizeof(EDITED_CRANE), "%s", CRANE_TEXT);
    {
        char *at = strstr(EDITED_CRANE, "\ncoaming = ");
        assert_non_null(at);
        at[10] = '#'; /* "coaming = #...": not a polygon */
    }
    assert_int_equal(load_with("bridge", "smooth", "paper", "auto", EDITED_CRANE), CRANE_RT_OK);
    assert_int_equal(load_with("bridge", "smooth", "overlap", "auto", EDITED_CRANE), CRANE_RT_E_CONFIG);
    /* the key's choices */
    assert_int_equal(load("bridge", "smooth", "sideways", "auto"), CRANE_RT_E_CONFIG);
    assert_non_null(strstr(RERR.text[0], "lift"));
}

/*
 * lift = cruise, programme = smooth, tc = auto, time_unit = auto (the shortest cycle of issue 13), at the
 * shipped scan period: the step-by-step search (every step within the budget) gives the one-shot
 * search's plan bit for bit; the plan, sampled 10 times finer than lib's grid with its sway, clears
 * crane.ini's obstacles by their margin; it passes a phase entry's every check at its own tc with the
 * unscaled limits; and it is shorter than lift = overlap's shortest at the same checks.
 */
static void cruise(const char *kind)
{
    crane_rt_plan_t plan;
    crane_rt_plan_t one;
    crane_rt_plan_t again;
    crane_rt_plan_t over;
    crane_diag_t d = {NULL, 0.0, 0.0, 0.0};
    uint32_t steps = 0U;
    uint32_t s2 = 0U;
    double where = 0.0;
    double clearance;
    crane_rt_supervision_t sv;
    crane_program_outputs_t last;
    int32_t detail = -1;
    crane_rt_phase_request_t rq;
    crane_program_config_t c;
    assert_int_equal(load(kind, "smooth", "cruise\ntime_unit = auto", "auto"), CRANE_RT_OK);
    c = RCFG.program;
    assert_true((c.lift == CRANE_LIFT_CRUISE) && (c.time_unit == CRANE_RT_TIME_UNIT_AUTO));
    assert_true(c.obstacles.count == 2);
    assert_true(crane_rt_plan_incremental(&c, CRANE_RT_TC_AUTO) && crane_rt_plan_incremental(&c, 20.0));
    assert_int_equal(plan_stepwise(&c, CRANE_RT_TC_AUTO, &plan, &steps), CRANE_RT_PLAN_DONE);
    assert_true(SEARCH.unit == CRANE_RT_TIME_UNITS_COUNT); /* every unit searched */
    /* the one-shot search (tools, tests): the same plan */
    rq = (crane_rt_phase_request_t){CRANE_DIRECTION_TO_HOPPER, 0.0, 0.0, c.hopper_x, c.hopper_z, CRANE_RT_TC_AUTO,
                                    true};
    (void)memset(&sv, 0, sizeof(sv));
    (void)memset(&last, 0, sizeof(last));
    assert_int_equal(crane_rt_plan_phase(&c, crane_rt_machine_of(c.kind), &c.transfer_machine, &sv, &last, &rq, &one,
                                         &LAW, &d, &detail),
                     CRANE_RT_OK);
    same_traj(&plan.traj, &one.traj);
    clearance = sampled_clearance(&plan, &c.obstacles, 20000U, &where);
    print_message("%s smooth cruise, tc auto, time_unit auto, period %.3f s: tc %.2f s, lift %s, window end %.3f s, "
                  "time unit %.2f s, blend %.3f, cruise %.3f m/s, clearance %.4f m at %.3f s, %u steps\n",
                  kind, c.period, plan.traj.request.tc, (plan.traj.lift == CRANE_LIFT_CRUISE) ? "cruise" : "paper",
                  plan.traj.lift_end, 1.0 / plan.traj.unit_inv, plan.traj.blend / plan.traj.lift_end,
                  plan.traj.cruise_speed, clearance, where, (unsigned)steps);
    assert_true(clearance >= 0.0);
    assert_true(plan.traj.lift == CRANE_LIFT_CRUISE);
    /* a phase entry at the tc found, the configured limits: the explicit tc plans (the same unit wins) */
    rq.tc = plan.traj.request.tc;
    assert_int_equal(crane_rt_plan_phase(&c, crane_rt_machine_of(c.kind), &c.transfer_machine, &sv, &last, &rq,
                                         &again, &LAW, &d, &detail),
                     CRANE_RT_OK);
    assert_true(again.traj.request.tc == plan.traj.request.tc);
    /* lift = overlap at the same checks: the cruise cycle is the shorter */
    assert_int_equal(load(kind, "smooth", "overlap", "auto"), CRANE_RT_OK);
    assert_int_equal(plan_stepwise(&RCFG.program, CRANE_RT_TC_AUTO, &over, &s2), CRANE_RT_PLAN_DONE);
    print_message("  lift = overlap: tc %.2f s (cruise %.2f s)\n", over.traj.request.tc, plan.traj.request.tc);
    assert_true(plan.traj.request.tc < over.traj.request.tc);
}

static void test_cruise_bridge(void **state)
{
    (void)state;
    cruise("bridge");
}

static void test_cruise_harbour(void **state)
{
    (void)state;
    cruise("harbour");
}

/* One time unit with the cruise lift: the plan has that unit; the units list is crane-plan's; the
 * time unit is the smooth programme's only, and in its range. */
static void test_time_unit_config(void **state)
{
    static const double RT[CRANE_RT_TIME_UNITS_COUNT] = CRANE_RT_TIME_UNITS;
    static const double PLAN[CRANE_TIME_UNIT_CHOICES] = CRANE_PLAN_TIME_UNITS;
    crane_rt_plan_t plan;
    uint32_t steps = 0U;
    uint32_t k;
    (void)state;
    for (k = 0U; k < (uint32_t)CRANE_TIME_UNIT_CHOICES; k++) {
        assert_true(((k < CRANE_RT_TIME_UNITS_COUNT) ? RT[k] : 0.0) == PLAN[k]);
    }
    assert_int_equal(load("bridge", "smooth", "cruise\ntime_unit = 0.9", "auto"), CRANE_RT_OK);
    assert_true(RCFG.program.time_unit == 0.9);
    assert_int_equal(plan_stepwise(&RCFG.program, CRANE_RT_TC_AUTO, &plan, &steps), CRANE_RT_PLAN_DONE);
    assert_true(fabs((1.0 / plan.traj.unit_inv) - 0.9) < 1e-12);
    assert_true(SEARCH.unit == 1U);
    assert_int_equal(load("bridge", "smooth", "paper\ntime_unit = 1.0", "20.0"), CRANE_RT_OK);
    assert_true(RCFG.program.time_unit == 0.0); /* the unit weights: today's path */
    assert_false(crane_rt_plan_incremental(&RCFG.program, 20.0));
    assert_int_equal(load("bridge", "paper", "cruise\ntime_unit = 0.8", "auto"), CRANE_RT_E_CONFIG);
    print_message("time_unit with programme = paper: %s\n", RERR.text[0]);
    assert_non_null(strstr(RERR.text[0], "time_unit"));
    assert_int_equal(load("bridge", "smooth", "cruise\ntime_unit = 5.0", "auto"), CRANE_RT_E_CONFIG);
    print_message("time_unit = 5: %s\n", RERR.text[0]);
    assert_non_null(strstr(RERR.text[0], "time_unit"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_bridge_paper),
        cmocka_unit_test(test_same_bridge_smooth),
        cmocka_unit_test(test_same_harbour_paper),
        cmocka_unit_test(test_same_harbour_smooth),
        cmocka_unit_test(test_overlap_bridge_smooth),
        cmocka_unit_test(test_overlap_harbour_smooth),
        cmocka_unit_test(test_overlap_start_covered),
        cmocka_unit_test(test_bad_obstacles),
        cmocka_unit_test(test_shipped_end_points_clear),
        cmocka_unit_test(test_cruise_bridge),
        cmocka_unit_test(test_cruise_harbour),
        cmocka_unit_test(test_time_unit_config),
    };
    read_text(CRANE_SOURCE_DIR "/config/runtime.ini", RUNTIME_TEXT);
    read_text(CRANE_SOURCE_DIR "/config/crane.ini", CRANE_TEXT);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
