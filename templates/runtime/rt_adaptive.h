/* rt_adaptive.h - pieces shared by the adaptive laws. */
#ifndef RT_ADAPTIVE_H
#define RT_ADAPTIVE_H

/* Euclidean norm of x[0..n-1]. */
double rt_norm2(const double *x, int n);

/* The switching sigma of Eq. (19) (ERRATA), also Eqs. (107)-(108): 0 for norm < bound,
 * sigma0 (norm / bound - 1) for bound <= norm < 2 bound, sigma0 beyond. */
double rt_switching_sigma(double norm, double bound, double sigma0);

#endif /* RT_ADAPTIVE_H */
