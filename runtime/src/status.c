/*
 * The runtime's shared checks (craneruntime/status.h). Bottom layer: no runtime include.
 */
#include <math.h>
#include <stddef.h>

#include "craneruntime/status.h"

crane_rt_status_t crane_rt_fail(crane_diag_t *diag, const char *field, double value, double lo, double hi)
{
    if (diag != NULL) {
        diag->field = field;
        diag->value = value;
        diag->min = lo;
        diag->max = hi;
    }
    return CRANE_RT_E_CONFIG;
}

bool crane_rt_in_range(double v, double lo, double hi)
{
    return (isfinite(v) != 0) && (v >= lo) && (v <= hi);
}
