"""The robust sampling loop: minimal samples drawn in the compiled loop, MSAC / LMedS scores with
early exit, the adaptive stopping rule.

Matrices are passed flat, row-major (``M.reshape(-1, 9)``); ``kind`` is 0 for H, 1 for F.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .common import FAST
from .minimal import _minimal
from .residuals import _lanes, _model, _sampson1, _singular, _total


@njit(error_model="numpy", cache=True, fastmath=FAST)
def _msac_cost(kind, m, Q, r, t2, bound):
    """MSAC cost of model m on the matches Q (4, n), residuals into r; stops (returning inf)
    once the partial cost reaches ``bound``: it only grows. Checked every 32 matches, so that
    the loops in between vectorise; summed in :func:`.residuals._lanes`' fixed order."""
    n = Q.shape[1]
    X, Y, U, V = Q[0], Q[1], Q[2], Q[3]
    if _singular(kind, m):
        return np.inf
    a = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for lo in range(0, n, 32):
        hi = min(lo + 32, n)
        for i in range(lo, hi):
            r[i] = _sampson1(kind, m, X[i], Y[i], U[i], V[i])
        a = _lanes(r, lo, hi, t2, a)
        if _total(a) >= bound:
            return np.inf
    return _total(a)


@njit(error_model="numpy", cache=True, fastmath=FAST)
def _residuals(kind, m, Q, r):
    X, Y, U, V = Q[0], Q[1], Q[2], Q[3]
    if _singular(kind, m):
        r[:] = np.inf
        return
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
