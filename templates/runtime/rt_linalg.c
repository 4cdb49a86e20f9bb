/* rt_linalg.c - see rt_linalg.h. */
#include "rt_linalg.h"

#include <math.h>

int rt_cholesky_solve(double *A, double *b, int n) {
    int i, j, k;
    for (j = 0; j < n; j++) {
        double s = A[j * n + j];
        for (k = 0; k < j; k++) s -= A[j * n + k] * A[j * n + k];
        if (!(s > 0.0)) return -1;
        A[j * n + j] = sqrt(s);
        for (i = j + 1; i < n; i++) {
            double r = A[i * n + j];
            for (k = 0; k < j; k++) r -= A[i * n + k] * A[j * n + k];
            A[i * n + j] = r / A[j * n + j];
        }
    }
    for (i = 0; i < n; i++) { /* L y = b */
        double r = b[i];
        for (k = 0; k < i; k++) r -= A[i * n + k] * b[k];
        b[i] = r / A[i * n + i];
    }
    for (i = n - 1; i >= 0; i--) { /* L^T x = y */
        double r = b[i];
        for (k = i + 1; k < n; k++) r -= A[k * n + i] * b[k];
        b[i] = r / A[i * n + i];
    }
    return 0;
}
