"""The noise level of real matches: a mixture of Gaussian inliers and uniform outliers.

Real feature matches are not a Gaussian core plus gross outliers: their localisation error has
heavy tails (scale changes, blur, lens distortion), so a scale read off the best-fitting core
(a median, or a truncated mean) is too small and makes differences between models that are
below the matches' real accuracy look like evidence. The noise level here is the
maximum-likelihood scale of Torr and Zisserman's MLESAC mixture, fitted by EM:

* inliers: the residual (a 2-vector for H, a signed distance for F, whose squares are the
  Sampson distances) is Gaussian with standard deviation sigma per coordinate;
* outliers: uniform over the region the matches occupy (the bounding box of the second
  view's points: its area for H, its diagonal for F), a density read from the data, not a
  threshold.

Heavy-tailed inliers widen sigma as far as the likelihood of the mixture asks, so the same rule
holds for exact synthetic matches, hand-given matches and SIFT/ORB matches: there is no fixed
floor to choose per source.
"""

from __future__ import annotations

import numpy as np

from ..kind import KINDS

__all__ = ["CODIM", "inlier_posterior", "outlier_density", "mixture_scale"]

#: Codimension of each model's variety in the joint image space (the residual's dimension).
CODIM = {k: K.codimension for k, K in KINDS.items()}


def outlier_density(kind: str, x2: np.ndarray) -> float:
    """The density of an outlier's residual: uniform over the second view's points' bounding
    box (per unit area for H, per unit length of its diagonal for F), in the points' units."""
    x2 = np.asarray(x2, dtype=float)
    if len(x2) == 0:
        return 1.0
    # per column: numpy reduces the short axis of an (n, 2) array 6 times slower
    ext = np.array([np.ptp(x2[:, j]) for j in range(x2.shape[1])])
    ext = np.maximum(ext, 1e-12 + 1e-6 * float(ext.max(initial=0.0)))
    if CODIM[kind] == 2:
        return float(1.0 / (ext[0] * ext[1]))
    return float(1.0 / np.hypot(*ext))


def mixture_scale(
    kind: str,
    r: np.ndarray,
    sigma0: float,
    density: float,
    iters: int = 50,
    tol: float = 1e-4,
) -> tuple[float, float]:
    """The mixture's sigma and inlier share from squared residuals ``r`` (EM from ``sigma0``).

    ``density``: the outlier density of :func:`outlier_density`. Returns ``(sigma, share)``;
    ``sigma`` is ``sigma0`` where fewer than 3 residuals are finite."""
    r = np.asarray(r, dtype=float)
    r = r[np.isfinite(r)]
    c = CODIM[kind]
    if len(r) < 3 or not np.isfinite(sigma0) or sigma0 <= 0:
        return float(sigma0), 1.0
    s2, share = float(sigma0) ** 2, 0.5
    norm = (2 * np.pi) ** (c / 2)
    for _ in range(iters):
        # the inlier density in logs: exact zeros (noise-free matches) must not underflow
        log_in = -r / (2 * s2) - np.log(norm * s2 ** (c / 2))
        log_out = np.log(density)
        a = np.log(share) + log_in
        b = np.log1p(-share) + log_out if share < 1 else np.full_like(r, -np.inf)
        w = 1.0 / (1.0 + np.exp(np.clip(b - a, -700, 700)))
        sw = float(w.sum())
        if sw < 1e-9:
            break
        new = max(float((w * r).sum()) / (c * sw), 1e-24)
        share = min(max(sw / len(r), 1e-6), 1 - 1e-9)
        done = abs(new - s2) <= tol * s2
        s2 = new
        if done:
            break
    return float(np.sqrt(s2)), float(share)


def inlier_posterior(kind: str, r: np.ndarray, sigma: float, share: float,
                     density: float) -> np.ndarray:  # fmt: skip
    """Each match's probability of being an inlier under the mixture of noise level ``sigma``
    and inlier share ``share`` (:func:`mixture_scale`'s): the weights of a maximum-likelihood
    fit of the mixture, where a gate would cut the Gaussian's tail (the 99 % gate: 1 % of the
    inliers, the farthest from the estimate that chose them). ``r``: squared residuals;
    ``density``: :func:`outlier_density`."""
    r = np.asarray(r, dtype=float)
    c = CODIM[kind]
    s2 = float(sigma) ** 2
    share = min(max(float(share), 1e-6), 1 - 1e-9)
    log_ratio = (np.log(density) + np.log((2 * np.pi) ** (c / 2) * s2 ** (c / 2))
                 + np.where(np.isfinite(r), r, np.inf) / (2 * s2))  # fmt: skip
    # w = share N / (share N + (1 - share) density), in logs (exact zeros, far outliers)
    return 1.0 / (1.0 + np.exp(np.clip(np.log1p(-share) - np.log(share) + log_ratio, -700, 700)))
