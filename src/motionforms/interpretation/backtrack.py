"""The backtracking step of an analysis: from the selected form (and the forms the data cannot
tell from it) to the case reported, with its physical parameters.

:func:`backtrack` runs :func:`.search.interpret` on the selected form's final estimate; when the
data hardly tell the general form from the selected one, on the general form too; when none of
their cases explains the matches, on the runners-up. The cases that explain the matches as
well as their form are ranked by the criterion, the implausible ones refused
(:mod:`.choice`), and a focal that the user did not give is estimated rather than assumed.
"""

from __future__ import annotations

import re
from dataclasses import replace
from functools import lru_cache

import numpy as np

from .. import catalog
from ..cases.describe import describe
from ..cases.labels import parse_case
from ..estimation import lm
from ..estimation.coordinates import printable
from ..estimation.distortion import distort, undistort
from ..estimation.geometry import packed
from ..estimation.linear import bank
from ..estimation.pipeline import Candidate, final_estimate, mixture_weights
from ..kind import KINDS
from ..options import DEFAULT, AnalyzeOptions, PlausibilityOptions, RobustOptions
from ..selection.criteria import criterion_penalty, parameter_penalty, prefer_simpler, stable
from .candidates import form_of_kind
from .choice import (
    NOTHING_DETERMINED,
    at_a_limit,
    beyond_its_order,
    determines_nothing,
    implausible,
    no_evidence,
    reported_case,
    undetermined,
    uninformative,
)
from .fitting import case_in_form, enters, fit_case, geometric_fit
from .model import case_model
from .physical import physical_parameters, raw_parameters
from .search import interpret

__all__ = ["backtrack"]


def _per_fit(fn):
    """``fn(f)`` computed once per fit object: the object is kept beside its value, so that no
    other object can take its id while the cache lives."""
    seen: dict[int, tuple] = {}

    def cached(f):
        hit = seen.get(id(f))
        if hit is None or hit[0] is not f:
            hit = seen[id(f)] = (f, fn(f))
        return hit[1]

    return cached


def _case_matrix_px(an, M: np.ndarray) -> list:
    """The best case's own matrix (its few physical parameters), in pixels."""
    c = an.coordinates
    return printable(c.homography_to_pixels(M) if an.selected.kind == "H"
                     else c.fundamental_to_pixels(M))  # fmt: skip


def backtrack(
    an,
    a: np.ndarray,
    b: np.ndarray,
    seed: int,
    ref: Candidate,
    options: AnalyzeOptions = DEFAULT,
    lens=None,
    finals: dict[str, Candidate] | None = None,
) -> dict:
    """Backtrack the selected form of the analysis ``an`` (its final estimate ``ref``) to its
    cases, and the best case's parameters with standard errors: ``Analysis.parameters``.
    ``finals``: the forms' final estimates that the decision made (by form id); another form
    backtracked (the general form, a runner-up) is fitted from its own where it has one, and
    the final estimates made here are added to it (the form that a case of theirs selects is
    reported as the estimate its case was fitted from).
    ``a``, ``b``: the matches in internal coordinates (undistorted by ``lens``, the adopted
    :class:`.distortion.Distortion`, whose own error then enters the parameters':
    :func:`lens_error`). Without a case, ``reason`` says why and ``reason_code`` is
    ``"none_explains"`` (no case tried explains the matches as well as the form),
    ``"undetermined"`` (those that do determine none of their parameters: a static camera's
    intrinsics) or ``"implausible"`` (those that do are not a real camera's)."""
    opts = options.backtrack
    finals = {} if finals is None else finals

    c = ref  # the selected form's polished estimate: its cases are fitted as it is

    def case_inliers(r: Candidate) -> tuple[np.ndarray, np.ndarray | None]:
        """The matches a form's cases are fitted to, as its final estimate was, and their
        weights: where its residuals are Gaussian, every match of some probability of being
        an inlier under the mixture, weighted by it (:func:`mixture_weights`: the mixture's
        maximum likelihood, where a gate's cut tail, chosen by the form's less accurate
        estimate, pulls a case towards the form); where they are heavy-tailed (a t beats the
        Gaussian by Schwarz's penalty: ``tail_evidence``), the matches within
        ``opts.case_gate`` of its final estimate, unweighted (None)."""
        w = mixture_weights(r.kind, r.residuals, an.sigma, b, options.robust.min_inlier_weight,
                            tail_evidence=True)  # fmt: skip
        if w is not None:
            return w > 0, w[w > 0]
        return r.residuals < KINDS[r.kind].chi2_quantile(opts.case_gate) * an.sigma**2, None

    inliers, weights = case_inliers(c)
    # a case explains the data only if its residuals are about those of its form (within one
    # parameter's penalty): otherwise the cases tried do not fit (e.g. a general form's
    # simplest cases). Residual terms, not criteria: a case's symbols can include directions
    # the data do not determine (the common scale of two focal lengths of a zoom)
    n = len(a)
    one = parameter_penalty(an.input["criterion"], n)  # one parameter's penalty

    def explained_below(cand) -> float:
        return cand.criterion - criterion_penalty(an.input["criterion"], n, cand.kind,
                                                  cand.dof) + one  # fmt: skip

    good = explained_below(c)
    phys = _per_fit(lambda f: physical_parameters(f, an.coordinates, (a[inliers], b[inliers])))
    raw = _per_fit(raw_parameters)

    sizes = an.input["image_size"], an.input.get("image_size_2")

    h_dof = bank("H").general.dof
    x1_px = an.coordinates.to_pixels(a[inliers])
    sigma_px = an.sigma * an.coordinates.scale

    @_per_fit
    def why(f) -> str | None:
        perspective = f.semantics.intrinsics.p == 3
        return (no_evidence(f, h_dof) or determines_nothing(phys(f))
                or implausible(phys(f), *sizes, perspective=perspective,
                               options=options.plausibility, given_focal=an.input["focal"])
                or (at_a_limit(raw(f), sizes[0], options.plausibility)
                    if perspective else None)
                or (beyond_its_order(phys(f), f.semantics.displacement.R, f.semantics.kind,
                                     x1_px, sigma_px, *sizes, given_focal=an.input["focal"],
                                     options=options.plausibility)
                    if perspective else None))  # fmt: skip

    def accept(f) -> bool:
        return why(f) is None

    crit = an.input["criterion"]
    # the general form, if the data cannot tell it from the selected one (within a
    # parameter's penalty), is backtracked too: a general motion that nearly satisfies a
    # pattern's constraint selects the pattern, whose cases are other motions
    general = _indistinguishable(an, c, a, b, one, opts.alternative_short, options.robust,
                                 finals)  # fmt: skip
    forms = [(c, inliers, weights)] + [(r, *case_inliers(r)) for r in general]
    fits, screened, of_form, good_of = [], 0, {}, {}

    def backtrack(cand, inl, w, threshold):
        nonlocal screened
        form = catalog.form(cand.form)
        bt = interpret(form, cand.M, a, b, inl, an.sigma, crit, seed, threshold, accept=accept,
                       options=opts, weights=w)  # fmt: skip
        fits.extend(bt.fits)
        screened += bt.screened
        of_form.update({id(f): cand.form for f in bt.fits})
        good_of.update({id(f): threshold for f in bt.fits})

    for cand, inl, w in forms:
        backtrack(cand, inl, w, good)
    if not any(f.residual <= good and accept(f) for f in fits):
        # none explains the matches: the next forms that the data hardly tell from the
        # selected one (within a parameter's penalty), each judged against its own residuals
        for r in _runners_up(an, c, a, b, one, opts.runners_up, options.robust, finals):
            forms.append((r, *case_inliers(r)))
            backtrack(*forms[-1], explained_below(r))
    # cases of all those forms ranked by the same criterion; ties keep the simpler, then the
    # order tried (the selected form first, each form's simplest first: perspective first)
    tried_at = {id(f): i for i, f in enumerate(fits)}
    fits.sort(key=lambda f: (stable(f.criterion), len(f.symbols), f.label))
    fits = prefer_simpler(fits, lambda f: f.criterion, lambda f: (len(f.symbols), tried_at[id(f)]))
    tried = [
        {
            "case": f.label,
            "form": of_form[id(f)],
            "parameters": len(f.symbols),
            "criterion": round(f.criterion, 4),
            "rms_px": round(f.rms * an.coordinates.scale, 4),
            "cases": f.count,
        }
        for f in fits
    ]
    fitting = [f for f in fits if f.residual <= good_of[id(f)]]  # best first, as ranked
    names = " and ".join(cand.form for cand, *_ in forms)
    if not fitting:
        return {
            "case": None,
            "reason_code": "none_explains",
            "reason": f"none of the {screened} parameterisations of {names}'s cases tried "
            f"(the simplest, the common camera models, then simplest-first; {len(fits)} close "
            "enough to be fitted in full) explains the matches as well as the form; parameters "
            "not recovered",
            "cases_tried": tried,
            "forms_backtracked": [cand.form for cand, *_ in forms],
        }
    plausible = [f for f in fitting if accept(f)]
    if not plausible:
        if all(why(f) == NOTHING_DETERMINED for f in fitting):
            code, what = "undetermined", (
                "determine none of their parameters (the matches fit a range of values of "
                "each: the form says what is known)")  # fmt: skip
        else:
            code = "implausible"
            what = f"have implausible parameters (the best: {why(fitting[0])})"
        return {
            "case": None,
            "reason_code": code,
            "reason": f"the {len(fitting)} parameterisations of {names}'s cases that explain "
            f"the matches as well as the form {what}; parameters not recovered",
            "cases_tried": tried,
            "forms_backtracked": [cand.form for cand, *_ in forms],
        }
    best = reported_case(plausible)
    if not an.coordinates.focal_given:
        best = _estimated_focal(an, best, of_form, forms, a, b, good_of[id(best)], phys, accept,
                                seed, opts)  # fmt: skip
    quantities = phys(best)
    if best.semantics.intrinsics.p == 3 and "principal_point_px" in _assumed(an, best):
        # the assumed centre's share of the uncertainty (``std_centre``), for the reported
        # case only: which case explains, and whether it is a camera's, is judged without it
        cov = centre_error(an, best, a[inliers], b[inliers], options.plausibility, weights)
        if cov is not None:
            quantities = physical_parameters(best, an.coordinates, (a[inliers], b[inliers]), cov)
    if lens is not None:
        quantities = lens_error(an, best, quantities, a[inliers], b[inliers], lens, opts.fit_steps,
                                weights)  # fmt: skip
    # the quantities that the centre's uncertainty leaves without information are not
    # determined (the case's evidence is its fit: the values as fitted chose it)
    quantities = informative(quantities, an.input["image_size"][0], options.plausibility)
    out = {
        "case": best.label,
        "case_form": of_form[id(best)],
        "case_description": _description(best.label),
        **_equally(best, plausible, options.selection.tie, of_form),
        "cases_tried": tried,
        "forms_backtracked": [cand.form for cand, *_ in forms],
        "raw": raw(best),
        "matrix_px": _case_matrix_px(an, best.M),
        **quantities,
    }
    assumed = _assumed(an, best)
    if assumed:
        out["assumed"] = assumed
    return out


@lru_cache(maxsize=4096)
def _description(label: str) -> str:
    return describe(parse_case(label))


@lru_cache(maxsize=4096)
def _reading(label: str) -> str:
    """What a case says of the matches: its description, a rotation's first- and second-order
    expansions (R2, R3) read as the rotation."""
    case = parse_case(label)
    return describe(case.replace(R=4)) if case["R"] in (2, 3) else _description(label)


def _equally(best, plausible: list, tie: float, of_form: dict, at_most: int = 3) -> dict:
    """``{"equally_explained_by": [...]}``: the other plausible cases whose criterion is within
    ``tie`` of the reported one's and whose reading differs from it and from each other (their
    description, a rotation's first- and second-order expansions read as the rotation: a
    varying focal for a displaced principal point, an orthographic camera for a perspective
    one), at most ``at_most``, each with its criterion's gap and the phrases of its description
    that the reported one's lacks (``differs``); empty where none.
    The data cannot tell them from the reported case, which the tie-breaks chose (the simpler,
    the principal point at the centre)."""

    seen = {_reading(best.label)}
    mine = set(_description(best.label).split("; "))
    alike = []
    for f in plausible:
        if f is best or abs(f.criterion - best.criterion) >= tie:
            continue
        read = _reading(f.label)
        if read in seen:  # the same reading (an axis's other sign, its normalisation)
            continue
        seen.add(read)
        words = _description(f.label)
        differs = "; ".join(w for w in words.split("; ") if w not in mine)
        alike.append({"case": f.label, "form": of_form[id(f)],
                      "criterion_gap": round(f.criterion - best.criterion, 4),
                      "case_description": words, "differs": differs})  # fmt: skip
        if len(alike) == at_most:
            break
    return {"equally_explained_by": alike} if alike else {}


def lens_error(an, fit, quantities: dict, a: np.ndarray, b: np.ndarray, lens,
               steps: int = DEFAULT.backtrack.fit_steps, weights=None) -> dict:  # fmt: skip
    """``quantities`` (:func:`.physical_parameters` of ``fit``) with the adopted lens model's
    error in their standard errors: the case refitted to the inliers ``a``, ``b`` undistorted
    with the division model's lambda moved by its standard error, both ways; half the change
    of each quantity is added in quadrature. The matches fix the lens to 15-30 % on a single
    pair, and a rotation fitted through a lens model half as strong as the true one is bent
    by it: the rig's pair 06 reported 10.2 +- 0.64 deg for a rig that turns by 1 deg."""
    if not (np.isfinite(lens.std) and lens.std > 0):
        return quantities
    model, kind = case_model(fit.semantics), an.selected.kind
    raw_a, raw_b = distort(a, lens.lam), distort(b, lens.lam)
    moved = []
    for lam in (lens.lam + lens.std, lens.lam - lens.std):
        a2, b2 = undistort(raw_a, lam), undistort(raw_b, lam)
        if not (np.isfinite(a2).all() and np.isfinite(b2).all()):
            return quantities
        th, M = geometric_fit(model, kind, a2, b2, an.sigma, fit.values, steps, weights)
        moved.append(physical_parameters(replace(fit, values=th, M=M), an.coordinates, (a2, b2)))
    out = dict(quantities)
    for name, q in quantities.items():
        if not (isinstance(q, dict) and "value" in q and "std" in q):
            continue
        try:
            hi, lo = (np.asarray(m[name]["value"], float) for m in moved)
            std = np.asarray(q["std"], float)
        except (KeyError, TypeError, ValueError):
            continue
        if hi.shape != std.shape or not np.isfinite(np.concatenate([hi, lo, std], None)).all():
            continue  # an undetermined quantity stays so
        part = np.abs(hi - lo) / 2
        out[name] = {**q, "std": _plain(np.hypot(std, part)), "std_lens": _plain(part)}
    return out


def centre_error(an, fit, a: np.ndarray, b: np.ndarray,
                 options: PlausibilityOptions = DEFAULT.plausibility,
                 weights=None) -> np.ndarray | None:  # fmt: skip
    """The covariance of ``fit``'s parameters (a case that takes the principal point as known
    where the user gave none) from the point's own uncertainty: off the centre by
    ``options.centre_std`` of the image's width and height on each axis, the same in both
    views (one camera has one centre; a zoom moves it much less, and two cameras' independent
    offsets are not modelled: a relative offset is confounded with a small pan). Linear: the
    fit's response to each offset, (J'J)^+ J' dr, at the inliers ``a``, ``b`` (weighted by
    ``weights``); None where there is nothing to propagate. :func:`.physical_parameters`
    propagates it to each quantity's ``std_centre``, and :func:`informative` says which it
    leaves without information. The stereo rig's pair 03 had reported 11.3 +- 0.46 degrees
    for a rig that turns by 1; synthetic general motions with the centre 2 % off give an rms
    z of 3.4 for the angle without the centre's share."""
    model, kind = case_model(fit.semantics), an.selected.kind
    share = options.centre_std
    if model.k == 0 or not share > 0 or len(a) == 0:
        return None
    P = packed(a, b)
    r0, J = lm.sampson_jacobian(kind, model.exponents, model.coefficients, fit.values, P,
                                an.sigma)  # fmt: skip
    sw = None if weights is None else np.tile(np.sqrt(weights), len(r0) // len(a))
    if sw is not None:
        J = J * sw[:, None]
    M = model.matrix(fit.values)
    size = an.input["image_size"]
    eps = 1e-6  # internal units (a thousandth of a pixel of a 1000 px image)
    moves = []
    for axis in (0, 1):  # both views' points moved: one camera's centre off
        d = np.zeros((4, 1))
        d[[axis, 2 + axis]] = eps
        dr = (lm.sampson_residuals(kind, M, P + d, an.sigma) - r0) * (
            share * size[axis] / an.coordinates.scale / eps
        )
        moves.append(fit.cov @ (J.T @ (dr if sw is None else dr * sw)))
    D = np.array(moves)
    return D.T @ D if np.isfinite(D).all() else None  # a match on a residual's singularity


def informative(
    quantities: dict, width: float, options: PlausibilityOptions = DEFAULT.plausibility
) -> dict:
    """``quantities`` with those whose standard error, with the assumed principal point's
    share (``std_centre``), carries no information of them (:func:`uninformative`; an image
    ``width`` px wide) not determined: value None, std infinite; ``std_centre`` kept."""
    out = dict(quantities)
    for name, q in quantities.items():
        if not (isinstance(q, dict) and "std_centre" in q):
            continue
        std = np.hypot(np.asarray(q["std"], float), np.asarray(q["std_centre"], float))
        if np.isfinite(std).all() and uninformative(name, q["value"], std, width, options):
            out[name] = {**q, "value": _none_like(q["value"]),
                         "std": _plain(np.full(std.shape, np.inf))}  # fmt: skip
    return out


def _none_like(value):
    """An undetermined value of the shape of ``value``: None, or a list of them."""
    return [None] * len(value) if isinstance(value, list) else None


def _plain(v: np.ndarray):
    """A number or a list of them, as the JSON holds them."""
    return v.tolist() if v.ndim else float(v)


def _assumed(an, fit) -> dict:
    """What the reported case takes as known that the user did not give: a focal of the
    internal scale ("focal known" without a focal) and the principal point at the image
    centre ("principal point known" without one). The reported values hold under these."""
    intr = fit.semantics.intrinsics
    out = {}
    if intr.p == 3 and intr.f == 1 and not an.coordinates.focal_given:
        out["focal_px"] = an.coordinates.scale
    if intr.c == 1 and an.input.get("principal_point") is None:
        out["principal_point_px"] = list(an.coordinates.origin)
    return out


def _estimated_focal(an, best, of_form, forms, a, b, good, phys, accept, seed, opts):
    """Without a given focal, a perspective case with the focal known (f1) means a focal of
    the internal scale, (W + H) / 2 px: an assumption the user did not make. Its sibling with a
    constant unknown focal (f2) is fitted (in its own form where that is another one: a pan
    with the focal known is H23, with a constant focal H148), and reported instead where it
    explains the matches too and determines the focal (where it does not, the focal does not
    enter the matrix, as for a rotation about the optical axis, and the simpler case stands)."""
    sem = best.semantics.intrinsics
    if sem.p != 3 or sem.f != 1 or sem.s != "equal":
        return best
    label = re.sub(r"f1(?=s)", "f2", best.label)
    cand, inl, w = next(f for f in forms if f[0].form == of_form[id(best)])
    found = case_in_form(catalog.form(cand.form), label, opts)
    if found is None or not enters(case_model(found[2]), "f"):
        return best  # the focal does not enter the sibling's matrix: it cannot be determined
    sibling = fit_case(catalog.form(cand.form), label, cand.M, a, b, inl, an.sigma,
                       an.input["criterion"], seed, opts, w)  # fmt: skip
    if sibling is None or sibling.residual > good or not accept(sibling):
        return best
    focal = phys(sibling).get("focal_px")
    if focal is None or undetermined(focal["std"]):
        return best
    of_form[id(sibling)] = form_of_kind(label, cand.kind)
    return sibling


def _indistinguishable(an, c: Candidate, a, b, margin: float, at_most: int,
                       robust: RobustOptions = DEFAULT.robust,
                       finals: dict | None = None) -> list[Candidate]:  # fmt: skip
    """The general form of the selected one's kind (the general H or F), polished like the
    selected one, if the data cannot tell them apart: a general motion that nearly satisfies a
    constraint or two of a pattern selects that pattern (a form one or two parameters short of
    the general one), whose cases are other motions. The general form contains the selected
    one, so its residuals are at most the selected one's; "cannot tell apart": its criterion
    less its ``short`` parameters' penalty (``margin`` each) is within one more ``margin`` of
    the selected one's (a general fit's shortfall counted as every "explains as well" test
    here counts it)."""
    general = bank(c.kind).general
    short = general.dof - c.dof  # parameters the selected form is short of the general one
    if not 1 <= short <= at_most:
        return []
    near = [r for r in an.ranking[1:] if r.form == general.id
            and r.criterion <= c.criterion + (short + 1) * margin][:1]  # fmt: skip
    return [_final(an, r, general, a, b, margin, robust, finals) for r in near]


def _runners_up(an, c: Candidate, a, b, margin: float, at_most: int,
                robust: RobustOptions = DEFAULT.robust,
                finals: dict | None = None) -> list[Candidate]:  # fmt: skip
    """The next-ranked forms of the selected one's kind, with no more degrees of freedom and a
    criterion within ``margin`` of it, polished like it: a form one parameter richer can win
    by a fluctuation of the noise, and its cases be none of the scene's (a roll of 3.5
    degrees selecting a 3-dof form over the roll's 2-dof H24 by 1.2). Not for the general
    form, whose having no case is an answer (a plane seen from a general motion)."""
    if c.dof == bank(c.kind).general.dof:
        return []  # the general H or F without a case: a plane, or an uncalibrated motion
    near = [r for r in an.ranking[1:] if r.kind == c.kind and r.dof <= c.dof
            and r.criterion <= c.criterion + margin][:at_most]  # fmt: skip
    return [_final(an, r, catalog.form(r.form), a, b, margin, robust, finals) for r in near]


def _final(an, r: Candidate, form, a, b, margin: float, robust: RobustOptions,
           finals: dict | None = None) -> Candidate:  # fmt: skip
    """A form's final estimate: the one in ``finals`` (the decision's), or one made as the
    decision makes it (:func:`final_estimate`: a polish that raises the criterion by more than
    a parameter's penalty is not kept), then added to ``finals``. Its cases are judged against
    its residuals: against a diverged polish, a case 74 units above the form as ranked had
    passed as explaining the matches."""
    if finals is not None and r.form in finals:
        return finals[r.form]
    kept = final_estimate(r, form, a, b, an.sigma, an.input["criterion"], margin, robust)[0]
    if finals is not None:
        finals[r.form] = kept
    return kept
