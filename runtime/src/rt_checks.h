/*
 * Configuration checks shared by the runtime's program modules (program.c, feedback.c). Internal:
 * not installed. Defined in program.c.
 */
#ifndef CRANERUNTIME_RT_CHECKS_H
#define CRANERUNTIME_RT_CHECKS_H

#include <stdbool.h>

#include "craneopt/status.h"
#include "craneruntime/feedback.h"

/* Fills diag (when given) with the offending field, value and range; returns CRANE_RT_E_CONFIG. */
crane_rt_status_t crane_rt_fail(crane_diag_t *diag, const char *field, double value, double lo, double hi);

/* True when v is finite and within [lo, hi]. */
bool crane_rt_in_range(double v, double lo, double hi);

#endif /* CRANERUNTIME_RT_CHECKS_H */
