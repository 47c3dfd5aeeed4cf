/*
 * Status names and the shared input checks.
 */
#include <math.h>
#include <stddef.h>

#include "internal.h"

const char *crane_status_name(crane_status_t status)
{
    const char *name = "CRANE_E_UNKNOWN";
    switch (status) {
    case CRANE_OK: name = "CRANE_OK"; break;
    case CRANE_E_NULL: name = "CRANE_E_NULL"; break;
    case CRANE_E_NOT_FINITE: name = "CRANE_E_NOT_FINITE"; break;
    case CRANE_E_RANGE: name = "CRANE_E_RANGE"; break;
    case CRANE_E_SINGULAR_SYSTEM: name = "CRANE_E_SINGULAR_SYSTEM"; break;
    case CRANE_E_UNREACHABLE: name = "CRANE_E_UNREACHABLE"; break;
    case CRANE_E_SINGULAR_POSE: name = "CRANE_E_SINGULAR_POSE"; break;
    case CRANE_E_INFEASIBLE: name = "CRANE_E_INFEASIBLE"; break;
    case CRANE_E_DOMAIN: name = "CRANE_E_DOMAIN"; break;
    default: break;
    }
    return name;
}

crane_status_t crane_fail(crane_status_t status, crane_diag_t *diag, const char *field,
                          crane_real_t value, crane_real_t min, crane_real_t max)
{
    if (diag != NULL) {
        diag->field = field;
        diag->value = value;
        diag->min = min;
        diag->max = max;
    }
    return status;
}

bool crane_is_finite(crane_real_t value)
{
    return (isnan(value) == 0) && (isinf(value) == 0);
}

crane_status_t crane_check_range(const char *field, crane_real_t value, crane_real_t min, crane_real_t max,
                                 crane_diag_t *diag)
{
    crane_status_t status = CRANE_OK;
    if (!crane_is_finite(value)) {
        status = crane_fail(CRANE_E_NOT_FINITE, diag, field, value, min, max);
    } else if ((value < min) || (value > max)) {
        status = crane_fail(CRANE_E_RANGE, diag, field, value, min, max);
    } else {
        /* within range */
    }
    return status;
}
