/*
 * craneruntime/servo.h - the servo laws of the runtime's machines (docs/CONTROL.md): a critically
 * damped position servo on a rigid mass or inertia (the classic references' trolley servo and the
 * harbour joint servo) and the harbour crane's mapping of a horizontal force at the sheave C to
 * joint torques. Pure: no I/O, no heap.
 */
#ifndef CRANERUNTIME_SERVO_H
#define CRANERUNTIME_SERVO_H

#include "craneopt/harbour.h"
#include "craneruntime/feedback.h"
#include "craneruntime/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Harbour crane: the equivalent mass of the sheave C for horizontal forces at C,
 * m_eq = 1 / (J M^-1 J^T), J = dC_x/d(phi, theta) = [l1 sin phi, -l2 cos theta], M the 2x2 inertia
 * matrix of jib and lever without the payload; and the torques dM = J^T [dF, 0].
 */
double crane_fb_harbour_equiv_mass(const crane_harbour_params_t *h, double phi, double theta);
/** A position servo on a rigid mass (or inertia), critically damped at bandwidth w:
 *  mass (w^2 e + 2 w e'). The classic references' trolley servo and the harbour joint servo. */
double crane_fb_servo(double mass, double w, double e, double e_dot);

/**
 * Harbour crane: the diagonal of the joint-space inertia that the joint servo is sized on, at the
 * pose (phi, theta): m[0] = J + m2 l1^2 + m (l1 cos phi)^2, m[1] = J_c2 + m2 lc2^2 + m (l2 sin theta)^2,
 * J the jib body's inertia about A (lib's crane_harbour_jib_inertia: jib_inertia and the
 * counterweight). The payload rides the sheave's vertical motion only (its horizontal motion is the
 * pendulum's), so its arm about each joint is dC_z/dq, not the link length.
 * Errors: CRANE_RT_E_NULL; CRANE_RT_E_CONFIG (invalid parameters, a non-finite pose).
 */
crane_rt_status_t crane_fb_harbour_joint_inertia(const crane_harbour_params_t *h, double phi, double theta,
                                                double m[2]);

/**
 * Harbour crane: the joint servo's torques about the reference (docs/CONTROL.md "Harbour joint
 * servo"), critically damped at bandwidth w on crane_fb_harbour_joint_inertia at the reference pose:
 * dM_A = m11 (w^2 e_phi + 2 w e_phi'), the same for the lever; 0 if that inertia cannot be had.
 */
void crane_fb_harbour_joint_servo(const crane_harbour_params_t *h, double w, const crane_fb_ref_t *ref,
                                  double phi, double phi_dot, double theta, double theta_dot,
                                  double *dm_a, double *dm_b);

void crane_fb_harbour_torques(const crane_harbour_params_t *h, double phi, double theta, double df,
                              double *dm_a, double *dm_b);

/*
 * Harbour crane: the sway cascade and the joint servo's integral action (docs/CONTROL.md "Harbour
 * sway cascade"). The outer loop acts on the payload's horizontal error e_x about the plan; the
 * joint servo (inner loop) makes the sheave C follow its reference, so the outer loop's actuator
 * is the sheave's horizontal position, moved at constant sheave height through the section 4.1
 * kinematics. Linearised (small psi, l' neglected), with e_c the sheave's horizontal error:
 *     e_x'' = w0^2 (e_c - e_x),   w0^2 = g / l        (the pendulum, independent of the mass)
 * e_x is the flat output: the correction d of the sheave reference with d'' = a and
 *     a = x2 + v / w0^2,   v = -(k0 e_x + k1 e_x' + k2 x2 + k3 x3),
 *     x2 = w0^2 (d - e_x),   x3 = w0^2 (d' - e_x')   (e_x'' and e_x''' with the sheave at d)
 * gives e_x'''' = v while the servo tracks: poles (s^2 + 2 zeta wc s + wc^2)^2, zeta =
 * CRANE_SWAY_DAMPING. The servo's own tracking error (a start offset, a drive's lag) is the inner
 * loop's to correct; it reaches the outer loop only through the observer. e_x, e_x' come from an observer of the pendulum driven by the measured e_c
 * (exact transition over a tick, e_c held) and the measured y = e_c - l (sin psi - sin psi_ref),
 * its poles at sway_observer (same damping). Every gain is a closed form of w0 (scheduled on the
 * measured rope length each tick) and of the Jacobian at the reference pose (the outreach).
 */
#define CRANE_SWAY_DAMPING 0.7 /**< damping of the cascade's and the observer's pole pairs */

/** Gains of the sway cascade at one rope length and period. */
typedef struct {
    double w0;    /**< pendulum frequency sqrt(g / l) [rad/s] */
    double c;     /**< cos(w0 T) */
    double s;     /**< sin(w0 T) */
    double l1;    /**< observer gain on e_x (current estimator) */
    double l2;    /**< observer gain on e_x' [1/s] */
    double k[4];  /**< k0..k3 of v */
} crane_harbour_sway_gains_t;

/** The measured joints, rope angle and rope length of one tick. */
typedef struct {
    double phi;
    double phi_dot;
    double theta;
    double theta_dot;
    double psi;   /**< rope angle [rad] */
    double l;     /**< rope length [m] */
} crane_harbour_meas_t;

/** Gains at rope length l (> 0), gravity g, period T, cascade poles wc and observer poles wo
 *  [rad/s]; CRANE_RT_E_NULL without k, CRANE_RT_E_CONFIG for a value <= 0 or non-finite, or
 *  w0 T or wo T >= 1 (the sampling too slow for the pendulum). */
crane_rt_status_t crane_fb_harbour_sway_gains(double g, double l, double period, double wc, double wo,
                                              crane_harbour_sway_gains_t *k);

/** One tick of the cascade: advances the correction by the last tick's acceleration, updates the
 *  observer with the measured sheave error e_c and payload error y, sets the new acceleration s->a. The correction of
 *  this tick is s->d, s->d_dot. A non-finite state returns to rest (no correction). */
void crane_fb_harbour_sway_step(crane_harbour_loop_t *s, const crane_harbour_sway_gains_t *k, double period,
                                double ec, double y);

/** Joint angles that move the sheave C by dx horizontally at constant height, at the pose
 *  (phi, theta): [dphi, dtheta] = [l2 sin theta, -l1 cos phi] dx / (l1 l2 cos(phi - theta)).
 *  CRANE_RT_E_PLAN at |cos(phi - theta)| < min_cos_gamma (the singular pose). */
crane_rt_status_t crane_fb_harbour_sheave_to_joints(const crane_harbour_params_t *h, double phi, double theta,
                                                    double dx, double *dphi, double *dtheta);

/**
 * Integral action with anti-windup (conditional integration): the integral of the error e grows by
 * e T unless the effort with it, effort_rest + gain * integral, is at the drive limit and e would
 * push it further; the integral's own effort is kept within +-limit. Returns gain * integral.
 */
double crane_fb_integral_step(double *integral, double e, double period, double gain, double effort_rest,
                              double limit);

/**
 * Harbour crane, per tick: the joint servo about the reference corrected by the sway cascade
 * (fc->harbour_cascade), with integral action (fc->harbour_integral, corner integral_bandwidth:
 * gain m w^2 wi on the error's integral) and anti-windup against the drive limits. effort_ff: the
 * feedforward of jib and lever; limit: their drive limits. With both options off the result is
 * crane_fb_harbour_joint_servo's.
 */
void crane_fb_harbour_law(const crane_harbour_params_t *h, const crane_feedback_config_t *fc, double w,
                          double period, const crane_fb_ref_t *ref, const crane_harbour_meas_t *meas,
                          const double effort_ff[2], const double limit[2], crane_harbour_loop_t *s,
                          double *dm_a, double *dm_b);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_SERVO_H */
