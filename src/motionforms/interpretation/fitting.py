"""A parameterisation fitted to the matches: Sampson residuals, outliers it cannot explain,
the covariance of its parameters."""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

import numpy as np

from .. import catalog
from ..derivation.semantics import Semantics, semantics
from ..estimation import lm
from ..estimation.geometry import packed, sampson
from ..options import DEFAULT, BacktrackOptions
from ..selection.criteria import CHI2_99, criterion_penalty, criterion_value
from .candidates import form_of_kind, forms_of, reading_and_count
from .model import CaseModel, case_model
from .screening import linearised, screen, unit

__all__ = ["CaseFit", "case_in_form", "covariance", "enters", "fit_case", "fit_group", "variance"]


@dataclass
class CaseFit:
    """One parameterisation fitted to the matches."""

    label: str  # one representative label
    count: int  # cases of the form with this parameterisation
    symbols: tuple[str, ...]
    values: np.ndarray
    cov: np.ndarray  # pseudo-inverse of J'J (sigma^2 units)
    null: np.ndarray  # directions of parameter space the data do not determine
    criterion: float
    residual: float  # the criterion's residual term (capped, sigma^2 units)
    rms: float  # internal units
    M: np.ndarray
    semantics: Semantics
    labels: list[str] = field(default_factory=list)


def covariance(J: np.ndarray, scale: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(J'J)^+ (units of sigma^2) and the basis of the directions the data do not determine
    (e.g. a common scale of both focal lengths when only their ratio is observable). With
    ``scale`` (the parameters' magnitudes) the test is on relative changes: a parameterisation
    with an angle of 0.006 and axis components of 17 is poorly scaled, not undetermined."""
    D = np.ones(J.shape[1]) if scale is None else np.asarray(scale, float)
    w, V = np.linalg.eigh(D[:, None] * (J.T @ J) * D[None, :])
    tiny = w <= 1e-9 * max(w.max(), 1e-300)
    inv = np.where(tiny, 0.0, 1.0 / np.where(tiny, 1.0, w))
    null = D[:, None] * V[:, tiny]
    null = null / np.maximum(np.linalg.norm(null, axis=0, keepdims=True), 1e-300)
    return D[:, None] * ((V * inv) @ V.T) * D[None, :], null


def variance(g: np.ndarray, cov: np.ndarray, null: np.ndarray) -> float:
    """Variance of a derived quantity with gradient g; infinite if g sees a null direction."""
    if null.size and np.abs(g @ null).max() > 1e-6 * max(np.linalg.norm(g), 1e-300):
        return np.inf
    return float(g @ cov @ g)


def geometric_fit(model: CaseModel, kind: str, a, b, sigma: float, th0,
                  steps: int = BacktrackOptions.fit_steps, weights=None):  # fmt: skip
    """Levenberg-Marquardt on the Sampson residuals from ``th0`` (each match's squared
    residual times its weight, where ``weights`` are given), at most ``steps`` per parameter
    plus one: (parameters, unit matrix)."""
    if model.k == 0:
        return th0, unit(model.matrix(th0))
    th, _ = lm.fit_sampson(kind, model.exponents, model.coefficients, th0, packed(a, b),
                           sigma, steps * (model.k + 1), weights=weights)  # fmt: skip
    return th, unit(model.matrix(th))


#: The general axes' labels: u-n normalised on component k with sign s (Table 2).
GENERAL_AXES = {4: (1, 1), 8: (1, -1), 12: (2, 1), 16: (2, -1), 20: (0, 1), 24: (0, -1)}


def renormalised_axis(sem: Semantics, sym, th: np.ndarray, label: str, form_id: str,
                      limit: float = BacktrackOptions.renormalise):  # fmt: skip
    """The same rotation with the general axis normalised on its largest component: (the
    semantics, its parameters, its label), or None if the axis is already (within ``limit``),
    if that label is not a case of the form, or if its parameters are not the same ones (a
    translation defined relative to the axis: random matches in a small image found one)."""
    d = sem.displacement
    if d.R == 1 or d.a != "free" or d.u not in GENERAL_AXES or "th" not in sym:
        return None
    idx = {n: i for i, n in enumerate(sym)}
    k0, s0 = GENERAL_AXES[d.u]
    if any("u" + "xyz"[i] not in idx for i in range(3) if i != k0):  # a constrained axis
        return None
    axis = np.array([s0 if i == k0 else th[idx["u" + "xyz"[i]]] for i in range(3)], float)
    k = int(np.argmax(np.abs(axis)))
    if abs(axis[k]) <= limit:
        return None
    sign = 1 if axis[k] > 0 else -1
    u = next(n for n, ks in GENERAL_AXES.items() if ks == (k, sign))
    new_label = re.sub(r"u\d+", f"u{u}", label, count=1)
    if form_id not in forms_of(new_label):
        return None
    new = replace(sem, displacement=replace(d, u=u))
    values = {n: th[i] for n, i in idx.items()}
    values["th"] = th[idx["th"]] * abs(axis[k])  # th u is the rotation vector
    values.update({"u" + "xyz"[i]: axis[i] / abs(axis[k]) for i in range(3)})
    symbols = case_model(new).symbols
    if any(n not in values for n in symbols):  # a translation tied to the axis: not a renaming
        return None
    return new, np.array([values[n] for n in symbols]), new_label


def _may_drop(out: np.ndarray, k: int, max_regated: float) -> bool:
    """Whether the inliers marked ``out`` may be dropped from a k-parameter fit: some, at most
    ``max_regated`` of them, and more than k left."""
    return bool(out.any()) and out.sum() <= max_regated * len(out) and len(out) - out.sum() > k


def fit_group(sem, cs, form, th0, x1, x2, a, b, sigma, criterion,
              options: BacktrackOptions = DEFAULT.backtrack, weights=None) -> CaseFit:  # fmt: skip
    """One parameterisation fitted to the inliers (a, b) from ``th0``, each weighted by
    ``weights`` where given, and scored on all matches."""
    model = case_model(sem)
    k = model.k
    w = None if weights is None else np.asarray(weights, float)
    gross = options.gross * CHI2_99[form.kind]
    th, M = th0, unit(model.matrix(th0))
    for i in range(3):  # without the form's inliers the case cannot explain
        out = sampson(form.kind, M, a, b) > gross * sigma**2
        if not _may_drop(out, k, options.max_regated):
            out[:] = False
        if i and not out.any():
            break
        a, b = a[~out], b[~out]
        w = None if w is None else w[~out]
        th, M = geometric_fit(model, form.kind, a, b, sigma, th, options.fit_steps, w)
    label = cs[0].label
    other = renormalised_axis(sem, model.symbols, th, label, form.id, options.renormalise)
    if other is not None:
        sem, th, label = other
        model = case_model(sem)
        th, M = geometric_fit(model, form.kind, a, b, sigma, th, options.fit_steps, w)
    # covariance from the analytic Jacobian of the normalised residuals at the optimum
    cov, null = np.zeros((k, k)), np.zeros((k, 0))
    for _ in range(3 if k else 0):
        r0, J = lm.sampson_jacobian(form.kind, model.exponents, model.coefficients, th,
                                    packed(a, b), sigma)  # fmt: skip
        if w is not None:  # the weighted fit's residuals and Jacobian
            sw = np.tile(np.sqrt(w), len(r0) // len(a))
            r0, J = r0 * sw, J * sw[:, None]
        cov, null = covariance(J, np.maximum(np.abs(th), 1e-3))
        # an outlier the fit absorbed has a small residual but a large deleted one (its
        # residual under the fit without it, r / (1 - leverage)), or alone carries as much
        # weight as all the others in some direction (leverage above max_leverage, where
        # inliers have about k / n): dropped, and refitted
        lev = np.minimum(np.einsum("ij,jk,ik->i", J, cov, J), 1 - 1e-9).reshape(-1, len(a))
        out = ((r0.reshape(-1, len(a)) ** 2 / (1 - lev)).sum(axis=0) > gross) | (
            lev.max(axis=0) > options.max_leverage
        )
        if not _may_drop(out, k, options.max_regated):
            break
        a, b = a[~out], b[~out]
        w = None if w is None else w[~out]
        th, M = geometric_fit(model, form.kind, a, b, sigma, th, options.fit_steps, w)
    e2 = sampson(form.kind, M, a, b)
    e2_all = sampson(form.kind, M, x1, x2)
    crit = float(criterion_value(criterion, e2_all, sigma, form.kind, k))
    return CaseFit(
        label=label,
        count=len(cs),
        symbols=model.symbols,
        values=th,
        cov=cov,
        null=null,
        criterion=crit,
        residual=crit - float(criterion_penalty(criterion, len(x1), form.kind, k)),
        rms=float(np.sqrt(np.mean(e2))),
        M=M,
        semantics=sem,
        labels=[c.label for c in cs[:5]],
    )


def case_in_form(form: catalog.Form, label: str,
                 options: BacktrackOptions = DEFAULT.backtrack):  # fmt: skip
    """The form a case (by label) is fitted in (``form``, or the form of the same kind that
    holds it), the parsed case and its parameterisation's semantics; None if the label has no
    form of that kind."""
    from ..cases.labels import complete, parse_case

    info = catalog.case(label)
    if form.id not in info.forms:
        own = form_of_kind(label, form.kind)
        if own is None:
            return None
        form = catalog.form(own)
    reading = reading_and_count(form.id, options.max_candidate_cases)[0]
    case = parse_case(info.label)
    return form, case, semantics(complete(case), form.kind, reading)


def enters(model: CaseModel, symbol: str, probes: int = 3, tol: float = 1e-9) -> bool:
    """Does ``symbol`` change the direction of the model's matrix (its only observable: the
    matrix is known up to a factor)? Checked at a few fixed random parameter vectors, the
    symbol scaled by 1.1 at each. A focal of a rotation about the optical axis does not enter
    (K R K^-1 = R where R turns about z): no matches can determine it."""
    if symbol not in model.symbols:
        return False
    j = model.symbols.index(symbol)
    th = np.random.default_rng(0).normal(size=(probes, model.k)) + 1.0
    moved = th.copy()
    moved[:, j] *= 1.1
    M, N = model.matrices(th), model.matrices(moved)
    m, n = np.linalg.norm(M, axis=1, keepdims=True), np.linalg.norm(N, axis=1, keepdims=True)
    if not (np.all(np.isfinite(m)) and np.all(np.isfinite(n)) and m.min() > 0 and n.min() > 0):
        return True  # no verdict at these points: taken to enter (the fit is made)
    M, N = M / m, N / n
    N = N * np.sign(np.sum(M * N, axis=1, keepdims=True))
    return bool(np.abs(M - N).max() > tol)


def fit_case(
    form: catalog.Form,
    label: str,
    M_hat: np.ndarray,
    x1: np.ndarray,
    x2: np.ndarray,
    inliers: np.ndarray,
    sigma: float,
    criterion: str,
    seed: int = 0,
    options: BacktrackOptions = DEFAULT.backtrack,
    weights: np.ndarray | None = None,
) -> CaseFit | None:
    """One case (by label) fitted as :func:`interpret` fits its parameterisations, from the
    estimate ``M_hat`` of ``form`` (``weights``: the inliers', as there); a case of another
    form of the same kind (a sibling that contains ``form``'s matrices) is fitted in its own
    form. None if the label has no form of that kind."""
    found = case_in_form(form, label, options)
    if found is None:
        return None
    form, case, sem = found
    a, b = x1[inliers], x2[inliers]
    lin = linearised(form.kind, M_hat, a, b, sigma, options.gross)
    th, _ = screen(case_model(sem), lin, M_hat, np.random.default_rng(seed), options=options)
    return fit_group(sem, [case], form, th, x1, x2, a, b, sigma, criterion, options, weights)
