"""Compiled (numba) kernels of the hot loops: Sampson distances of many models, the robust
sampling loop with its minimal solvers, Gram matrices and the Levenberg-Marquardt refinement.

A profile of the pure-numpy estimator (``bench/speed.py``, 1000 matches) spent its time in numpy
call overhead on small arrays, not in arithmetic: these kernels do the same computations in
single loops. :mod:`.geometry` keeps the numpy versions, which the tests check these against.

Matrices are passed flat, row-major (``M.reshape(-1, 9)``); ``kind`` is 0 for H, 1 for F.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = [
    "KIND",
    "compiled",
    "sampson_many",
    "capped_sums",
    "gram9",
    "weighted_gram",
    "fit_subspaces",
    "sample_loop",
    "draw_samples",
    "lm_refine",
]

KIND = {"H": 0, "F": 1}

#: Floating-point licences of the scoring loops: reassociation lets LLVM vectorise the sums
#: over matches (about 5x); no licence to assume finite values.
FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}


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
def _sampson1(kind, m, x, y, u, v):
    """Squared Sampson distance of one match (x, y) -> (u, v) to the model m (9-tuple)."""
    if kind == 0:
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
        for i in range(N):
            out[s, i] = _sampson1(kind, m, X[i], Y[i], U[i], V[i])
    return out


@njit(error_model="numpy", cache=True, fastmath=FAST)
def capped_sums(kind, M, P, cap):
    """(S, 9) models -> (S,) sums over the matches of min(squared Sampson distance, cap)."""
    S, N = M.shape[0], P.shape[1]
    X, Y, U, V = P[0], P[1], P[2], P[3]
    out = np.zeros(S)
    for s in range(S):
        m = _model(M, s)
        acc = 0.0
        for i in range(N):
            acc += min(_sampson1(kind, m, X[i], Y[i], U[i], V[i]), cap)
        out[s] = acc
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
    matches of weight 0 are skipped)."""
    G = np.zeros((9, 9))
    r = np.empty((2, 9))
    weighted = w.shape[0] == P.shape[1]
    for i in range(P.shape[1]):
        wi = w[i] if weighted else 1.0
        if wi == 0.0:
            continue
        k = _rows(kind, P[0, i], P[1, i], P[2, i], P[3, i], r)
        for q in range(k):
            for a in range(9):
                ra = wi * r[q, a]
                for b in range(a, 9):
                    G[a, b] += ra * r[q, b]
    for a in range(9):
        for b in range(a):
            G[a, b] = G[b, a]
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
            # solve L L' z = y
            for a in range(p):
                acc = y[a]
                for k in range(a):
                    acc -= L[a, k] * z[k]
                z[a] = acc / L[a, a]
            for a in range(p - 1, -1, -1):
                acc = z[a]
                for k in range(a + 1, p):
                    acc -= L[k, a] * z[k]
                z[a] = acc / L[a, a]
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


@njit(error_model="numpy", cache=True, inline="always")
def _det3(M):
    return (
        M[0] * (M[4] * M[8] - M[5] * M[7])
        - M[1] * (M[3] * M[8] - M[5] * M[6])
        + M[2] * (M[3] * M[7] - M[4] * M[6])
    )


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


@njit(error_model="numpy", cache=True)
def _minimal(kind, P, idx, out):
    """Models of one minimal sample into out (3, 9), unit norm: the 4-point H (null vector of
    the 8x9 DLT) or the 7-point F (up to 3 real roots of det(a F1 + (1 - a) F2) = 0). Returns
    how many."""
    m = idx.shape[0]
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
    for k in range(ts.shape[0]):
        nrm = 0.0
        for i in range(9):
            out[k, i] = F2[i] + ts[k] * D[i]
            nrm += out[k, i] * out[k, i]
        nrm = np.sqrt(nrm)
        for i in range(9):
            out[k, i] /= nrm
    return ts.shape[0]


@njit(error_model="numpy", cache=True, fastmath=FAST)
def _msac_cost(kind, m, Q, r, t2, bound):
    """MSAC cost of model m on the matches Q (4, n), residuals into r; stops (returning inf)
    once the partial cost reaches ``bound``: it only grows. Checked every 32 matches, so that
    the loop in between vectorises."""
    n = Q.shape[1]
    X, Y, U, V = Q[0], Q[1], Q[2], Q[3]
    cost = 0.0
    for lo in range(0, n, 32):
        hi = min(lo + 32, n)
        for i in range(lo, hi):
            e = _sampson1(kind, m, X[i], Y[i], U[i], V[i])
            r[i] = e
            cost += min(e, t2)
        if cost >= bound:
            return np.inf
    return cost


@njit(error_model="numpy", cache=True, fastmath=FAST)
def _residuals(kind, m, Q, r):
    X, Y, U, V = Q[0], Q[1], Q[2], Q[3]
    for i in range(Q.shape[1]):
        r[i] = _sampson1(kind, m, X[i], Y[i], U[i], V[i])


@njit(error_model="numpy", cache=True)
def _select(a, k):
    """The k-th smallest of a (reordered in place; quickselect)."""
    lo, hi = 0, a.shape[0] - 1
    while lo < hi:
        pivot = a[(lo + hi) // 2]
        i, j = lo, hi
        while i <= j:
            while a[i] < pivot:
                i += 1
            while a[j] > pivot:
                j -= 1
            if i <= j:
                a[i], a[j] = a[j], a[i]
                i += 1
                j -= 1
        if k <= j:
            hi = j
        elif k >= i:
            lo = i
        else:
            return a[k]
    return a[k]


@njit(error_model="numpy", cache=True)
def _median(r, work):
    """np.median of r (work: scratch of the same size)."""
    n = r.shape[0]
    work[:] = r
    hi = _select(work, n // 2)
    if n % 2:
        return hi
    lo = work[0]
    for i in range(1, n // 2):  # the largest of the lower half
        lo = max(lo, work[i])
    return 0.5 * (lo + hi)


@njit(error_model="numpy", cache=True)
def _draw(n, idx):
    """idx[:] = distinct random indices in [0, n) (numba's generator)."""
    m = idx.shape[0]
    for j in range(m):
        while True:
            v = np.random.randint(0, n)  # noqa: NPY002 (numba has no Generator API)
            fresh = True
            for q in range(j):
                if idx[q] == v:
                    fresh = False
                    break
            if fresh:
                idx[j] = v
                break


@njit(error_model="numpy", cache=True)
def draw_samples(seed, n, m, k):
    """The first k minimal samples :func:`sample_loop` draws from ``seed`` (for tests)."""
    np.random.seed(seed)  # noqa: NPY002
    out = np.empty((k, m), dtype=np.int64)
    idx = np.empty(m, dtype=np.int64)
    for i in range(k):
        _draw(n, idx)
        out[i] = idx
    return out


@njit(error_model="numpy", cache=True)
def sample_loop(kind, P, seed, m, Q, t2, use_median, log_fail, gate_k, chi2_med, dof, min_h,
                max_h, keep, ratio_floor):  # fmt: skip
    """The robust sampling loop over minimal samples of m matches of P, drawn as
    :func:`draw_samples` draws them from ``seed``, each model scored on the pre-emptive
    subset Q (4, n): MSAC cost
    sum(min(r, t2)) or, with ``use_median``, the median (LMedS). Stops when
    ``max(needed, min_h)`` samples are drawn, ``needed`` from the best model's inlier ratio
    (``log_fail`` = log(1 - confidence); the inlier gate is t2, or with the median ``gate_k``
    times the LMedS scale), or from ``ratio_floor`` if that is higher: a model explaining
    fewer matches would not matter. Returns the ``keep`` best models (best first), their costs
    and the number of samples drawn."""
    ns = Q.shape[1]
    np.random.seed(seed)  # noqa: NPY002 (numba's own generator, seeded from the caller's)
    idx = np.empty(m, dtype=np.int64)
    best_M = np.zeros((keep, 9))
    best_c = np.full(keep, np.inf)
    models = np.empty((3, 9))
    r = np.empty(ns)
    work = np.empty(ns)
    needed = max_h
    drawn = 0
    ratio = max(1e-3, ratio_floor)
    if ratio_floor > 0:
        needed = int(np.ceil(log_fail / np.log(1 - min(ratio, 1 - 1e-6) ** m)))
    while drawn < min(max(needed, min_h), max_h):
        _draw(P.shape[1], idx)
        k = _minimal(kind, P, idx, models)
        drawn += 1
        improved = False
        for j in range(k):
            mj = _model(models, j)
            bound = best_c[keep - 1]
            if use_median:
                _residuals(kind, mj, Q, r)
                cost = _median(r, work)
            else:
                cost = _msac_cost(kind, mj, Q, r, t2, bound)
            if cost >= bound:
                continue
            pos = keep - 1
            while pos > 0 and best_c[pos - 1] > cost:
                best_c[pos] = best_c[pos - 1]
                best_M[pos] = best_M[pos - 1]
                pos -= 1
            best_c[pos] = cost
            best_M[pos] = models[j]
            if pos == 0:
                improved = True
                if use_median:
                    g = gate_k * np.sqrt(cost / chi2_med) * (1 + 5 / max(ns - dof, 1))
                    gate2 = g * g
                else:
                    gate2 = t2
                cnt = 0
                for i in range(ns):
                    if r[i] < gate2:
                        cnt += 1
                ratio = min(max(cnt / ns, 1e-3, ratio_floor), 1 - 1e-6)
        if improved:
            denom = np.log(1 - ratio**m)
            needed = max_h if denom == 0.0 else int(np.ceil(log_fail / denom))
    n_ok = 0
    for j in range(keep):
        if np.isfinite(best_c[j]):
            n_ok += 1
    return best_M[:n_ok], best_c[:n_ok], drawn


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


def compiled() -> bool:
    """Whether the kernels are in numba's on-disk cache (else the first call compiles them,
    once, in about 15 s). Reads numba's cache index files; True when it cannot tell."""
    import os

    try:
        return all(
            os.path.exists(fn._cache._cache_file._index_path)
            for fn in (
                sampson_many,
                capped_sums,
                weighted_gram,
                fit_subspaces,
                sample_loop,
                lm_refine,
            )  # fmt: skip
        )
    except AttributeError:  # another numba version
        return True
