"""Compiled Levenberg-Marquardt for polynomial matrix models (numba).

A *polynomial model* maps a few parameters th to the 9 entries of a 3x3 matrix,
``M(th) = C @ monomials(th)``, with the monomials' integer exponents ``E`` (terms, k) and
their coefficients ``C`` (9, terms). Every case matrix of the catalog is one (its symbolic
derivation, expanded: :class:`motionforms.interpretation.model.CaseModel`), and so is a form
(E the identity: its entries are its parameters). The kernels evaluate the model with its
analytic Jacobian and fit it, by one Levenberg-Marquardt loop, either

* to a linear target, ``|A u(th) - c|^2`` with u = M / |M| signed towards a reference (the
  screening of a case against a form's estimate or against linearised data), or
* to the matches, the Sampson residuals of :func:`.geometry.sampson_residuals` (the case fit,
  and a form's refinement, with a det F penalty for the F forms whose pattern leaves it free).

This is the one Levenberg-Marquardt of forms and cases. One call per fit: the call overhead of
a Python loop over small arrays, which dominated the backtracking, is paid once.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..kind import KINDS
from .kernels import _epipolar
from .kernels.linalg import _cholesky, _cholesky_solve
from .kernels.residuals import _det3, _homography_terms

__all__ = ["evaluate", "fit_linear", "fit_sampson", "regated", "sampson_jacobian", "screen_fit"]


@njit(error_model="numpy", cache=True)
def _evaluate(E, C, th, M, J):
    """M (outputs,) and dM/dth (outputs, k) of the polynomial model at th. Each monomial's
    derivatives from the products of its factors before and after each parameter: O(k) per
    term."""
    T, k = E.shape
    nq = C.shape[0]
    M[:] = 0.0
    J[:] = 0.0
    pw = np.empty(k)  # th_i ** e_i
    dpw = np.empty(k)  # d (th_i ** e_i) / d th_i
    pre = np.empty(k + 1)
    for t in range(T):
        for i in range(k):
            e = E[t, i]
            if e == 0:
                pw[i] = 1.0
                dpw[i] = 0.0
            elif e == 1:
                pw[i] = th[i]
                dpw[i] = 1.0
            else:
                q = th[i] ** (e - 1)
                pw[i] = q * th[i]
                dpw[i] = e * q
        pre[0] = 1.0
        for i in range(k):
            pre[i + 1] = pre[i] * pw[i]
        mono = pre[k]
        for q in range(nq):
            M[q] += C[q, t] * mono
        post = 1.0
        for i in range(k - 1, -1, -1):
            if dpw[i] != 0.0:
                d = pre[i] * dpw[i] * post
                for q in range(nq):
                    J[q, i] += C[q, t] * d
            post *= pw[i]


def evaluate(E: np.ndarray, C: np.ndarray, th: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The model's outputs (C's rows: 9 entries for a matrix) and their analytic Jacobian
    (outputs, k) at th."""
    th = np.ascontiguousarray(th, dtype=np.float64)
    M, J = np.empty(C.shape[0]), np.empty((C.shape[0], len(th)))
    _evaluate(E, C, th, M, J)
    return M, J


@njit(error_model="numpy", cache=True)
def _linear_residuals(E, C, th, A, identity, c, ref, r, Jr, M, J, u, Ju):
    """r = A u - c and its Jacobian Jr, u = s M / |M| with the sign s of M . ref (A the
    identity where ``identity``: not multiplied). M, J, u, Ju are work arrays. False where M
    is zero or not finite."""
    _evaluate(E, C, th, M, J)
    k = th.shape[0]
    big = 0.0
    for q in range(9):
        big = max(big, abs(M[q]))
    if not np.isfinite(big) or big == 0.0:
        return False
    nrm = 0.0
    dot = 0.0
    for q in range(9):
        nrm += (M[q] / big) ** 2
        dot += M[q] * ref[q]
    nrm = big * np.sqrt(nrm)
    s = 1.0 if dot >= 0 else -1.0
    for q in range(9):
        u[q] = s * M[q] / nrm
    for i in range(k):
        uj = 0.0
        for q in range(9):
            uj += u[q] * J[q, i]
        for q in range(9):
            Ju[q, i] = s * (J[q, i] - u[q] * uj) / nrm
    if identity:
        for q in range(9):
            r[q] = u[q] - c[q]
            for i in range(k):
                Jr[q, i] = Ju[q, i]
        return True
    for p in range(A.shape[0]):
        acc = -c[p]
        for q in range(9):
            acc += A[p, q] * u[q]
        r[p] = acc
        for i in range(k):
            acc = 0.0
            for q in range(9):
                acc += A[p, q] * Ju[q, i]
            Jr[p, i] = acc
    return True


@njit(error_model="numpy", cache=True)
def _damped_solve(A, g, lam, D, step):
    """The Marquardt step from the normal equations A = J'J, g = J'r:
    (A + lam (diag A + 1e-12)) step = -g, in the work matrix D (A is left as it is)."""
    k = g.shape[0]
    for a in range(k):
        for b in range(k):
            D[a, b] = A[a, b]
        D[a, a] += lam * (A[a, a] + 1e-12)
    _cholesky(D, D, True)
    _cholesky_solve(D, g, step)
    for a in range(k):
        step[a] = -step[a]  # the solve of -g, exactly: negation commutes with rounding


@njit(error_model="numpy", cache=True)
def _damped_step(A, g, lam, step):
    """:func:`_damped_solve` with its work matrix allocated."""
    _damped_solve(A, g, lam, np.empty_like(A), step)


@njit(error_model="numpy", cache=True)
def _linear_workspace(k, m):
    """The work arrays of :func:`_fit_linear` for k parameters and m residuals."""
    return (np.empty(k), np.empty(k), np.empty(m), np.empty(m), np.empty((m, k)),
            np.empty((m, k)), np.empty(9), np.empty((9, k)), np.empty(9), np.empty((9, k)),
            np.empty((k, k)), np.empty((k, k)), np.empty(k), np.empty(k))  # fmt: skip


@njit(error_model="numpy", cache=True)
def _fit_linear(E, C, th0, A, identity, c, ref, iters, rtol, work):
    """Levenberg-Marquardt on |A u(th) - c|^2 from th0 (see :func:`fit_linear`), in the work
    arrays of :func:`_linear_workspace` (no allocation per step): the parameters are left in
    ``work[0]``; returns the cost."""
    th, trial, r, r2, Jr, Jr2, M, J, u, Ju, N, D, g, step = work
    k = th0.shape[0]
    m = r.shape[0]
    for i in range(k):
        th[i] = th0[i]
    if not _linear_residuals(E, C, th, A, identity, c, ref, r, Jr, M, J, u, Ju):
        return np.inf
    cost = 0.0
    for p in range(m):
        cost += r[p] ** 2
    if not np.isfinite(cost):
        return np.inf
    lam = 1e-3
    for _ in range(iters):
        for a in range(k):  # the normal equations N = J'J, g = J'r
            acc = 0.0
            for p in range(m):
                acc += Jr[p, a] * r[p]
            g[a] = acc
            for b in range(a + 1):
                acc = 0.0
                for p in range(m):
                    acc += Jr[p, a] * Jr[p, b]
                N[a, b] = acc
                N[b, a] = acc
        _damped_solve(N, g, lam, D, step)
        for i in range(k):
            trial[i] = th[i] + step[i]
        c2 = np.inf
        if _linear_residuals(E, C, trial, A, identity, c, ref, r2, Jr2, M, J, u, Ju):
            c2 = 0.0
            for p in range(m):
                c2 += r2[p] ** 2
        if np.isfinite(c2) and c2 < cost:
            for i in range(k):
                th[i] = trial[i]
            for p in range(m):
                r[p] = r2[p]
                for i in range(k):
                    Jr[p, i] = Jr2[p, i]
            done = cost - c2 <= rtol * cost
            cost = c2
            lam = max(lam / 3, 1e-12)
            if done:
                break
        else:
            lam *= 4
            if lam > 1e8:
                break
    return cost


def fit_linear(E, C, th, A, c, ref, iters: int, rtol: float = 1e-5) -> tuple[np.ndarray, float]:
    """Levenberg-Marquardt on ``|A u(th) - c|^2``, u the model's unit matrix signed towards
    ``ref``: (parameters, cost). Stops when an accepted step gains less than ``rtol`` of the
    cost, after ``iters`` steps, or when the damping exceeds 1e8."""
    th = np.ascontiguousarray(th, dtype=np.float64)
    A = np.ascontiguousarray(A, dtype=np.float64)
    work = _linear_workspace(len(th), A.shape[0])
    cost = _fit_linear(E, C, th, A, False, np.ascontiguousarray(c, dtype=np.float64),
                       np.ascontiguousarray(ref, dtype=np.float64), iters, rtol, work)  # fmt: skip
    return work[0].copy(), float(cost)


@njit(error_model="numpy", cache=True)
def _screen_fit(E, C, starts, target, L, tol, agreeing, iters_target, iters_data):
    k = starts.shape[1]
    eye = np.empty((0, 0))
    zero = np.zeros(9)
    work = _linear_workspace(k, 9)
    best_th = np.zeros(k)
    best = np.inf
    reached = 0  # starts that ended at the lowest cost so far (within 1e-6 of it)
    for i in range(starts.shape[0]):
        cost = _fit_linear(E, C, starts[i], eye, True, target, target, iters_target, 1e-5, work)
        if cost < best * (1 - 1e-6):
            reached = 1
        elif cost <= best * (1 + 1e-6):
            reached += 1
        if cost < best:
            best = cost
            best_th[:] = work[0]
        if best < tol or reached >= agreeing:
            break
    if not np.isfinite(best):
        return best_th, np.inf, False
    cost = _fit_linear(E, C, best_th, L, False, zero, target, iters_data, 1e-5, work)
    return work[0].copy(), cost, True


def screen_fit(E, C, starts, target, L, tol: float, agreeing: int, iters_target: int,
               iters_data: int):  # fmt: skip
    """The screening's fits in one call: to the unit matrix ``target`` from each start in turn
    (rows of ``starts``) until one comes within ``tol`` of it or ``agreeing`` starts have
    ended at the same lowest cost (the basin found again), then from the best to the
    linearised data ``|L u|^2``. Returns (parameters, linearised cost, whether any start gave
    a finite fit)."""
    th, cost, ok = _screen_fit(E, C, np.ascontiguousarray(starts, dtype=np.float64),
                               np.ascontiguousarray(target, dtype=np.float64),
                               np.ascontiguousarray(L, dtype=np.float64), float(tol),
                               int(agreeing), int(iters_target), int(iters_data))  # fmt: skip
    return th, float(cost), bool(ok)


@njit(error_model="numpy", cache=True)
def _reduced_rows(rows, keep, L):
    """L (9, 9) with |L m|^2 = sum over the kept matches of |rows[i] m|^2: the square root
    of their Gram matrix, from its eigendecomposition."""
    G = np.zeros((9, 9))
    for i in range(rows.shape[0]):
        if not keep[i]:
            continue
        for q in range(rows.shape[1]):
            for a in range(9):
                ra = rows[i, q, a]
                if ra != 0.0:
                    for b in range(a, 9):
                        G[a, b] += ra * rows[i, q, b]
    for a in range(9):
        for b in range(a):
            G[a, b] = G[b, a]
    w, V = np.linalg.eigh(G)
    for a in range(9):
        sw = np.sqrt(max(w[a], 0.0))
        for b in range(9):
            L[a, b] = sw * V[b, a]


@njit(error_model="numpy", cache=True)
def _signed_unit(E, C, th, ref, M, J, m):
    """The model's matrix at th at unit norm, signed towards ref, into m."""
    _evaluate(E, C, th, M, J)
    big = 0.0
    for q in range(9):
        big = max(big, abs(M[q]))
    if not np.isfinite(big) or big == 0.0:
        for q in range(9):
            m[q] = M[q]
        return
    nrm = 0.0
    for q in range(9):
        nrm += (M[q] / big) ** 2
    nrm = np.sqrt(nrm)
    dot = 0.0
    for q in range(9):
        m[q] = M[q] / big / nrm
        dot += m[q] * ref[q]
    if dot < 0:
        for q in range(9):
            m[q] = -m[q]


@njit(error_model="numpy", cache=True)
def _regated(E, C, th, cost, drops, rows, gate, max_regated, target, iters):
    k = th.shape[0]
    n = rows.shape[0]
    zero = np.zeros(9)
    work = _linear_workspace(k, 9)
    L = np.empty((9, 9))
    fits = np.empty((drops.shape[0] + 1, k))
    fits[0] = th
    for s in range(drops.shape[0]):  # refitted on the kept part of each subset
        _reduced_rows(rows, ~drops[s], L)
        _fit_linear(E, C, th, L, False, zero, target, iters, 1e-5, work)
        fits[s + 1] = work[0]
    best_th = th.copy()
    best = cost
    M, J, m = np.empty(9), np.empty((9, k)), np.empty(9)
    keep = np.empty(n, dtype=np.bool_)
    for f in range(fits.shape[0]):
        _signed_unit(E, C, fits[f], target, M, J, m)
        dropped = 0
        for i in range(n):
            d = 0.0
            for q in range(rows.shape[1]):
                acc = 0.0
                for a in range(9):
                    acc += rows[i, q, a] * m[a]
                d += acc * acc
            keep[i] = not d > gate
            if not keep[i]:
                dropped += 1
        if dropped == 0 or dropped > max_regated * n:
            continue
        _reduced_rows(rows, keep, L)
        c2 = _fit_linear(E, C, fits[f], L, False, zero, target, iters, 1e-5, work)
        c2 += gate * dropped
        if c2 < best:
            best = c2
            best_th[:] = work[0]
    return best_th, best


def regated(E, C, th, cost: float, drops, rows, gate: float, max_regated: float, target,
            iters: int) -> tuple[np.ndarray, float]:  # fmt: skip
    """The screening's refits in one call: from th (of linearised cost ``cost``), the fits to
    the linearised data of the matches kept by each row of ``drops`` (random subsets), then
    from each of those and th, the fit without the matches whose linearised squared distance
    exceeds ``gate`` (the cost then counts ``gate`` for each), where some and at most
    ``max_regated`` of them are dropped. ``rows`` (matches, rows per match, 9): the
    linearised data's rows. Returns the best (parameters, cost), th's if none is lower."""
    th, cost = _regated(E, C, np.ascontiguousarray(th, dtype=np.float64), float(cost),
                        np.ascontiguousarray(drops, dtype=np.bool_),
                        np.ascontiguousarray(rows, dtype=np.float64), float(gate),
                        float(max_regated), np.ascontiguousarray(target, dtype=np.float64),
                        int(iters))  # fmt: skip
    return th, float(cost)


@njit(error_model="numpy", cache=True, inline="always")
def _h_whitened(m, x, y, u, v):
    """The whitened 2-vector of a homography's algebraic error (see sampson_residuals)."""
    e1, e2, _, _, _, _, _, a11, a12, a22 = _homography_terms(m, x, y, u, v)
    l11 = np.sqrt(max(a11, 1e-300))
    l21 = a12 / l11
    l22 = np.sqrt(max(a22 - l21 * l21, 1e-300))
    w1 = e1 / l11
    return w1, (e2 - l21 * w1) / l22


@njit(error_model="numpy", cache=True, inline="always")
def _h_whitened_gradient(m, x, y, u, v, sigma, Jm, row1, row2):
    """d (w1, w2) / d m of :func:`_h_whitened` (over sigma) into rows row1, row2 of Jm."""
    e1, e2, j11, j12, j21, j22, cc, a11, a12, a22 = _homography_terms(m, x, y, u, v)
    l11 = np.sqrt(max(a11, 1e-300))
    l21 = a12 / l11
    l22 = np.sqrt(max(a22 - l21 * l21, 1e-300))
    w1 = e1 / l11
    w2 = (e2 - l21 * w1) / l22
    # derivatives of the terms in the 9 entries (tuples: no allocation per match); the j's are
    # linear in m: dj11 = u e6 - e0, dj12 = u e7 - e1, dj21 = v e6 - e3, dj22 = v e7 - e4
    de1 = (-x, -y, -1.0, 0.0, 0.0, 0.0, u * x, u * y, u)
    de2 = (0.0, 0.0, 0.0, -x, -y, -1.0, v * x, v * y, v)
    c2 = 2 * cc
    da11 = (-2 * j11, -2 * j12, 0.0, 0.0, 0.0, 0.0, 2 * j11 * u + c2 * x,
            2 * j12 * u + c2 * y, c2)  # fmt: skip
    da22 = (0.0, 0.0, 0.0, -2 * j21, -2 * j22, 0.0, 2 * j21 * v + c2 * x,
            2 * j22 * v + c2 * y, c2)  # fmt: skip
    da12 = (-j21, -j22, 0.0, -j11, -j12, 0.0, j21 * u + j11 * v, j22 * u + j12 * v, 0.0)
    i11, i22, isg = 1.0 / l11, 1.0 / l22, 1.0 / sigma
    for q in range(9):
        dl11 = 0.5 * da11[q] * i11
        dl21 = (da12[q] - l21 * dl11) * i11
        dl22 = 0.5 * (da22[q] - 2 * l21 * dl21) * i22
        dw1 = (de1[q] - w1 * dl11) * i11
        dw2 = (de2[q] - l21 * dw1 - w1 * dl21 - w2 * dl22) * i22
        Jm[row1, q] = dw1 * isg
        Jm[row2, q] = dw2 * isg


@njit(error_model="numpy", cache=True)
def _sampson_residuals(kind, m, P, sigma, r, W):
    """The residuals in units of sigma, each match's times W[i] where W is given (the square
    root of its weight; an empty W: all 1)."""
    n = P.shape[1]
    weighted = W.shape[0] == n
    for i in range(n):
        x, y, u, v = P[0, i], P[1, i], P[2, i], P[3, i]
        s = sigma / W[i] if weighted else sigma
        if kind == 0:
            w1, w2 = _h_whitened(m, x, y, u, v)
            r[i] = w1 / s
            r[n + i] = w2 / s
        else:
            _, _, _, _, num, den = _epipolar(m, x, y, u, v)
            r[i] = num / np.sqrt(den) / s


@njit(error_model="numpy", cache=True)
def _sampson_system(kind, E, C, th, P, sigma, w_det, r, Jr, M, J, jac, normal_A, normal_g, W):
    """Sampson residuals (H: 2 per match, F: 1) of the model at th, in units of sigma, and
    their Jacobian in th: analytic in the entries (F's signed distance, H's whitened pair), chained
    with the model's analytic Jacobian. ``w_det > 0`` appends w_det * det(M / |M|) (an F
    form whose pattern does not make det F = 0), with its analytic derivative. With an empty
    ``Jr`` the Jacobian is not formed: its normal equations J'J and J'r go into ``normal_A``
    and ``normal_g`` (through the 9 x 9 Gram matrix of the entries' gradients: fewer
    operations per match than the k columns). False where the residuals are not finite."""
    _evaluate(E, C, th, M, J)
    k = th.shape[0]
    n = P.shape[1]
    ns = n * (2 if kind == 0 else 1)
    big = 0.0
    for q in range(9):
        big = max(big, abs(M[q]))
    if not np.isfinite(big) or big == 0.0:
        return False
    m = M / big  # the residuals do not depend on the scale
    _sampson_residuals(kind, m, P, sigma, r, W)
    cof = np.zeros(9)
    d = 0.0
    nrm = 0.0
    if w_det > 0:
        for q in range(9):
            nrm += m[q] * m[q]
        nrm = np.sqrt(nrm)
        Mn = m / nrm
        d = _det3(Mn)
        r[ns] = w_det * d
        cof[0] = Mn[4] * Mn[8] - Mn[5] * Mn[7]
        cof[1] = Mn[5] * Mn[6] - Mn[3] * Mn[8]
        cof[2] = Mn[3] * Mn[7] - Mn[4] * Mn[6]
        cof[3] = Mn[2] * Mn[7] - Mn[1] * Mn[8]
        cof[4] = Mn[0] * Mn[8] - Mn[2] * Mn[6]
        cof[5] = Mn[1] * Mn[6] - Mn[0] * Mn[7]
        cof[6] = Mn[1] * Mn[5] - Mn[2] * Mn[4]
        cof[7] = Mn[2] * Mn[3] - Mn[0] * Mn[5]
        cof[8] = Mn[0] * Mn[4] - Mn[1] * Mn[3]
        for q in range(9):  # d det(m / |m|) / d m, at |m| = nrm
            cof[q] = w_det * (cof[q] - 3 * d * Mn[q]) / nrm
    for i in range(r.shape[0]):
        if not np.isfinite(r[i]):
            return False
    if not jac:
        return True
    Jm = np.zeros((r.shape[0], 9))  # d r / d m
    weighted = W.shape[0] == n  # each match's rows times the square root of its weight
    if w_det > 0:
        for q in range(9):
            Jm[ns, q] = cof[q]
    if kind == 1:
        for i in range(n):
            x, y, u, v = P[0, i], P[1, i], P[2, i], P[3, i]
            a0, a1, b0, b1, num, den = _epipolar(m, x, y, u, v)
            sq = np.sqrt(den)
            q = num / den
            f = (W[i] if weighted else 1.0) / (sq * sigma)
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
                    Jm[i, 3 * kk + ll] = g * f
    else:  # the whitened pair's analytic derivative, by the chain rule through its terms
        for i in range(n):
            s = sigma / W[i] if weighted else sigma
            _h_whitened_gradient(m, P[0, i], P[1, i], P[2, i], P[3, i], s, Jm, i, n + i)
    if Jr.shape[0] == 0:  # the normal equations only: (J'J, J'r) into A, g through the 9 entries
        G = np.zeros((9, 9))
        gm = np.zeros(9)
        for i in range(r.shape[0]):
            for p in range(9):
                jp = Jm[i, p]
                if jp != 0.0:
                    gm[p] += jp * r[i]
                    for q in range(p, 9):
                        G[p, q] += jp * Jm[i, q]
        for p in range(9):
            for q in range(p):
                G[p, q] = G[q, p]
        GJ = G @ J
        for a in range(k):
            acc = 0.0
            for q in range(9):
                acc += J[q, a] * gm[q]
            normal_g[a] = acc / big
            for b in range(k):
                acc = 0.0
                for q in range(9):
                    acc += J[q, a] * GJ[q, b]
                normal_A[a, b] = acc / (big * big)
        return True
    for i in range(r.shape[0]):
        for a in range(k):
            acc = 0.0
            for q in range(9):
                acc += Jm[i, q] * J[q, a]
            Jr[i, a] = acc / big
    return True


@njit(error_model="numpy", cache=True)
def _fit_sampson(kind, E, C, th, P, sigma, w_det, iters, rtol, homogeneous, W):
    k = th.shape[0]
    mres = P.shape[1] * (2 if kind == 0 else 1) + (1 if w_det > 0 else 0)
    r, r2 = np.empty(mres), np.empty(mres)
    none = np.empty((0, k))  # the Jacobian is not formed: its normal equations are
    A, g = np.empty((k, k)), np.empty(k)
    M, J = np.empty(9), np.empty((9, k))
    th = th.copy()
    if not _sampson_system(kind, E, C, th, P, sigma, w_det, r, none, M, J, True, A, g, W):
        return th, np.inf
    cost = (r**2).sum()
    lam = 1e-3
    step = np.empty(k)
    for _ in range(iters):
        _damped_step(A, g, lam, step)
        trial = th + step
        ok = _sampson_system(kind, E, C, trial, P, sigma, w_det, r2, none, M, J, False, A, g, W)
        c2 = (r2**2).sum() if ok else np.inf
        if np.isfinite(c2) and c2 < cost:
            th = trial
            small = np.sqrt((step**2).sum()) < 1e-10 * np.sqrt((th**2).sum())
            if homogeneous:  # a linear model's scale is free: kept at unit norm (scaled
                # first: a step along the free scale can be huge, its square overflow)
                big_th = np.abs(th).max()
                th = th / big_th
                th = th / np.sqrt((th**2).sum())
            _sampson_system(kind, E, C, th, P, sigma, w_det, r, none, M, J, True, A, g, W)
            done = cost - c2 <= rtol * cost or small
            cost = c2
            lam = max(lam / 3, 1e-12)
            if done:
                break
        else:
            lam *= 4
            if lam > 1e8:
                break
    return th, cost


def fit_sampson(kind: str, E, C, th, P, sigma: float, iters: int, rtol: float = 1e-10,
                w_det: float = 0.0, homogeneous: bool = False, weights=None):  # fmt: skip
    """Levenberg-Marquardt on the Sampson residuals of the matches P (4, N: x1, y1, x2, y2)
    in units of sigma, and with ``w_det > 0`` the residual w_det det(M / |M|): (parameters,
    cost). A form is the model of E the identity and C its basis (M = B x): ``homogeneous``
    keeps its parameters at unit norm (the free scale). ``weights`` (N,), positive: each
    match's squared residual times its weight (a reweighted step of an M-estimator)."""
    th = np.ascontiguousarray(th, dtype=np.float64)
    W = _NO_WEIGHTS if weights is None else np.sqrt(np.ascontiguousarray(weights, float))
    th, cost = _fit_sampson(KINDS[kind].code, np.ascontiguousarray(E),
                            np.ascontiguousarray(C, dtype=np.float64), th, P, float(sigma),
                            float(w_det), iters, rtol, bool(homogeneous), W)  # fmt: skip
    return th, float(cost)


_NO_WEIGHTS = np.empty(0)


def sampson_residuals(kind: str, M: np.ndarray, P: np.ndarray, sigma: float) -> np.ndarray:
    """The signed Sampson residuals of the matrix M (3, 3) at the matches P (4, N), in units
    of sigma, as :func:`sampson_jacobian` orders them (H: the n first, then the n second
    components)."""
    P = np.ascontiguousarray(P, dtype=np.float64)
    r = np.empty(P.shape[1] * KINDS[kind].codimension)
    _sampson_residuals(KINDS[kind].code, np.ascontiguousarray(M, dtype=np.float64).ravel(), P,
                       float(sigma), r, _NO_WEIGHTS)  # fmt: skip
    return r


def sampson_jacobian(kind: str, E, C, th, P, sigma: float,
                     w_det: float = 0.0) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The Sampson residuals at th (units of sigma; H: the n first, then the n second
    components; with ``w_det > 0`` the det residual last) and their Jacobian in th."""
    th = np.ascontiguousarray(th, dtype=np.float64)
    mres = P.shape[1] * KINDS[kind].codimension + (1 if w_det > 0 else 0)
    r, Jr = np.empty(mres), np.empty((mres, len(th)))
    ok = _sampson_system(KINDS[kind].code, E, C, th, P, float(sigma), float(w_det), r, Jr,
                         np.empty(9), np.empty((9, len(th))), True, np.empty((0, 0)),
                         np.empty(0), _NO_WEIGHTS)  # fmt: skip
    if not ok:
        r[:] = np.inf
        Jr[:] = 0.0
    return r, Jr
