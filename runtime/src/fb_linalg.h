/*
 * Matrix helpers of the tracking feedback's design (fb_linalg.c). Internal: not installed.
 */
#ifndef CRANERUNTIME_FB_LINALG_H
#define CRANERUNTIME_FB_LINALG_H

#include <stdbool.h>
#include <stdint.h>

#include "craneruntime/feedback.h"

/* A matrix in a struct: const-correct passing of 2-D arrays in C11. */
typedef struct {
    double a[CRANE_FB_NZ][CRANE_FB_NZ];
} crane_rt_mat_t;

void crane_rt_mat_eye(crane_rt_mat_t *c);
/* c = a b (c may alias a or b) */
void crane_rt_mat_mul(const crane_rt_mat_t *a, const crane_rt_mat_t *b, crane_rt_mat_t *c);
void crane_rt_mat_transpose(const crane_rt_mat_t *a, crane_rt_mat_t *c);
double crane_rt_mat_norm1(const crane_rt_mat_t *a);
bool crane_rt_mat_finite(const crane_rt_mat_t *a);
/* Gauss-Jordan inverse with partial pivoting; false when singular. */
bool crane_rt_mat_inv(const crane_rt_mat_t *a, crane_rt_mat_t *inv);
/* e = exp(m): scaling and squaring with a truncated Taylor series (fixed order). */
bool crane_rt_mat_expm(const crane_rt_mat_t *m, crane_rt_mat_t *e);
/* The DARE by the structure-preserving doubling algorithm (fb_linalg.c); false when it does not
 * converge within its step bound or a value is not finite. */
bool crane_rt_dare_sda(const crane_rt_mat_t *a0, const crane_rt_mat_t *g0, const crane_rt_mat_t *h0,
                       crane_rt_mat_t *p);

#endif /* CRANERUNTIME_FB_LINALG_H */
