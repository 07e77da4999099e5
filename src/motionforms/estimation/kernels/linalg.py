"""Small dense linear algebra for the compiled Levenberg-Marquardt loops."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(error_model="numpy", cache=True)
def _cholesky(A, L, clamp):
    """L L' = A, the lower triangle of L written (L may be A itself). With ``clamp`` a
    non-positive pivot is taken as 1e-300 (the solve then stays finite); without, the
    factorisation stops and returns False where A is not positive definite."""
    p = A.shape[0]
    for j in range(p):
        d = A[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if clamp:
            d = max(d, 1e-300)
        elif not d > 0:
            return False
        d = np.sqrt(d)
        L[j, j] = d
        for i in range(j + 1, p):
            acc = A[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            L[i, j] = acc / d
    return True


@njit(error_model="numpy", cache=True)
def _cholesky_solve(L, b, x):
    """x with L L' x = b (L from :func:`_cholesky`)."""
    p = b.shape[0]
    for i in range(p):
        acc = b[i]
        for k in range(i):
            acc -= L[i, k] * x[k]
        x[i] = acc / L[i, i]
    for i in range(p - 1, -1, -1):
        acc = x[i]
        for k in range(i + 1, p):
            acc -= L[k, i] * x[k]
        x[i] = acc / L[i, i]
