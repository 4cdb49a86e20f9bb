/* rt_linalg.h - dense linear algebra of the model functions (no allocation). */
#ifndef RT_LINALG_H
#define RT_LINALG_H

#include "rt_real.h"

/* Solve A x = b for a symmetric positive definite n x n matrix A (row-major) by Cholesky
 * factorisation A = L L^T in place (A is overwritten by L below its diagonal); b becomes x.
 * Returns 0, or -1 (A and b partly overwritten) if A is not positive definite. */
int rt_cholesky_solve(rt_real *A, rt_real *b, int n);

#endif /* RT_LINALG_H */
