/*
 * Phase II for the unloading bridge (see craneopt/bridge.h).
 */
#include <math.h>
#include <stddef.h>

#include "craneopt/bridge.h"
#include "internal.h"

crane_status_t crane_bridge_params_validate(const crane_bridge_params_t *params, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if (params == NULL) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        st = crane_check_range("zt", params->zt, -CRANE_BRIDGE_ZT_MAX, CRANE_BRIDGE_ZT_MAX, diag);
        if (st == CRANE_OK) {
            st = crane_check_range("m1", params->m1, CRANE_MASS_MIN, CRANE_MASS_MAX, diag);
        }
        if (st == CRANE_OK) {
            st = crane_check_range("m", params->m, CRANE_MASS_MIN, CRANE_MASS_MAX, diag);
        }
    }
    return st;
}

crane_status_t crane_rope_from_height(crane_real_t zs, const crane_payload_state_t *payload,
                                      crane_rope_state_t *rope, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((payload == NULL) || (rope == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else if (!crane_is_finite(zs)) {
        st = crane_fail(CRANE_E_NOT_FINITE, diag, "suspension_height", zs, -INFINITY, INFINITY);
    } else {
        const crane_real_t h0 = zs - payload->z[0];
        const crane_real_t h1 = -payload->z[1];
        const crane_real_t h2 = -payload->z[2];
        const crane_real_t p0 = payload->psi[0];
        const crane_real_t p1 = payload->psi[1];
        const crane_real_t p2 = payload->psi[2];
        const crane_real_t tn = CRANE_TAN(p0);
        const crane_real_t sec = CRANE_R(1.0) / CRANE_COS(p0);
        const crane_real_t sec2 = sec * sec;
        const crane_real_t l0 = h0 * sec;
        if (!(l0 >= CRANE_ROPE_MIN)) {
            /* the suspension is too low for this payload position: say how high it must be */
            st = crane_fail(CRANE_E_DOMAIN, diag, "suspension_height", zs,
                            payload->z[0] + (CRANE_ROPE_MIN * CRANE_COS(p0)), INFINITY);
        } else {
            rope->xi[0] = payload->x[0] + (h0 * tn);
            rope->xi[1] = payload->x[1] + (h1 * tn) + (h0 * sec2 * p1);
            rope->xi[2] = payload->x[2] + (h2 * tn) + (CRANE_R(2.0) * h1 * sec2 * p1) +
                          (h0 * sec2 * ((CRANE_R(2.0) * tn * p1 * p1) + p2));
            rope->l[0] = l0;
            rope->l[1] = (h1 * sec) + (h0 * sec * tn * p1);
            rope->l[2] = (h2 * sec) + (CRANE_R(2.0) * h1 * sec * tn * p1) +
                         (h0 * sec * ((((tn * tn) + sec2) * p1 * p1) + (tn * p2)));
        }
    }
    return st;
}

crane_status_t crane_bridge_eval(const crane_bridge_params_t *params,
                                 const crane_payload_state_t *payload,
                                 crane_bridge_setpoint_t *setpoint, crane_diag_t *diag)
{
    crane_status_t st = CRANE_OK;
    if ((params == NULL) || (payload == NULL) || (setpoint == NULL)) {
        st = crane_fail(CRANE_E_NULL, diag, NULL, CRANE_R(0.0), CRANE_R(0.0), CRANE_R(0.0));
    } else {
        st = crane_bridge_params_validate(params, diag);
    }
    if (st == CRANE_OK) {
        st = crane_rope_from_height(params->zt, payload, &setpoint->rope, diag);
        if ((st == CRANE_E_DOMAIN) && (diag != NULL)) {
            diag->field = "zt";
        }
    }
    if (st == CRANE_OK) {
        /* eq. (1b) with F sin(psi) = m x'' (eq. 2) */
        setpoint->Fd = (params->m1 * setpoint->rope.xi[2]) + (params->m * payload->x[2]);
        setpoint->F = params->m * payload->S[0];
    }
    return st;
}
