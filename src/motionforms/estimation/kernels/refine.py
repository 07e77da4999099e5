"""Levenberg-Marquardt refinement of a form on Sampson distances (analytic Jacobian for F), with a
small Cholesky solve.

Matrices are passed flat, row-major (``M.reshape(-1, 9)``); ``kind`` is 0 for H, 1 for F.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .common import FAST
from .minimal import _det3
from .residuals import _epipolar, _model, _sampson1


@njit(error_model="numpy", cache=True, fastmath=FAST)
def _lm_residuals(kind, M, P, sigma, w_det, out, J):
    """Residuals of the flat model M (any scale; Sampson distances do not depend on it) in
    units of sigma: for F the signed distance num / sqrt(den), and with ``J`` of shape
    (m, 9) its analytic gradient in the entries of M; for H the distance (J unused).
    ``w_det > 0`` appends w_det * det(M / |M|)."""
    n = P.shape[1]
    X, Y, U, V = P[0], P[1], P[2], P[3]
    m = _model(M.reshape(1, 9), 0)
    jac = J.shape[0] > 0
    for i in range(n):
        x, y, u, v = X[i], Y[i], U[i], V[i]
        if kind == 0:
            out[i] = np.sqrt(_sampson1(kind, m, x, y, u, v)) / sigma
            continue
        a0, a1, b0, b1, num, den = _epipolar(m, x, y, u, v)
        sq = np.sqrt(den)
        out[i] = num / sq / sigma
        if jac:
            # d r / d M_kl = (x2_k x1_l - num / den (a_k x1_l [k < 2] + b_l x2_k [l < 2])) / sq
            q = num / den
            f = 1.0 / (sq * sigma)
            p1 = (x, y, 1.0)
            p2 = (u, v, 1.0)
            for kk in range(3):
                for ll in range(3):
                    g = p2[kk] * p1[ll]
                    if kk == 0:
                        g -= q * a0 * p1[ll]
                    elif kk == 1:
                        g -= q * a1 * p1[ll]
                    if ll == 0:
                        g -= q * b0 * p2[kk]
                    elif ll == 1:
                        g -= q * b1 * p2[kk]
                    J[i, 3 * kk + ll] = g * f
    if w_det > 0:
        nrm = np.sqrt((M**2).sum())
        Mn = M / nrm
        d = _det3(Mn)
        out[n] = w_det * d
        if jac:  # d det(M / |M|) / d M at |M| = 1: cofactors - 3 det(M) M
            c = (
                Mn[4] * Mn[8] - Mn[5] * Mn[7], Mn[5] * Mn[6] - Mn[3] * Mn[8],
                Mn[3] * Mn[7] - Mn[4] * Mn[6], Mn[2] * Mn[7] - Mn[1] * Mn[8],
                Mn[0] * Mn[8] - Mn[2] * Mn[6], Mn[1] * Mn[6] - Mn[0] * Mn[7],
                Mn[1] * Mn[5] - Mn[2] * Mn[4], Mn[2] * Mn[3] - Mn[0] * Mn[5],
                Mn[0] * Mn[4] - Mn[1] * Mn[3],
            )  # fmt: skip
            for k in range(9):
                J[n, k] = w_det * (c[k] - 3 * d * Mn[k]) / nrm


@njit(error_model="numpy", cache=True)
def _matvec(B, x):
    out = np.zeros(B.shape[0])
    for i in range(B.shape[0]):
        for j in range(B.shape[1]):
            out[i] += B[i, j] * x[j]
    return out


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


@njit(error_model="numpy", cache=True)
def lm_refine(kind, B, x, P, sigma, w_det, iters):
    """Levenberg-Marquardt on the Sampson distances (in units of sigma) of the model
    ``B @ x``, over the form's parameters x (kept at unit norm); ``w_det > 0`` adds the
    residual w_det * det(M) (F forms whose pattern does not make det F = 0). The Jacobian is
    analytic for F, by forward differences for H. Returns the parameters and the final
    cost."""
    p = x.shape[0]
    n = P.shape[1]
    m = n + (1 if w_det > 0 else 0)
    x = x / np.sqrt((x**2).sum())
    r0 = np.empty(m)
    rn = np.empty(m)
    J = np.zeros((m, p))
    JM = np.zeros((m if kind == 1 else 0, 9))
    none = np.zeros((0, 9))
    _lm_residuals(kind, _matvec(B, x), P, sigma, w_det, r0, JM)
    cost = (r0**2).sum()
    lam = 1e-3
    A = np.empty((p, p))
    g = np.empty(p)
    for _ in range(iters):
        if kind == 1:
            for i in range(m):
                for j in range(p):
                    acc = 0.0
                    for q in range(9):
                        acc += JM[i, q] * B[q, j]
                    J[i, j] = acc
        else:
            h = 1e-6 * max(np.sqrt((x**2).sum()), 1e-12)
            for j in range(p):
                xj = x.copy()
                xj[j] += h
                _lm_residuals(kind, _matvec(B, xj), P, sigma, w_det, rn, none)
                J[:, j] = (rn - r0) / h
        for a in range(p):
            acc = 0.0
            for i in range(m):
                acc += J[i, a] * r0[i]
            g[a] = -acc
            for b in range(a + 1):
                acc = 0.0
                for i in range(m):
                    acc += J[i, a] * J[i, b]
                A[a, b] = acc
                A[b, a] = acc
        for j in range(p):
            A[j, j] += lam * (A[j, j] + 1e-12)
        step = _spd_solve(A, g)
        xn = x + step
        _lm_residuals(kind, _matvec(B, xn), P, sigma, w_det, rn, none)
        cn = (rn**2).sum()
        if cn < cost:
            x = xn / np.sqrt((xn**2).sum())
            _lm_residuals(kind, _matvec(B, x), P, sigma, w_det, r0, JM)
            cost = cn
            lam *= 0.3
        else:
            lam *= 10
        if np.sqrt((step**2).sum()) < 1e-10 * np.sqrt((x**2).sum()):
            break
    return x, cost
