/*
 * craneopt/harbour.h - phase II for the harbour (level-luffing grab) crane: jib angle phi and
 * lever-luffing angle theta from the section 4.1 constraints, and the drive torques M_A, M_B from
 * eq. (1a).
 *
 * Geometry (crane frame, x towards the hopper, z up): pivot A fixed; jib tip
 * B = A + l1 (-cos phi, sin phi); lever tip (rope sheave) C = B + l2 (-sin theta, -cos theta);
 * payload P = C + l (-sin psi, -cos psi). These are the paper's two constraints
 *     l1 cos(phi) + l2 sin(theta) + l sin(psi) + x - xk - a = 0
 *     l1 sin(phi) - l2 cos(theta) - l cos(psi) - z + zk + b = 0
 * with A = (xk + a, zk + b). The system is redundant in l: the caller supplies the rope-length
 * programme (crane_harbour_rope_level gives the level-luffing one, sheave at constant height).
 *
 * Inverse kinematics takes the branch cos(phi - theta) > 0 (lever hanging forward of the jib
 * line); the Jacobian determinant is l1 l2 cos(phi - theta), so |cos(phi - theta)| below
 * min_cos_gamma is reported as CRANE_E_SINGULAR_POSE, and a sheave beyond the links' reach or a
 * jib angle outside [phi_min, phi_max] as CRANE_E_UNREACHABLE.
 *
 * Dynamics (Lagrange; docs/MATH.md shows the derivation and where the OCR'd eq. 1a differs), with
 * a counterweight m_cw at l_cw from A on the jib line beyond A (the tail) and J_j the jib's own
 * inertia about A (jib_inertia: given = the J_A key, or the tapered-jib value m1 l1 (lc1 - l1/6)):
 *   (J_j + m_cw l_cw^2 + m2 l1^2) phi'' - m2 l1 lc2 sin(phi - theta) theta'' + m2 l1 lc2 cos(phi - theta) theta'^2
 *       = M_A - (m1 lc1 - m_cw l_cw) g cos(phi) - m2 g l1 cos(phi) - F l1 cos(psi - phi)
 *   -m2 l1 lc2 sin(phi - theta) phi'' + (J_c2 + m2 lc2^2) theta'' - m2 l1 lc2 cos(phi - theta) phi'^2
 *       = M_B - m2 g lc2 sin(theta) + F l2 sin(psi - theta)
 * O(1) per call: one acos/atan2 pair and a 2x2 solve.
 */
#ifndef CRANEOPT_HARBOUR_H
#define CRANEOPT_HARBOUR_H

#include "craneopt/bridge.h"
#include "craneopt/status.h"
#include "craneopt/trajectory.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_LINK_MIN CRANE_R(1.0)                      /**< [m] l1, l2 */
#define CRANE_LINK_MAX CRANE_R(100.0)                    /**< [m] */
#define CRANE_INERTIA_MIN CRANE_R(1.0)                   /**< [kg m^2] */
#define CRANE_INERTIA_MAX CRANE_R(1.0e10)
#define CRANE_PIVOT_MAX CRANE_R(1000.0)                  /**< [m] |x_A|, |z_A| */
#define CRANE_MIN_COS_GAMMA_MIN CRANE_REAL_COS_GAMMA_MIN /**< smallest min_cos_gamma: 1e-6 (double), 1e-3 (float) */
#define CRANE_MIN_COS_GAMMA_MAX CRANE_R(0.5)
#define CRANE_COUNTERWEIGHT_MAX CRANE_R(1.0e6)        /**< [kg] m_cw; 0 = no counterweight */

/** How the jib's own inertia about A is obtained. */
typedef enum {
    CRANE_JIB_INERTIA_GIVEN = 0, /**< the J_A field as configured (the shipped default) */
    CRANE_JIB_INERTIA_TAPER = 1  /**< slender jib with a linearly tapered mass per metre whose centre of
                                      gravity is lc1: J_A = m1 l1 (lc1 - l1/6), lc1 in [l1/3, 2 l1/3] */
} crane_jib_inertia_t;

typedef struct {
    crane_real_t l1;    /**< jib length A-B [m] */
    crane_real_t l2;    /**< lever length B-C [m] */
    crane_real_t lc1;   /**< A to jib centre of gravity [m], in [0, l1] */
    crane_real_t lc2;   /**< B to lever centre of gravity [m], in [0, l2] */
    crane_real_t m1;    /**< jib mass [kg] */
    crane_real_t m2;    /**< lever mass [kg] */
    crane_real_t J_A;   /**< jib inertia about A [kg m^2] (used when jib_inertia = GIVEN) */
    crane_real_t J_c2;  /**< lever inertia about its centre of gravity [kg m^2] */
    crane_real_t x_A;   /**< pivot A in the crane frame [m] */
    crane_real_t z_A;   /**< pivot A in the crane frame [m] */
    crane_real_t tip_height;    /**< level-luffing sheave height above A [m] (crane_harbour_rope_level) */
    crane_real_t m;     /**< grab + cargo mass [kg] */
    crane_real_t g;     /**< gravity [m/s^2]; must equal the trajectory's */
    crane_real_t phi_min; /**< smallest jib angle [rad] */
    crane_real_t phi_max; /**< largest jib angle [rad] */
    crane_real_t min_cos_gamma; /**< singularity guard on |cos(phi - theta)|, in [CRANE_MIN_COS_GAMMA_MIN, 0.5] */
    crane_real_t m_cw;  /**< counterweight mass [kg] on the jib's tail, in [0, 1e6]; 0 = none */
    crane_real_t l_cw;  /**< A to the counterweight's centre of gravity, beyond A on the jib line [m], in [0, l1] */
    crane_jib_inertia_t jib_inertia; /**< where the jib's own inertia about A comes from */
} crane_harbour_params_t;

typedef struct {
    crane_rope_state_t rope; /**< sheave C (xi = its horizontal position) and rope length */
    crane_real_t sheave_z[3];      /**< sheave height and its derivatives [m ...] */
    crane_real_t phi[3];     /**< jib angle and derivatives [rad, rad/s, rad/s^2] */
    crane_real_t theta[3];   /**< lever angle and derivatives */
    crane_real_t M_A;        /**< jib drive torque [N m] */
    crane_real_t M_B;        /**< lever drive torque [N m] */
    crane_real_t F;          /**< rope force m S [N] */
    crane_real_t cos_gamma;  /**< cos(phi - theta): distance from the singular pose */
} crane_harbour_setpoint_t;

crane_status_t crane_harbour_params_validate(const crane_harbour_params_t *params, crane_diag_t *diag);

/**
 * The jib body's inertia about A [kg m^2]: the jib's own (jib_inertia) plus the counterweight's
 * m_cw l_cw^2 (a point mass: a 3 m block's own inertia is ~1 % of that at an 8 m arm).
 * Errors: CRANE_E_NULL, parameter errors.
 */
crane_status_t crane_harbour_jib_inertia(const crane_harbour_params_t *params, crane_real_t *J, crane_diag_t *diag);

/** Level-luffing rope programme: the sheave stays at z_A + tip_height. */
crane_status_t crane_harbour_rope_level(const crane_harbour_params_t *params,
                                        const crane_payload_state_t *payload,
                                        crane_rope_state_t *rope, crane_diag_t *diag);

/**
 * Jib and lever motion and torques for one payload state and rope-length programme value
 * (rope->l[0..2]; rope->xi is ignored on input). Errors: CRANE_E_NULL, parameter errors,
 * CRANE_E_RANGE (rope length), CRANE_E_UNREACHABLE, CRANE_E_SINGULAR_POSE.
 */
crane_status_t crane_harbour_eval(const crane_harbour_params_t *params,
                                  const crane_payload_state_t *payload,
                                  const crane_rope_state_t *rope,
                                  crane_harbour_setpoint_t *setpoint, crane_diag_t *diag);

#ifdef __cplusplus
}
#endif

#endif /* CRANEOPT_HARBOUR_H */
