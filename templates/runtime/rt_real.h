/* rt_real.h - the floating-point type of the model cores and of the model functions.
 *
 * double by default (the FMUs, whose variables are Float64); float when compiled with
 * -DRT_SINGLE (an exported controller for a single-precision FPU).  Literals are written
 * RT(0.5) (0.5 or 0.5f) and the type-generic math of tgmath.h picks sin or sinf by the
 * argument, so one source serves both precisions and a single build promotes nothing to
 * double (-Wdouble-promotion clean).  A literal inside RT() always has a point or an
 * exponent (RT(2.0), not RT(2)). */
#ifndef RT_REAL_H
#define RT_REAL_H

#include <tgmath.h>

#ifdef RT_SINGLE
typedef float rt_real;
#define RT(x) x##f
#else
typedef double rt_real;
#define RT(x) x
#endif

#endif /* RT_REAL_H */
