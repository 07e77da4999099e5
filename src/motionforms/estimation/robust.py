"""Robust estimation of the general H and F: batched sampling, LMedS or MSAC scoring, local
optimisation. Samplers, solvers and scorers are separate pieces, as in OpenCV's usac.

The general models give the inlier sets and the noise level from which every particular form is
then fitted and scored (see :mod:`motionforms.estimation.pipeline`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kind import KINDS
from ..options import RobustOptions
from . import kernels
from .geometry import capped_sums, packed, per_frozen_pair, sampson, weighted_gram
from .noise import mixture_scale, outlier_density

__all__ = [
    "RobustFit",
    "robust_general",
    "plane_and_parallax",
    "one_per_point",
    "point_ids",
    "best_of_each",
    "credited",
    "CHI2_MEDIAN",
    "sigma_from_median",
]

#: Median of chi-square with 1 and 2 degrees of freedom: Sampson distances to F (codimension 1)
#: and to H (codimension 2) of Gaussian noise are sigma^2 chi2_1 and sigma^2 chi2_2.
CHI2_MEDIAN = {k: K.chi2_median for k, K in KINDS.items()}
#: The 4-point homography and the 7-point fundamental matrix (up to 3 solutions a sample).
MIN_SAMPLE = {k: K.minimal_sample for k, K in KINDS.items()}


@dataclass
class RobustFit:
    kind: str
    M: np.ndarray  # 3x3, unit Frobenius norm
    residuals: np.ndarray  # squared Sampson distances of every match
    inliers: np.ndarray  # bool mask (of matches sharing a point, the closest one at most)
    sigma: float
    hypotheses: int
    groups: np.ndarray | None = None  # :func:`one_per_point` of the matches


def sigma_from_median(kind: str, med: float, n: int, p: int) -> float:
    """Rousseeuw's LMedS scale with the small-sample correction (1 + 5 / (n - p))."""
    return float(np.sqrt(med / CHI2_MEDIAN[kind]) * (1 + 5 / max(n - p, 1)))


def point_ids(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The index of each row's distinct point in ``x`` (N, 2), and how many rows each distinct
    point has (a 1-D sort of the points as complex numbers: ``np.unique(axis=0)`` costs ten
    times more)."""
    c = np.ascontiguousarray(x, dtype=np.float64).view(np.complex128).ravel()
    _, inv, counts = np.unique(c, return_inverse=True, return_counts=True)
    return inv.ravel(), counts


_GROUPS: dict = {}


def one_per_point(x1: np.ndarray, x2: np.ndarray) -> np.ndarray | None:
    """Groups of matches linked by a shared point (in either view: a point matched to several,
    and whatever those share in turn), one id per match; None where every match has its own
    points. Of a group at most one match is right: the pre-emptive scoring takes one of each,
    or a model through the shared point (a homography onto it, an F with its epipole there)
    would score every match of the group as an inlier. Kept for read-only arrays (an
    analysis's frozen matches, fitted several times: :func:`.geometry.per_frozen_pair`)."""
    return per_frozen_pair(_GROUPS, x1, x2, _groups)


def _groups(x1: np.ndarray, x2: np.ndarray) -> np.ndarray | None:
    n = len(x1)
    (i1, c1), (i2, c2) = point_ids(x1), point_ids(x2)
    if len(c1) == n and len(c2) == n:
        return None
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n1, n2 = len(c1), len(c2)
    graph = coo_matrix((np.ones(n), (i1, n1 + i2)), shape=(n1 + n2, n1 + n2))
    return connected_components(graph, directed=False)[1][i1]


def best_of_each(r: np.ndarray, groups: np.ndarray | None) -> np.ndarray:
    """The match of each :func:`one_per_point` group with the smallest residual ``r`` (the
    first of equal ones): the one a model is credited with. All matches where ``groups`` is
    None."""
    if groups is None:
        return np.ones(len(r), bool)
    order = np.lexsort((np.arange(len(r)), r, groups))
    first = np.r_[True, groups[order][1:] != groups[order][:-1]]
    out = np.zeros(len(r), bool)
    out[order[first]] = True
    return out


def credited(r: np.ndarray, groups: np.ndarray | None) -> np.ndarray:
    """Residuals ``r`` with the rivals of each group's best match at infinity: a truncated
    cost then charges them the truncation whatever the model, the same constant for all."""
    return r if groups is None else np.where(best_of_each(r, groups), r, np.inf)


def _refit(kind: str, G: np.ndarray) -> np.ndarray:
    _, V = np.linalg.eigh(G)
    M = V[:, 0].reshape(3, 3)
    if kind == "F":
        u, s, vt = np.linalg.svd(M)
        M = u @ np.diag([s[0], s[1], 0]) @ vt
    return M / np.linalg.norm(M)


def _local_optimisation(kind, M, x1, x2, m, t, iters: int = 3, groups=None):
    """Sampson-weighted refits on the inliers (within ``t``; of a group sharing a point, the
    closest match), while the truncated cost drops."""
    r = sampson(kind, M, x1, x2)
    best = (np.inf, M, r)
    for _ in range(iters):
        # the closest of each group (without groups: all matches, the frozen arrays as given,
        # whose packed copy the kernels keep)
        use = None if groups is None else best_of_each(r, groups)
        rc = r if use is None else np.where(use, r, np.inf)
        cost = float(np.minimum(rc, t**2).sum())
        if cost >= best[0] * (1 - 1e-6):
            break
        best = (cost, M, r)
        y1, y2 = (x1, x2) if use is None else (x1[use], x2[use])
        G, count = weighted_gram(kind, M, y1, y2, t**2)
        if count < m or not np.isfinite(G).all():
            break
        M = _refit(kind, G)
        r = sampson(kind, M, x1, x2)
    return best[1], best[2]


def _inner_optimisation(kind, M, r, x1, x2, s1, s2, m, t, rng,
                        subsets: int = RobustOptions.inner_subsets,
                        inner_size: int = RobustOptions.inner_size, groups=None):  # fmt: skip
    """LO-RANSAC's inner sampling (Chum et al.): least-squares fits on random subsets of the
    inliers (batched), scored on the pre-emptive matches (s1, s2); the best, if it beats M
    there, is refitted on all (:func:`_local_optimisation`) and kept if its truncated cost is
    lower. An outlier near a poorly determined model is absorbed by every refit on all the
    inliers (the refits converge to that compromise); a subset without it is not."""
    inl = np.flatnonzero(credited(r, groups) < t**2)
    size = min(inner_size * m, len(inl) // 2)
    if size < 2 * m or subsets == 0:
        return M, r
    order = np.concatenate([rng.permutation(inl) for _ in range(-(-subsets * size // len(inl)))])
    P = packed(x1, x2)
    flat = np.ascontiguousarray(M, dtype=np.float64).ravel()
    G = np.stack([
        kernels.weighted_gram(kernels.KIND[kind], flat, P[:, order[i * size:(i + 1) * size]],
                              np.inf)[0]
        for i in range(subsets)
    ])  # fmt: skip
    _, V = np.linalg.eigh(G)
    Ms = V[:, :, 0].reshape(-1, 3, 3)
    if kind == "F":
        u, sv, vt = np.linalg.svd(Ms)
        Ms = u @ (sv[:, :, None] * np.array([1.0, 1.0, 0.0])[:, None] * vt)
    Ms = Ms / np.linalg.norm(Ms, axis=(1, 2), keepdims=True)
    Ms = Ms[np.isfinite(Ms).all(axis=(1, 2))]
    if len(Ms) == 0:
        return M, r
    costs = capped_sums(kind, np.concatenate([M[None], Ms]), s1, s2, t**2)
    j = int(np.argmin(costs))
    if j == 0:
        return M, r
    M2, r2 = _local_optimisation(kind, Ms[j - 1], x1, x2, m, t, groups=groups)
    if np.minimum(credited(r2, groups), t**2).sum() < np.minimum(credited(r, groups), t**2).sum():
        return M2, r2
    return M, r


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
    local_optimisations: int = 1,
    preemptive: int = 256,
    inner: tuple[int, int] = (RobustOptions.inner_subsets, RobustOptions.inner_size),
    keep: int = 16,
    ratio_floor: float = 0.0,
) -> RobustFit:
    """General H (4-point) or F (7-point) from random minimal samples.

    ``scorer="lmeds"``: least median of squares, as in the papers (breaks down beyond 50 %
    outliers). ``scorer="msac"`` (default): the truncated quadratic cost at ``threshold`` (a
    Sampson distance in the units of the points; default: 2.5 times the LMedS scale), which
    works with more outliers when the threshold is given. Either way the noise level is then
    re-estimated from the winner's residuals (:func:`_final_fit`: the scale of a mixture of
    inliers and outliers, :mod:`.noise`).

    Samples are drawn in the compiled loop from a seed drawn from ``rng``; the loop
    (:func:`.kernels.sample_loop`) scores each model on a fixed random subset of ``preemptive``
    matches (pre-emptive scoring) and stops adaptively at ``confidence``. Of the ``keep`` best,
    the first ``local_optimisations`` are locally optimised on all matches (LO-RANSAC); with a
    fixed MSAC threshold only those are kept, and a model is dropped as soon as its partial cost
    exceeds theirs (the cost only grows), which gives the same result sooner. With
    ``ratio_floor``, sampling stops once a model of that inlier ratio would have been found at
    ``confidence``: models explaining fewer matches are not needed.
    """
    if scorer not in ("msac", "lmeds"):
        raise ValueError(f"scorer must be 'lmeds' or 'msac', not {scorer!r}")
    n = len(x1)
    m = MIN_SAMPLE[kind]
    dof = KINDS[kind].general_dof
    groups = one_per_point(x1, x2)
    if groups is not None:  # one random match of each point matched several times
        order = rng.permutation(n)
        _, first = np.unique(groups[order], return_index=True)
        sub = np.sort(order[np.sort(first)][:preemptive])
    else:
        sub = rng.permutation(n)[:preemptive] if n > preemptive else np.arange(n)
    s1, s2 = x1[sub], x2[sub]
    ns = len(sub)
    fixed = scorer == "msac" and threshold is not None
    seed = int(rng.integers(2**31 - 1))  # the kernel draws its samples from this seed
    Ms, _, drawn = kernels.sample_loop(
        kernels.KIND[kind], packed(x1, x2), seed, m, packed(s1, s2), threshold**2 if fixed else 0.0,
        not fixed, float(np.log(1 - confidence)), 2.5, CHI2_MEDIAN[kind], dof,
        min_hypotheses, max_hypotheses, max(local_optimisations, 1) if fixed else keep,
        float(ratio_floor),
    )  # fmt: skip
    if len(Ms) == 0:  # every sample degenerate
        r = np.full(n, np.inf)
        return RobustFit(kind, np.zeros((3, 3)), r, np.zeros(n, bool), np.inf, int(drawn), groups)
    Ms = Ms.reshape(-1, 3, 3)
    best_r = sampson(kind, Ms[0], s1, s2)
    if fixed:
        t = threshold
    else:
        t = 2.5 * sigma_from_median(kind, float(np.median(best_r)), ns, dof)
    if scorer == "msac":
        cost = capped_sums(kind, Ms, s1, s2, t**2)
    else:
        cost = np.median(sampson(kind, Ms, s1, s2), axis=1)
    # local optimisation of the few best hypotheses (LO-RANSAC); keep the best outcome
    best = None
    for j in np.argsort(cost, kind="stable")[:local_optimisations]:
        M, r = _local_optimisation(kind, Ms[j], x1, x2, m, t, groups=groups)
        if np.mean(credited(r, groups) < t**2) >= ratio_floor:  # below it: not needed (above)
            M, r = _inner_optimisation(kind, M, r, x1, x2, s1, s2, m, t, rng, *inner,
                                       groups=groups)  # fmt: skip
        c = float(np.minimum(credited(r, groups), t**2).sum())
        if best is None or c < best[0]:
            best = (c, M, r)
    _, M, r = best
    return _final_fit(kind, M, r, x2, t, int(drawn), groups)


#: Epipoles drawn by the plane-and-parallax step (pairs of matches off the plane).
PARALLAX_SAMPLES = 256


def _final_fit(kind: str, M: np.ndarray, r: np.ndarray, x2, t: float, hypotheses: int,
               groups=None):  # fmt: skip
    """A RobustFit from a model and its residuals: the noise level is the mixture's scale
    (:mod:`.noise`), from the median scale of the residuals within ``t`` (where they are
    redundant; else ``t`` / 2.5) and not below half of it (a cluster of matches that the model
    fits exactly, its own sample, is not the noise);
    the inliers are within 2.5 of it (``<=``: noise-free data has sigma 0). Of matches sharing
    a point, only the closest counts (``groups``)."""
    K = KINDS[kind]
    dof = K.general_dof
    rc = credited(r, groups)
    inl0 = rc < t**2
    sig0 = t / 2.5
    # the inliers' median measures the noise where they are redundant: n matches give
    # n * codimension equations, of which the fit absorbs dof; with fewer than dof left over,
    # their residuals are the fit's (a minimal sample's own matches, fitted exactly)
    if inl0.sum() * K.codimension >= 2 * dof:
        sig0 = sigma_from_median(kind, float(np.median(rc[inl0])), int(inl0.sum()), dof) or sig0
    sig = max(mixture_scale(kind, rc, sig0, outlier_density(kind, x2))[0], 0.5 * sig0)
    return RobustFit(kind, M, r, rc <= (2.5 * sig) ** 2, sig, hypotheses, groups)


def plane_and_parallax(h: RobustFit, f: RobustFit, x1, x2, rng: np.random.Generator,
                       threshold: float | None = None,
                       plane_share: float = RobustOptions.h_ratio_of_f) -> RobustFit:  # fmt: skip
    """DEGENSAC's recovery of an F from a dominant plane (Chum, Werner and Matas 2005; OpenCV's
    usac degeneracy): where most matches lie on one plane, the 7-point samples are mostly the
    plane's, and the best F found can be a plane's degenerate F that explains few of the
    matches off it. With the plane's homography H, F = [e]x H for the epipole e, which two
    matches off the plane fix (the meeting point of the lines through x2 and H x1). Epipoles
    are drawn from pairs of matches the H does not explain, scored by MSAC at ``threshold``
    (default 2.5 times the F's noise level), the best refitted on its inliers (LO-RANSAC); it
    replaces ``f`` where its truncated cost is lower. Only where the H explains at least
    ``plane_share`` of the F's inliers (a dominant plane)."""
    t = threshold if threshold is not None else 2.5 * f.sigma
    off = np.flatnonzero(~h.inliers)
    if len(off) < 2 or not np.isfinite(t) or t <= 0 or not np.isfinite(h.M).all():
        return f
    if (f.inliers & h.inliers).sum() < plane_share * f.inliers.sum():
        return f  # most of the F's support is off the plane: not a plane's F
    one = np.ones((len(x1), 1))
    p1, p2 = np.hstack([x1, one]), np.hstack([x2, one])
    lines = np.cross(p2[off], p1[off] @ h.M.T)
    i = rng.integers(len(off), size=PARALLAX_SAMPLES)
    j = rng.integers(len(off), size=PARALLAX_SAMPLES)
    keep = i != j
    if f.groups is not None:  # two matches of one point fix no epipole
        keep &= f.groups[off[i]] != f.groups[off[j]]
    e = np.cross(lines[i[keep]], lines[j[keep]])
    norm = np.linalg.norm(e, axis=1)
    e = e[norm > 1e-12] / norm[norm > 1e-12, None]
    if len(e) == 0:
        return f
    ex = np.zeros((len(e), 3, 3))
    ex[:, 0, 1], ex[:, 0, 2], ex[:, 1, 2] = -e[:, 2], e[:, 1], -e[:, 0]
    ex[:, 1, 0], ex[:, 2, 0], ex[:, 2, 1] = e[:, 2], -e[:, 1], e[:, 0]
    Fs = ex @ h.M
    Fs = Fs / np.linalg.norm(Fs, axis=(1, 2), keepdims=True)
    costs = capped_sums("F", Fs, x1, x2, t**2)
    best = Fs[int(np.argmin(costs))]
    g = f.groups
    M, r = _local_optimisation("F", best, x1, x2, MIN_SAMPLE["F"], t, groups=g)
    if np.minimum(credited(r, g), t**2).sum() >= np.minimum(credited(f.residuals, g), t**2).sum():
        return f
    return _final_fit("F", M, r, x2, t, f.hypotheses + len(Fs), g)
