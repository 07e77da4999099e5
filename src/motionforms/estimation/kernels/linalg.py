"""Small dense linear algebra for the compiled Levenberg-Marquardt loops."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(error_model="numpy", cache=True)
def _spd_solve(A, b):
    """Solve A x = b for a symmetric positive definite A (Cholesky; A is overwritten)."""
    p = b.shape[0]
    for j in range(p):
        d = A[j, j]
        for k in range(j):
            d -= A[j, k] * A[j, k]
        d = np.sqrt(max(d, 1e-300))
        A[j, j] = d
        for i in range(j + 1, p):
            acc = A[i, j]
            for k in range(j):
                acc -= A[i, k] * A[j, k]
            A[i, j] = acc / d
    x = b.copy()
    for i in range(p):
        for k in range(i):
            x[i] -= A[i, k] * x[k]
        x[i] /= A[i, i]
    for i in range(p - 1, -1, -1):
        for k in range(i + 1, p):
            x[i] -= A[k, i] * x[k]
        x[i] /= A[i, i]
    return x
