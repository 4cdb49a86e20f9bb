/* rt_adaptive.c - see rt_adaptive.h. */
#include "rt_adaptive.h"

#include <math.h>

double rt_norm2(const double *x, int n) {
    double r = 0.0;
    int i;
    for (i = 0; i < n; i++) r += x[i] * x[i];
    return sqrt(r);
}

double rt_switching_sigma(double norm, double bound, double sigma0) {
    if (norm < bound) return 0.0;
    if (norm < 2.0 * bound) return sigma0 * (norm / bound - 1.0);
    return sigma0;
}
