"""Sampson distances of many models, capped sums, the linear constraint rows and the (weighted)
Gram matrices of the matches.

Matrices are passed flat, row-major (``M.reshape(-1, 9)``); ``kind`` is 0 for H, 1 for F.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .common import FAST


@njit(error_model="numpy", cache=True, inline="always")
def _model(M, s):
    """Row s of (S, 9) as a tuple (a value: the loops over matches can keep it in registers)."""
    return (M[s, 0], M[s, 1], M[s, 2], M[s, 3], M[s, 4], M[s, 5], M[s, 6], M[s, 7], M[s, 8])


@njit(error_model="numpy", cache=True, inline="always")
def _epipolar(m, x, y, u, v):
    """F x1 (first two entries), F' x2 (first two), x2' F x1 and the squared gradient norm."""
    a0 = m[0] * x + m[1] * y + m[2]
    a1 = m[3] * x + m[4] * y + m[5]
    a2 = m[6] * x + m[7] * y + m[8]
    b0 = m[0] * u + m[3] * v + m[6]
    b1 = m[1] * u + m[4] * v + m[7]
    num = u * a0 + v * a1 + a2
    den = max(a0 * a0 + a1 * a1 + b0 * b0 + b1 * b1, 1e-300)
    return a0, a1, b0, b1, num, den


@njit(error_model="numpy", cache=True, inline="always")
def _homography_terms(m, x, y, u, v):
    """The algebraic error (e1, e2) of one match under the homography m (9-tuple), the
    entries j11, j12, j21, j22 of its Jacobian in (x, y), the projective depth c, and J J' =
    [[a11, a12], [a12, a22]] (the Sampson metric)."""
    p0 = m[0] * x + m[1] * y + m[2]
    p1 = m[3] * x + m[4] * y + m[5]
    c = m[6] * x + m[7] * y + m[8]
    e1 = u * c - p0
    e2 = v * c - p1
    j11 = u * m[6] - m[0]
    j12 = u * m[7] - m[1]
    j21 = v * m[6] - m[3]
    j22 = v * m[7] - m[4]
    c2 = c * c
    a11 = j11 * j11 + j12 * j12 + c2
    a22 = j21 * j21 + j22 * j22 + c2
    a12 = j11 * j21 + j12 * j22
    return e1, e2, j11, j12, j21, j22, c, a11, a12, a22


@njit(error_model="numpy", cache=True, inline="always")
def _det3(M):
    """The determinant of a 3 x 3 matrix, row-major (9 entries: an array or a tuple)."""
    return (
        M[0] * (M[4] * M[8] - M[5] * M[7])
        - M[1] * (M[3] * M[8] - M[5] * M[6])
        + M[2] * (M[3] * M[7] - M[4] * M[6])
    )


#: A homography whose determinant is within this of its (Frobenius) norm cubed is singular:
#: it maps the plane onto a line or a point, and the Sampson distance to it means nothing (a
#: rank-1 "homography" onto the image centre is close to every match near it: random matches
#: in a small image selected one). No form of the catalog is singular by its pattern.
SINGULAR_H = 1e-9


@njit(error_model="numpy", cache=True, inline="always")
def _singular(kind, m):
    """Whether m (9-tuple) is a singular homography (never for an F: kind 1)."""
    if kind != 0:
        return False
    det = _det3(m)
    n2 = 0.0
    for i in range(9):
        n2 += m[i] * m[i]
    return abs(det) <= SINGULAR_H * n2 * np.sqrt(n2)


@njit(error_model="numpy", cache=True, inline="always")
def _sampson1(kind, m, x, y, u, v):
    """Squared Sampson distance of one match (x, y) -> (u, v) to the model m (9-tuple)."""
    if kind == 0:
        e1, e2, _, _, _, _, _, a11, a12, a22 = _homography_terms(m, x, y, u, v)
        det = max(a11 * a22 - a12 * a12, 1e-300)
        return (a22 * e1 * e1 - 2.0 * a12 * e1 * e2 + a11 * e2 * e2) / det
    _, _, _, _, num, den = _epipolar(m, x, y, u, v)
    return num * num / den


@njit(error_model="numpy", cache=True, fastmath=FAST)
def sampson_many(kind, M, P):
    """(S, 9) models, matches P (4, N) = rows x1, y1, x2, y2 -> (S, N) squared Sampson
    distances."""
    S, N = M.shape[0], P.shape[1]
    X, Y, U, V = P[0], P[1], P[2], P[3]
    out = np.empty((S, N))
    for s in range(S):
        m = _model(M, s)
        if _singular(kind, m):
            out[s, :] = np.inf
            continue
        for i in range(N):
            out[s, i] = _sampson1(kind, m, X[i], Y[i], U[i], V[i])
    return out


@njit(error_model="numpy", cache=True, inline="always")
def _lanes(r, lo, hi, cap, a):
    """The 8 partial sums ``a`` (a tuple) plus min(r[i], cap) for i in [lo, hi), match i in
    lane (i - lo) % 8 (``lo`` a multiple of 8 keeps it i % 8). The additions are the code's,
    in this order, vectorised or not: the sums do not depend on the compiler's choice of loop
    (see :data:`.common.FAST`)."""
    a0, a1, a2, a3, a4, a5, a6, a7 = a
    i = lo
    while i + 8 <= hi:
        a0 += min(r[i], cap)
        a1 += min(r[i + 1], cap)
        a2 += min(r[i + 2], cap)
        a3 += min(r[i + 3], cap)
        a4 += min(r[i + 4], cap)
        a5 += min(r[i + 5], cap)
        a6 += min(r[i + 6], cap)
        a7 += min(r[i + 7], cap)
        i += 8
    while i < hi:
        a0 += min(r[i], cap)
        i += 1
    return (a0, a1, a2, a3, a4, a5, a6, a7)


@njit(error_model="numpy", cache=True, inline="always")
def _total(a):
    """The sum of the partial sums of :func:`_lanes`, as a fixed tree."""
    return ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]))


@njit(error_model="numpy", cache=True, fastmath=FAST)
def capped_sums(kind, M, P, cap):
    """(S, 9) models -> (S,) sums over the matches of min(squared Sampson distance, cap)."""
    S, N = M.shape[0], P.shape[1]
    X, Y, U, V = P[0], P[1], P[2], P[3]
    out = np.zeros(S)
    r = np.empty(N)
    for s in range(S):
        m = _model(M, s)
        if _singular(kind, m):
            out[s] = N * cap  # every match an outlier
            continue
        for i in range(N):
            r[i] = _sampson1(kind, m, X[i], Y[i], U[i], V[i])
        out[s] = _total(_lanes(r, 0, N, cap, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)))
    return out


@njit(error_model="numpy", cache=True, inline="always")
def _rows(kind, x, y, u, v, r):
    """The linear constraint rows of one match on vec(M): 2 for H (DLT), 1 for F; returns the
    number of rows written to r (2, 9)."""
    if kind == 0:
        r[0, 0], r[0, 1], r[0, 2] = x, y, 1.0
        r[0, 3], r[0, 4], r[0, 5] = 0.0, 0.0, 0.0
        r[0, 6], r[0, 7], r[0, 8] = -u * x, -u * y, -u
        r[1, 0], r[1, 1], r[1, 2] = 0.0, 0.0, 0.0
        r[1, 3], r[1, 4], r[1, 5] = x, y, 1.0
        r[1, 6], r[1, 7], r[1, 8] = -v * x, -v * y, -v
        return 2
    r[0, 0], r[0, 1], r[0, 2] = u * x, u * y, u
    r[0, 3], r[0, 4], r[0, 5] = v * x, v * y, v
    r[0, 6], r[0, 7], r[0, 8] = x, y, 1.0
    return 1


@njit(error_model="numpy", cache=True)
def gram9(kind, P, w):
    """The 9x9 Gram matrix A' W A of the linear system (``w``: per-match weights, or empty;
    matches of weight 0 are skipped). From its structure: with X = (x, y, 1), an H match's
    rows are (X, 0, -u X) and (0, X, -v X), so its Gram is XX' times the 3x3 pattern
    [[1, 0, -u], [0, 1, -v], [-u, -v, u^2 + v^2]] (Kronecker); an F match's row is
    (u, v, 1) (x) X, its Gram UU' (x) XX'. Sums of the six distinct entries of XX' times each
    weight of the pattern: 24 (H) or 36 (F) accumulations a match instead of 90 or 45."""
    S = np.zeros((6, 6))  # S[p, q] = sum of w * pattern_p * XX'_q
    weighted = w.shape[0] == P.shape[1]
    for i in range(P.shape[1]):
        wi = w[i] if weighted else 1.0
        if wi == 0.0:
            continue
        x, y, u, v = P[0, i], P[1, i], P[2, i], P[3, i]
        xx = (x * x, x * y, x, y * y, y, 1.0)
        if kind == 0:
            pat = (wi, 0.0, -wi * u, wi, -wi * v, wi * (u * u + v * v))
        else:
            pat = (wi * u * u, wi * u * v, wi * u, wi * v * v, wi * v, wi)
        for p in range(6):
            c = pat[p]
            if c != 0.0:
                for q in range(6):
                    S[p, q] += c * xx[q]
    # the symmetric 3x3 index (a, b) -> position among (00, 01, 02, 11, 12, 22)
    sym = np.array([[0, 1, 2], [1, 3, 4], [2, 4, 5]])
    G = np.empty((9, 9))
    for A in range(3):
        for B in range(3):
            p = sym[A, B]
            for a in range(3):
                for b in range(3):
                    G[3 * A + a, 3 * B + b] = S[p, sym[a, b]]
    return G


@njit(error_model="numpy", cache=True)
def weighted_gram(kind, M, P, gate2):
    """The Gram matrix of the matches whose squared Sampson distance to the flat model M is
    below ``gate2``, each weighted by the inverse squared gradient norm of its algebraic
    residual at M (so that the algebraic cost approximates the Sampson one: one step of
    Sampson-weighted least squares). Returns (G, number of matches used)."""
    N = P.shape[1]
    den = np.empty(N)
    use = np.zeros(N, dtype=np.bool_)
    top = 0.0
    m = (M[0], M[1], M[2], M[3], M[4], M[5], M[6], M[7], M[8])
    for i in range(N):
        x, y, u, v = P[0, i], P[1, i], P[2, i], P[3, i]
        if _sampson1(kind, m, x, y, u, v) >= gate2:
            continue
        use[i] = True
        if kind == 0:
            c = M[6] * x + M[7] * y + M[8]
            j11 = u * M[6] - M[0]
            j12 = u * M[7] - M[1]
            j21 = v * M[6] - M[3]
            j22 = v * M[7] - M[4]
            d = (j11 * j11 + j12 * j12 + j21 * j21 + j22 * j22 + 2 * c * c) / 2
        else:
            d = _epipolar(m, x, y, u, v)[5]
        den[i] = d
        top = max(top, d)
    floor = 1e-12 * max(top, 1e-300)
    w = np.zeros(N)
    count = 0
    for i in range(N):
        if use[i]:
            w[i] = 1.0 / max(den[i], floor)
            count += 1
    return gram9(kind, P, w), count
