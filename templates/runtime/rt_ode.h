/* rt_ode.h - fixed-step integration of x' = f(t, x) over a communication step, inputs held. */
#ifndef RT_ODE_H
#define RT_ODE_H

#include "rt_real.h"

/* Right-hand side: dx = f(t, x) for n = the size given to rt_rk4; context carries the held inputs
 * and parameters.  Returns 0, or non-zero to stop the integration (the value is passed on). */
typedef int (*rt_rhs)(void *context, rt_real t, const rt_real *x, rt_real *dx);

/* The number of equal sub-steps of at most max_step that make up step: ceil(step / max_step - 1e-9),
 * at least 1.  0 if that is not a finite number of at most limit sub-steps (max_step <= 0, NaN, a
 * step far too long): the caller reports it, nothing is integrated. */
long rt_substeps(rt_real step, rt_real max_step, long limit);

/* Classical RK4 with `substeps` equal steps h = step / substeps from t0: x (n values) is advanced in
 * place to t0 + step; the stages are evaluated at t0 + s h, + h/2, + h/2, + h.  work holds 5 n
 * values.  Returns 0, or the first non-zero value of f (x then holds the last completed sub-step). */
int rt_rk4(rt_rhs f, void *context, rt_real t0, rt_real step, long substeps, rt_real *x, int n, rt_real *work);

#endif /* RT_ODE_H */
