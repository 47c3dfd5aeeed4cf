/* Plans the paper's example through the installed headers and library; exit 0 when x(tc) = xk. */
#include <math.h>
#include <stdio.h>

#include "craneopt/defaults.h"

int main(void)
{
    crane_machine_t m;
    crane_limits_t lim;
    crane_trajectory_request_t rq;
    crane_trajectory_t tr;
    crane_setpoint_t sp;
    int rc = 1;
    if ((crane_default_machine(CRANE_MACHINE_BRIDGE, &m, &lim, &rq) == CRANE_OK) &&
        (crane_trajectory_solve(&rq, &tr, NULL) == CRANE_OK) &&
        (crane_machine_eval(&m, &tr, rq.tc, CRANE_SIDE_LEFT, &sp, NULL) == CRANE_OK)) {
        rc = (fabs(sp.payload.x[0] - rq.xk) < 1e-9) ? 0 : 1;
        printf("x(tc) = %.12f, F_d(tc-) = %.3f N\n", sp.payload.x[0], sp.bridge.Fd);
    }
    return rc;
}
