"""Backtracking: from the selected form to the cases that generate it, and their parameters.

The selected form's cases are grouped by what their matrices mean (:class:`Semantics`); for the
simplest parameterisations (fewest symbols) the case's own matrix M(theta) — the symbolic
derivation of the catalog, compiled — is fitted to the inliers (Sampson distance, up to scale)
starting from the form's estimate, and the cases are ranked by the same criterion. When none
of the simplest explains the data (a general form), the form's common camera models are tried,
then further cases in simplest-first order. The best case's parameters come with standard
errors from the Jacobian at the optimum; rotation angle
and axis, translation direction, focal lengths, principal point and skew are reported in
pixels and degrees.

This is the papers' "future work (i)": given a form, find which of its cases the data support.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.optimize import least_squares

from .. import catalog
from ..cases.labels import Case
from ..derivation.engine import polynomial_entries
from ..derivation.semantics import Semantics, semantics
from ..estimation.coordinates import Coordinates
from ..estimation.geometry import (
    _epipolar_terms,
    _homography_terms,
    sampson,
    sampson_residuals,
)
from ..selection.criteria import (
    CHI2_99,
    criterion_penalty,
    criterion_value,
    parameter_penalty,
    prefer_simpler,
)

__all__ = ["CaseFit", "fit_case", "interpret", "physical_parameters"]

MAX_PARAMETERISATIONS = 8
MAX_CANDIDATE_CASES = 2000
STARTS = 6
#: Half the squared distance between unit-norm matrices below which a start has reached the
#: form's estimate (whose own noise is about 1e-4 per entry).
ALGEBRAIC_TOL = 1e-6
#: When none of the simplest parameterisations fits, this many of the form's common physical
#: models are tried (see :func:`_common_key`).
MAX_COMMON = 16
#: A parameterisation is fitted geometrically only if its fit to the linearised data comes
#: within this many parameter penalties (ln 4n for GRIC) of the form's.
SCREEN_MARGIN = 4

#: A case is refitted without the form's inliers it cannot explain, if they are at most
#: MAX_REGATED of them (more means the case does not fit, and its criterion says so): an
#: outlier that the form's extra freedom absorbed. Such a match lies beyond GROSS times the
#: 99 % gate (4.5 sigma for F), where no Gaussian inlier of the case is (p < 1e-5).
MAX_REGATED = 0.05
GROSS = 3.0
MAX_LEVERAGE = 0.5

#: A screened parameterisation between one and SUBSET_RANGE screening margins above the form
#: is refitted on SUBSETS random thirds of the inliers (one outlier: missed with p = 0.2).
SUBSET_RANGE = 10
SUBSETS = 4
#: At most this many parameterisations are screened, and this many fitted, for one form.
MAX_SCREEN = 96
MAX_FITS = 24


@dataclass
class CaseFit:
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


def _symbols(sem: Semantics) -> list:
    """The free symbols of the case matrix, from its (cached) factors: no expansion needed."""
    from ..derivation.engine import symbolic_factors

    P, E, Q = symbolic_factors(sem, 0)
    syms = {s for m in (P, E, Q) for row in m for e in row for s in e.free_symbols}
    return sorted(syms, key=lambda s: str(s))


_LEVEL = {1: 0, 2: 1, 3: 2}


def parameter_count(case: Case) -> int:
    """About how many parameters the matrix of a case (as printed) has, read off its labels with
    no algebra: used only to try the simplest parameterisations first."""
    from ..cases.families import axis_spec, translation_spec

    g = case.as_dict()
    n = _LEVEL[g["g"]] + _LEVEL[g["f"]] + {1: 0, 2: 2, 3: 1}[g["s"]] + 2 * _LEVEL[g["c"]]
    if g["p"] == 2:  # only the second frame's beta enters H (its third column is dropped in A1)
        n += (g["b"] != 1) + (g["B"] != 1)
    nt, tz = 0, ()
    if g["T"] == 2:
        _, tz = translation_spec(g["t"])
        nt = 2 - len(tz)
    if g["R"] == 1:
        return n + nt
    _, _, uz = axis_spec(g["u"])
    nu = 2 - len(uz)
    if g["a"] == 1:
        return n + nu  # the unit axis; a screw's translation follows it
    if g["T"] == 2 and g["Z"] == 2:
        return n + 1 + max(nu - sum(1 for k in tz if k not in uz), 0)
    if g["T"] == 2 and g["Z"] == 1:
        return n + 1 + max(nu + nt - 1, 0)
    return n + 1 + nu + nt


@lru_cache(maxsize=256)
def _compile(sem: Semantics):
    import symengine as se

    entries = polynomial_entries(sem)
    syms = _symbols(sem)
    if not syms:
        M = np.array([float(e) for e in entries]).reshape(3, 3)
        return (), (lambda th: M)
    f = se.Lambdify(syms, entries, real=True)

    def M(th):
        return np.asarray(f(np.asarray(th, float)), float).reshape(3, 3)

    def batch(TH):  # (m, k) parameters -> (m, 9) entries, in one call
        return np.asarray(f(np.asarray(TH, float)), float).reshape(-1, 9)

    M.batch = batch
    return tuple(str(s) for s in syms), M


def _covariance(J: np.ndarray, scale: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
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


def _variance(g: np.ndarray, cov: np.ndarray, null: np.ndarray) -> float:
    """Variance of a derived quantity with gradient g; infinite if g sees a null direction."""
    if null.size and np.abs(g @ null).max() > 1e-6 * max(np.linalg.norm(g), 1e-300):
        return np.inf
    return float(g @ cov @ g)


def _unit(M):
    m = np.abs(M).max()  # scaled first: the squares of a diverging trial would overflow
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

    def per_match(self, m: np.ndarray) -> np.ndarray:
        """Each match's linearised squared Sampson distance (sigma^2 units) at matrix m."""
        return np.sum((self.rows @ m) ** 2, axis=1)

    def without(self, drop: np.ndarray) -> Linearised:
        """The same without the matches ``drop`` (a mask)."""
        rows = self.rows[~drop]
        L = np.linalg.qr(rows.reshape(-1, 9), mode="r")
        if L.shape[0] < 9:
            L = np.vstack([L, np.zeros((9 - L.shape[0], 9))])
        return Linearised(L, self.form_cost, rows, self.gate)


def linearised(kind: str, M_hat: np.ndarray, a: np.ndarray, b: np.ndarray, sigma: float):
    """:class:`Linearised` of the matches (a, b) at M_hat: the algebraic residuals of each
    match whitened by its Sampson normalisation there (exact at M_hat)."""
    M = _unit(M_hat)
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
    L = np.linalg.qr(rows.reshape(-1, 9), mode="r")
    if L.shape[0] < 9:
        L = np.vstack([L, np.zeros((9 - L.shape[0], 9))])
    return Linearised(L, float(np.sum((L @ M.ravel()) ** 2)), rows, GROSS * CHI2_99[kind])


def _screen(
    Mf, k: int, lin: Linearised, M_hat: np.ndarray, rng, margin: float | None = None
) -> tuple[np.ndarray, float]:
    """A parameterisation fitted cheaply (nine residuals; the matrices of a finite-difference
    Jacobian evaluated in one call): to the form's estimate from a few starts (well
    conditioned), then from the best to the linearised data, without the matches it cannot
    explain (gross outliers of it). Its parameters and linearised cost (truncated). If the
    cost is more than ``margin`` above the form's, but not far more, it is refitted on subsets
    too."""
    if k == 0:
        m = _unit(Mf(np.zeros(0))).ravel()
        return np.zeros(0), float(np.sum((lin.L @ m) ** 2))
    batch = Mf.batch
    steps = np.eye(k)
    target = _unit(M_hat).ravel()

    def units(th):
        h = 1e-7 * np.maximum(1.0, np.abs(th))
        m = batch(np.vstack([th, th + h[:, None] * steps]))  # one call for f and its Jacobian
        m = m / np.maximum(np.abs(m).max(axis=1, keepdims=True), 1e-300)
        m = m / np.sqrt(np.einsum("ij,ij->i", m, m))[:, None]
        m *= np.where(m @ target < 0, -1.0, 1.0)[:, None]
        return m[0], ((m[1:] - m[0]) / h[:, None]).T

    def algebraic(th):
        m, J = units(th)
        return m - target, J

    data = _on(lin, units)
    best_th, best = None, np.inf
    for i in range(STARTS):
        th = rng.normal(0, 1, k) * (0.3 if i else 0.05)
        th, cost = _levenberg_marquardt(algebraic, th, 50 * (k + 1))
        if cost < best:
            best_th, best = th, cost
        if best < 2 * ALGEBRAIC_TOL:  # the form's matrix reached: no other start needed
            break
    if best_th is None or not np.isfinite(best):
        return np.zeros(k), np.inf
    th, cost = _levenberg_marquardt(data, best_th, 30 * (k + 1))
    starts = [th]
    if margin is not None and margin < cost - lin.form_cost <= SUBSET_RANGE * margin:
        # an outlier that the form's extra freedom absorbed pulls the whole fit (no single
        # residual stands out): refitted on random thirds of the matches, some without it
        for _ in range(SUBSETS):
            part = lin.without(rng.random(len(lin.rows)) > 1 / 3)
            starts.append(_levenberg_marquardt(_on(part, units), th, 30 * (k + 1))[0])
    best_th, best = th, cost
    for th0 in starts:
        # the matches the parameterisation cannot explain (see GROSS) dropped, at the cost of
        # the gate: a truncated cost
        drop = lin.per_match(units(th0)[0]) > lin.gate
        if not drop.any() or drop.sum() > MAX_REGATED * len(drop):
            continue
        th2, cost2 = _levenberg_marquardt(_on(lin.without(drop), units), th0, 30 * (k + 1))
        cost2 += lin.gate * drop.sum()
        if cost2 < best:
            best_th, best = th2, cost2
    return best_th, best


def _on(lin: Linearised, units):
    """The residuals and Jacobian of the linearised data at a parameter vector."""

    def rj(th):
        m, J = units(th)
        return lin.L @ m, lin.L @ J

    return rj


def _levenberg_marquardt(rj, th, iters: int, rtol: float = 1e-5):
    """A small Levenberg-Marquardt for a few parameters and few residuals, where the call
    overhead of a general solver dominates; ``rj(th) -> (residuals, Jacobian)``. Stops when
    an accepted step lowers the cost by less than ``rtol`` of it."""
    r, J = rj(th)
    cost = float(r @ r)
    if not np.isfinite(cost):
        return th, np.inf
    lam = 1e-3
    eye = np.eye(len(th))
    for _ in range(iters):
        A = J.T @ J
        g = J.T @ r
        try:
            # Marquardt's scaling, kept definite where a parameter is not seen at all
            step = np.linalg.solve(A + lam * (np.diag(np.diag(A)) + 1e-12 * eye), -g)
        except np.linalg.LinAlgError:
            break
        r2, J2 = rj(th + step)
        c2 = float(r2 @ r2)
        if np.isfinite(c2) and c2 < cost:
            th, r, J = th + step, r2, J2
            done = cost - c2 <= rtol * cost
            cost = c2
            lam = max(lam / 3, 1e-12)
            if done:
                break
        else:
            lam *= 4
            if lam > 1e8:
                break
    return th, cost


def _fit_case(Mf, kind, a, b, sigma, th0):
    """Levenberg-Marquardt on the Sampson residuals from ``th0``: (parameters, unit matrix)."""
    if len(th0) == 0:
        return th0, _unit(Mf(th0))

    def geometric(t):
        return sampson_residuals(kind, _unit(Mf(t)), a, b) / sigma

    k = len(th0)
    r = least_squares(geometric, th0, method="lm" if len(a) > k else "trf", max_nfev=100 * (k + 1))
    return r.x, _unit(Mf(r.x))


#: The general axes' labels: u-n normalised on component k with sign s (Table 2).
GENERAL_AXES = {4: (1, 1), 8: (1, -1), 12: (2, 1), 16: (2, -1), 20: (0, 1), 24: (0, -1)}
#: A fitted axis whose largest component is this many times its normalised one is refitted
#: normalised on the largest (an axis normalised on a near-zero component is ill-conditioned:
#: angle 1e-5, components 1e4).
RENORMALISE = 2.0


def _renormalised_axis(sem: Semantics, sym, th: np.ndarray, label: str, form_id: str):
    """The same rotation with the general axis normalised on its largest component: (the
    semantics, its parameters, its label), or None if the axis is already, or if that label
    is not a case of the form."""
    import re
    from dataclasses import replace

    d = sem.displacement
    if d.R == 1 or d.a != "free" or d.u not in GENERAL_AXES or "th" not in sym:
        return None
    idx = {n: i for i, n in enumerate(sym)}
    k0, s0 = GENERAL_AXES[d.u]
    if any("u" + "xyz"[i] not in idx for i in range(3) if i != k0):  # a constrained axis
        return None
    axis = np.array([s0 if i == k0 else th[idx["u" + "xyz"[i]]] for i in range(3)], float)
    k = int(np.argmax(np.abs(axis)))
    if abs(axis[k]) <= RENORMALISE:
        return None
    sign = 1 if axis[k] > 0 else -1
    u = next(n for n, ks in GENERAL_AXES.items() if ks == (k, sign))
    new_label = re.sub(r"u\d+", f"u{u}", label, count=1)
    if form_id not in _forms_of(new_label):
        return None
    new = replace(sem, displacement=replace(d, u=u))
    new_sym, _ = _compile(new)
    values = {n: th[i] for n, i in idx.items()}
    values["th"] = th[idx["th"]] * abs(axis[k])  # th u is the rotation vector
    values.update({"u" + "xyz"[i]: axis[i] / abs(axis[k]) for i in range(3)})
    return new, np.array([values[n] for n in new_sym]), new_label


def _moved(kind, Mf, th, step, M, a, b):
    """The Sampson residuals at th + step, the matrix's sign kept near M's."""
    Mj = _unit(Mf(th + step))
    return sampson_residuals(kind, Mj * np.sign(np.vdot(Mj, M)), a, b)


def _forms_of(label: str) -> tuple[str, ...]:
    try:
        return catalog.case(label).forms
    except (KeyError, ValueError):
        return ()


def _may_drop(out: np.ndarray, k: int) -> bool:
    """Whether the inliers marked ``out`` may be dropped from a k-parameter fit: some, at most
    MAX_REGATED of them, and more than k left."""
    return bool(out.any()) and out.sum() <= MAX_REGATED * len(out) and len(out) - out.sum() > k


def _fit_group(sem, cs, form, th0, x1, x2, a, b, sigma, criterion) -> CaseFit:
    """One parameterisation fitted to the inliers (a, b) from ``th0`` and scored on all
    matches."""
    sym, Mf = _compile(sem)
    k = len(sym)
    th, M = th0, _unit(Mf(th0))
    for i in range(3):  # without the form's inliers the case cannot explain (see GROSS)
        out = sampson(form.kind, M, a, b) > GROSS * CHI2_99[form.kind] * sigma**2
        if not _may_drop(out, k):
            out[:] = False
        if i and not out.any():
            break
        a, b = a[~out], b[~out]
        th, M = _fit_case(Mf, form.kind, a, b, sigma, th)
    label = cs[0].label
    other = _renormalised_axis(sem, sym, th, label, form.id)
    if other is not None:
        sem, th, label = other
        sym, Mf = _compile(sem)
        th, M = _fit_case(Mf, form.kind, a, b, sigma, th)
    # covariance from the Jacobian of the normalised residuals at the optimum
    cov, null = np.zeros((k, k)), np.zeros((k, 0))
    for _ in range(3 if k else 0):
        h = 1e-6 * np.maximum(np.abs(th), 1e-3)  # steps relative to the parameters
        r0 = sampson_residuals(form.kind, M, a, b) / sigma
        J = np.stack(
            [(_moved(form.kind, Mf, th, h[j] * np.eye(k)[j], M, a, b) / sigma - r0) / h[j]
             for j in range(k)],
            axis=1,
        )  # fmt: skip
        cov, null = _covariance(J, np.maximum(np.abs(th), 1e-3))
        # an outlier the fit absorbed has a small residual but a large deleted one (its
        # residual under the fit without it, r / (1 - leverage)), or alone carries as much
        # weight as all the others in some direction (leverage above MAX_LEVERAGE, where
        # inliers have about k / n): dropped, and refitted
        lev = np.minimum(np.einsum("ij,jk,ik->i", J, cov, J), 1 - 1e-9).reshape(-1, len(a))
        out = ((r0.reshape(-1, len(a)) ** 2 / (1 - lev)).sum(axis=0)
               > GROSS * CHI2_99[form.kind]) | (lev.max(axis=0) > MAX_LEVERAGE)  # fmt: skip
        if not _may_drop(out, k):
            break
        a, b = a[~out], b[~out]
        th, M = _fit_case(Mf, form.kind, a, b, sigma, th)
    e2 = sampson(form.kind, M, a, b)
    e2_all = sampson(form.kind, M, x1, x2)
    crit = float(criterion_value(criterion, e2_all, sigma, form.kind, k))
    return CaseFit(
        label=label,
        count=len(cs),
        symbols=sym,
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


def _preferred_components(kind: str, M: np.ndarray) -> tuple[int, int]:
    """Which component of the rotation axis and of the translation to normalise to 1 (the
    largest, for conditioning), estimated from the form's matrix in internal coordinates
    (focal about 1, principal point about 0): the axis of H ~ K R K^-1 is its real
    eigenvector; the translation of F is the epipole of the second image, its axis that of the
    smaller rotation of F read as an essential matrix."""
    axis = 1
    trans = 2
    if kind == "H":
        w, V = np.linalg.eig(M)
        j = int(np.argmin(np.abs(w.imag)))
        if np.abs(w.imag).max() > 1e-9:  # a rotation: one real eigenvalue
            axis = int(np.argmax(np.abs(V[:, j].real)))
    else:
        U, _, Vt = np.linalg.svd(M)
        trans = int(np.argmax(np.abs(U[:, -1])))
        # the rotation of M read as an essential matrix (focal about 1): the smaller of the
        # two (the twisted pair) is the likelier; its axis's largest component
        W = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        Rs = [U @ Wk @ Vt for Wk in (W, W.T)]
        Rs = [R * np.sign(np.linalg.det(R)) for R in Rs]
        R = max(Rs, key=np.trace)
        w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
        if np.linalg.norm(w) > 1e-9:
            axis = int(np.argmax(np.abs(w)))
    return axis, trans


def _common_key(case: Case) -> tuple[int, int] | None:
    """A common physical model: perspective, zero skew, unit aspect, known or constant
    principal point, known / constant / varying focal; no rotation, or one about a free axis or
    a coordinate axis; no translation, or a free one or one along a coordinate axis. A general
    form's simplest cases are quarter turns and partly constrained motions; these are what a
    user expects it to be explained by (and a similarity's, a zoom with a rotation about the
    optical axis). Returns (the axis component normalised to 1, 10 + the coordinate axis when
    the rotation is about one, or -1 without rotation; the same for the translation), or None
    for other cases."""
    from ..cases.families import axis_spec, translation_spec

    g = case.as_dict()
    if g.get("p") != 3 or g.get("g") != 1 or g.get("s") != 1 or g.get("c") not in (1, 2):
        return None
    if g.get("b", 1) != 1 or g.get("B", 1) != 1 or g["R"] not in (1, 4):
        return None
    axis = trans = -1
    if g["R"] == 4:
        k, sign, zeros = axis_spec(g["u"])
        if g.get("a") == 1 or sign != 1 or len(zeros) == 1:
            return None
        axis = k if not zeros else 10 + k
    if g["T"] == 2:
        k, zeros = translation_spec(g["t"])
        if len(zeros) == 1 or (g["R"] != 1 and g.get("Z") != 3):
            return None
        trans = k if not zeros else 10 + k
    return axis, trans


@catalog.register_cache
@lru_cache(maxsize=32)
def _common_models(form_id: str) -> dict[tuple[int, int], list[tuple[Semantics, list[Case]]]]:
    """The form's common camera models (:func:`_common_key`) by normalised components, each a
    list of (semantics, cases), simplest first; cached per form."""
    kind = catalog.form(form_id).kind
    reading, all_cases, _ = _candidates(form_id)
    groups: dict[tuple[int, int], dict[Semantics, list[Case]]] = {}
    for c in all_cases:
        key = _common_key(c)
        if key is not None:
            groups.setdefault(key, {}).setdefault(semantics(c, kind, reading), []).append(c)
    return {
        key: sorted(g.items(), key=lambda kv: (parameter_count(kv[1][0]), kv[1][0].values))
        for key, g in groups.items()
    }


@catalog.register_cache
@lru_cache(maxsize=32)
def _candidates(form_id: str) -> tuple[str, list[Case], list[Case]]:
    """(reading, all the form's cases, the simplest of them): per form, cached (a general F
    has about 87 000 cases)."""
    reading = "printed"
    all_cases = catalog.cases_of(form_id)
    if not all_cases:  # a form that only the papers' reading of Tables 1-2 generates
        reading = "paper"
        all_cases = catalog.cases_of(form_id, paper=True)
    cases = all_cases
    # only the simplest cases are candidates: those of the lowest parameter counts (all the
    # cases of one semantics have the same count, so groups stay whole)
    if len(cases) > MAX_CANDIDATE_CASES:
        counts = np.array([parameter_count(c) for c in cases])
        cut = np.sort(counts)[MAX_CANDIDATE_CASES]
        cases = [c for c, k in zip(cases, counts) if k < cut] or [
            c for c, k in zip(cases, counts) if k == cut
        ]
    return reading, all_cases, cases


@catalog.register_cache
@lru_cache(maxsize=32)
def _order(form_id: str) -> list[tuple[Semantics, list[Case]]]:
    """The candidate cases of the form grouped by parameterisation, simplest first: fewest
    parameters, then perspective before the affine approximations, exact rotations before
    expansions; cached per form."""
    reading, _, cases = _candidates(form_id)
    kind = catalog.form(form_id).kind
    groups: dict[Semantics, list[Case]] = {}
    for c in cases:
        groups.setdefault(semantics(c, kind, reading), []).append(c)
    return sorted(
        groups.items(),
        key=lambda kv: (
            parameter_count(kv[1][0]),
            -kv[0].intrinsics.p,
            -kv[0].displacement.R,
            kv[1][0].values,
        ),
    )


def form_of_kind(label: str, kind: str) -> str | None:
    """The (first) form of that kind that the case generates, or None."""
    return next((f for f in catalog.case(label).forms if catalog.form(f).kind == kind), None)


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
) -> CaseFit | None:
    """One case (by label) fitted as :func:`interpret` fits its parameterisations, from the
    estimate ``M_hat`` of ``form``; a case of another form of the same kind (a sibling that
    contains ``form``'s matrices) is fitted in its own form. None if the label has no form of
    that kind."""
    from ..cases.labels import complete, parse_case

    info = catalog.case(label)
    if form.id not in info.forms:
        own = form_of_kind(label, form.kind)
        if own is None:
            return None
        form = catalog.form(own)
    reading = _candidates(form.id)[0]
    case = parse_case(info.label)
    sem = semantics(complete(case), form.kind, reading)
    a, b = x1[inliers], x2[inliers]
    sym, Mf = _compile(sem)
    th, _ = _screen(Mf, len(sym), linearised(form.kind, M_hat, a, b, sigma), M_hat,
                    np.random.default_rng(seed))  # fmt: skip
    return _fit_group(sem, [case], form, th, x1, x2, a, b, sigma, criterion)


@dataclass
class Backtracking:
    """The parameterisations fitted (best first) and how many were screened."""

    fits: list[CaseFit]
    screened: int


def interpret(
    form: catalog.Form,
    M_hat: np.ndarray,
    x1: np.ndarray,
    x2: np.ndarray,
    inliers: np.ndarray,
    sigma: float,
    criterion: str,
    seed: int = 0,
    good_enough: float | None = None,
    accept=None,
) -> Backtracking:
    """Fit the form's parameterisations to its inliers; best first.

    Without ``good_enough`` the simplest few are fitted. With it (a residual term, see
    :attr:`CaseFit.residual`, below which a case explains the data), the search goes on until
    one does: the simplest, then the form's common physical models (:func:`_common_key`), then
    further in simplest-first order (at most one parameter more than the form has degrees of
    freedom: more would leave directions the data cannot determine), ending with the
    parameter level of the first that explains. Each parameterisation is first fitted to the
    linearised data (:func:`linearised`, cheap), and fitted geometrically only if it comes
    within SCREEN_MARGIN parameter penalties of the form; at most MAX_SCREEN are screened and
    MAX_FITS fitted. ``accept(fit)``, if given, must hold too for a fit that explains the data
    to end the search (a plausibility test of its physical parameters).
    """
    _, all_cases, _ = _candidates(form.id)
    order = _order(form.id)
    a, b = x1[inliers], x2[inliers]
    rng = np.random.default_rng(seed)
    lin = linearised(form.kind, M_hat, a, b, sigma)
    margin = SCREEN_MARGIN * parameter_penalty(criterion, len(x1))
    simplest = order[:MAX_PARAMETERISATIONS]
    if good_enough is None:
        phases = [simplest]
    else:
        further = (  # lazy: read only if the first phases find nothing
            kv for kv in order[MAX_PARAMETERISATIONS:] if parameter_count(kv[1][0]) <= form.dof + 1
        )
        common = _common_candidates(form, M_hat)
        # a form of very many cases (the general F): its simplest cases are quarter turns and
        # axis-aligned motions; the common camera models first
        big = len(all_cases) > MAX_CANDIDATE_CASES
        phases = [common, simplest] if big else [simplest, common, further]
    fits: list[CaseFit] = []
    seen: set[Semantics] = set()
    screened = 0
    found = False
    for phase in phases:
        level = None
        for sem, cs in phase:
            k = parameter_count(cs[0])
            if level is not None and k > level:
                break
            if sem in seen:
                continue
            if screened >= MAX_SCREEN or len(fits) >= MAX_FITS:
                break
            seen.add(sem)
            screened += 1
            sym, Mf = _compile(sem)
            th, cost = _screen(Mf, len(sym), lin, M_hat, rng, margin)
            if good_enough is not None and not cost - lin.form_cost <= margin:
                continue
            fits.append(_fit_group(sem, cs, form, th, x1, x2, a, b, sigma, criterion))
            if (
                good_enough is not None
                and fits[-1].residual <= good_enough
                and (accept is None or accept(fits[-1]))
            ):
                found = True
                level = k if level is None else level
        if found:
            break
    # ties within noise keep the simpler, then the order tried (simplest first)
    tried = {id(f): i for i, f in enumerate(fits)}
    ranked = sorted(fits, key=lambda f: (f.criterion, len(f.symbols)))
    ranked = prefer_simpler(ranked, lambda f: f.criterion, lambda f: (len(f.symbols), tried[id(f)]))
    return Backtracking(ranked, screened)


def _common_candidates(form: catalog.Form, M_hat: np.ndarray) -> list[tuple[Semantics, list[Case]]]:
    """The form's common camera models whose free axis and translation are normalised on the
    largest component of the form's estimate, simplest first (at most MAX_COMMON)."""
    axis, trans = _preferred_components(form.kind, M_hat)
    extra = [
        (sem, cs)
        for (ka, kt), models in _common_models(form.id).items()
        if ka in (-1, axis) or ka >= 10
        if kt in (-1, trans) or kt >= 10
        for sem, cs in models
    ]
    extra.sort(key=lambda kv: (parameter_count(kv[1][0]), kv[1][0].values))
    return extra[:MAX_COMMON]


def raw_parameters(fit: CaseFit) -> dict:
    """The case's own symbols with standard errors (None where not determined)."""
    out = {}
    for i, name in enumerate(fit.symbols):
        e = np.zeros(len(fit.symbols))
        e[i] = 1.0
        var = _variance(e, fit.cov, fit.null)
        out[name] = {"value": float(fit.values[i]), "std": float(np.sqrt(var))}
    return out


def _rodrigues(u: np.ndarray, deg: float) -> np.ndarray:
    k = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    t = np.radians(deg)
    return np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * k @ k


def _angle_axis(R: np.ndarray) -> tuple[float, np.ndarray]:
    """Angle in [0, 180] degrees and unit axis of a rotation matrix."""
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    c = np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)
    ang = np.arctan2(np.linalg.norm(w) / 2, c)
    if np.linalg.norm(w) > 1e-6:
        return float(np.degrees(ang)), w / np.linalg.norm(w)
    # near 0 or 180 degrees: the axis is the eigenvector of eigenvalue 1
    vals, vecs = np.linalg.eigh((R + R.T) / 2)
    return float(np.degrees(ang)), vecs[:, np.argmax(vals)]


@lru_cache(maxsize=256)
def _intrinsic_factors(sem: Semantics):
    """th -> (P, Q) of the case matrix M = P E Q, numerically (F: x2' M x1 = (P' x2)' E (Q x1),
    so Q x1 and P' x2 are the matches' rays in the cameras' frames, up to scale)."""
    import symengine as se

    from ..derivation.engine import symbolic_factors

    P, _, Q = symbolic_factors(sem, 0)
    syms = _symbols(sem)
    entries = [se.sympify(e) for m in (P, Q) for row in m for e in row]
    if not syms:
        PQ = np.array([float(e) for e in entries]).reshape(2, 3, 3)
        return lambda th: (PQ[0], PQ[1])
    f = se.Lambdify(syms, entries, real=True)

    def PQ(th):
        v = np.asarray(f(np.asarray(th, float)), float).reshape(2, 3, 3)
        return v[0], v[1]

    return PQ


def _in_front(R: np.ndarray, t: np.ndarray, r1: np.ndarray, r2: np.ndarray) -> int:
    """How many matches (rays r1, r2 of the two cameras, (N, 3)) triangulate in front of both
    cameras for X2 = R X1 + t (depths by least squares)."""
    a = r1 @ R.T
    A11, A12, A22 = (a * a).sum(1), -(a * r2).sum(1), (r2 * r2).sum(1)
    b1, b2 = -(a @ t), r2 @ t
    det = A11 * A22 - A12**2
    ok = np.abs(det) > 1e-12
    l1 = np.where(ok, (b1 * A22 - A12 * b2) / np.where(ok, det, 1.0), 0.0)
    l2 = np.where(ok, (A11 * b2 - A12 * b1) / np.where(ok, det, 1.0), 0.0)
    return int(((l1 > 0) & (l2 > 0)).sum())


def _half_turn(t: np.ndarray) -> np.ndarray:
    """The rotation by half a turn about the direction t."""
    return 2 * np.outer(t, t) / (t @ t) - np.eye(3)


def _rays(M: np.ndarray, x: np.ndarray) -> np.ndarray:
    r = np.c_[x, np.ones(len(x))] @ M.T
    z = r[:, 2:]
    return r / np.where(np.abs(z) > 1e-12, z, 1e-12)


@lru_cache(maxsize=256)
def _vector_function(exprs: tuple[str, ...], names: tuple[str, ...]):
    """The expressions (of the parameters ``names``) as one compiled function of the parameter
    vector; cached (the standard errors evaluate them a few dozen times)."""
    import sympy as sp

    symbols = [sp.Symbol(n) for n in names]
    f = sp.lambdify([symbols], [sp.sympify(e) for e in exprs], modules="numpy")
    return lambda th: np.array(f(list(th)), dtype=float)


def physical_parameters(fit: CaseFit, coords: Coordinates, points=None) -> dict:
    """The case's parameters in physical units, each ``{"value", "std"}``.

    Focal lengths, principal point and skew in pixels (internal unit = ``coords.scale``);
    rotation angle in degrees with the axis as a unit vector; translation as a unit direction.
    Standard errors are propagated from the parameter covariance by finite differences.
    ``points``: the inliers (internal coordinates of both views); for an F they choose, of the
    displacements that give the same matrix (the translation's sign; for an exact rotation
    the twisted pair, turned half a turn about the translation), the one that puts the most
    matches in front of both cameras.
    """
    sym = list(fit.symbols)
    x, cov = fit.values, fit.cov  # in units of the normalised residuals' variance
    idx = {s: i for i, s in enumerate(sym)}
    d = fit.semantics.displacement
    intr = fit.semantics.intrinsics
    s = coords.scale
    out: dict = {}

    def put(name, fn):
        v = fn(x)
        g = np.zeros((np.size(v), len(x)))
        for j in range(len(x)):  # central differences, steps relative to the parameter
            e = np.zeros(len(x))
            e[j] = 1e-6 * max(abs(x[j]), 1e-3)
            g[:, j] = (np.atleast_1d(fn(x + e)) - np.atleast_1d(fn(x - e))) / (2 * e[j])
        var = np.array([_variance(gi, cov, fit.null) if np.any(gi) else 0.0 for gi in g])
        std = np.sqrt(np.maximum(var, 0))
        # a value the data do not determine (infinite std) is arbitrary: not reported
        vals = [float(u) if np.isfinite(e) else None for u, e in zip(np.ravel(v), std)]
        if np.ndim(v) == 0:
            out[name] = {"value": vals[0], "std": float(std[0])}
        else:
            out[name] = {"value": vals, "std": std.tolist()}

    def val(name, default, th):
        return th[idx[name]] if name in idx else default

    # matrices are defined up to sign: focal lengths are reported positive
    for name, label in (("f", "focal_px"), ("f_1", "focal_1_px"), ("f_2", "focal_2_px")):
        if name in idx:
            put(label, lambda th, n=name: s * abs(th[idx[n]]))
    if "f_1" in idx and "f_2" in idx:
        put("focal_ratio", lambda th: abs(th[idx["f_2"]] / th[idx["f_1"]]))
    for pre, label in (("", "principal_point_px"), ("_1", "principal_point_1_px"),
                       ("_2", "principal_point_2_px")):  # fmt: skip
        if "u0" + pre in idx or "v0" + pre in idx:
            o = coords.second_origin if pre == "_2" else coords.origin
            put(label, lambda th, p=pre, o=o: np.array(o)
                + s * np.array([val("u0" + p, 0.0, th), val("v0" + p, 0.0, th)]))  # fmt: skip

    # K and K D, D = diag(+-1, +-1, 1), give the same matrices up to D acting on the
    # displacement (K D R D K^-1 = K R' K^-1, R' = D R D a rotation): the scale of each image
    # axis (alpha_u, alpha_v) is reported positive, with the skew, the rotation and the
    # translation transformed by D (for a reflection, D [r]x D = -[D r]x)
    def scales(th, frame):  # (alpha_u, alpha_v) of a frame
        av = val("f", 1.0, th) if intr.f == 2 else val(f"f_{frame}", 1.0, th)
        if intr.s == "equal":
            return av, av
        if intr.s == "one":
            return 1.0, av
        if intr.s == "ratio":
            return val("k", 1.0, th) * av, av
        return val(f"fu_{frame}", 1.0, th), av

    def flip(th, frame):  # the sign of alpha_v
        av = scales(th, frame)[1]
        return np.sign(av) if av else 1.0

    def S_of(th, frame):
        au, av = scales(th, frame)
        return np.diag([np.sign(au) if au else 1.0, np.sign(av) if av else 1.0, 1.0])

    for name in ("g", "g_1", "g_2"):
        if name in idx:
            frame = 2 if name == "g_2" else 1
            put("skew" + name[1:] + "_px", lambda th, n=name, k=frame: s * th[idx[n]] * flip(th, k))
    from ..derivation.matrices import displacement_branches

    u_expr, t_expr, t_den = displacement_branches(d.R, d.u, d.t, d.Z)[0]

    def vec(exprs, th):
        return _vector_function(tuple(str(e) for e in exprs), tuple(sym))(th)

    # the displacement of the same F that puts the matches in front of both cameras
    free_angle = d.R != 1 and "th" in idx and d.a == "free"
    if free_angle:

        def axis(th):
            return vec(u_expr, th)

        def angle(th):
            r = th[idx["th"]] * np.linalg.norm(axis(th))
            return np.degrees(r if d.R in (2, 3) else 2 * np.arctan(r / 2))

        def unit_axis(th):
            return np.sign(th[idx["th"]]) * axis(th) / np.linalg.norm(axis(th))

    # the displacement of the same F that puts the matches in front of both cameras
    sign, twist = 1.0, False
    if fit.semantics.kind == "F" and d.t and d.a != "quarter" and points is not None:
        P, Q = _intrinsic_factors(fit.semantics)(x)
        r1, r2 = _rays(Q, points[0]), _rays(P.T, points[1])
        R0 = np.eye(3)
        if free_angle and d.R == 4:
            R0 = _rodrigues(unit_axis(x), abs(angle(x)))
        elif free_angle:  # the expansion's matrix, for the depths only
            k = np.cross(np.eye(3), x[idx["th"]] * axis(x))  # [r]x
            R0 = np.eye(3) + k + (k @ k / 2 if d.R == 3 else 0.0)
        t0 = vec(t_expr, x)
        options = [(1.0, False), (-1.0, False)]
        if free_angle and d.R == 4:
            options += [(1.0, True), (-1.0, True)]
        counts = [_in_front(_half_turn(t0) @ R0 if tw else R0, sg * t0, r1, r2)
                  for sg, tw in options]  # fmt: skip
        sign, twist = options[int(np.argmax(counts))]

    if d.t and d.a != "quarter":

        def direction(th):
            t = sign * (S_of(th, 2) @ vec(t_expr, th))
            return t / np.linalg.norm(t) + 0.0  # no negative zeros

        put("translation_direction", direction)
    if free_angle and d.R == 4:  # exact: R = S2 R' S1 (a half turn about z if they differ)

        def rotation(th):
            R = _rodrigues(unit_axis(th), abs(angle(th)))
            if twist:  # half a turn about the translation: the same F
                R = _half_turn(vec(t_expr, th)) @ R
            return S_of(th, 2) @ R @ S_of(th, 1)

        put("rotation_angle_deg", lambda th: _angle_axis(rotation(th))[0])
        put("rotation_axis", lambda th: _angle_axis(rotation(th))[1])
    elif free_angle:  # the expansion's rotation vector th * u: angle >= 0, axis signed
        put("rotation_angle_deg", lambda th: abs(angle(th)))
        put("rotation_axis", lambda th: np.linalg.det(S_of(th, 2)) * S_of(th, 2) @ unit_axis(th))
    elif d.R != 1 and d.a == "quarter":
        out["rotation_angle_deg"] = {"value": 90.0, "std": 0.0}
    return out
