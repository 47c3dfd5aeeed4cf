/*
 * craneruntime/feedback.h - tracking feedback of crane-runtime (docs/CONTROL.md): the planner's
 * feedforward plus a discrete LQR state feedback on the suspension point (trolley / sheave C) and
 * the rope angle, gains scheduled on the rope length. Pure: no I/O, no heap, no recursion.
 *
 * Model (linearised trolley-pendulum about the reference, small psi, l' neglected; psi > 0 when the
 * suspension point leads the payload, payload x = xi - l sin psi):
 *     m1 xi'' = F - m g psi                (from (m1 + m) xi'' - m l psi'' = F, l psi'' - xi'' + g psi = 0)
 *     l psi'' = xi'' - g psi
 * states x = [xi - xi_ref, xi' - xi_ref', psi - psi_ref, psi' - psi_ref'], input u = dF / F_s
 * (F_s: a force scale, the drive force limit on the bridge), exact zero-order hold at the period
 * T, and one cycle of latency (the drives apply a setpoint at the next SYNC): z = [x, u_prev],
 *     z+ = Az z + Bz u,   Az = [Ad Bd; 0 0],  Bz = [0; 1],   u = -K(l) z,  dF = F_s u.
 * Weights on the payload's position and velocity error and on the rope angle and rate:
 *     J = sum z' S' diag(q_position, q_velocity, q_angle, q_rate, 0) S z + r_force dF^2,
 *     S: e_x = e_xi - l e_psi, e_x' = e_xi' - l e_psi' (linearised payload error).
 * At each phase entry the gains are solved (structure-preserving doubling for the DARE, a fixed
 * number of steps) at CRANE_FB_TABLE rope lengths spanning the phase's planned rope range; per
 * tick they are interpolated linearly on the measured rope length (clamped to the table).
 * The state error is estimated by a steady-state Kalman filter (current-estimator form) from the
 * measured errors y = [e_xi, e_xi', e_psi] (the rope rate is not measured; a differenced angle
 * would carry the sensor noise times the rate gain into the force):
 *     xp = Ad xh_(k-1) + Bd F_s u_(k-2),   xh_k = xp + M (y_k - C xp),   u_k = -K [xh_k, u_(k-1)]
 * with the measurement noise V = diag(POS, VEL, angle_noise)^2 and disturbance forces of std
 * force_noise on the trolley and on the payload (W = (Bd Bd' + Bw Bw') force_noise^2 + floor);
 * M is solved with the gains (the dual DARE, same doubling) and scheduled the same way.
 */
#ifndef CRANERUNTIME_FEEDBACK_H
#define CRANERUNTIME_FEEDBACK_H

#include <stdbool.h>
#include <stdint.h>

#include "craneopt/planner.h"
#include "craneruntime/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CRANE_FB_NX 4U     /**< plant states */
#define CRANE_FB_NZ 5U     /**< plant states + the delayed input */
#define CRANE_FB_TABLE 8U  /**< rope lengths of one gain table */
#define CRANE_FB_NY 3U     /**< measured errors: e_xi, e_xi', e_psi */
#define CRANE_FB_NOBS 32U  /**< observer data per table point: M (4x3), Ad (4x4), Bd F_s (4) */
#define CRANE_FB_POS_NOISE 1.0e-3  /**< trolley / sheave position measurement std [m] */
#define CRANE_FB_VEL_NOISE 1.0e-2  /**< trolley / sheave velocity measurement std [m/s] */
#define CRANE_FB_W_FLOOR 1.0e-12   /**< process noise floor on every state */

/** [control] of runtime.ini (docs/RUNTIME.md, docs/CONTROL.md). */
typedef struct {
    bool enabled;          /**< feedback = on | off; off: outputs bit-identical to the feedforward */
    double q_position;     /**< payload position error weight [1/m^2] */
    double q_velocity;     /**< payload velocity error weight [s^2/m^2] */
    double q_angle;        /**< rope angle error weight [1/rad^2] */
    double q_rate;         /**< rope rate error weight [s^2/rad^2] */
    double r_force;        /**< force correction weight [1/N^2] */
    double angle_noise;    /**< rope angle measurement std [rad] (observer) */
    double force_noise;    /**< disturbance force std on trolley and payload [N] (observer) */
    uint32_t hold_cycles;  /**< active position hold + sway damping at the start of HANDBACK */
    bool harbour_cascade;  /**< harbour: harbour_sway = cascade (the sway loop shapes the servo's reference) */
    double sway_bandwidth; /**< harbour cascade: closed-loop payload poles [rad/s] (servo.h) */
    double sway_observer;  /**< harbour cascade: observer poles [rad/s] */
    double sway_latency;   /**< harbour cascade: the rope angle's latency, compensated on the reference [s] */
    bool harbour_integral; /**< harbour: harbour_integral = on (integral action in the joint servo) */
    double integral_bandwidth; /**< harbour: the joint servo's integral corner [rad/s] */
    bool bridge_integral;  /**< bridge: bridge_integral = on (integral of the payload position error) */
    double bridge_integral_bandwidth; /**< bridge: its corner wi [rad/s] (gain k_x wi) */
} crane_feedback_config_t;

/** One design point of the model. */
typedef struct {
    double m1;       /**< trolley mass, or the sheave's equivalent mass (harbour) [kg] */
    double m;        /**< nominal payload mass [kg] */
    double g;        /**< [m/s^2] */
    double l;        /**< rope length [m] */
    double period;   /**< T [s] */
    double f_scale;  /**< F_s [N] */
} crane_fb_model_t;

/** Gains at CRANE_FB_TABLE rope lengths (ascending), for u = dF / f_scale. */
typedef struct {
    double l[CRANE_FB_TABLE];
    double k[CRANE_FB_TABLE][CRANE_FB_NZ];
    double obs[CRANE_FB_TABLE][CRANE_FB_NOBS]; /**< M row-major [0..11], Ad [12..27], Bd F_s [28..31] */
    double f_scale;
    bool valid;
} crane_fb_table_t;

/** The harbour crane's sway cascade and joint integrators (servo.h; treat as private). */
typedef struct {
    double xh;         /**< estimated payload horizontal error [m] */
    double vh;         /**< its rate [m/s] */
    double ec_prev;    /**< sheave error of the last tick: the pendulum's input over the interval [m] */
    double d;          /**< sheave reference correction [m] (horizontal, sheave height kept) */
    double d_dot;      /**< [m/s] */
    double a;          /**< its acceleration over the current tick [m/s^2] */
    double i_phi;      /**< integral of the jib angle error [rad s] */
    double i_theta;    /**< integral of the lever angle error [rad s] */
    bool primed;       /**< xh, vh valid */
} crane_harbour_loop_t;

/** Loop state (treat as private). */
typedef struct {
    crane_fb_table_t table;
    double u_prev;     /**< last correction sent, scaled (dF / f_scale) */
    double u_prev2;    /**< the one before (applied by the plant during the last cycle) */
    double xh[CRANE_FB_NX]; /**< estimated state error */
    bool primed;       /**< xh valid */
    double i_pos;      /**< bridge integral: the estimated payload position error's integral [m s] */
    crane_harbour_loop_t harbour; /**< harbour crane: sway cascade and joint integrators */
} crane_feedback_t;

/** Reference of one tick (the planner's suspension point and rope angle). */
typedef struct {
    double xi;       /**< [m] */
    double xi_dot;   /**< [m/s] */
    double psi;      /**< [rad] */
    double psi_dot;  /**< [rad/s] */
    double phi;      /**< harbour: jib angle [rad] (the joint servo's reference) */
    double phi_dot;  /**< [rad/s] */
    double theta;    /**< harbour: lever angle [rad] */
    double theta_dot; /**< [rad/s] */
} crane_fb_ref_t;

/** Ranges of the [control] values; diag names the key ("control.q_position", ...). */
crane_rt_status_t crane_fb_config_check(const crane_feedback_config_t *cfg, crane_diag_t *diag);

/** Continuous model matrices A (4x4) and B (4) at the design point. */
crane_rt_status_t crane_fb_continuous(const crane_fb_model_t *mdl, double a[CRANE_FB_NX][CRANE_FB_NX],
                                      double b[CRANE_FB_NX]);

/** Augmented discrete model (exact ZOH + one cycle of latency), input scaled by f_scale. */
crane_rt_status_t crane_fb_augmented(const crane_fb_model_t *mdl, double az[CRANE_FB_NZ][CRANE_FB_NZ],
                                     double bz[CRANE_FB_NZ]);

/** The weight matrix Q (5x5) and the scalar R of the scaled problem at the design point. */
crane_rt_status_t crane_fb_weights(const crane_feedback_config_t *cfg, const crane_fb_model_t *mdl,
                                   double q[CRANE_FB_NZ][CRANE_FB_NZ], double *r);

/**
 * Discrete LQR at one design point: P (the DARE solution, may be NULL) and K (u = -K z).
 * CRANE_RT_E_PLAN when the doubling does not converge or a value is not finite.
 */
crane_rt_status_t crane_fb_design(const crane_feedback_config_t *cfg, const crane_fb_model_t *mdl,
                                  double k[CRANE_FB_NZ], double p[CRANE_FB_NZ][CRANE_FB_NZ]);

/** Steady-state Kalman gain M (4x3, current-estimator form) at one design point. */
crane_rt_status_t crane_fb_observer(const crane_feedback_config_t *cfg, const crane_fb_model_t *mdl,
                                    double m[CRANE_FB_NX][CRANE_FB_NY]);

/** A table over [lmin, lmax] (mdl->l ignored); lmin == lmax gives one repeated point. */
crane_rt_status_t crane_fb_table_build(const crane_feedback_config_t *cfg, const crane_fb_model_t *mdl,
                                       double lmin, double lmax, crane_fb_table_t *table);

/** Gains at rope length l: linear interpolation, clamped to the table's range. */
void crane_fb_gains(const crane_fb_table_t *table, double l, double k[CRANE_FB_NZ]);

/** Observer data at rope length l, interpolated like the gains (CRANE_FB_NOBS values). */
void crane_fb_observer_data(const crane_fb_table_t *table, double l, double obs[CRANE_FB_NOBS]);

/** Resets the loop state (no correction sent, estimate empty); keeps the table. */
void crane_fb_reset(crane_feedback_t *fb);

/**
 * One tick: the horizontal force correction dF [N] for the measured suspension point (xi, xi_dot),
 * the measured rope angle psi and rope length l. Updates the estimate and u_prev.
 * Returns 0 when the table is not valid.
 */
double crane_fb_step(crane_feedback_t *fb, const crane_feedback_config_t *cfg, double period,
                     const crane_fb_ref_t *ref, double xi, double xi_dot, double psi, double l);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_FEEDBACK_H */
