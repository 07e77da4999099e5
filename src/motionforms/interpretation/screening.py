"""Screening: a parameterisation fitted cheaply, to the data linearised at the form's estimate.

For a matrix m near the form's estimate, the inliers' Sampson distances are about
``|L m|^2 / |m|^2`` (:class:`Linearised`: nine residuals instead of one or two per match). A
parameterisation is fitted to the form's estimate from a few starts, then to the linearised
data; only those that come close to the form are fitted to the matches in full
(:mod:`.fitting`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..estimation import lm
from ..estimation.geometry import _epipolar_terms, _homography_terms
from ..options import DEFAULT, BacktrackOptions
from ..selection.criteria import CHI2_99
from .model import CaseModel

__all__ = ["Linearised", "linearised", "screen", "unit"]


def unit(M: np.ndarray) -> np.ndarray:
    """M at unit Frobenius norm (scaled first: the squares of a diverging trial overflow)."""
    m = np.abs(M).max()
    if not np.isfinite(m) or m == 0:
        return M
    M = M / m
    return M / np.linalg.norm(M)


@dataclass
class Linearised:
    """The inliers' Sampson distances linearised at the form's estimate: for a matrix m near
    it, |L m|^2 / |m|^2 is about the sum of the squared Sampson distances over sigma^2."""

    L: np.ndarray  # (9, 9)
    form_cost: float  # the same at the form's estimate
    rows: np.ndarray  # (matches, rows per match, 9): L's rows before reduction
    gate: float  # squared distance (sigma^2 units) beyond which a match is a gross outlier


def _reduced(rows: np.ndarray) -> np.ndarray:
    """A (9, 9) L with |L m|^2 = |rows m|^2 for every m: the square root of the rows' Gram
    matrix (a 9 x 9 eigendecomposition; a QR of the tall rows costs far more)."""
    R = rows.reshape(-1, 9)
    w, V = np.linalg.eigh(R.T @ R)
    return np.ascontiguousarray(np.sqrt(np.maximum(w, 0.0))[:, None] * V.T)


def linearised(kind: str, M_hat: np.ndarray, a: np.ndarray, b: np.ndarray, sigma: float,
               gross: float = BacktrackOptions.gross) -> Linearised:  # fmt: skip
    """:class:`Linearised` of the matches (a, b) at M_hat: the algebraic residuals of each
    match whitened by its Sampson normalisation there (exact at M_hat)."""
    M = unit(M_hat)
    x, y, u, v = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
    one, zero = np.ones_like(x), np.zeros_like(x)
    if kind == "F":
        rows = np.stack([u * x, u * y, u, v * x, v * y, v, x, y, one], axis=1)
        _, den = _epipolar_terms(M[None], a, b)
        rows = rows / np.sqrt(den[0])[:, None]
    else:
        A1 = np.stack([-x, -y, -one, zero, zero, zero, u * x, u * y, u], axis=1)
        A2 = np.stack([zero, zero, zero, -x, -y, -one, v * x, v * y, v], axis=1)
        _, _, a11, a12, a22 = (t[0] for t in _homography_terms(M[None], a, b))
        l11 = np.sqrt(np.maximum(a11, 1e-300))
        l21 = a12 / l11
        l22 = np.sqrt(np.maximum(a22 - l21**2, 1e-300))
        r1 = A1 / l11[:, None]
        rows = np.stack([r1, (A2 - l21[:, None] * r1) / l22[:, None]], axis=1)
    rows = rows.reshape(len(a), -1, 9) / sigma
    L = _reduced(rows)
    return Linearised(L, float(np.sum((L @ M.ravel()) ** 2)), rows, gross * CHI2_99[kind])


def _unit_at(model: CaseModel, th: np.ndarray, ref: np.ndarray) -> np.ndarray:
    m = model.matrices(th)
    m = unit(m)
    return m if m @ ref >= 0 else -m


def screen(
    model: CaseModel,
    lin: Linearised,
    M_hat: np.ndarray,
    rng: np.random.Generator,
    margin: float | None = None,
    options: BacktrackOptions = DEFAULT.backtrack,
) -> tuple[np.ndarray, float]:
    """A parameterisation fitted cheaply: to the form's estimate from a few starts (well
    conditioned), then from the best to the linearised data, without the matches it cannot
    explain (gross outliers of it). Its parameters and linearised cost (truncated). If the
    cost is more than ``margin`` above the form's, but not far more, it is refitted on subsets
    too."""
    k = model.k
    E, C = model.exponents, model.coefficients
    target = unit(M_hat).ravel()
    if k == 0:
        return np.zeros(0), float(np.sum((lin.L @ _unit_at(model, np.zeros(0), target)) ** 2))
    starts = rng.normal(0, 1, (options.starts, k))
    starts[0] *= 0.05  # the first near the origin, the others wider
    starts[1:] *= 0.3
    iters = options.linearised_steps * (k + 1)
    th, cost, ok = lm.screen_fit(E, C, starts, target, lin.L, 2 * options.algebraic_tol,
                                 options.agreeing_starts, options.screen_steps * (k + 1),
                                 iters)  # fmt: skip
    if not ok:
        return np.zeros(k), np.inf
    n = len(lin.rows)
    drops = np.zeros((0, n), dtype=bool)
    if margin is not None and margin < cost - lin.form_cost <= options.subset_range * margin:
        # an outlier that the form's extra freedom absorbed pulls the whole fit (no single
        # residual stands out): refitted on random thirds of the matches, some without it
        drops = np.array([rng.random(n) > 1 / 3 for _ in range(options.subsets)]).reshape(-1, n)
    # from th and each of those, the matches the parameterisation cannot explain (see
    # BacktrackOptions.gross) dropped, at the cost of the gate: a truncated cost
    return lm.regated(E, C, th, cost, drops, lin.rows, lin.gate, options.max_regated, target,
                      iters)  # fmt: skip
