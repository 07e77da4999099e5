"""Linear fits of many forms at once from one Gram matrix (inverse iteration in each form's
subspace).

Matrices are passed flat, row-major (``M.reshape(-1, 9)``); ``kind`` is 0 for H, 1 for F.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .linalg import _cholesky_solve


@njit(error_model="numpy", cache=True)
def fit_subspaces(G, param, sign, dinv, nparams, start, exact_below):
    """Linear fits of many forms from one Gram matrix: for each form s, the unit vector M in
    its subspace (entry i is sign[s, i] * dinv[s, i] * y[param[s, i]], or 0 where
    param[s, i] < 0) minimising M' G M, i.e. the smallest eigenvector of the p x p matrix
    C = Bn' G Bn. Found by inverse iteration from the projection of ``start`` (9,) on the
    subspace (C shifted by 1e-13 trace(C), so that exact data, C singular, converges at once);
    where the two smallest eigenvalues are too close for it to converge in 12 steps, a full
    symmetric eigensolver, unless the smallest eigenvalue is provably at least ``exact_below``
    (1 / trace(C^-1) bounds it from below): such a form cannot compete and keeps the
    approximation. Returns (M (S, 9), algebraic cost M' G M (S,))."""
    S = param.shape[0]
    out = np.zeros((S, 9))
    cost = np.zeros(S)
    C = np.empty((9, 9))
    L = np.empty((9, 9))
    y = np.empty(9)
    z = np.empty(9)
    for s in range(S):
        p = nparams[s]
        for a in range(p):
            y[a] = 0.0
            for b in range(p):
                C[a, b] = 0.0
        for i in range(9):
            pi = param[s, i]
            if pi < 0:
                continue
            wi = sign[s, i] * dinv[s, i]
            y[pi] += wi * start[i]
            for j in range(9):
                pj = param[s, j]
                if pj >= 0:
                    C[pi, pj] += wi * sign[s, j] * dinv[s, j] * G[i, j]
        tr = 0.0
        for a in range(p):
            tr += C[a, a]
        nrm = 0.0
        for a in range(p):
            nrm += y[a] * y[a]
        if nrm < 1e-24:
            for a in range(p):
                y[a] = 1.0
            nrm = p
        nrm = np.sqrt(nrm)
        for a in range(p):
            y[a] /= nrm
        if not tr > 0.0:  # C = 0: every vector of the subspace fits exactly
            for i in range(9):
                pi = param[s, i]
                out[s, i] = sign[s, i] * dinv[s, i] * y[pi] if pi >= 0 else 0.0
            continue
        shift = 1e-13 * tr
        # Cholesky of C + shift (C is positive semi-definite)
        for a in range(p):
            for b in range(a + 1):
                acc = C[a, b] + (shift if a == b else 0.0)
                for k in range(b):
                    acc -= L[a, k] * L[b, k]
                if a == b:
                    L[a, a] = np.sqrt(max(acc, shift))
                else:
                    L[a, b] = acc / L[b, b]
        converged = False
        for _ in range(12):
            _cholesky_solve(L[:p, :p], y[:p], z[:p])  # L L' z = y
            nrm = 0.0
            for a in range(p):
                nrm += z[a] * z[a]
            nrm = np.sqrt(nrm)
            dot = 0.0
            for a in range(p):
                z[a] /= nrm
                dot += z[a] * y[a]
            change = 0.0
            for a in range(p):
                d = z[a] - (y[a] if dot >= 0 else -y[a])
                change += d * d
                y[a] = z[a]
            if change < 1e-24:
                converged = True
                break
        if not converged:
            # lower bound of the smallest eigenvalue: 1 / trace(C^-1) = 1 / |L^-1|_F^2
            tinv = 0.0
            for col in range(p):
                for a in range(p):
                    acc = 1.0 if a == col else 0.0
                    for k in range(col, a):
                        acc -= L[a, k] * z[k]
                    z[a] = acc / L[a, a] if a >= col else 0.0
                    tinv += z[a] * z[a]
            if 1.0 / tinv < exact_below:  # it may compete: the full solver
                _, V = np.linalg.eigh(C[:p, :p].copy())
                for a in range(p):
                    y[a] = V[a, 0]
        c = 0.0
        for a in range(p):
            for b in range(p):
                c += y[a] * C[a, b] * y[b]
        cost[s] = max(c, 0.0)
        for i in range(9):
            pi = param[s, i]
            if pi >= 0:
                out[s, i] = sign[s, i] * dinv[s, i] * y[pi]
    return out, cost
