"""``analyze``: point matches in, the particular case of motion and camera out.

The orchestration of one pair's analysis; its stages' own modules: :mod:`.inputs` (the
arguments checked, repeated and shared matches, degenerate configurations), :mod:`.lens` (the
division model's tests, its search through the forms, a known lens, :func:`estimate_lens`),
:mod:`.decision` (the final estimates, H or F, the image centre's convention, the chance test)
and :mod:`.result` (:class:`Analysis`)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import InvalidInputError, LimitExceededError, NoModelError, TooFewMatchesError
from ..estimation.coordinates import Coordinates
from ..estimation.linear import bank
from ..estimation.pipeline import fit_forms, polish
from ..interpretation.backtrack import backtrack
from ..options import DEFAULT, AnalyzeOptions
from ..selection.kinds import parallax, plane_noise
from .decision import _centre_convention, _chance, _decide, _why_selected
from .inputs import (
    DEFAULT_CRITERION,
    DEFAULT_MIN_NOISE_PX,
    DEFAULT_THRESHOLD_PX,
    FEATURE_MIN_NOISE_PX,
    MIN_MATCHES,
    MIN_THRESHOLD_PX,
    RELIABLE_MATCHES,
    _arguments,
    _degeneracy,
    _frozen,
    _shared_points,
    _unique_matches,
    _validate,
    far_outside,
)
from .lens import (
    SharedLens,
    _f_bent,
    _lens,
    _lens_f,
    _lens_search,
    _undistorted,
    estimate_lens,
    known_lens,
)
from .result import RANKING_SIZE, Analysis, Reason, Status

__all__ = [
    "Analysis",
    "Reason",
    "Status",
    "analyze",
    "analyze_images",
    "estimate_lens",
    "known_lens",
    "far_outside",
    "SharedLens",
    "MIN_MATCHES",
    "MIN_THRESHOLD_PX",
    "RANKING_SIZE",
    "RELIABLE_MATCHES",
    "DEFAULT_CRITERION",
    "DEFAULT_MIN_NOISE_PX",
    "DEFAULT_THRESHOLD_PX",
    "FEATURE_MIN_NOISE_PX",
]


def analyze(
    x1,
    x2,
    *,
    image_size,
    focal: float | None = None,
    principal_point=None,
    seed: int = 0,
    criterion: str | None = None,
    scorer: str = "msac",
    threshold_px: float = DEFAULT_THRESHOLD_PX,
    min_noise_px: float = DEFAULT_MIN_NOISE_PX,
    cases: bool = True,
    distortion: bool = True,
    lens=None,
    options: AnalyzeOptions | None = None,
) -> Analysis:
    """Fit every form of the catalog to the matches ``x1 -> x2`` (pixels, shape (N, 2)) and
    select the best by an information criterion (``"gric"`` by default, or ``"g-aic"``).

    ``scorer="lmeds"`` uses the papers' least median of squares for the general fits (no
    threshold; up to 50 % outliers); ``"msac"`` (default) the truncated cost at
    ``threshold_px``; ``min_noise_px`` is a floor of the noise level. With ``cases=True`` the
    selected form is backtracked to its cases and the best case's parameters are estimated
    (``Analysis.parameters``). With ``distortion=True`` a radial lens distortion (division
    model) is estimated with the general H, or with the general F where the decision is an F,
    and, where the criterion asks for it, the matches are undistorted before every form is
    fitted (``Analysis.distortion``; matrices then map undistorted pixels). ``lens``: a known
    lens instead of those tests, the division model's lambda per px^2 about each view's centre
    (the principal point where given), or a :class:`SharedLens` (:func:`estimate_lens`: one
    lens from several pairs of one camera, whose standard error then enters the
    parameters'). ``options`` (:class:`~motionforms.options.AnalyzeOptions`): the tuned
    numbers of every stage. The same input and seed give the same output.
    """
    seed, criterion, threshold_px, min_noise_px, options = _arguments(
        seed, criterion, threshold_px, min_noise_px, options
    )
    for name, v in (("cases", cases), ("distortion", distortion)):
        if not isinstance(v, (bool, np.bool_)):
            raise InvalidInputError(f"{name} must be True or False, got {v!r}")
    if not isinstance(scorer, str) or scorer not in ("lmeds", "msac"):
        raise InvalidInputError(f"scorer must be 'lmeds' or 'msac', not {scorer!r}")
    x1, x2, sizes, focal, pps = _validate(x1, x2, image_size, focal, principal_point,
                                          options.plausibility.fov_deg)  # fmt: skip
    diagonal = float(np.hypot(*sizes[0]))
    for name, v in (("threshold_px", threshold_px), ("min_noise_px", min_noise_px)):
        if v > diagonal:
            raise InvalidInputError(
                f"{name} {v:g} px is beyond the image's diagonal ({diagonal:.0f} px): every "
                "match would be an inlier of anything"
            )
    n_given = len(x1)
    if n_given > options.limits.max_matches:
        raise LimitExceededError(
            f"{n_given} matches, over the limit of {options.limits.max_matches} (about 1.6 kB "
            "of memory a match): raise it with options=AnalyzeOptions(limits=LimitOptions("
            "max_matches=...)), or --max-matches on the command line"
        )
    x1, x2 = _unique_matches(x1, x2)
    size = sizes[0]
    coords = Coordinates.for_image(size, focal, pps[0], sizes[1], pps[1])
    given = known_lens(lens, coords, size, options.lens)
    inp = {
        "matches": n_given,
        "image_size": list(size),
        "focal": focal,
        "principal_point": None if pps[0] is None else list(pps[0]),
        "seed": seed,
        "criterion": criterion,
    }
    if len(x1) < n_given:
        inp["duplicate_matches"] = n_given - len(x1)
    shared = _shared_points(x1, x2)
    if shared:
        inp["shared_points"] = shared
    if sizes[1] != size:
        inp["image_size_2"] = list(sizes[1])
    if pps[1] is not None and pps[1] != pps[0]:
        inp["principal_point_2"] = list(pps[1])
    degenerate = _degeneracy(x1, x2, coords.scale)
    a, b = _frozen(coords.to_internal(x1)), _frozen(coords.to_internal2(x2))
    if given is not None:  # a known lens: every form fitted to the matches it undistorts
        a, b = _undistorted(a, b, given.lam)
    if degenerate:
        code, reason = degenerate
        return Analysis(Status.DEGENERATE, reason, coords, 0.0, None, [], inp, x1=x1, x2=x2,
                        reason_code=code)  # fmt: skip
    try:
        sel = options.selection
        opts = dict(criterion=criterion, scorer=scorer, threshold=threshold_px / coords.scale,
                    min_sigma=min_noise_px / coords.scale, options=options.robust)  # fmt: skip
        res = fit_forms(a, b, np.random.default_rng(seed), **opts)
        unbent = (res, a, b)  # the fit before any lens, where the lens search starts
        tested = distortion and given is None  # a known lens is not tested
        lens, lens_evidence, candidate = (
            _lens(res, a, b, criterion, coords.scale, options.lens, sel) if tested
            else (given, None if given is None else {"given": True}, False))  # fmt: skip
        if lens is not None and candidate:
            # a lens that explains the plane's residuals is adopted where it removes the F's
            # parallax: the F had been absorbing the distortion, not a 3-D scene's depth
            au, bu = _undistorted(a, b, lens.lam)
            res_u = fit_forms(au, bu, np.random.default_rng(seed), **opts)
            g0, g1 = res.general, res_u.general
            before = parallax(g0["H"], g0["F"], opts["min_sigma"], sel)
            after = parallax(g1["H"], g1["F"], opts["min_sigma"], sel)
            lens_evidence["parallax_z"] = [round(before.z, 2), round(after.z, 2)]
            if before.significant and not after.significant:
                lens_evidence["adopted"] = True
                a, b, res = au, bu, res_u
            else:
                lens = None
        elif lens is not None and tested:  # every form fitted again to the undistorted matches
            au, bu = _undistorted(a, b, lens.lam)
            res_u = fit_forms(au, bu, np.random.default_rng(seed), **opts)
            worse = _f_bent(res, res_u, criterion, opts["min_sigma"], sel)
            if worse is None:
                a, b, res = au, bu, res_u
            else:
                lens_evidence.update(adopted=False, f_criterion_undistorted=worse)
                lens = None
        if lens is None and principal_point is None:
            res, coords, a, b = _centre_convention(res, x1, x2, a, b, coords, sizes, opts, sel)
            unbent = (res, a, b)  # in the coordinates it chose
        ranking, final, h_vs_f = _decide(res, a, b, criterion, opts, sel)
        if lens is None and tested and ranking[0].kind == "F":
            # no lens with the plane's H, and a 3-D scene: its F may still be bent by one
            lens, f_evidence = _lens_f(res, a, b, criterion, coords.scale, options.lens,
                                          sel.tie)  # fmt: skip
            if f_evidence is not None:
                lens_evidence = {**(lens_evidence or {}), **f_evidence, "adopted": bool(lens)}
            if lens is not None:
                a, b = _undistorted(a, b, lens.lam)
                res = fit_forms(a, b, np.random.default_rng(seed), **opts)
                ranking, final, h_vs_f = _decide(res, a, b, criterion, opts, sel)
        if tested and options.lens.search == "always" and ranking[0].kind == "F":
            # a 3-D scene: the lens that its forms need, which the general F can absorb (a
            # general H cannot: its own test sees a plane's lens); the lens the general models
            # adopted, if any, stays unless one searched beats it
            found, searched = _lens_search(unbent, (lens, a, b, res), ranking[0].kind,
                                           criterion, coords, size, seed, opts, options.lens,
                                           sel.tie)  # fmt: skip
            lens_evidence = {**(lens_evidence or {}), "search": searched}
            if found is not None and found[0] is not lens:
                lens, a, b, res = found
                ranking, final, h_vs_f = _decide(res, a, b, criterion, opts, sel)
                lens_evidence["found_by"] = "forms"
            lens_evidence["adopted"] = lens is not None
        if h_vs_f and h_vs_f["why"] == "no parallax":
            # a plane or a rotation: its noise level is the H's own (an F that absorbs error
            # along its epipolar lines had set it, and at that level the best H explains less
            # than half the general H's matches: H1 with none had been selected)
            s_h = plane_noise(res.general["H"], res.general["F"], opts["min_sigma"], sel)
            h = next(c for c in ranking if c.kind == "H")
            crushed = h.final_inliers(res.sigma).sum() < 0.5 * res.general["H"].inliers.sum()
            if s_h > res.sigma and crushed:
                res = fit_forms(a, b, np.random.default_rng(seed), general=res.general,
                                **{**opts, "min_sigma": s_h})  # fmt: skip
                ranking, final, h_vs_f = _decide(res, a, b, criterion, opts, sel)
        best = ranking[0]
        why = _why_selected(ranking, h_vs_f, sel.tie)
        reason = _chance(a, b, best, res.sigma, seed, threshold_px / coords.scale, sel,
                         options.robust)  # fmt: skip
        status = Status.DEGENERATE if reason else Status.OK
        out = Analysis(
            status, reason, coords, res.sigma, None if reason else best, ranking, inp,
            h_vs_f=h_vs_f, x1=x1, x2=x2, why=why, reason_code=Reason.CHANCE if reason else None,
        )  # fmt: skip
        if lens_evidence is not None:
            corner = float(np.hypot(*size)) / 2
            out.distortion = {**lens_evidence, **(lens.to_dict(corner) if lens else {})}
        if cases and out.selected is not None:
            form = bank(best.kind).forms[best.form]
            ref = final.get(best.form) or polish(best, form, a, b, res.sigma, criterion,
                                                 options=options.robust)  # fmt: skip
            out.parameters = backtrack(out, a, b, seed, ref, options, lens=lens, finals=final)
            _case_breaks_the_tie(out, final)
        return out
    except NoModelError as e:
        return Analysis(Status.DEGENERATE, str(e), coords, 0.0, None, [], inp, x1=x1, x2=x2,
                        reason_code=Reason.NO_MODEL)  # fmt: skip


def _case_breaks_the_tie(an: Analysis, finals: dict) -> None:
    """Where the reported case is one of another form that the data cannot tell from the
    selected one (a runner-up or the general form, backtracked because the selected form's
    cases do not explain the matches), that form is selected, as the final estimate its
    cases were fitted from (in ``finals``, where the decision and the backtracking put the
    forms' final estimates): the case's evidence breaks the tie, and the form, its
    description and its case then agree. The ranking's first and ``why`` say so."""
    cf = an.parameters.get("case_form")
    sel = an.selected
    if not cf or sel is None or cf == sel.form:
        return
    if cf not in an.parameters.get("forms_backtracked", []):
        return  # the constant-focal sibling of the selected form's case: the same motion
    alt = next((c for c in an.ranking if c.form == cf), None)
    if alt is None:
        return
    final = finals.get(cf, alt)
    an.ranking = [final] + [c for c in an.ranking if c is not alt]
    an.selected = final
    an.why = (f"the data hardly tell it from {sel.form} ({sel.criterion:.4f}), none of whose "
              "cases explains the matches; its case does")  # fmt: skip


def analyze_images(
    image1, image2, *, features: str = "sift", min_noise_px: float = FEATURE_MIN_NOISE_PX, **kw
) -> Analysis:
    """Match features between two images (paths) and :func:`analyze` the matches; the image
    sizes come from the images (they may differ: each view's centre is its own default
    principal point), ``Analysis.input["matches"]`` counts the matches."""
    from ..io import match_images

    options = kw.get("options") or DEFAULT
    if not isinstance(options, AnalyzeOptions):
        raise InvalidInputError(f"options must be an AnalyzeOptions, got {type(options).__name__}")
    if options.lens.search == "images":  # a real lens's pair: searched (LensOptions.search)
        kw["options"] = replace(options, lens=replace(options.lens, search="always"))
    limits = options.limits.check()
    x1, x2, sizes = match_images(image1, image2, method=features, both_sizes=True, limits=limits)
    if len(x1) < MIN_MATCHES:
        raise TooFewMatchesError(
            f"only {len(x1)} features matched between the images; at least {MIN_MATCHES} needed"
        )
    out = analyze(x1, x2, image_size=sizes, min_noise_px=min_noise_px, **kw)
    out.input["images"] = [str(image1), str(image2)]
    out.input["features"] = features
    return out
