/*
 * craneopt/bridge.h - phase II for the unloading bridge: trolley motion, rope length and the
 * trolley drive force F_d from the inverse dynamics of eq. (1b).
 *
 *     xi = x + (zt - z) tan(psi),   l = (zt - z) / cos(psi),   m1 xi'' = F_d - F sin(psi)
 *     =>  F_d = m1 xi'' + m x''     (F sin(psi) = m S sin(psi) = m x'')
 *
 * xi'' needs psi'', hence x'''' and z'''': all analytic from crane_payload_state_t, no numerical
 * differentiation. O(1): one tan/cos pair per call.
 */
#ifndef CRANEOPT_BRIDGE_H
#define CRANEOPT_BRIDGE_H

#include "craneopt/status.h"
#include "craneopt/trajectory.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Allowed ranges (closed) of the bridge parameters. */
#define CRANE_BRIDGE_ZT_MAX CRANE_R(200.0) /**< [m] |zt| */
#define CRANE_MASS_MIN CRANE_R(1.0)        /**< [kg] */
#define CRANE_MASS_MAX CRANE_R(1.0e6)      /**< [kg] */
#define CRANE_ROPE_MIN CRANE_R(0.5)        /**< [m] shortest rope the models accept (the grab's own height) */

typedef struct {
    crane_real_t zt; /**< height of the rope suspension point (trolley) in the crane frame [m] */
    crane_real_t m1; /**< trolley mass [kg] */
    crane_real_t m;  /**< grab + cargo mass [kg] */
} crane_bridge_params_t;

/** Rope suspension point and rope length, with first and second derivatives. */
typedef struct {
    crane_real_t xi[3]; /**< trolley (suspension point) position, speed, acceleration [m ...] */
    crane_real_t l[3];  /**< rope length and its derivatives [m, m/s, m/s^2] */
} crane_rope_state_t;

typedef struct {
    crane_rope_state_t rope; /**< trolley and rope */
    crane_real_t Fd;         /**< trolley drive force [N] */
    crane_real_t F;          /**< rope force m S [N] */
} crane_bridge_setpoint_t;

/** Validates every field; diag names the first offending one. */
crane_status_t crane_bridge_params_validate(const crane_bridge_params_t *params, crane_diag_t *diag);

/**
 * Suspension point and rope for a suspension at fixed height zs above the payload's frame origin:
 * the geometry shared by the bridge trolley and the harbour crane's level-luffing sheave.
 * Errors: CRANE_E_NULL; CRANE_E_DOMAIN when the rope would be shorter than CRANE_ROPE_MIN, i.e. the
 * payload reaches the suspension: field "suspension_height", value zs, min the lowest zs that works
 * at this instant (crane_bridge_eval reports it as "zt", crane_harbour_rope_level as "tip_height").
 */
crane_status_t crane_rope_from_height(crane_real_t zs, const crane_payload_state_t *payload,
                                      crane_rope_state_t *rope, crane_diag_t *diag);

/**
 * The bridge's drive setpoint for one payload state. Errors: CRANE_E_NULL, parameter errors as
 * crane_bridge_params_validate, CRANE_E_DOMAIN from crane_rope_from_height.
 */
crane_status_t crane_bridge_eval(const crane_bridge_params_t *params,
                                 const crane_payload_state_t *payload,
                                 crane_bridge_setpoint_t *setpoint, crane_diag_t *diag);

#ifdef __cplusplus
}
#endif

#endif /* CRANEOPT_BRIDGE_H */
