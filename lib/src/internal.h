/*
 * Internal helpers shared by the craneopt modules. Not installed, not part of the API.
 */
#ifndef CRANEOPT_INTERNAL_H
#define CRANEOPT_INTERNAL_H

#include <stdbool.h>

#include "craneopt/status.h"

/* Fills diag (when given) and returns status; the one place that writes diagnostics. */
crane_status_t crane_fail(crane_status_t status, crane_diag_t *diag, const char *field,
                          crane_real_t value, crane_real_t min, crane_real_t max);

/* CRANE_OK when value is finite and within [min, max]; otherwise the error with diag filled in. */
crane_status_t crane_check_range(const char *field, crane_real_t value, crane_real_t min, crane_real_t max,
                                 crane_diag_t *diag);

/* True when value is neither NaN nor infinite. */
bool crane_is_finite(crane_real_t value);

#endif /* CRANEOPT_INTERNAL_H */
