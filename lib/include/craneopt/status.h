/*
 * craneopt/status.h - status codes and diagnostics shared by every craneopt module.
 *
 * Every public function of the library returns a crane_status_t: CRANE_OK (0) on success, a
 * negative code on failure. A failure never produces an output: on any error the output
 * structures are left unspecified and must not be used (the runtime never sends them).
 * Where the failure concerns one input field, the optional crane_diag_t names it together with
 * the offending value and the allowed closed range [min, max], so that a caller can print
 * "which field, which limit" without knowing the library's internals.
 *
 * The library holds no state: no globals, no heap, no I/O. All strings it hands out are string
 * literals with static storage duration.
 */
#ifndef CRANEOPT_STATUS_H
#define CRANEOPT_STATUS_H

#include <stdint.h>

#include "craneopt/real.h"

#ifdef __cplusplus
extern "C" {
#endif

/* lib/'s status space is -1..-99; can/ uses -100..-199 (cranecan/status.h) and the runtime
 * -200..-299 (craneruntime/status.h), so a code names the library it came from. */
typedef int32_t crane_status_t;

#define CRANE_OK ((crane_status_t)0)
/** A required pointer argument was NULL. */
#define CRANE_E_NULL ((crane_status_t)-1)
/** An input field is not finite (NaN or infinity). diag names the field. */
#define CRANE_E_NOT_FINITE ((crane_status_t)-2)
/** An input field is outside its allowed range. diag names the field and the range. */
#define CRANE_E_RANGE ((crane_status_t)-3)
/** The boundary-value system could not be solved to working precision (pivot vanished). */
#define CRANE_E_SINGULAR_SYSTEM ((crane_status_t)-4)
/** The payload path leaves the crane's workspace (link lengths or jib angle range). */
#define CRANE_E_UNREACHABLE ((crane_status_t)-5)
/** The harbour crane's jib and lever are (nearly) aligned: the pose is singular. */
#define CRANE_E_SINGULAR_POSE ((crane_status_t)-6)
/** No cycle time in the searched interval satisfies all limits. diag names the binding limit. */
#define CRANE_E_INFEASIBLE ((crane_status_t)-7)
/** The path is physically impossible for a rope: slack rope or payload at/above the suspension. */
#define CRANE_E_DOMAIN ((crane_status_t)-8)

/** Which field failed, its value, and its allowed closed range. */
typedef struct {
    const char *field; /**< name of the offending field (a string literal), NULL when none */
    crane_real_t value;      /**< the offending value */
    crane_real_t min;  /**< smallest allowed value */
    crane_real_t max;  /**< largest allowed value */
} crane_diag_t;

/** Name of a status code, e.g. "CRANE_E_RANGE"; "CRANE_E_UNKNOWN" for an unknown code. */
const char *crane_status_name(crane_status_t status);

#ifdef __cplusplus
}
#endif

#endif /* CRANEOPT_STATUS_H */
