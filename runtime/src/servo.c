/*
 * Servo laws: the critically damped position servo (the classic references' trolley servo and the
 * harbour joint servo) and the harbour crane's sheave-force mapping (craneruntime/servo.h).
 */
#include <math.h>
#include <stddef.h>

#include "craneruntime/servo.h"

double crane_fb_harbour_equiv_mass(const crane_harbour_params_t *h, double phi, double theta)
{
    double meq = NAN;
    if (h != NULL) {
        const double j1 = h->l1 * sin(phi);
        const double j2 = -h->l2 * cos(theta);
        const double m11 = h->J_A + (h->m2 * h->l1 * h->l1);
        const double m12 = -h->m2 * h->lc2 * h->l1 * sin(phi - theta);
        const double m22 = h->J_c2 + (h->m2 * h->lc2 * h->lc2);
        const double det = (m11 * m22) - (m12 * m12);
        /* J M^-1 J^T with M^-1 = [m22 -m12; -m12 m11] / det */
        const double s = ((j1 * j1 * m22) - (2.0 * j1 * j2 * m12) + (j2 * j2 * m11)) / det;
        if (s > 0.0) {
            meq = 1.0 / s;
        }
    }
    return meq;
}

double crane_fb_servo(double mass, double w, double e, double e_dot)
{
    return mass * ((w * w * e) + (2.0 * w * e_dot));
}

void crane_fb_harbour_joint_servo(const crane_harbour_params_t *h, double w, const crane_fb_ref_t *ref,
                                  double phi, double phi_dot, double theta, double theta_dot,
                                  double *dm_a, double *dm_b)
{
    if ((h != NULL) && (ref != NULL) && (dm_a != NULL) && (dm_b != NULL)) {
        const double m11 = h->J_A + ((h->m2 + h->m) * h->l1 * h->l1);
        const double m22 = h->J_c2 + (h->m2 * h->lc2 * h->lc2) + (h->m * h->l2 * h->l2);
        *dm_a = crane_fb_servo(m11, w, ref->phi - phi, ref->phi_dot - phi_dot);
        *dm_b = crane_fb_servo(m22, w, ref->theta - theta, ref->theta_dot - theta_dot);
    }
}

void crane_fb_harbour_torques(const crane_harbour_params_t *h, double phi, double theta, double df,
                              double *dm_a, double *dm_b)
{
    if ((h != NULL) && (dm_a != NULL) && (dm_b != NULL)) {
        *dm_a = h->l1 * sin(phi) * df;
        *dm_b = -h->l2 * cos(theta) * df;
    }
}
