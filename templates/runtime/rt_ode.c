/* rt_ode.c - see rt_ode.h. */
#include "rt_ode.h"

long rt_substeps(rt_real step, rt_real max_step, long limit) {
    rt_real count;
    if (!(max_step > RT(0.0))) return 0;
    count = rt_ceil(step / max_step - RT(1e-9));
    if (!(count <= (rt_real)limit)) return 0; /* also NaN and infinity: never converted to long */
    return count < RT(1.0) ? 1 : (long)count;
}

void rt_accumulate(rt_real *x, rt_real *carry, rt_real increment) {
    const rt_real y = increment - *carry;
    const rt_real sum = *x + y;
    *carry = (sum - *x) - y; /* what of y the sum lost (algebraically 0) */
    *x = sum;
}

int rt_rk4(rt_rhs f, void *context, rt_real t0, rt_real step, long substeps, rt_real *x, rt_real *carry, int n,
           rt_real *work) {
    rt_real *k1 = work, *k2 = work + n, *k3 = work + 2 * n, *k4 = work + 3 * n, *xs = work + 4 * n;
    const rt_real h = step / (rt_real)substeps;
    long s;
    int i, status;
    for (s = 0; s < substeps; s++) {
        const rt_real t = t0 + (rt_real)s * h;
        if ((status = f(context, t, x, k1)) != 0) return status;
        for (i = 0; i < n; i++) xs[i] = x[i] + RT(0.5) * h * k1[i];
        if ((status = f(context, t + RT(0.5) * h, xs, k2)) != 0) return status;
        for (i = 0; i < n; i++) xs[i] = x[i] + RT(0.5) * h * k2[i];
        if ((status = f(context, t + RT(0.5) * h, xs, k3)) != 0) return status;
        for (i = 0; i < n; i++) xs[i] = x[i] + h * k3[i];
        if ((status = f(context, t + h, xs, k4)) != 0) return status;
        for (i = 0; i < n; i++) {
            const rt_real increment = h / RT(6.0) * (k1[i] + RT(2.0) * k2[i] + RT(2.0) * k3[i] + k4[i]);
            if (carry)
                rt_accumulate(&x[i], &carry[i], increment);
            else
                x[i] += increment;
        }
    }
    return 0;
}
