/* rt_real.h - the floating-point type of the model cores and of the model functions.
 *
 * double by default (the FMUs, whose variables are Float64); float when compiled with
 * -DRT_SINGLE (an exported controller for a single-precision FPU).  Literals are written
 * RT(0.5) (0.5 or 0.5f) and the math functions rt_sin, rt_sqrt, ... (sin or sinf, ...), so
 * one source serves both precisions and a single build promotes nothing to double
 * (-Wdouble-promotion clean).  A literal inside RT() always has a point or an exponent
 * (RT(2.0), not RT(2)). */
#ifndef RT_REAL_H
#define RT_REAL_H

#include <math.h>

#ifdef RT_SINGLE
typedef float rt_real;
#define RT(x) x##f
#define RT_MATH(name) name##f
#else
typedef double rt_real;
#define RT(x) x
#define RT_MATH(name) name
#endif

#define rt_sin RT_MATH(sin)
#define rt_cos RT_MATH(cos)
#define rt_tan RT_MATH(tan)
#define rt_exp RT_MATH(exp)
#define rt_expm1 RT_MATH(expm1)
#define rt_sqrt RT_MATH(sqrt)
#define rt_pow RT_MATH(pow)
#define rt_fabs RT_MATH(fabs)
#define rt_ceil RT_MATH(ceil)
#define rt_floor RT_MATH(floor)
#define rt_fmin RT_MATH(fmin)
#define rt_fmax RT_MATH(fmax)

#endif /* RT_REAL_H */
