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

/*
 * One status space per library, so a code says where it came from: lib/ (crane_status_t,
 * craneopt/status.h) -1..-99, can/ (crane_can_status_t, cranecan/status.h) -100..-199, the
 * runtime -200..-299. 0 is success everywhere.
 */
typedef int32_t crane_rt_status_t;
#define CRANE_RT_OK ((crane_rt_status_t)0)
#define CRANE_RT_E_NULL ((crane_rt_status_t)-200)   /**< a required pointer argument is NULL */
#define CRANE_RT_E_CONFIG ((crane_rt_status_t)-201) /**< configuration invalid (diag names it) */
#define CRANE_RT_E_PLAN ((crane_rt_status_t)-202)   /**< planning error at phase entry */
#define CRANE_RT_E_IO ((crane_rt_status_t)-203)     /**< CAN / OS call failed */
#define CRANE_RT_E_STATE ((crane_rt_status_t)-204)  /**< called in the wrong state */
#define CRANE_RT_E_RANGE ((crane_rt_status_t)-205)  /**< a value beyond its configured limit (never clamped) */

/** Fills diag (when given) with the offending field, value and range; returns CRANE_RT_E_CONFIG. */
crane_rt_status_t crane_rt_fail(crane_diag_t *diag, const char *field, double value, double lo, double hi);

/** True when v is finite and within [lo, hi]. */
bool crane_rt_in_range(double v, double lo, double hi);

#ifdef __cplusplus
}
#endif

#endif /* CRANERUNTIME_STATUS_H */
