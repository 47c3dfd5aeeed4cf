/*
 * Driver of the float-vs-double accuracy study (bench/float_accuracy.py builds and runs it).
 *
 * Compiled twice, against a CRANE_REAL=double and a CRANE_REAL=float build of lib/ (craneopt/real.h,
 * docs/DEPLOYMENT.md section 3). The field types follow the build; everything is printed as %.17g.
 * A case the library rejects prints "ERROR" with the status code in the time column.
 *
 * Output, one line per value:  case <tab> quantity <tab> t <tab> value
 *   - the paper example (bridge, xk 9 m, zk 8 m, tc 20 s) and a sweep over tc, xk, zk and both
 *     directions: payload state, rope and trolley force (phase I + bridge phase II)
 *   - the default harbour crane over a tc sweep: jib/lever angles and torques
 *   - planning: shortest safe tc, the cost J, the peaks of the limited quantities
 */
#include <math.h>
#include <stdio.h>

#include "craneopt/defaults.h"
#include "craneopt/planner.h"

#define SAMPLES 400
/* [s] upper end of the tc search, the same in both builds (the float build's CRANE_TC_MAX), so that
 * both scan the same grid and the comparison is not blurred by the search tolerance */
#define PLAN_TC_MAX CRANE_R(60.0)

static void emit(const char *c, const char *q, double t, double v)
{
    printf("%s\t%s\t%.17g\t%.17g\n", c, q, t, v);
}

static void bridge_case(const char *name, const crane_machine_t *m, crane_trajectory_request_t rq)
{
    crane_trajectory_t tr;
    const crane_status_t st = crane_trajectory_solve(&rq, &tr, NULL);
    if (st != CRANE_OK) {
        printf("%s\tERROR\t%d\t0\n", name, (int)st);
        return;
    }
    for (int k = 0; k <= SAMPLES; k++) {
        const crane_real_t t = rq.tc * (crane_real_t)k / (crane_real_t)SAMPLES;
        crane_setpoint_t sp;
        if (crane_machine_eval(m, &tr, t, CRANE_SIDE_RIGHT, &sp, NULL) != CRANE_OK) {
            emit(name, "ERROR", (double)t, 0.0);
            continue;
        }
        static const char *const XN[5] = {"x", "xd", "xdd", "xddd", "xdddd"};
        static const char *const ZN[3] = {"z", "zd", "zdd"};
        for (int i = 0; i < 5; i++) {
            emit(name, XN[i], t, (double)sp.payload.x[i] - ((i == 0) ? (double)rq.x0 : 0.0));
        }
        for (int i = 0; i < 3; i++) {
            emit(name, ZN[i], t, (double)sp.payload.z[i] - ((i == 0) ? (double)rq.z0 : 0.0));
        }
        emit(name, "psi", t, (double)sp.payload.psi[0]);
        emit(name, "psid", t, (double)sp.payload.psi[1]);
        emit(name, "psidd", t, (double)sp.payload.psi[2]);
        emit(name, "S", t, (double)sp.payload.S[0]);
        emit(name, "xi_d", t, (double)sp.bridge.rope.xi[1]);
        emit(name, "xi_dd", t, (double)sp.bridge.rope.xi[2]);
        emit(name, "l_d", t, (double)sp.bridge.rope.l[1]);
        emit(name, "Fd", t, (double)sp.bridge.Fd);
    }
    crane_real_t cost = CRANE_R(0.0);
    if (crane_trajectory_cost(&tr, &cost) == CRANE_OK) {
        emit(name, "J", 0.0, (double)cost);
    }
}

static void harbour_case(const char *name, const crane_machine_t *m, crane_trajectory_request_t rq)
{
    crane_trajectory_t tr;
    const crane_status_t st = crane_trajectory_solve(&rq, &tr, NULL);
    if (st != CRANE_OK) {
        printf("%s\tERROR\t%d\t0\n", name, (int)st);
        return;
    }
    for (int k = 0; k <= SAMPLES; k++) {
        const crane_real_t t = rq.tc * (crane_real_t)k / (crane_real_t)SAMPLES;
        crane_setpoint_t sp;
        if (crane_machine_eval(m, &tr, t, CRANE_SIDE_RIGHT, &sp, NULL) != CRANE_OK) {
            emit(name, "ERROR", (double)t, 0.0);
            continue;
        }
        emit(name, "phi", t, (double)sp.harbour.phi[0]);
        emit(name, "theta", t, (double)sp.harbour.theta[0]);
        emit(name, "phi_dd", t, (double)sp.harbour.phi[2]);
        emit(name, "M_A", t, (double)sp.harbour.M_A);
        emit(name, "M_B", t, (double)sp.harbour.M_B);
        emit(name, "sheave_dd", t, (double)sp.harbour.rope.xi[2]);
    }
}

static void plan_case(const char *name, crane_machine_kind_t kind)
{
    crane_machine_t m;
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    crane_tc_result_t res;
    crane_diag_t d = {0};
    if ((crane_default_machine(kind, &m, &lim, &rq) != CRANE_OK) ||
        (crane_plan_shortest_tc(&m, &rq, &lim, CRANE_R(5.0), PLAN_TC_MAX, CRANE_R(1e-3), 2000, &res, &d) != CRANE_OK)) {
        printf("%s\tERROR\t0\t0\n", name);
        return;
    }
    emit(name, "tc_min", 0.0, (double)res.tc);
    emit(name, "binding", 0.0, (double)res.binding);
    for (int i = 0; i < (int)CRANE_LIMIT_COUNT; i++) {
        if (crane_limit_applies(kind, (crane_limit_t)i)) {
            char q[48];
            (void)snprintf(q, sizeof q, "peak_%s", crane_limit_name((crane_limit_t)i));
            emit(name, q, 0.0, (double)res.peaks.value[i]);
        }
    }
}

int main(void)
{
    crane_machine_t bridge;
    crane_machine_t harbour;
    crane_limits_t lim;
    crane_trajectory_request_t paper;
    crane_trajectory_request_t hex;
    if ((crane_default_machine(CRANE_MACHINE_BRIDGE, &bridge, &lim, &paper) != CRANE_OK) ||
        (crane_default_machine(CRANE_MACHINE_HARBOUR, &harbour, &lim, &hex) != CRANE_OK)) {
        return 1;
    }
    bridge_case("paper", &bridge, paper);

    static const crane_real_t TC[] = {CRANE_R(8.0), CRANE_R(12.0), CRANE_R(20.0), CRANE_R(30.0), CRANE_R(60.0),
                                      CRANE_R(120.0), CRANE_R(300.0), CRANE_R(600.0)};
    static const crane_real_t XK[] = {CRANE_R(3.0), CRANE_R(9.0), CRANE_R(30.0)};
    static const crane_real_t ZK[] = {-CRANE_R(5.0), CRANE_R(8.0)};
    char name[64];
    for (size_t i = 0; i < sizeof TC / sizeof TC[0]; i++) {
        for (size_t j = 0; j < sizeof XK / sizeof XK[0]; j++) {
            for (size_t k = 0; k < sizeof ZK / sizeof ZK[0]; k++) {
                for (int dir = 0; dir < 2; dir++) {
                    crane_trajectory_request_t rq = paper;
                    rq.tc = TC[i];
                    rq.xk = XK[j];
                    rq.zk = ZK[k];
                    rq.x0 = CRANE_R(120.0); /* a start point away from the origin, as on a real quay */
                    rq.z0 = CRANE_R(3.0);
                    rq.direction = (dir == 0) ? CRANE_DIRECTION_TO_HOPPER : CRANE_DIRECTION_TO_VESSEL;
                    (void)snprintf(name, sizeof name, "sweep_tc%g_xk%g_zk%g_%s", (double)TC[i], (double)XK[j], (double)ZK[k],
                                   dir == 0 ? "hopper" : "vessel");
                    bridge_case(name, &bridge, rq);
                }
            }
        }
    }
    static const crane_real_t HTC[] = {CRANE_R(12.0), CRANE_R(20.0), CRANE_R(40.0), CRANE_R(120.0)};
    for (size_t i = 0; i < sizeof HTC / sizeof HTC[0]; i++) {
        crane_trajectory_request_t rq = hex;
        rq.tc = HTC[i];
        (void)snprintf(name, sizeof name, "harbour_tc%g", (double)HTC[i]);
        harbour_case(name, &harbour, rq);
    }
    plan_case("plan_bridge", CRANE_MACHINE_BRIDGE);
    plan_case("plan_harbour", CRANE_MACHINE_HARBOUR);
    return 0;
}
