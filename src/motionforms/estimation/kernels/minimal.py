"""Minimal solvers: the 4-point homography (DLT null vector) and the 7-point fundamental matrix
(the real roots of a cubic), with their linear algebra.

Matrices are passed flat, row-major (``M.reshape(-1, 9)``); ``kind`` is 0 for H, 1 for F.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .residuals import _det3, _rows


@njit(error_model="numpy", cache=True)
def _null_space(A, m):
    """Null space of the (m, 9) matrix A (overwritten) by Gaussian elimination with full
    pivoting: (9 - m, 9) rows, or an empty array when A has rank < m (degenerate sample)."""
    cols = np.arange(9)
    scale = 0.0
    for i in range(m):
        for j in range(9):
            scale = max(scale, abs(A[i, j]))
    if scale == 0.0:
        return np.empty((0, 9))
    for r in range(m):
        pi, pj, best = r, r, 0.0
        for i in range(r, m):
            for j in range(r, 9):
                a = abs(A[i, j])
                if a > best:
                    pi, pj, best = i, j, a
        if best < 1e-10 * scale:
            return np.empty((0, 9))
        if pi != r:
            for j in range(9):
                A[r, j], A[pi, j] = A[pi, j], A[r, j]
        if pj != r:
            for i in range(m):
                A[i, r], A[i, pj] = A[i, pj], A[i, r]
            cols[r], cols[pj] = cols[pj], cols[r]
        p = A[r, r]
        for j in range(r, 9):
            A[r, j] /= p
        for i in range(m):
            if i != r:
                f = A[i, r]
                if f != 0.0:
                    for j in range(r, 9):
                        A[i, j] -= f * A[r, j]
    out = np.zeros((9 - m, 9))
    for k in range(9 - m):
        out[k, cols[m + k]] = 1.0
        for i in range(m):
            out[k, cols[i]] = -A[i, m + k]
    return out


@njit(error_model="numpy", cache=True)
def _real_cubic_roots(c3, c2, c1, c0):
    """Real roots of c3 t^3 + c2 t^2 + c1 t + c0 (a quadratic or linear when c3 vanishes)."""
    big = max(abs(c3), abs(c2), abs(c1), abs(c0))
    roots = np.empty(3)
    if big == 0.0:
        return roots[:0]
    if abs(c3) < 1e-12 * big:
        if abs(c2) < 1e-12 * big:
            if c1 == 0.0:
                return roots[:0]
            roots[0] = -c0 / c1
            return roots[:1]
        disc = c1 * c1 - 4 * c2 * c0
        if disc < 0:
            return roots[:0]
        sq = np.sqrt(disc)
        q = -0.5 * (c1 + sq if c1 >= 0 else c1 - sq)
        roots[0] = q / c2
        if q == 0.0:
            return roots[:1]
        roots[1] = c0 / q
        return roots[:2]
    a, b, c = c2 / c3, c1 / c3, c0 / c3
    q = (a * a - 3 * b) / 9
    r = (2 * a * a * a - 9 * a * b + 27 * c) / 54
    if r * r < q * q * q:
        th = np.arccos(min(max(r / np.sqrt(q * q * q), -1.0), 1.0))
        sq = -2 * np.sqrt(q)
        roots[0] = sq * np.cos(th / 3) - a / 3
        roots[1] = sq * np.cos((th + 2 * np.pi) / 3) - a / 3
        roots[2] = sq * np.cos((th - 2 * np.pi) / 3) - a / 3
        k = 3
    else:
        A = -np.sign(r) * (abs(r) + np.sqrt(r * r - q * q * q)) ** (1.0 / 3.0)
        B = q / A if A != 0.0 else 0.0
        roots[0] = A + B - a / 3
        k = 1
    for j in range(k):  # Newton polish
        t = roots[j]
        for _ in range(2):
            f = ((c3 * t + c2) * t + c1) * t + c0
            d = (3 * c3 * t + 2 * c2) * t + c1
            if d == 0.0:
                break
            t -= f / d
        roots[j] = t
    return roots[:k]


#: Relative tolerance of the sample checks (as OpenCV's ``haveCollinearPoints``: a twice
#: signed area at rounding level of the points' spread is no area).
SAMPLE_TOL = 1e-9


@njit(error_model="numpy", cache=True, inline="always")
def _orientation(P, r0, i, j, k, tol):
    """The sign of the triangle (i, j, k) in the view whose x row is r0: +1, -1, or 0 where its
    twice signed area is within tol."""
    ax, ay = P[r0, j] - P[r0, i], P[r0 + 1, j] - P[r0 + 1, i]
    bx, by = P[r0, k] - P[r0, i], P[r0 + 1, k] - P[r0 + 1, i]
    d = ax * by - ay * bx
    return 0 if abs(d) <= tol else (1 if d > 0 else -1)


@njit(error_model="numpy", cache=True)
def _degenerate_sample(kind, P, idx):
    """A sample no model should come from: two matches sharing a point in either image (of
    one point matched to two, at most one match is right; a homography through both is
    singular, and explains every match of that point exactly). For the 4-point H also, as in
    OpenCV's usac: three points on a line in either image, or triangles whose orientation the
    two views do not agree on (a homography between views of a plane in front of both cameras
    keeps every triangle's orientation, or flips them all)."""
    m = idx.shape[0]
    tol = np.empty(2)
    for view in range(2):
        r0 = 2 * view
        lo0, hi0, lo1, hi1 = np.inf, -np.inf, np.inf, -np.inf
        for i in range(m):
            x, y = P[r0, idx[i]], P[r0 + 1, idx[i]]
            lo0, hi0, lo1, hi1 = min(lo0, x), max(hi0, x), min(lo1, y), max(hi1, y)
        span = max(hi0 - lo0, hi1 - lo1)
        if span == 0.0:
            return True
        tol[view] = SAMPLE_TOL * span * span
        t = SAMPLE_TOL * span
        for i in range(m):
            for j in range(i + 1, m):
                if (abs(P[r0, idx[i]] - P[r0, idx[j]]) <= t
                        and abs(P[r0 + 1, idx[i]] - P[r0 + 1, idx[j]]) <= t):  # fmt: skip
                    return True
    if kind != 0:
        return False
    agree = 0
    for i in range(m):
        for j in range(i + 1, m):
            for k in range(j + 1, m):
                o1 = _orientation(P, 0, idx[i], idx[j], idx[k], tol[0])
                o2 = _orientation(P, 2, idx[i], idx[j], idx[k], tol[1])
                if o1 == 0 or o2 == 0:
                    return True
                s = o1 * o2
                if agree == 0:
                    agree = s
                elif s != agree:
                    return True
    return False


@njit(error_model="numpy", cache=True)
def _minimal(kind, P, idx, out):
    """Models of one minimal sample into out (3, 9), unit norm: the 4-point H (null vector of
    the 8x9 DLT) or the 7-point F (up to 3 real roots of det(a F1 + (1 - a) F2) = 0). Returns
    how many: none for a degenerate sample (:func:`_degenerate_sample`)."""
    m = idx.shape[0]
    if _degenerate_sample(kind, P, idx):
        return 0
    rows = 2 * m if kind == 0 else m
    A = np.empty((rows, 9))
    r = np.empty((2, 9))
    q = 0
    for i in range(m):
        j = idx[i]
        k = _rows(kind, P[0, j], P[1, j], P[2, j], P[3, j], r)
        for t in range(k):
            A[q] = r[t]
            q += 1
    N = _null_space(A, rows)
    if N.shape[0] == 0:
        return 0
    if kind == 0:
        nrm = 0.0
        for i in range(9):
            nrm += N[0, i] * N[0, i]
        nrm = np.sqrt(nrm)
        for i in range(9):
            out[0, i] = N[0, i] / nrm
        return 1
    # det(F2 + t D) = c0 + c1 t + c2 t^2 + c3 t^3 with D = F1 - F2
    F2 = N[1]
    D = np.empty(9)
    Fp = np.empty(9)
    Fm = np.empty(9)
    for i in range(9):
        D[i] = N[0, i] - N[1, i]
        Fp[i] = F2[i] + D[i]
        Fm[i] = F2[i] - D[i]
    c0 = _det3(F2)
    c3 = _det3(D)
    dp = _det3(Fp)
    dm = _det3(Fm)
    c2 = 0.5 * (dp + dm) - c0
    c1 = 0.5 * (dp - dm) - c3
    ts = _real_cubic_roots(c3, c2, c1, c0)
    kept = 0
    for k in range(ts.shape[0]):
        nrm = 0.0
        for i in range(9):
            out[kept, i] = F2[i] + ts[k] * D[i]
            nrm += out[kept, i] * out[kept, i]
        nrm = np.sqrt(nrm)
        for i in range(9):
            out[kept, i] /= nrm
        if _oriented(out[kept], P, idx):
            kept += 1
    return kept


@njit(error_model="numpy", cache=True)
def _oriented(f, P, idx):
    """The oriented epipolar constraint (Chum, Werner and Matas 2004; OpenCV's usac): the
    points of a scene in front of both cameras put every match on the same side,
    e2 x x2 ~ +F x1 for one sign of the epipole e2 (F' e2 = 0). A sample whose matches
    disagree is not of such a scene. Signs within rounding of 0 do not count."""
    # e2: the largest cross product of two columns of F (each column is orthogonal to e2)
    e = np.zeros(3)
    best = -1.0
    for a, b in ((0, 1), (0, 2), (1, 2)):
        cx = f[3 + a] * f[6 + b] - f[6 + a] * f[3 + b]
        cy = f[6 + a] * f[b] - f[a] * f[6 + b]
        cz = f[a] * f[3 + b] - f[3 + a] * f[b]
        n = cx * cx + cy * cy + cz * cz
        if n > best:
            best, e[0], e[1], e[2] = n, cx, cy, cz
    if best <= 0.0:
        return True
    sign = 0
    for j in range(idx.shape[0]):
        i = idx[j]
        x, y, u, v = P[0, i], P[1, i], P[2, i], P[3, i]
        lx = f[0] * x + f[1] * y + f[2]  # F x1
        ly = f[3] * x + f[4] * y + f[5]
        lz = f[6] * x + f[7] * y + f[8]
        ex = e[1] - e[2] * v  # e2 x (u, v, 1)
        ey = e[2] * u - e[0]
        ez = e[0] * v - e[1] * u
        d = ex * lx + ey * ly + ez * lz
        scale = np.sqrt((ex * ex + ey * ey + ez * ez) * (lx * lx + ly * ly + lz * lz))
        if abs(d) <= 1e-9 * scale:
            continue
        sj = 1 if d > 0 else -1
        if sign == 0:
            sign = sj
        elif sj != sign:
            return False
    return True


def _sample(x1, x2, m: int, name: str) -> np.ndarray:
    x1 = np.asarray(x1, dtype=np.float64)
    x2 = np.asarray(x2, dtype=np.float64)
    if x1.shape != (m, 2) or x2.shape != (m, 2):
        raise ValueError(
            f"{name} takes two ({m}, 2) arrays of points, got {x1.shape} and {x2.shape}"
        )
    return np.ascontiguousarray(np.vstack([x1.T, x2.T]))


def homography_4pt(x1, x2) -> np.ndarray | None:
    """The homography H (unit norm) with x2 ~ H x1 through 4 matches (rows of the (4, 2)
    arrays), or None for a degenerate sample (three collinear points, or a point repeated,
    in either image)."""
    out = np.empty((3, 9))
    k = _minimal(0, _sample(x1, x2, 4, "homography_4pt"), np.arange(4), out)
    return out[0].reshape(3, 3).copy() if k else None


def fundamental_7pt(x1, x2) -> list[np.ndarray]:
    """The 1 or 3 fundamental matrices (unit norm, det 0) with x2' F x1 = 0 through 7 matches
    (rows of the (7, 2) arrays); empty for a degenerate sample (a point repeated in either
    image)."""
    out = np.empty((3, 9))
    k = _minimal(1, _sample(x1, x2, 7, "fundamental_7pt"), np.arange(7), out)
    return [out[i].reshape(3, 3).copy() for i in range(k)]
