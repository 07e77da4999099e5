"""Robust estimation of the general H and F: batched sampling, LMedS or MSAC scoring, local
optimisation. Samplers, solvers and scorers are separate pieces, as in OpenCV's usac.

The general models give the inlier sets and the noise level from which every particular form is
then fitted and scored (see :mod:`motionforms.estimation.pipeline`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import design_f, design_h, gram, sampson, sampson_weights

__all__ = ["RobustFit", "robust_general", "CHI2_MEDIAN", "sigma_from_median"]

#: Median of chi-square with 1 and 2 degrees of freedom: Sampson distances to F (codimension 1)
#: and to H (codimension 2) of Gaussian noise are sigma^2 chi2_1 and sigma^2 chi2_2.
CHI2_MEDIAN = {"F": 0.454936, "H": 1.386294}
MIN_SAMPLE = {"H": 4, "F": 8}


@dataclass
class RobustFit:
    kind: str
    M: np.ndarray  # 3x3, unit Frobenius norm
    residuals: np.ndarray  # squared Sampson distances of every match
    inliers: np.ndarray  # bool mask
    sigma: float
    hypotheses: int


def sigma_from_median(kind: str, med: float, n: int, p: int) -> float:
    """Rousseeuw's LMedS scale with the small-sample correction (1 + 5 / (n - p))."""
    return float(np.sqrt(med / CHI2_MEDIAN[kind]) * (1 + 5 / max(n - p, 1)))


def _truncated_mean(codim: int, c: float) -> float:
    """E[chi2_codim | chi2_codim < c] (codim 1 or 2)."""
    from math import erf, exp, pi, sqrt

    if codim == 2:
        return (2 - (c + 2) * exp(-c / 2)) / (1 - exp(-c / 2))
    p = erf(sqrt(c / 2))
    return 1 - 2 * sqrt(c) * exp(-c / 2) / sqrt(2 * pi) / p


def refine_sigma(kind: str, r: np.ndarray, sigma: float, k: float = 2.5, iters: int = 5) -> float:
    """Noise level from the residuals within k sigma, corrected for the truncation.

    The LMedS scale is biased up by outliers (the median falls in the inliers' upper quantiles);
    this fixed point is not.
    """
    codim = 2 if kind == "H" else 1
    c = k * k
    corr = _truncated_mean(codim, c)
    for _ in range(iters):
        inl = r < c * sigma**2
        if inl.sum() < 5:
            break
        sigma = float(np.sqrt(r[inl].mean() / corr))
    return sigma


def _samples(rng: np.random.Generator, n: int, k: int, m: int) -> np.ndarray:
    """k samples of m distinct indices in [0, n) (rows with a repeat are drawn again)."""
    idx = rng.integers(0, n, size=(k, m))
    for _ in range(20):
        s = np.sort(idx, axis=1)
        bad = np.any(s[:, 1:] == s[:, :-1], axis=1)
        if not bad.any():
            break
        idx[bad] = rng.integers(0, n, size=(int(bad.sum()), m))
    return idx


def _solve_minimal(kind: str, x1: np.ndarray, x2: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """Minimal-sample solutions (S, 3, 3). H: the 8 x 9 system with h33 = 1, one batched solve
    (a sample whose system is singular gets a zero matrix); F: null vector by SVD (F33 is 0 in
    many particular cases, so it cannot be fixed to 1), projected to rank 2."""
    a, b = x1[idx], x2[idx]  # (S, m, 2)
    S, m = idx.shape
    if kind == "H":
        A = design_h(a.reshape(-1, 2), b.reshape(-1, 2)).reshape(S, 2 * m, 9)
        lhs, rhs = A[:, :, :8], -A[:, :, 8]
        scale = np.abs(lhs).max(axis=(1, 2))
        ok = np.abs(np.linalg.det(lhs / scale[:, None, None])) > 1e-12
        h = np.zeros((S, 9))
        if ok.any():
            h[ok, :8] = np.linalg.solve(lhs[ok], rhs[ok][..., None])[..., 0]
            h[ok, 8] = 1.0
        M = h.reshape(S, 3, 3)
    else:
        A = design_f(a.reshape(-1, 2), b.reshape(-1, 2)).reshape(S, m, 9)
        M = np.linalg.svd(A)[2][:, -1].reshape(S, 3, 3)
        u, sv, vt = np.linalg.svd(M)  # rank 2: the hypotheses score much better so
        sv[:, 2] = 0
        M = np.einsum("sij,sj,sjk->sik", u, sv, vt)
    n = np.linalg.norm(M, axis=(1, 2), keepdims=True)
    return M / np.where(n > 0, n, 1.0)


def _refit(kind: str, x1, x2, w=None) -> np.ndarray:
    G = gram(kind, x1, x2, w)
    if not np.isfinite(G).all():
        G = gram(kind, x1, x2)
    _, V = np.linalg.eigh(G)
    M = V[:, 0].reshape(3, 3)
    if kind == "F":
        u, s, vt = np.linalg.svd(M)
        M = u @ np.diag([s[0], s[1], 0]) @ vt
    return M / np.linalg.norm(M)


def _local_optimisation(kind, M, x1, x2, m, t, iters: int = 3):
    """Sampson-weighted refits on the inliers (within ``t``), while the truncated cost drops."""
    r = sampson(kind, M, x1, x2)
    best = (np.inf, M, r)
    for _ in range(iters):
        cost = float(np.minimum(r, t**2).sum())
        if cost >= best[0] * (1 - 1e-6):
            break
        best = (cost, M, r)
        inl = r < t**2
        if inl.sum() < m:
            break
        M = _refit(kind, x1[inl], x2[inl], sampson_weights(kind, M, x1[inl], x2[inl]))
        r = sampson(kind, M, x1, x2)
    return best[1], best[2]


def robust_general(
    kind: str,
    x1: np.ndarray,
    x2: np.ndarray,
    rng: np.random.Generator,
    *,
    scorer: str = "msac",
    threshold: float | None = None,
    confidence: float = 0.99,
    max_hypotheses: int = 1000,
    min_hypotheses: int = 128,
    batch: int = 128,
    local_optimisations: int = 2,
    preemptive: int = 256,
) -> RobustFit:
    """General H (4-point DLT) or F (8-point) from random minimal samples.

    ``scorer="lmeds"``: least median of squares, as in the papers (breaks down beyond 50 %
    outliers). ``scorer="msac"`` (default): the truncated quadratic cost at ``threshold`` (a
    Sampson distance in the units of the points; default: 2.5 times the LMedS scale), which
    works with more outliers when the threshold is given. Either way the noise level is then
    re-estimated from the winner's inliers (:func:`refine_sigma`).

    Hypotheses are scored on a fixed random subset of ``preemptive`` matches (pre-emptive
    scoring); the best few are locally optimised on all matches (LO-RANSAC).
    """
    if scorer not in ("msac", "lmeds"):
        raise ValueError(f"scorer must be 'lmeds' or 'msac', not {scorer!r}")
    n = len(x1)
    m = MIN_SAMPLE[kind]
    dof = 8 if kind == "H" else 7
    sub = rng.permutation(n)[:preemptive] if n > preemptive else np.arange(n)
    s1, s2 = x1[sub], x2[sub]
    ns = len(sub)
    fixed = scorer == "msac" and threshold is not None

    def gate(rb: np.ndarray) -> float:
        """The inlier threshold: the given one, else 2.5 times the LMedS scale of ``rb``."""
        if fixed:
            return threshold
        return 2.5 * sigma_from_median(kind, float(np.median(rb)), ns, dof)

    all_M, all_r = [], []
    drawn, needed = 0, max_hypotheses
    best_cost, best_r = np.inf, None
    while drawn < min(max(needed, min_hypotheses), max_hypotheses):
        k = min(batch, max_hypotheses - drawn)
        M = _solve_minimal(kind, x1, x2, _samples(rng, n, k, m))
        r = sampson(kind, M, s1, s2)
        r[~np.any(M.reshape(k, 9) != 0, axis=1)] = np.inf  # degenerate samples
        all_M.append(M)
        all_r.append(r)
        cost = np.minimum(r, threshold**2).sum(axis=1) if fixed else np.median(r, axis=1)
        j = int(np.argmin(cost))
        if cost[j] < best_cost:
            best_cost, best_r = float(cost[j]), r[j]
        drawn += k
        # adaptive stop: inlier ratio of the best hypothesis
        ratio = min(max(float(np.mean(best_r < gate(best_r) ** 2)), 1e-3), 1 - 1e-6)
        needed = int(np.ceil(np.log(1 - confidence) / np.log(1 - ratio**m)))
    R = np.concatenate(all_r)
    Ms = np.concatenate(all_M)
    t = gate(best_r)
    cost = np.minimum(R, t**2).sum(axis=1) if scorer == "msac" else np.median(R, axis=1)
    # local optimisation of the few best hypotheses (LO-RANSAC); keep the best outcome
    best = None
    for j in np.argsort(cost)[:local_optimisations]:
        M, r = _local_optimisation(kind, Ms[j], x1, x2, m, t)
        c = float(np.minimum(r, t**2).sum())
        if best is None or c < best[0]:
            best = (c, M, r)
    _, M, r = best
    inl0 = r < t**2
    if inl0.sum() >= 5:  # the median of the winner's inliers within the threshold
        sig0 = sigma_from_median(kind, float(np.median(r[inl0])), int(inl0.sum()), dof)
    else:
        sig0 = t / 2.5
    sig = max(refine_sigma(kind, r, sig0), 0.5 * sig0)
    inl = r < (2.5 * sig) ** 2
    return RobustFit(kind, M, r, inl, sig, drawn)
