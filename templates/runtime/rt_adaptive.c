/* rt_adaptive.c - see rt_adaptive.h. */
#include "rt_adaptive.h"

rt_real rt_norm2(const rt_real *x, int n) {
    rt_real r = RT(0.0);
    int i;
    for (i = 0; i < n; i++) r += x[i] * x[i];
    return rt_sqrt(r);
}

rt_real rt_switching_sigma(rt_real norm, rt_real bound, rt_real sigma0) {
    if (norm < bound) return RT(0.0);
    if (norm < RT(2.0) * bound) return sigma0 * (norm / bound - RT(1.0));
    return sigma0;
}
