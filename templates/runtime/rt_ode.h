/* rt_ode.h - fixed-step integration of x' = f(t, x) over a communication step, inputs held. */
#ifndef RT_ODE_H
#define RT_ODE_H

#include <stddef.h>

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
 * values.  carry: NULL (x += increment), or n compensation terms kept with the state from one call to
 * the next (0 at the start) with which every increment is added by compensated (Kahan) summation -
 * for slowly moving states such as parameter estimates, whose small increments a float would
 * otherwise round away step after step.  Returns 0, or the first non-zero value of f (x then holds
 * the last completed sub-step). */
int rt_rk4(rt_rhs f, void *context, rt_real t0, rt_real step, long substeps, rt_real *x, rt_real *carry, int n,
           rt_real *work);

/* *x += increment by compensated (Kahan) summation: *carry holds the part of the previous increments
 * that the rounding of *x lost (0 at the start), and is updated. */
void rt_accumulate(rt_real *x, rt_real *carry, rt_real increment);

#endif /* RT_ODE_H */
