"""Information criteria for geometric model selection.

A squared residual counts at most ``CAP = lambda3 (r - 2) = 4`` (in units of sigma^2) for an
H, and for an F less by the difference of the per-match term, so that a match neither explains
costs every model the same (:func:`outlier_cap`): one criterion for every form of both kinds.
(Torr caps at lambda3 (r - d): with d = 3 an outlier would cost an F less than an H; a common
cap of 4, more.)

* GRIC (Torr 1998): ``sum rho(e^2 / sigma^2) + lambda1 d n + lambda2 k`` with
  ``rho(x) = min(x, CAP)``, r = 4 (two image points), lambda1 = ln r,
  lambda2 = ln(r n), lambda3 = 2; d = 2 for H (a 2-D manifold in the 4-D joint space), 3 for F.
* Geometric AIC (Kanatani 1998): ``J / sigma^2 + 2 (d n + k)`` with J the residual sum, i.e.
  Kanatani's ``J + 2 (dN + k) eps^2`` divided by eps^2, with the same capping of J.

k is the number of degrees of freedom of the model (dof of the form; an array scores several
models of one kind at once, ``e2`` then (models, n)); n the number of matches.
"""

from __future__ import annotations

import numpy as np

from ..kind import KINDS
from ..options import SelectionOptions

__all__ = [
    "CRITERIA",
    "TIE",
    "stable",
    "gric",
    "g_aic",
    "criterion_value",
    "criterion_from_sum",
    "criterion_penalty",
    "parameter_penalty",
    "cross_kind_value",
    "outlier_cap",
    "prefer_simpler",
    "MANIFOLD_DIM",
    "CHI2_99",
]

R_DATA = 4
LAMBDA3 = 2.0
MANIFOLD_DIM = {k: K.manifold_dim for k, K in KINDS.items()}


#: chi-square 99 % quantiles of the squared Sampson distance over sigma^2 (codimension 2 for
#: H, 1 for F): the inliers of a final estimate.
CHI2_99 = {k: K.chi2_99 for k, K in KINDS.items()}

#: The cap of a squared residual (sigma^2 units) within a kind: Torr's lambda3 (r - d) with
#: d = 2, the homography's.
CAP = LAMBDA3 * (R_DATA - 2)


def outlier_cap(name: str, kind: str) -> float:
    """The cap (sigma^2 units) at which an outlier costs a model of this kind as much as it
    costs a homography: CAP less the difference of the per-match term (4 - ln 4 for a GRIC F).
    Every form of the kind is capped at it, in every comparison (the ranking is one criterion
    for both kinds); an F's cap truncates about 11 % of its inliers' squared distances, an H's
    14 %."""
    # the per-match term of one match and no parameter, read off the criterion itself
    extra = criterion_penalty(name, 1, kind, 0) - criterion_penalty(name, 1, "H", 0)
    return float(CAP - extra)


def _capped(e2: np.ndarray, sigma: float, cap: float = CAP) -> np.ndarray:
    return np.minimum(np.asarray(e2) / sigma**2, cap)


def gric(e2: np.ndarray, sigma: float, kind: str, k) -> np.ndarray:
    """GRIC of residuals ``e2`` (..., n) squared, in the same units as sigma; a residual
    counts at most :func:`outlier_cap` (an outlier costs every model alike)."""
    capped = _capped(e2, sigma, outlier_cap("gric", kind)).sum(axis=-1)
    return gric_from_sum(capped, np.shape(e2)[-1], kind, k)


def g_aic(e2: np.ndarray, sigma: float, kind: str, k) -> np.ndarray:
    """Kanatani's geometric AIC (normalised by sigma^2), residuals capped as in GRIC."""
    capped = _capped(e2, sigma, outlier_cap("g-aic", kind)).sum(axis=-1)
    return g_aic_from_sum(capped, np.shape(e2)[-1], kind, k)


def gric_from_sum(capped_sum, n: int, kind: str, k):
    """GRIC from the sum of the capped residuals (sigma^2 units) of n matches."""
    return capped_sum + np.log(R_DATA) * MANIFOLD_DIM[kind] * n + np.log(R_DATA * n) * k


def g_aic_from_sum(capped_sum, n: int, kind: str, k):
    """Geometric AIC from the sum of the capped residuals (sigma^2 units) of n matches."""
    return capped_sum + 2.0 * (MANIFOLD_DIM[kind] * n + k)


CRITERIA = {"gric": gric, "g-aic": g_aic}
_FROM_SUM = {"gric": gric_from_sum, "g-aic": g_aic_from_sum}


def _check(name: str) -> None:
    if name not in CRITERIA:
        raise ValueError(f"unknown criterion {name!r}; choose from {sorted(CRITERIA)}")


def criterion_value(name: str, e2, sigma: float, kind: str, k: int):
    _check(name)
    return CRITERIA[name](e2, sigma, kind, k)


#: The criterion between the best H and the best F: the criterion itself, now that every
#: comparison caps an outlier at :func:`outlier_cap` (the name is kept for callers).
cross_kind_value = criterion_value


def criterion_penalty(name: str, n: int, kind: str, k):
    """The criterion's terms other than the residual sum (n matches, k parameters)."""
    return criterion_from_sum(name, 0.0, n, kind, k)


def parameter_penalty(name: str, n: int) -> float:
    """What one parameter more costs under the criterion with n matches (ln 4n for GRIC, 2
    for the geometric AIC): the unit of the selection's margins."""
    return float(criterion_penalty(name, n, "H", 1) - criterion_penalty(name, n, "H", 0))


def criterion_from_sum(name: str, capped_sum, n: int, kind: str, k):
    """The criterion from the sum of capped residuals (sigma^2 units, at most CAP each)."""
    _check(name)
    return _FROM_SUM[name](capped_sum, n, kind, k)


#: "Within noise": a criterion difference below TIE. The criteria already charge each parameter
#: (ln 4n for GRIC), and the residual sum of a model nested in another differs from it by a
#: chi-square of one degree of freedom per parameter, whose spread is about 1.4. The default of
#: ``SelectionOptions.tie``, which the decision between forms takes from the options.
TIE = SelectionOptions.tie

#: Criteria that differ by less than this are equal when ranked: the last bits of a float
#: sum depend on the order of its terms, and the ranking (then the JSON) must not.
STABLE_TOL = 1e-6


def stable(value: float, tol: float = STABLE_TOL) -> float:
    """``value`` rounded to ``tol``, for sort keys: ties then go to the next key."""
    return round(value / tol) * tol


def prefer_simpler(ranked: list, score, size, tol: float = TIE) -> list:
    """``ranked`` best first: of the models whose ``score`` is within ``tol`` of the best, the
    one of smallest ``size`` goes first; the others keep their order."""
    if not ranked:
        return ranked
    best = score(ranked[0])
    first = min((m for m in ranked if score(m) - best < tol), key=size)
    return [first] + [m for m in ranked if m is not first]
