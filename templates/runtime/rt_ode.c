/* rt_ode.c - see rt_ode.h. */
#include "rt_ode.h"

#include <math.h>

long rt_substeps(double step, double max_step, long limit) {
    double count;
    if (!(max_step > 0.0)) return 0;
    count = ceil(step / max_step - 1e-9);
    if (!(count <= (double)limit)) return 0; /* also NaN and infinity: never converted to long */
    return count < 1.0 ? 1 : (long)count;
}

int rt_rk4(rt_rhs f, void *context, double t0, double step, long substeps, double *x, int n, double *work) {
    double *k1 = work, *k2 = work + n, *k3 = work + 2 * n, *k4 = work + 3 * n, *xs = work + 4 * n;
    const double h = step / (double)substeps;
    long s;
    int i, status;
    for (s = 0; s < substeps; s++) {
        const double t = t0 + (double)s * h;
        if ((status = f(context, t, x, k1)) != 0) return status;
        for (i = 0; i < n; i++) xs[i] = x[i] + 0.5 * h * k1[i];
        if ((status = f(context, t + 0.5 * h, xs, k2)) != 0) return status;
        for (i = 0; i < n; i++) xs[i] = x[i] + 0.5 * h * k2[i];
        if ((status = f(context, t + 0.5 * h, xs, k3)) != 0) return status;
        for (i = 0; i < n; i++) xs[i] = x[i] + h * k3[i];
        if ((status = f(context, t + h, xs, k4)) != 0) return status;
        for (i = 0; i < n; i++) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    return 0;
}
