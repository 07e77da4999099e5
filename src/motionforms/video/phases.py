"""Motion phases: change points of the per-pair motion, and each phase's rates and totals.

Each consecutive pair gives the image motion of a video camera (:func:`.motion.fit_rotation`):
the shift at the centre in x and in y, the turn about the centre and the scale, all in pixels
at the image's border so that the four are comparable and independent of the focal. A phase is
a run of pairs with the same motion: the sequence is cut where a piecewise-constant model pays
for its extra parameters, by optimal partitioning (dynamic programming) with the BIC's penalty,
``(d + 1) ln n`` per phase (``d`` means and one change point), on the motions standardised by
their noise. The noise of each component is measured from the data (the median absolute
successive difference, robust to the change points themselves), never below the fits' own
standard errors. Real per-pair motions have heavy tails (a codec's key frame every 12 frames,
a re-detection of the tracks): each pair's deviation from the running median of five is
clipped at ``HUBER`` noise levels first (Huber's idea applied to the residuals of a robust
smoother, which follows a true change within two pairs), so that no one or two odd pairs can
pay for a phase of their own.
"""

from __future__ import annotations

import numpy as np

__all__ = ["change_points", "combine"]

#: A pair's deviation from the median of the two pairs on either side counts at most this
#: many noise levels (so at most d HUBER^2 in a phase's cost, under its penalty (d+1) ln n).
HUBER = 2.0


def _rolling_median(y: np.ndarray, half: int) -> np.ndarray:
    n = len(y)
    idx = np.clip(np.arange(n)[:, None] + np.arange(-half, half + 1)[None], 0, n - 1)
    return np.median(y[idx], axis=1)


def noise_levels(y: np.ndarray, std: np.ndarray) -> np.ndarray:
    """Per component: the robust scale of successive differences, at least the fits' own."""
    if len(y) < 3:
        return np.maximum(np.median(std, axis=0), 1e-9)
    d = np.abs(np.diff(y, axis=0))
    mad = 1.4826 * np.median(d, axis=0) / np.sqrt(2)
    return np.maximum(np.maximum(mad, np.median(std, axis=0)), 1e-9)


def change_points(y: np.ndarray, std: np.ndarray) -> list[tuple[int, int]]:
    """Phases ``[(a, b), ...]`` (pair indices, ``b`` excluded) of the motions ``y`` (n, d)."""
    n, d = y.shape
    if n == 0:
        return []
    sigma = noise_levels(y, std)
    z = y / sigma
    med = _rolling_median(z, 2)
    z = med + np.clip(z - med, -HUBER, HUBER)
    s1 = np.vstack([np.zeros(d), np.cumsum(z, axis=0)])
    s2 = np.concatenate([[0.0], np.cumsum((z**2).sum(axis=1))])
    pen = (d + 1) * np.log(max(n, 2))
    best = np.empty(n + 1)
    best[0] = -pen
    arg = np.zeros(n + 1, int)
    for b in range(1, n + 1):
        a = np.arange(b)
        m = (b - a)[:, None]
        cost = (s2[b] - s2[a]) - ((s1[b] - s1[a]) ** 2 / m).sum(axis=1)
        tot = best[a] + cost + pen
        k = int(np.argmin(tot))
        best[b], arg[b] = tot[k], k
    cuts, b = [], n
    while b > 0:
        cuts.append((int(arg[b]), b))
        b = int(arg[b])
    return cuts[::-1]


def combine(values: np.ndarray, stds: np.ndarray) -> tuple[float, float, float]:
    """Total of per-pair values and its standard error, inflated by the pairs' dispersion
    about their mean when it exceeds their own errors (Birge's ratio); and that ratio."""
    values, stds = np.asarray(values, float), np.asarray(stds, float)
    n = len(values)
    stds = np.maximum(stds, 1e-12)
    w = 1 / stds**2
    mean = (w * values).sum() / w.sum()
    ratio = 1.0
    if n > 1:
        ratio = max(1.0, float(np.sqrt((w * (values - mean) ** 2).sum() / (n - 1))))
    # the total is n times the weighted mean rate
    return float(n * mean), float(n * ratio / np.sqrt(w.sum())), ratio
