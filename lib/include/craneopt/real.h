/*
 * craneopt/real.h - the library's one real type, crane_real_t, and everything that must follow it.
 *
 * double by default. A build defining CRANE_REAL_FLOAT (CMake: -DCRANE_REAL=float) makes every
 * field, argument and computation of the library single precision, for microcontrollers whose FPU
 * has no double (Cortex-M4F): there double would be emulated in software. The definition changes
 * struct layouts, so the library and every translation unit that uses its headers must agree on
 * it: CMake makes it a PUBLIC compile definition of craneopt and writes it into craneopt.pc.
 *
 * What float costs (docs/DEPLOYMENT.md, section 3): up to tc = 60 s every quantity stays within
 * ~5e-6 of its scale; beyond ~100 s the basis' scaling factor e^{-sqrt(3) tc/2} underflows float.
 * Hence CRANE_REAL_TC_MAX, and the other limits below that depend on the precision.
 */
#ifndef CRANEOPT_REAL_H
#define CRANEOPT_REAL_H

#include <float.h>
#include <math.h>

#if defined(CRANE_REAL_FLOAT)

typedef float crane_real_t;

/* A floating literal of the real type: CRANE_R(0.5) is 0.5f here, so float code never touches a
 * double constant (which would promote the whole expression) and the value is rounded once. The
 * argument must be the literal itself, not a macro: token pasting does not expand it first. */
/* cppcheck-suppress misra-c2012-20.10 ; token pasting is the only portable way to write a literal of the configured type */
#define CRANE_R(c) (c##f)

#define CRANE_SIN sinf
#define CRANE_COS cosf
#define CRANE_TAN tanf
#define CRANE_EXP expf
#define CRANE_ACOS acosf
#define CRANE_ATAN2 atan2f
#define CRANE_HYPOT hypotf
#define CRANE_POW powf
#define CRANE_LOG2 log2f
#define CRANE_CEIL ceilf
#define CRANE_FMIN fminf
#define CRANE_FMAX fmaxf
#define CRANE_FABS fabsf
#define CRANE_SQRT sqrtf

/* cppcheck-suppress misra-c2012-2.5 ; for the library's users and tests: error bounds in ulp of the real type */
#define CRANE_REAL_EPSILON FLT_EPSILON

/* [s] e^{-sqrt(3) tc/2} reaches FLT_MIN (1.2e-38) at tc ~ 101 s; at 60 s it is 2.7e-23 and the
 * measured error is still ~5e-6 (docs/DEPLOYMENT.md), at 120 s it is O(1). */
#define CRANE_REAL_TC_MAX 60.0f
/* solve4's smallest scaled pivot: ~42 ulp of 1, the same multiple of the precision as double's 1e-14 */
#define CRANE_REAL_PIVOT_MIN 5.0e-6f
/* [s] shortest tc of the smooth programme: its scaled 5x5's Skeel condition is 4e8 at 1 s, 1e6 at
 * 2 s, 2e3 at 5 s and ~500 at 8 s (docs/NUMERICS.md); at 8 s float keeps its ~1e-4 of scale */
#define CRANE_REAL_SMOOTH_TC_MIN 8.0f
/* [s] finest tc search tolerance: ~26 ulp of tc at CRANE_REAL_TC_MAX, so every bisection step still
 * moves the bracket (the ulp of 60 s is 3.8e-6 s) */
#define CRANE_REAL_TC_TOLERANCE_MIN 1.0e-4f
/* smallest allowed singularity guard |cos(phi - theta)|: cos_gamma carries ~3 ulp of absolute
 * rounding error (~4e-7 in float), so at 1e-3 the guard still decides on a value accurate to 4e-4 */
#define CRANE_REAL_COS_GAMMA_MIN 1.0e-3f

#else

typedef double crane_real_t;

#define CRANE_R(c) (c)

#define CRANE_SIN sin
#define CRANE_COS cos
#define CRANE_TAN tan
#define CRANE_EXP exp
#define CRANE_ACOS acos
#define CRANE_ATAN2 atan2
#define CRANE_HYPOT hypot
#define CRANE_POW pow
#define CRANE_LOG2 log2
#define CRANE_CEIL ceil
#define CRANE_FMIN fmin
#define CRANE_FMAX fmax
#define CRANE_FABS fabs
#define CRANE_SQRT sqrt

/* cppcheck-suppress misra-c2012-2.5 ; for the library's users and tests: error bounds in ulp of the real type */
#define CRANE_REAL_EPSILON DBL_EPSILON

/* [s] e^{-sqrt(3) tc/2} = 1.4e-226 at 600 s: far above the double underflow (2.2e-308) */
#define CRANE_REAL_TC_MAX 600.0
/* solve4's smallest scaled pivot: ~45 ulp of 1 */
#define CRANE_REAL_PIVOT_MIN 1e-14
/* [s] shortest tc of the smooth programme: Skeel condition 1.3e6 at 2 s leaves ~3e-10 of scale
 * (4e8 at 1 s would not keep the 1e-9 of the boundary conditions) */
#define CRANE_REAL_SMOOTH_TC_MIN 2.0
/* [s] finest tc search tolerance */
#define CRANE_REAL_TC_TOLERANCE_MIN 1e-6
/* smallest allowed singularity guard |cos(phi - theta)| */
#define CRANE_REAL_COS_GAMMA_MIN 1e-6

#endif

#endif /* CRANEOPT_REAL_H */
