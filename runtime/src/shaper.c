/*
 * shaper.c - trapezoid, ZV and ZVD reference moves (craneruntime/shaper.h, docs/CONTROL.md).
 */
#include <math.h>
#include <stddef.h>

#include "craneruntime/shaper.h"
#include "craneruntime/status.h"

#define TWO_PI 6.283185307179586
/* The shaper may take at most this share of the phase time: the trapezoid keeps a third. */
#define SHAPER_SHARE_MAX (2.0 / 3.0)

crane_rt_status_t crane_shaped_move_init(crane_shaped_move_t *mv, crane_reference_t kind, double x0, double x1,
                                         double duration, double rope_length, double g, crane_diag_t *diag)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if (mv == NULL) {
        st = CRANE_RT_E_NULL;
    } else if ((kind != CRANE_REF_TRAPEZOID) && (kind != CRANE_REF_ZV) && (kind != CRANE_REF_ZVD)) {
        st = crane_rt_fail(diag, "control.reference", (double)kind, (double)CRANE_REF_TRAPEZOID,
                           (double)CRANE_REF_ZVD);
    } else if (!crane_rt_in_range(x0, -1.0e4, 1.0e4)) {
        st = crane_rt_fail(diag, "shaper.x0", x0, -1.0e4, 1.0e4);
    } else if (!crane_rt_in_range(x1, -1.0e4, 1.0e4)) {
        st = crane_rt_fail(diag, "shaper.x1", x1, -1.0e4, 1.0e4);
    } else if (!crane_rt_in_range(duration, 0.1, 1.0e4)) {
        st = crane_rt_fail(diag, "shaper.duration", duration, 0.1, 1.0e4);
    } else if (!crane_rt_in_range(rope_length, 0.01, 1.0e3)) {
        st = crane_rt_fail(diag, "shaper.rope_length", rope_length, 0.01, 1.0e3);
    } else if (!crane_rt_in_range(g, 0.1, 100.0)) {
        st = crane_rt_fail(diag, "shaper.g", g, 0.1, 100.0);
    } else {
        const double period = TWO_PI * sqrt(rope_length / g);
        mv->x0 = x0;
        mv->distance = x1 - x0;
        for (uint32_t i = 0U; i < CRANE_SHAPER_IMPULSES; i++) {
            mv->amp[i] = 0.0;
            mv->delay[i] = 0.0;
        }
        if (kind == CRANE_REF_TRAPEZOID) {
            mv->n = 1U;
            mv->amp[0] = 1.0;
        } else if (kind == CRANE_REF_ZV) {
            mv->n = 2U;
            mv->amp[0] = 0.5;
            mv->amp[1] = 0.5;
            mv->delay[1] = 0.5 * period;
        } else {
            mv->n = 3U;
            mv->amp[0] = 0.25;
            mv->amp[1] = 0.5;
            mv->amp[2] = 0.25;
            mv->delay[1] = 0.5 * period;
            mv->delay[2] = period;
        }
        const double shaper = mv->delay[mv->n - 1U];
        if (shaper > (SHAPER_SHARE_MAX * duration)) {
            st = crane_rt_fail(diag, "shaper.duration", duration, shaper / SHAPER_SHARE_MAX, 1.0e4);
        } else {
            mv->t_move = duration - shaper;
            mv->t_acc = mv->t_move / 3.0;
            /* equal thirds: D = v (t_move - t_acc) */
            mv->v_peak = mv->distance / (mv->t_move - mv->t_acc);
            mv->accel = mv->v_peak / mv->t_acc;
        }
    }
    return st;
}

/* The unshaped trapezoid, relative to its start. */
static void trapezoid(const crane_shaped_move_t *mv, double t, double *x, double *v, double *a)
{
    const double ta = mv->t_acc;
    const double tm = mv->t_move;
    if (t <= 0.0) {
        *x = 0.0;
        *v = 0.0;
        *a = 0.0;
    } else if (t < ta) {
        *x = 0.5 * mv->accel * t * t;
        *v = mv->accel * t;
        *a = mv->accel;
    } else if (t < (tm - ta)) {
        *x = (0.5 * mv->accel * ta * ta) + (mv->v_peak * (t - ta));
        *v = mv->v_peak;
        *a = 0.0;
    } else if (t < tm) {
        const double r = tm - t;
        *x = mv->distance - (0.5 * mv->accel * r * r);
        *v = mv->accel * r;
        *a = -mv->accel;
    } else {
        *x = mv->distance;
        *v = 0.0;
        *a = 0.0;
    }
}

crane_rt_status_t crane_shaped_move_eval(const crane_shaped_move_t *mv, double t, double *x, double *v, double *a)
{
    crane_rt_status_t st = CRANE_RT_OK;
    if ((mv == NULL) || (x == NULL) || (v == NULL) || (a == NULL)) {
        st = CRANE_RT_E_NULL;
    } else if (isfinite(t) == 0) {
        st = CRANE_RT_E_CONFIG;
    } else {
        double sx = 0.0;
        double sv = 0.0;
        double sa = 0.0;
        for (uint32_t i = 0U; (i < mv->n) && (i < CRANE_SHAPER_IMPULSES); i++) {
            double xi = 0.0;
            double vi = 0.0;
            double ai = 0.0;
            trapezoid(mv, t - mv->delay[i], &xi, &vi, &ai);
            sx += mv->amp[i] * xi;
            sv += mv->amp[i] * vi;
            sa += mv->amp[i] * ai;
        }
        *x = mv->x0 + sx;
        *v = sv;
        *a = sa;
    }
    return st;
}
