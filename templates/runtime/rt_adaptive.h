/* rt_adaptive.h - pieces shared by the adaptive laws. */
#ifndef RT_ADAPTIVE_H
#define RT_ADAPTIVE_H

#include "rt_real.h"

/* Euclidean norm of x[0..n-1]. */
rt_real rt_norm2(const rt_real *x, int n);

/* The switching sigma of Eq. (19) (ERRATA), also Eqs. (107)-(108): 0 for norm < bound,
 * sigma0 (norm / bound - 1) for bound <= norm < 2 bound, sigma0 beyond. */
rt_real rt_switching_sigma(rt_real norm, rt_real bound, rt_real sigma0);

#endif /* RT_ADAPTIVE_H */
