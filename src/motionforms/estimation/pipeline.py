"""Every form of the catalog fitted to one pair of views, with shared work.

1. the general F, then the general H, are estimated robustly (:mod:`.robust`): inlier sets
   and noise level (the H's sampling needs only the confidence to find an H that could matter
   against the F);
2. one Gram matrix per kind on those inliers fits every form linearly (:mod:`.linear`);
3. every form is scored by the criterion on a subsample, the best of each kind on all matches
   (residuals capped alike);
4. the best candidates are re-fitted on their own inliers and refined on the Sampson
   distance in their own parameters (det F = 0 enforced by a growing penalty where the form
   does not make it identical), then re-scored; :func:`polish` gives the selected one its
   final estimate (reweighted for heavy-tailed noise where its residuals have them). (The
   choice between the best H and the best F is made in :mod:`motionforms.selection.kinds`,
   with an outlier costing both the same.)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import NoModelError
from ..kind import KINDS
from ..options import DEFAULT, BacktrackOptions, RobustOptions
from ..selection.criteria import CAP, CHI2_99, criterion_from_sum, criterion_value, outlier_cap
from . import lm
from .geometry import capped_sums, packed, sampson, weighted_gram
from .linear import bank
from .noise import inlier_posterior, mixture_scale, outlier_density
from .robust import RobustFit, plane_and_parallax, robust_general

__all__ = [
    "Candidate",
    "FitResult",
    "final_estimate",
    "fit_forms",
    "moved_general",
    "linear_best_moved",
    "refine",
]

#: Weights (times sqrt(n)) of the det F penalty in successive Levenberg-Marquardt rounds:
#: one round at 1e8 alone gets stuck (identification 94 %), four rounds from 10 cost 1 ms more
#: for the same selections.
DET_PENALTY_WEIGHTS = (1e4, 1e8)
#: ... until |det M| / |M|^3 is below this (sigma3 / sigma2 about 1e-10).
DET_TOL = 1e-10


@dataclass
class Candidate:
    form: str
    kind: str
    dof: int
    M: np.ndarray  # 3x3 internal coordinates, unit norm
    residuals: np.ndarray  # squared Sampson distance of every match (internal units)
    criterion: float

    def inliers(self, sigma: float) -> np.ndarray:
        return self.residuals < CAP * sigma**2

    def final_inliers(self, sigma: float) -> np.ndarray:
        """The inliers of a final estimate: the 99 % chi-square gate (CAP would truncate the
        noise distribution)."""
        return self.residuals < CHI2_99[self.kind] * sigma**2


@dataclass
class FitResult:
    candidates: list[Candidate]  # best first
    sigma: float
    general: dict[str, RobustFit] = field(default_factory=dict)
    #: per kind, the best criterion of the linear fits (before any refinement) ...
    linear_best: dict[str, float] = field(default_factory=dict)
    sub: np.ndarray | None = None  # ... the subsample that chose their shortlist
    quick_sigma: float = 0.0  # ... and the noise level


def _shortlist(kind: str, g: RobustFit, x1, x2, sub, sigma: float, criterion: str, shortlist: int):
    """Every form of ``kind`` fitted linearly on the general fit's inliers, scored on the
    subsample; the ``shortlist`` best: (their form ids, matrices, dofs), or None."""
    fb = bank(kind)
    inl = g.inliers
    if inl.sum() < 2:
        return None
    ids, M, _ = fb.fit_all(weighted_gram(kind, g.M, x1[inl], x2[inl])[0], g.M, exact=False)
    dof = fb.dofs
    cap = outlier_cap(criterion, kind)
    sums = capped_sums(kind, M, x1[sub], x2[sub], cap * sigma**2) / sigma**2
    quick = criterion_from_sum(criterion, sums, len(sub), kind, dof)
    keep = np.argsort(quick, kind="stable")[:shortlist]
    return [ids[j] for j in keep], M[keep], dof[keep]


def _linear_candidates(
    kind: str, g: RobustFit, x1, x2, sub, sigma: float, criterion: str, shortlist: int
) -> list[Candidate]:
    """The :func:`_shortlist` scored on all matches, as candidates."""
    short = _shortlist(kind, g, x1, x2, sub, sigma, criterion, shortlist)
    if short is None:
        return []
    ids, M, dof = short
    e2 = sampson(kind, M, x1, x2)
    crit = criterion_value(criterion, e2, sigma, kind, dof)
    return [
        Candidate(ids[i], kind, int(dof[i]), M[i], e2[i], float(crit[i])) for i in range(len(ids))
    ]


def moved_general(general: dict[str, RobustFit], shifts) -> dict[str, RobustFit]:
    """The general fits in coordinates whose origins are moved by ``shifts`` (one per view,
    internal units): the same models exactly (x = x' + shift), inliers and residuals
    unchanged."""
    S1, S2 = (np.array([[1.0, 0.0, d[0]], [0.0, 1.0, d[1]], [0.0, 0.0, 1.0]]) for d in shifts)
    out = {}
    for kind, g in general.items():
        M = np.linalg.solve(S2, g.M @ S1) if kind == "H" else S2.T @ g.M @ S1
        with np.errstate(invalid="ignore", divide="ignore"):  # a failed (zero) fit stays one
            M = M / np.linalg.norm(M)
        out[kind] = RobustFit(kind, M, g.residuals, g.inliers, g.sigma, g.hypotheses, g.groups)
    return out


def linear_best_moved(res: FitResult, x1m, x2m, shifts, kind: str, criterion: str,
                      shortlist: int = RobustOptions.shortlist) -> float:  # fmt: skip
    """:attr:`FitResult.linear_best` of ``kind`` in coordinates whose origins are moved by
    ``shifts`` (one per view; x1m, x2m already in them): the general fit moved exactly, then
    the same procedure (every form fitted linearly, the shortlist scored on all matches).
    Cheap: no sampling, no refinement, no residuals kept."""
    gm = moved_general({kind: res.general[kind]}, shifts)[kind]
    sigma = res.quick_sigma
    short = _shortlist(kind, gm, x1m, x2m, res.sub, sigma, criterion, shortlist)
    if short is None:
        return np.inf
    _, M, dof = short
    sums = capped_sums(kind, M, x1m, x2m, outlier_cap(criterion, kind) * sigma**2) / sigma**2
    return float(np.min(criterion_from_sum(criterion, sums, len(x1m), kind, dof)))


def _refit_in_form(
    kind: str, form, M: np.ndarray, x1, x2, gate: float, min_count: int
) -> np.ndarray | None:
    """Sampson-weighted least squares in the form's subspace on the matches within ``gate`` of
    M (None when fewer than ``min_count`` are left)."""
    G, count = weighted_gram(kind, M, x1, x2, gate)
    if count < min_count:
        return None
    return bank(kind).fit_one(form.id, G, M)


def _lm_in_form(kind: str, form, M, a, b, sigma: float, iters: int, weights=None) -> np.ndarray:
    """Levenberg-Marquardt on the Sampson distances of the matches (a, b) in the form's own
    parameters (each match's squared distance times its weight, where given), from M."""
    B = form.basis.astype(float)
    x = np.linalg.lstsq(B, M.ravel(), rcond=None)[0]
    # det F = 0 where the form does not make it identical: a quadratic penalty whose
    # weight grows from round to round (the penalty method's path to the constrained optimum)
    rounds = DET_PENALTY_WEIGHTS if kind == "F" and not form.det_zero else (0.0,)
    P = packed(a, b)
    E = np.eye(B.shape[1], dtype=np.int64)  # a form is a linear model: M = B x
    for w in rounds:
        x, _ = lm.fit_sampson(kind, E, B, x / np.linalg.norm(x), P, sigma, iters,
                              w_det=w * np.sqrt(len(a)), homogeneous=True,
                              weights=weights)  # fmt: skip
        M = (B @ x).reshape(3, 3)
        M = M / np.linalg.norm(M)
        if w and abs(np.linalg.det(M)) < DET_TOL:
            break
    return M


#: The Student t's degrees of freedom a final estimate's residuals choose among (infinity:
#: the Gaussian, no reweighting).
TAIL_DOF = (1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0, 30.0, 50.0, 100.0, np.inf)


def tail_dof(x: np.ndarray, d: int, penalty: float = 0.0) -> float:
    """The degrees of freedom of :data:`TAIL_DOF` that give the squared residuals x (sigma^2
    units, d-dimensional residuals) the largest likelihood under a Student t of scale sigma;
    the Gaussian (infinity) unless that t's log-likelihood exceeds the Gaussian's by more than
    ``penalty``."""
    from scipy.special import gammaln

    x = np.asarray(x, dtype=float)
    nu = np.array(TAIL_DOF[:-1])
    n = len(x)
    ll = (n * (gammaln((nu + d) / 2) - gammaln(nu / 2) - 0.5 * d * np.log(nu * np.pi))
          - 0.5 * (nu + d) * np.log1p(x[None, :] / nu[:, None]).sum(axis=1))  # fmt: skip
    gauss = -0.5 * d * np.log(2 * np.pi) * n - 0.5 * float(x.sum())
    best = int(np.argmax(ll))
    return np.inf if ll[best] <= gauss + penalty else TAIL_DOF[best]


def reweighted(cand: Candidate, form, x1, x2, sigma: float, criterion: str, iters: int,
               rounds: int, gross: float = BacktrackOptions.gross) -> Candidate:  # fmt: skip
    """The candidate refitted as an M-estimate of heavy-tailed noise: a Student t of scale
    sigma, its degrees of freedom chosen by the residuals' likelihood (:func:`tail_dof`) on
    the matches within ``gross`` times the 99 % gate, each match weighted (nu + d) / (nu +
    e^2 / sigma^2), for ``rounds`` rounds; the candidate itself where the Gaussian is chosen.
    Real matches have heavy tails (a few px of localisation error on some: nu of 2 to 20 on
    the CMP sets); a synthetic scene's Gaussian noise chooses the Gaussian."""
    kind, M, e2 = cand.kind, cand.M, cand.residuals
    d = KINDS[kind].codimension
    for _ in range(rounds):
        x = e2 / sigma**2
        wide = x < gross * CHI2_99[kind]
        if wide.sum() <= max(form.dof, 1):
            break
        nu = tail_dof(x[wide], d)
        if np.isinf(nu):
            break
        w = (nu + d) / (nu + x[wide])
        M = _lm_in_form(kind, form, M, x1[wide], x2[wide], sigma, iters, weights=w)
        e2 = sampson(kind, M, x1, x2)
    if M is cand.M:
        return cand
    crit = float(criterion_value(criterion, e2, sigma, kind, form.dof))
    return Candidate(form.id, kind, form.dof, M, e2, crit)


def mixture_weights(kind: str, residuals: np.ndarray, sigma: float, x2, min_weight: float,
                    gaussian: bool = False,
                    tail_evidence: bool = False) -> np.ndarray | None:  # fmt: skip
    """Each match's probability of being an inlier under the Gaussian-and-uniform mixture
    fitted to ``residuals`` (squared, of a final estimate; its own sigma, from ``sigma``: the
    analysis's may be a floor), zero below ``min_weight``; None where the residuals' tails are
    heavy (:func:`tail_dof` chooses a Student t; ``gaussian``: known not to) or too few
    matches carry weight. ``tail_evidence``: the t must beat the Gaussian by half ln n
    (Schwarz's penalty for its one more parameter, nu), for a caller whose estimator the
    verdict switches: the case fits, weighted by the mixture or gated by a t (a t of 100
    weights as the Gaussian does). By the likelihood alone, a third of a roll's Gaussian
    residuals (400 inliers, 1 px) chose a t of 20 to 100, by 0.1 to 1 unit, and their case was
    fitted to the gate's cut tail: up to 4x as far from the truth as on its true inliers."""
    x = residuals / sigma**2
    wide = x < BacktrackOptions.gross * CHI2_99[kind]
    if wide.sum() <= KINDS[kind].general_dof:
        return None
    pen = 0.5 * np.log(wide.sum()) if tail_evidence else 0.0
    if not gaussian and not np.isinf(tail_dof(x[wide], KINDS[kind].codimension, pen)):
        return None
    density = outlier_density(kind, x2)
    w = inlier_posterior(kind, residuals, *mixture_scale(kind, residuals, sigma, density), density)
    w = np.where(w > min_weight, w, 0.0)
    return w if np.count_nonzero(w) > KINDS[kind].general_dof else None


def mixture_refit(cand: Candidate, form, x1, x2, sigma: float, criterion: str, iters: int,
                  min_weight: float, gaussian: bool = False) -> Candidate:  # fmt: skip
    """The candidate refitted by the maximum likelihood of the noise model its residuals
    choose where it is the Gaussian's mixture with uniform outliers: each match weighted by its
    probability of being an inlier (:func:`mixture_weights`), instead of the 99 % gate, whose
    cut tail (1 % of the inliers, the farthest from the estimate) is missing information; the
    candidate itself where the tails are heavy (:func:`reweighted` has refitted it)."""
    w = None if form.dof == 0 else mixture_weights(cand.kind, cand.residuals, sigma, x2,
                                                   min_weight, gaussian)  # fmt: skip
    if w is None:
        return cand
    m = w > 0
    M = _lm_in_form(cand.kind, form, cand.M, x1[m], x2[m], sigma, iters, weights=w[m])
    e2 = sampson(cand.kind, M, x1, x2)
    crit = float(criterion_value(criterion, e2, sigma, cand.kind, form.dof))
    return Candidate(form.id, cand.kind, form.dof, M, e2, crit)


def refine(
    cand: Candidate,
    form,
    x1,
    x2,
    sigma: float,
    criterion: str,
    iters: int = 5,
    points: int | None = None,
    gate: float | None = None,
    linear: bool = True,
    refine_points: int = RobustOptions.refine_points,
):
    """Re-fit on the candidate's inliers, then Levenberg-Marquardt on Sampson distances."""
    kind = cand.kind
    M = cand.M
    points = refine_points if points is None and linear else points
    if gate is None:
        gate = CAP * sigma**2
    for _ in range(2 if linear else 0):  # linear re-fit on own inliers (IRLS-like)
        M_new = _refit_in_form(kind, form, M, x1, x2, gate, max(form.dof, 2))
        if M_new is None:
            break
        M = M_new
    inl = sampson(kind, M, x1, x2) < gate
    if form.dof > 0 and inl.sum() > form.dof:
        a, b = x1[inl], x2[inl]
        if points is not None and len(a) > points:  # the Jacobian on a fixed subset
            keep = np.linspace(0, len(a) - 1, points).astype(int)
            a, b = a[keep], b[keep]
        M = _lm_in_form(kind, form, M, a, b, sigma, iters)
    e2 = sampson(kind, M, x1, x2)
    crit = float(criterion_value(criterion, e2, sigma, kind, form.dof))
    return Candidate(form.id, kind, form.dof, M, e2, crit)


def polish(cand: Candidate, form, x1, x2, sigma: float, criterion: str, iters: int = 10,
           options: RobustOptions = DEFAULT.robust):  # fmt: skip
    """Final estimate of one candidate: Sampson-weighted least squares in the form's subspace on
    all its inliers (99 % chi-square gate), iterated; then Levenberg-Marquardt on all of them;
    then, where the residuals have heavy tails, :func:`reweighted` (``options.tail_rounds``),
    and where they are Gaussian, :func:`mixture_refit` (``options.mixture_steps``)."""
    kind = cand.kind
    M = cand.M
    gate = CHI2_99[kind] * sigma**2
    for _ in range(iters):
        M_new = _refit_in_form(kind, form, M, x1, x2, gate, form.dof + 1)
        if M_new is None:
            break
        converged = np.linalg.norm(M_new - np.sign(np.vdot(M_new, M)) * M) < 1e-9  # LM follows
        M = M_new
        if converged:
            break
    tmp = Candidate(cand.form, kind, cand.dof, M, sampson(kind, M, x1, x2), cand.criterion)
    out = refine(tmp, form, x1, x2, sigma, criterion, points=None, gate=gate, linear=False,
                 refine_points=options.refine_points)  # fmt: skip
    gated = out
    if options.tail_rounds and form.dof > 0:
        out = reweighted(out, form, x1, x2, sigma, criterion, options.tail_steps,
                         options.tail_rounds)  # fmt: skip
    if options.mixture_steps:  # where a t reweighted it, its new residuals' tails decide
        out = mixture_refit(out, form, x1, x2, sigma, criterion, options.mixture_steps,
                            options.min_inlier_weight,
                            gaussian=out is gated and bool(options.tail_rounds))  # fmt: skip
    return out


def _noise_level(general: dict[str, RobustFit]) -> float:
    """One noise level for every candidate.

    On data that a homography explains, the general F is degenerate (any [e]x H fits) and its
    scale is biased low by the free epipole; so the H scale is used when H explains the matches
    about as well as F (within 50 %), the F scale otherwise.
    """
    h, f = general.get("H"), general.get("F")
    if h is None or f is None:
        return max((h or f).sigma, 1e-12)
    return max(h.sigma if h.sigma < 1.5 * f.sigma else f.sigma, 1e-12)


def final_estimate(cand: Candidate, form, x1, x2, sigma: float, criterion: str,
                   tolerance: float, options: RobustOptions = DEFAULT.robust,
                   ) -> tuple[Candidate, Candidate]:  # fmt: skip
    """(kept, polished): the candidate's :func:`polish`, and the estimate kept, the polish
    unless it raises the criterion by more than ``tolerance`` (a parameter's penalty), then the
    candidate as it was. A refinement never makes the criterion worse than the estimate it
    started from: a polish can diverge on data that fit no form well (a runner-up of the
    distorted stereo rig went from 1255.8 to 1342.2)."""
    p = polish(cand, form, x1, x2, sigma, criterion, options=options)
    return (p if p.criterion <= cand.criterion + tolerance else cand), p


def fit_forms(
    x1: np.ndarray,
    x2: np.ndarray,
    rng: np.random.Generator,
    *,
    criterion: str = "gric",
    scorer: str = "msac",
    refine_top: int = 3,
    subsample: int = 300,
    kinds: tuple[str, ...] = ("H", "F"),
    threshold: float | None = None,
    min_sigma: float = 0.0,
    general: dict[str, RobustFit] | None = None,
    options: RobustOptions = DEFAULT.robust,
) -> FitResult:
    """Fit and score every form of the catalog (internal coordinates); ``threshold`` is the
    MSAC threshold of the general fits (a Sampson distance, internal units), ``min_sigma`` a floor
    of the noise level; ``general``: robust general fits already made (no sampling);
    ``options``: the sampling's and the refinement's numbers."""
    shortlist = options.shortlist
    n = len(x1)
    # F first: an H matters only if it explains a good share of the F's inliers (the
    # dominant plane of the plane-and-parallax step; it replaces the F when the F shows no
    # parallax beyond it), so the H's sampling needs no more confidence than it takes to find
    # an H of that inlier ratio
    given = general
    general = {}
    for k in sorted(kinds, key=lambda k: k != "F"):
        if given is not None:
            general[k] = given[k]
            continue
        floor = 0.0
        if k == "H" and "F" in general:
            floor = options.h_ratio_of_f * float(general["F"].inliers.mean())
        lo, hi = options.hypotheses(k)
        general[k] = robust_general(
            k, x1, x2, rng, scorer=scorer, threshold=threshold, min_hypotheses=lo,
            max_hypotheses=hi, ratio_floor=floor, inner=(options.inner_subsets, options.inner_size),
            local_optimisations=options.local_optimisations,
        )  # fmt: skip
    if given is None and "H" in general and "F" in general:
        # a dominant plane can leave the sampled F a plane's: recovered from the H (DEGENSAC)
        general["F"] = plane_and_parallax(general["H"], general["F"], x1, x2, rng, threshold,
                                          options.h_ratio_of_f)  # fmt: skip
    general = {k: general[k] for k in kinds}
    sigma = max(_noise_level(general), min_sigma)
    quick_sigma = sigma
    sub = np.sort(rng.permutation(n)[:subsample]) if n > subsample else np.arange(n)
    cands: list[Candidate] = []
    linear_best: dict[str, float] = {}
    for kind in kinds:
        c = _linear_candidates(kind, general[kind], x1, x2, sub, sigma, criterion, shortlist)
        if c:
            linear_best[kind] = min(x.criterion for x in c)
            cands += c
    cands.sort(key=lambda c: c.criterion)
    if not cands:
        raise NoModelError(
            "no form could be fitted to the matches: every minimal sample is degenerate "
            "(points repeated or aligned, or a noise level that allows no inlier)"
        )
    refined = [
        refine(
            c,
            bank(c.kind).forms[c.form],
            x1,
            x2,
            sigma,
            criterion,
            refine_points=options.refine_points,
        )
        for c in cands[:refine_top]
    ]
    done = {c.form for c in refined}
    cands = refined + [c for c in cands if c.form not in done]
    cands.sort(key=lambda c: c.criterion)
    # the best model's own noise level, if lower, re-scores every candidate alike
    best = cands[0]
    s_best = mixture_scale(best.kind, best.residuals, sigma, outlier_density(best.kind, x2))[0]
    if min_sigma <= s_best < sigma:
        sigma = s_best
        for kind in kinds:  # one batched call per kind
            group = [c for c in cands if c.kind == kind]
            if group:
                e2 = np.stack([c.residuals for c in group])
                dof = np.array([c.dof for c in group])
                for c, v in zip(group, criterion_value(criterion, e2, sigma, kind, dof)):
                    c.criterion = float(v)
        cands.sort(key=lambda c: c.criterion)
    return FitResult(cands, sigma, general, linear_best, sub, quick_sigma)
