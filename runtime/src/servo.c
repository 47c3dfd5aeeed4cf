/*
 * Servo laws: the critically damped position servo (the classic references' trolley servo and the
 * harbour joint servo), the harbour crane's sheave-force mapping, and its sway cascade and joint
 * integral action (craneruntime/servo.h, docs/CONTROL.md).
 */
#include <math.h>
#include <stddef.h>

#include "craneruntime/servo.h"

crane_rt_status_t crane_fb_harbour_joint_inertia(const crane_harbour_params_t *h, double phi, double theta,
                                                double m[2])
{
    crane_rt_status_t st = CRANE_RT_OK;
    crane_real_t jj = CRANE_R(0.0);
    if ((h == NULL) || (m == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if ((isfinite(phi + theta) == 0) || (crane_harbour_jib_inertia(h, &jj, NULL) != CRANE_OK)) {
        st = CRANE_RT_E_CONFIG;
    } else {
        /* the payload rides the sheave's vertical motion (the rope holds it), not its horizontal one
         * (the pendulum): its lever arm about each joint is dC_z/dq = [l1 cos phi, l2 sin theta] */
        const double jz1 = h->l1 * cos(phi);
        const double jz2 = h->l2 * sin(theta);
        m[0] = (double)jj + (h->m2 * h->l1 * h->l1) + (h->m * jz1 * jz1);
        m[1] = h->J_c2 + (h->m2 * h->lc2 * h->lc2) + (h->m * jz2 * jz2);
    }
    return st;
}

double crane_fb_harbour_equiv_mass(const crane_harbour_params_t *h, double phi, double theta)
{
    double meq = NAN;
    crane_real_t jj = CRANE_R(0.0);
    if ((h != NULL) && (crane_harbour_jib_inertia(h, &jj, NULL) == CRANE_OK)) {
        const double j1 = h->l1 * sin(phi);
        const double j2 = -h->l2 * cos(theta);
        const double m11 = (double)jj + (h->m2 * h->l1 * h->l1);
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

/* the joint servo on given diagonal inertias (callers have checked the pointers) */
static void joint_servo(const double mj[2], double w, const crane_fb_ref_t *ref, double phi, double phi_dot,
                        double theta, double theta_dot, double *dm_a, double *dm_b)
{
    *dm_a = crane_fb_servo(mj[0], w, ref->phi - phi, ref->phi_dot - phi_dot);
    *dm_b = crane_fb_servo(mj[1], w, ref->theta - theta, ref->theta_dot - theta_dot);
}

void crane_fb_harbour_joint_servo(const crane_harbour_params_t *h, double w, const crane_fb_ref_t *ref,
                                  double phi, double phi_dot, double theta, double theta_dot,
                                  double *dm_a, double *dm_b)
{
    double mj[2] = {0.0, 0.0};
    if ((ref != NULL) && (dm_a != NULL) && (dm_b != NULL) &&
        (crane_fb_harbour_joint_inertia(h, ref->phi, ref->theta, mj) == CRANE_RT_OK)) {
        joint_servo(mj, w, ref, phi, phi_dot, theta, theta_dot, dm_a, dm_b);
    } else if ((dm_a != NULL) && (dm_b != NULL)) {
        /* no inertia model: no correction rather than a wrong one */
        *dm_a = 0.0;
        *dm_b = 0.0;
    } else {
        /* nothing to write */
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

/* Gains of the sway cascade (craneruntime/servo.h). The observer's error e+ = (I - L C) Phi e has
 * det = 1 - l1 and trace = (2 - l1) c - l2 s / w0; both matched to the discrete image
 * r e^(+-j omega_d T) of the continuous pole pair wo (zeta), r = e^(-zeta wo T). */
crane_rt_status_t crane_fb_harbour_sway_gains(double g, double l, double period, double wc, double wo,
                                              crane_harbour_sway_gains_t *k)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if (k == NULL) {
        st = CRANE_RT_E_NULL;
    } else if (!(g > 0.0) || !(l > 0.0) || !(period > 0.0) || !(wc > 0.0) || !(wo > 0.0) ||
               (isfinite(g + l + period + wc + wo) == 0)) {
        st = CRANE_RT_E_CONFIG;
    } else {
        const double w0 = sqrt(g / l);
        const double z = CRANE_SWAY_DAMPING;
        if (!((w0 * period) < 1.0) || !((wo * period) < 1.0)) {
            st = CRANE_RT_E_CONFIG;
        } else {
            const double r = exp(-z * wo * period);
            const double wd = wo * sqrt(1.0 - (z * z)) * period;
            const double w2 = wc * wc;
            k->w0 = w0;
            k->c = cos(w0 * period);
            k->s = sin(w0 * period);
            k->l1 = 1.0 - (r * r);
            k->l2 = ((((1.0 + (r * r)) * k->c) - (2.0 * r * cos(wd))) * w0) / k->s;
            /* (s^2 + 2 z wc s + wc^2)^2 = s^4 + k3 s^3 + k2 s^2 + k1 s + k0 */
            k->k[0] = w2 * w2;
            k->k[1] = 4.0 * z * wc * w2;
            k->k[2] = (2.0 + (4.0 * z * z)) * w2;
            k->k[3] = 4.0 * z * wc;
        }
    }
    return st;
}

void crane_fb_harbour_sway_step(crane_harbour_loop_t *s, const crane_harbour_sway_gains_t *k, double period,
                                double ec, double y)
{
    if ((s != NULL) && (k != NULL)) {
        const double w2 = k->w0 * k->w0;
        /* the correction moved with the last tick's acceleration over the interval */
        s->d += (s->d_dot * period) + (0.5 * s->a * period * period);
        s->d_dot += s->a * period;
        if (!s->primed) {
            /* the phases start at rest: the measured error, rate 0 */
            s->xh = y;
            s->vh = 0.0;
            s->primed = true;
        } else {
            /* the pendulum about the sheave error held over the last tick, exactly */
            const double q = s->xh - s->ec_prev;
            const double xp = ((q * k->c) + ((s->vh * k->s) / k->w0)) + s->ec_prev;
            const double vp = (-k->w0 * k->s * q) + (s->vh * k->c);
            const double res = y - xp;
            s->xh = xp + (k->l1 * res);
            s->vh = vp + (k->l2 * res);
        }
        s->ec_prev = ec;
        {
            /* the payload's acceleration and jerk as the outer loop's own model has them (the sheave at
             * its corrected reference): the servo's tracking error, e.g. a start offset, is the inner
             * loop's to correct and reaches this loop only through the estimate */
            const double x2 = w2 * (s->d - s->xh);
            const double x3 = w2 * (s->d_dot - s->vh);
            const double v = -((k->k[0] * s->xh) + (k->k[1] * s->vh) + (k->k[2] * x2) + (k->k[3] * x3));
            s->a = x2 + (v / w2);
        }
        if (isfinite(s->d + s->d_dot + s->a + s->xh + s->vh) == 0) {
            /* a non-finite input: no correction rather than a non-finite one */
            s->d = 0.0;
            s->d_dot = 0.0;
            s->a = 0.0;
            s->xh = 0.0;
            s->vh = 0.0;
            s->primed = false;
        }
    }
}

crane_rt_status_t crane_fb_harbour_sheave_to_joints(const crane_harbour_params_t *h, double phi, double theta,
                                                    double dx, double *dphi, double *dtheta)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((h == NULL) || (dphi == NULL) || (dtheta == NULL)) {
        st = CRANE_RT_E_NULL;
    } else {
        const double cg = cos(phi - theta);
        if (!(fabs(cg) >= h->min_cos_gamma) || !(h->l1 > 0.0) || !(h->l2 > 0.0)) {
            st = CRANE_RT_E_PLAN;
        } else {
            /* C_x = x_A - l1 cos phi - l2 sin theta, C_z = z_A + l1 sin phi - l2 cos theta:
             * dC = [l1 sin phi, -l2 cos theta; l1 cos phi, l2 sin theta] dq, solved for dC = [dx, 0] */
            const double det = h->l1 * h->l2 * cg;
            *dphi = (h->l2 * sin(theta) * dx) / det;
            *dtheta = (-h->l1 * cos(phi) * dx) / det;
        }
    }
    return st;
}

double crane_fb_integral_step(double *integral, double e, double period, double gain, double effort_rest,
                              double limit)
{
    double out = 0.0;
    if ((integral != NULL) && (gain > 0.0) && (limit > 0.0)) {
        const double u = effort_rest + (gain * *integral);
        const bool saturated = (fabs(u) >= limit) && ((e * u) > 0.0);
        if (!saturated && (isfinite(e) != 0)) {
            *integral += e * period;
        }
        /* the integral alone never asks for more than the drive can give */
        *integral = fmax(-limit / gain, fmin(limit / gain, *integral));
        out = gain * *integral;
    }
    return out;
}

static double sheave_x(const crane_harbour_params_t *h, double phi, double theta)
{
    return h->x_A - (h->l1 * cos(phi)) - (h->l2 * sin(theta));
}

void crane_fb_harbour_law(const crane_harbour_params_t *h, const crane_feedback_config_t *fc, double w,
                          double period, const crane_fb_ref_t *ref, const crane_harbour_meas_t *meas,
                          const double effort_ff[2], const double limit[2], crane_harbour_loop_t *s,
                          double *dm_a, double *dm_b)
{
    if ((h != NULL) && (fc != NULL) && (ref != NULL) && (meas != NULL) && (effort_ff != NULL) &&
        (limit != NULL) && (s != NULL) && (dm_a != NULL) && (dm_b != NULL)) {
        double mj[2] = {0.0, 0.0};
        const crane_rt_status_t mst = crane_fb_harbour_joint_inertia(h, ref->phi, ref->theta, mj);
        const double m11 = mj[0];
        const double m22 = mj[1];
        if (mst != CRANE_RT_OK) {
            /* no inertia model (the parameters were validated at load: not reached in service) */
            *dm_a = 0.0;
            *dm_b = 0.0;
        } else {
            crane_fb_ref_t r = *ref;
            double ff_a = 0.0;
            double ff_b = 0.0;
            crane_harbour_sway_gains_t k;
            if (fc->harbour_cascade &&
                (crane_fb_harbour_sway_gains(h->g, meas->l, period, fc->sway_bandwidth, fc->sway_observer, &k) ==
                 CRANE_RT_OK)) {
                const double ec = sheave_x(h, meas->phi, meas->theta) - sheave_x(h, ref->phi, ref->theta);
                /* the angle arrives sway_latency late: compared with the reference as it was then (at the
                 * plan's 1.8 deg of swing, 20 ms are a 1 cm phantom error at a 30 m rope) */
                const double y = ec - (meas->l * (sin(meas->psi) - sin(ref->psi - (fc->sway_latency * ref->psi_dot))));
                double jp = 0.0;
                double jt = 0.0;
                crane_fb_harbour_sway_step(s, &k, period, ec, y);
                /* the joints per metre of sheave motion at the reference pose (the outreach's schedule) */
                if (crane_fb_harbour_sheave_to_joints(h, ref->phi, ref->theta, 1.0, &jp, &jt) == CRANE_RT_OK) {
                    r.phi += jp * s->d;
                    r.phi_dot += jp * s->d_dot;
                    r.theta += jt * s->d;
                    r.theta_dot += jt * s->d_dot;
                    ff_a = m11 * jp * s->a; /* the correction's own acceleration, fed forward */
                    ff_b = m22 * jt * s->a;
                }
            }
            joint_servo(mj, w, &r, meas->phi, meas->phi_dot, meas->theta, meas->theta_dot, dm_a, dm_b);
            *dm_a += ff_a;
            *dm_b += ff_b;
            if (fc->harbour_integral) {
                const double wi = fc->integral_bandwidth * w * w;
                *dm_a += crane_fb_integral_step(&s->i_phi, r.phi - meas->phi, period, m11 * wi, effort_ff[0] + *dm_a,
                                                limit[0]);
                *dm_b += crane_fb_integral_step(&s->i_theta, r.theta - meas->theta, period, m22 * wi,
                                                effort_ff[1] + *dm_b, limit[1]);
            }
        }
    }
}
