/*
 * craneruntime/status.h - the runtime's status codes and the configuration checks every runtime
 * module shares. The bottom layer of runtime/src (docs/RUNTIME.md "Layers"): it depends on nothing
 * of the runtime, so the control laws and the planner can be linked and tested without the rest.
 */
#ifndef CRANERUNTIME_STATUS_H
#define CRANERUNTIME_STATUS_H

#include <stdbool.h>
#include <stdint.h>

#include "craneopt/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef int32_t crane_rt_status_t;
#define CRANE_RT_OK ((crane_rt_status_t)0)
#define CRANE_RT_E_NULL ((crane_rt_status_t)-1)
#define CRANE_RT_E_CONFIG ((crane_rt_status_t)-2)   /**< configuration invalid (diag names it) */
#define CRANE_RT_E_PLAN ((crane_rt_status_t)-3)     /**< planning error at phase entry */
#define CRANE_RT_E_IO ((crane_rt_status_t)-4)       /**< CAN / OS call failed */
#define CRANE_RT_E_STATE ((crane_rt_status_t)-5)    /**< called in the wrong state */

/** Fills diag (when given) with the offending field, value and range; returns CRANE_RT_E_CONFIG. */
crane_rt_status_t crane_rt_fail(crane_diag_t *diag, const char *field, double value, double lo, double hi);

/** True when v is finite and within [lo, hi]. */
bool crane_rt_in_range(double v, double lo, double hi);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_STATUS_H */
