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
 * Harbour crane: the joint servo's torques about the reference (docs/CONTROL.md "Harbour joint
 * servo"), critically damped at bandwidth w on the diagonal inertias of jib and lever with the
 * payload at the sheave: dM_A = m11 (w^2 e_phi + 2 w e_phi'), the same for the lever.
 */
void crane_fb_harbour_joint_servo(const crane_harbour_params_t *h, double w, const crane_fb_ref_t *ref,
                                  double phi, double phi_dot, double theta, double theta_dot,
                                  double *dm_a, double *dm_b);

void crane_fb_harbour_torques(const crane_harbour_params_t *h, double phi, double theta, double df,
                              double *dm_a, double *dm_b);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_SERVO_H */
