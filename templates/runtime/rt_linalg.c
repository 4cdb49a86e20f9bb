/* rt_linalg.c - see rt_linalg.h. */
#include "rt_linalg.h"

int rt_cholesky_solve(rt_real *A, rt_real *b, int n) {
    int i, j, k;
    for (j = 0; j < n; j++) {
        rt_real s = A[j * n + j];
        for (k = 0; k < j; k++) s -= A[j * n + k] * A[j * n + k];
        if (!(s > RT(0.0))) return -1;
        A[j * n + j] = rt_sqrt(s);
        for (i = j + 1; i < n; i++) {
            rt_real r = A[i * n + j];
            for (k = 0; k < j; k++) r -= A[i * n + k] * A[j * n + k];
            A[i * n + j] = r / A[j * n + j];
        }
    }
    for (i = 0; i < n; i++) { /* L y = b */
        rt_real r = b[i];
        for (k = 0; k < i; k++) r -= A[i * n + k] * b[k];
        b[i] = r / A[i * n + i];
    }
    for (i = n - 1; i >= 0; i--) { /* L^T x = y */
        rt_real r = b[i];
        for (k = i + 1; k < n; k++) r -= A[k * n + i] * b[k];
        b[i] = r / A[i * n + i];
    }
    return 0;
}
