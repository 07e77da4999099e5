"""The camera's lens in an analysis: the division model's tests with the general H and F,
its search through the forms, a lens the user knows, and one lens for several pairs
(:func:`estimate_lens`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InvalidInputError, NoModelError
from ..estimation.coordinates import Coordinates
from ..estimation.distortion import (
    Distortion,
    epipolar_division_residuals,
    fit_fundamental_division,
    fit_homography_division,
    transfer_residuals,
    undistort,
)
from ..estimation.linear import bank
from ..estimation.pipeline import Candidate, FitResult, fit_forms, refine
from ..options import AnalyzeOptions, LensOptions, SelectionOptions, real_number
from ..selection.criteria import CHI2_99, criterion_value, parameter_penalty
from ..selection.kinds import parallax, plane_noise
from .inputs import (
    DEFAULT_MIN_NOISE_PX,
    DEFAULT_THRESHOLD_PX,
    _arguments,
    _degeneracy,
    _frozen,
    _unique_matches,
    _validate,
)

__all__ = ["SharedLens", "estimate_lens", "known_lens"]


def _undistorted(a: np.ndarray, b: np.ndarray, lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Both views' matches undistorted by the division model ``lam``, read-only."""
    return _frozen(undistort(a, lam)), _frozen(undistort(b, lam))


def _spread(a, b, m: int):
    """At most m of the matches a -> b, spread evenly over them (a lens test's subset)."""
    if len(a) <= m:
        return a, b
    keep = np.linspace(0, len(a) - 1, m).astype(int)
    return a[keep], b[keep]


def _lens_on_all(g, a, b, H, lam, std, lens: LensOptions):
    """The division model fitted on all the general H's inliers, from the subset's fit."""
    if g.inliers.sum() <= lens.points:
        return lam, std
    _, lam, std = fit_homography_division(H, a[g.inliers], b[g.inliers],
                                          max_lambda=lens.max_lambda)  # fmt: skip
    return lam, std


def _lens(res: FitResult, a, b, criterion: str, scale: float, lens: LensOptions,
          sel: SelectionOptions):  # fmt: skip
    """Radial distortion (:mod:`..estimation.distortion`): the general H with a division
    parameter, fitted on the general H's inliers, is adopted where it beats by the criterion
    (one parameter more) the general H by more than a tie, and the best F: a plane or a
    rotating camera seen through a distorting lens. Where the F wins, the scene may have
    parallax, which a division parameter fitted to a dominant plane could mimic (a dolly's
    radial flow): the lens is then only a candidate if it pays its parameter at the plane's own
    noise level, and the caller adopts it only where undistorting the matches removes the F's
    parallax. Not tested where the matches off the H outnumber its own. Returns (Distortion or
    None, the evidence, whether it is only a candidate)."""
    g, f = res.general.get("H"), res.general.get("F")
    fs = [c for c in res.candidates if c.kind == "F"]
    if g is None or g.inliers.sum() < 12:
        return None, None, False
    s_p = plane_noise(g, f, 0.0, sel) if f is not None else res.sigma
    if f is not None and (g.residuals < CHI2_99["H"] * s_p**2).sum() < 0.5 * f.inliers.sum():
        # the matches off the H (at the plane's noise level) outnumber its own: no lens makes
        # that scene a plane
        return None, {"adopted": False, "tested": False}, False
    # both fitted and measured alike: transfer errors in the (distorted) second image, fitted
    # on at most lens.points of the inliers spread over them (as the forms' refinement is)
    ia, ib = _spread(a[g.inliers], b[g.inliers], lens.points)
    H, lam, std = fit_homography_division(g.M, ia, ib, max_lambda=lens.max_lambda)
    H0, _, _ = fit_homography_division(g.M, ia, ib, free_lambda=False)
    sigma = res.sigma
    k = bank("H").general.dof
    e2, e2_0 = transfer_residuals(H, lam, a, b), transfer_residuals(H0, 0.0, a, b)
    with_lam = float(criterion_value(criterion, e2, sigma, "H", k + 1))
    without = float(criterion_value(criterion, e2_0, sigma, "H", k))
    best_f = min((c.criterion for c in fs), default=np.inf)
    adopted = with_lam < without - sel.tie and with_lam < best_f
    evidence = {"h_criterion": round(without, 4), "h_division_criterion": round(with_lam, 4),
                "best_f_criterion": round(best_f, 4) if np.isfinite(best_f) else None,
                "adopted": bool(adopted)}  # fmt: skip
    if adopted:
        lam, std = _lens_on_all(g, a, b, H, lam, std, lens)
        return Distortion(lam, std * sigma, scale), evidence, False
    # at the plane's own noise level (the F's, lower, makes any pattern of a plane's residuals
    # evidence): a lens that pays its parameter there is a candidate, adopted by the caller if
    # it removes the F's parallax
    s_p = max(s_p, sigma)
    if f is not None and criterion_value(criterion, e2, s_p, "H", k + 1) < criterion_value(
        criterion, e2_0, s_p, "H", k
    ):
        lam, std = _lens_on_all(g, a, b, H, lam, std, lens)
        return Distortion(lam, std * s_p, scale), evidence, True
    return None, evidence, False


def _best_of_kind(r: FitResult | None, kind: str, criterion: str,
                  sigma: float) -> tuple[Candidate | None, float]:  # fmt: skip
    """The candidate of ``kind`` of the lowest criterion at the noise level ``sigma`` (one
    level for fits that are compared), and that criterion; (None, inf) where there is none.
    Of equal criteria, the first in the ranking."""
    best, value = None, np.inf
    for c in r.candidates if r is not None else []:
        if c.kind == kind:
            v = float(criterion_value(criterion, c.residuals, sigma, c.kind, c.dof))
            if v < value:
                best, value = c, v
    return best, value


def _f_bent(res: FitResult, res_u: FitResult, criterion: str, min_sigma: float,
            sel: SelectionOptions) -> list | None:  # fmt: skip
    """Whether a lens model that the general H adopted makes the F fit worse: the best F
    form's criterion on the matches as given (``res``) and as undistorted (``res_u``), both
    at the first fit's noise level; (before, after) where the second is above the first by
    more than the lens model's own price (one parameter's penalty, ln 4n for GRIC), else
    None. A lens bends every view alike, so undistorting with a true one does not hurt the
    scene's F; a division parameter that helps the H but costs the F more than it is worth
    is absorbing the parallax of a 3-D scene, which the F explains as it is (a held-out
    truck right had read as a pan through a lens of 73 px at the corner, the F 33 worse
    through it). The two F are separate robust fits, whose criteria differ by their samples
    alone by up to 8 on CMP's planes (WhiteBoard, Brussels: a plane's F is a family of
    degenerate matrices, and repeated façades give it "parallax"). Only where the
    undistorted matches still show parallax (:func:`..selection.kinds.parallax`)."""
    g = res_u.general
    if "H" not in g or "F" not in g or not parallax(g["H"], g["F"], min_sigma, sel).significant:
        return None

    before, after = (_best_of_kind(r, "F", criterion, res.sigma)[1] for r in (res, res_u))
    price = parameter_penalty(criterion, len(g["F"].residuals))
    if not (np.isfinite(before) and after > before + price):
        return None
    return [round(before, 4), round(after, 4)]


def _lens_f(res: FitResult, a, b, criterion: str, scale: float, lens: LensOptions,
            tie: float):  # fmt: skip
    """Radial distortion of a 3-D scene: the general F with a division parameter (the radial
    fundamental matrix, :func:`~.estimation.distortion.fit_fundamental_division`), fitted on
    the general F's inliers, is adopted where it pays its one parameter by the criterion against
    the same fit without it by more than ``tie`` (a nested test; within a tie the model
    without the lens, the simpler, stands, as between forms). The caller tests it only where
    the decision is an F: a plane's or a rotation's lens is the general H's test, and on a
    plane the F is a family whose freedom a division parameter would spend on the noise.
    Returns (Distortion or None, the evidence or None where not tested)."""
    f = res.general.get("F")
    if f is None or f.inliers.sum() < lens.min_f_inliers:
        return None, None
    ia, ib = _spread(a[f.inliers], b[f.inliers], lens.f_points)
    F, lam, std = fit_fundamental_division(f.M, ia, ib, max_lambda=lens.max_lambda)
    F0, _, _ = fit_fundamental_division(f.M, ia, ib, free_lambda=False)
    sigma, k = res.sigma, bank("F").general.dof
    with_lam = float(criterion_value(criterion, epipolar_division_residuals(F, lam, a, b),
                                     sigma, "F", k + 1))  # fmt: skip
    without = float(criterion_value(criterion, epipolar_division_residuals(F0, 0.0, a, b),
                                    sigma, "F", k))  # fmt: skip
    evidence = {"f_criterion": round(without, 4), "f_division_criterion": round(with_lam, 4)}
    if not with_lam < without - tie:  # within noise of each other: the simpler, no lens
        return None, evidence
    if f.inliers.sum() > lens.f_points:  # the lens kept: fitted again on all the inliers
        F, lam, std = fit_fundamental_division(F, a[f.inliers], b[f.inliers],
                                               max_lambda=lens.max_lambda)  # fmt: skip
    return Distortion(lam, std * sigma, scale), evidence


def _lens_grid(size, coords: Coordinates, lens: LensOptions) -> list[float]:
    """The lens search's lambdas (internal units): 0 and each of ``lens.search_corners``
    (lambda r^2 at the image corner)."""
    r2 = (float(np.hypot(*size)) / 2 / coords.scale) ** 2  # the corner's squared radius
    return sorted({0.0, *(float(d) / r2 for d in lens.search_corners)})


def _over_grid(res: FitResult, a, b, kind: str, grid: list[float], criterion: str, seed: int,
               opts: dict) -> dict[float, tuple]:  # fmt: skip
    """Every form fitted to the matches undistorted by each lambda of ``grid`` (``res``: the
    fit at lambda 0), the same seed for each: lambda -> (its best form of ``kind``, that
    form's criterion), all at the noise level of ``res``."""
    fits = {0.0: _best_of_kind(res, kind, criterion, res.sigma)}
    for lam in grid:
        if lam not in fits:
            au, bu = _undistorted(a, b, lam)
            try:
                r = fit_forms(au, bu, np.random.default_rng(seed), **opts)
            except NoModelError:
                r = None
            fits[lam] = _best_of_kind(r, kind, criterion, res.sigma)
    return fits


def _golden_section(f, values: dict, lo: float, hi: float, steps: int) -> tuple[float, float]:
    """The minimum of a smooth ``f`` on (lo, hi) by ``steps`` golden-section steps; ``values``
    (lambda -> f(lambda)) holds what ``f`` has evaluated. Returns (the best lambda, the
    curvature of the parabola through the three best points: 2 / curvature is the variance
    of lambda where f is -2 log L up to constants)."""
    g = (np.sqrt(5) - 1) / 2
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    for _ in range(steps):
        if f(x1) < f(x2):
            hi, x2 = x2, x1
            x1 = hi - g * (hi - lo)
        else:
            lo, x1 = x1, x2
            x2 = lo + g * (hi - lo)
    pts = sorted(values, key=lambda lam: values[lam])[:3]
    (l0, l1, l2), (v0, v1, v2) = sorted(pts), [values[lam] for lam in sorted(pts)]
    return pts[0], 2 * ((v2 - v1) / (l2 - l1) - (v1 - v0) / (l1 - l0)) / (l2 - l0)


def _lens_search(unbent: tuple, current: tuple, kind: str, criterion: str, coords: Coordinates,
                 size, seed: int, opts: dict, lens: LensOptions, tie: float):  # fmt: skip
    """A lens found through the forms of a 3-D scene: the general F absorbs a lens that a
    form of few parameters cannot, so the general models' tests (:func:`_lens`, :func:`_lens_f`)
    miss it or take too little of it (the stereo rig's pair 09: the radial F's lambda -0.07 +- 0.04
    in internal units, the calibration's -0.29; the matches undistorted by the calibration's
    lens make a 2-parameter F beat the general one by 53: ``bench/lens_through_forms.py``).

    First every form is fitted to the matches (``unbent``: the fit without a lens, and its
    matches) undistorted by each lambda of ``lens.search_corners`` (lambda r^2 at the image
    corner), each lambda scored by its best form of ``kind``, all at the noise level of the
    fit without a lens. Then that best form alone is refined over the interval between the
    neighbours of the best lambda (golden section: one form's criterion is smooth in lambda,
    the best of all forms is not, as forms trade places), which gives lambda, and a parabola
    through its last three its standard error (the criterion being -2 log L up to constants,
    var = 2 / curvature). The lens is adopted where its criterion, with its parameter's
    penalty, beats the fit without a lens by more than a tie, and beats the lens the general
    models adopted (``current``: (Distortion or None, a, b, res)), scored alike; every form is
    then fitted anew to the matches it undistorts. The same seed for every fit: the
    differences are the lens's, not the samples'. Returns (the adopted (Distortion, a, b, res)
    or None, the evidence)."""
    res, a, b = unbent
    sigma, n = res.sigma, len(a)

    def best_of(r: FitResult | None) -> tuple[Candidate | None, float]:
        return _best_of_kind(r, kind, criterion, sigma)

    grid = _lens_grid(size, coords, lens)
    fits = _over_grid(res, a, b, kind, grid, criterion, seed, opts)
    values = [fits[lam][1] for lam in grid]
    penalty = parameter_penalty(criterion, n)
    without = values[grid.index(0.0)]
    searched = {
        "lambda_per_px2": [lam / coords.scale**2 for lam in grid],
        "criterion": [round(v, 4) if np.isfinite(v) else None for v in values],
        "penalty": round(penalty, 4),
    }
    i = int(np.argmin(values))
    if grid[i] == 0.0 or not 0 < i < len(grid) - 1:
        return None, searched  # no lens better, or the best at the edge: not determined
    form_cand = fits[grid[i]][0]
    form = bank(kind).forms[form_cand.form]
    one: dict[float, float] = {}

    def form_at(lam: float) -> float:  # the best lambda's form alone, refined at lam
        if lam not in one:
            au, bu = undistort(a, lam), undistort(b, lam)
            c = refine(form_cand, form, au, bu, sigma, criterion,
                       refine_points=opts["options"].refine_points)  # fmt: skip
            one[lam] = float(criterion_value(criterion, c.residuals, sigma, kind, c.dof))
        return one[lam]

    best, curvature = _golden_section(form_at, one, grid[i - 1], grid[i + 1], lens.search_steps)
    searched.update(lambda_per_px2_best=float(best / coords.scale**2),
                    criterion_best=round(float(one[best]), 4))  # fmt: skip
    if not (curvature > 0 and one[best] + penalty < without - tie):
        return None, searched
    adopted, _, _, r_adopted = current
    if adopted is not None and best_of(r_adopted)[1] <= one[best] + tie:
        return current, searched
    au, bu = _undistorted(a, b, best)
    r = fit_forms(au, bu, np.random.default_rng(seed), **opts)
    return (Distortion(best, float(np.sqrt(2 / curvature)), coords.scale), au, bu, r), searched


@dataclass(frozen=True)
class SharedLens:
    """One lens for several pairs of one camera (:func:`estimate_lens`): the division model's
    lambda per px^2 about the image centre and its standard error, whether the pairs together
    ask for it (``adopted``; otherwise lambda is 0), and the evidence."""

    lambda_per_px2: float
    lambda_per_px2_std: float
    adopted: bool
    evidence: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {
            "model": "division",
            "lambda_per_px2": self.lambda_per_px2,
            "lambda_per_px2_std": self.lambda_per_px2_std,
            "adopted": self.adopted,
            **self.evidence,
        }


def known_lens(lens, coords: Coordinates, size, opts: LensOptions) -> Distortion | None:
    """``analyze``'s ``lens`` (None, lambda per px^2 or a :class:`SharedLens`) as a
    :class:`Distortion` in the internal units of ``coords``, or None; an
    :class:`~motionforms.errors.InvalidInputError` where it is no lens the model describes."""
    if lens is None:
        return None
    if isinstance(lens, SharedLens):
        lam, std = lens.lambda_per_px2, lens.lambda_per_px2_std
    else:
        lam, std = real_number(lens), 0.0
        if lam is None:
            raise InvalidInputError(
                "lens must be the division model's lambda per px^2 (a number, as "
                "Analysis.distortion['lambda_per_px2'] reports it) or a SharedLens from "
                f"estimate_lens, got {lens!r}"
            )
    s2 = coords.scale**2
    ok = np.isfinite(lam) and np.isfinite(std) and std >= 0
    if not (ok and abs(lam) * s2 <= opts.max_lambda):
        corner = float(np.hypot(*size)) / 2
        raise InvalidInputError(
            f"lens lambda {lam:g} per px^2 (std {std:g}) is not a lens this model describes: "
            f"|lambda| at most {opts.max_lambda / s2:.3g} per px^2 for a {size[0]:g} x "
            f"{size[1]:g} image (LensOptions.max_lambda: |lambda| r^2 at most "
            f"{opts.max_lambda * (corner / coords.scale) ** 2:.2f} at the corner, {corner:.0f} px "
            "out)"
        )
    return Distortion(float(lam) * s2, float(std) * s2, coords.scale)


def estimate_lens(
    pairs,
    *,
    image_size,
    principal_point=None,
    seed: int = 0,
    criterion: str | None = None,
    threshold_px: float = DEFAULT_THRESHOLD_PX,
    min_noise_px: float = DEFAULT_MIN_NOISE_PX,
    options: AnalyzeOptions | None = None,
) -> SharedLens:
    """One lens (a division model about the image centre) for several pairs of matches of one
    camera, ``pairs`` a sequence of ``(x1, x2)`` in pixels of images of ``image_size``
    (about ``principal_point`` where given, as :func:`analyze` takes a lens): a lens is the
    camera's, not the pair's, and one pair often cannot tell it (the stereo rig's pairs 03
    and 12 alone find none where the calibration says -9.4e-7 per px^2).

    Each pair's every form is fitted to its matches undistorted by each lambda of
    ``LensOptions.search_corners`` (as the search of one pair in :func:`analyze`), each
    lambda scored by the pair's best form of the kind its fit without a lens selects, at
    that fit's noise level (the best of both kinds instead trades places between them from
    one lambda to the next: on the stereo rig it found -8.4e-7 at two seeds and no lens at
    two). The pairs' criteria are summed (independent pairs, one lambda: the joint
    criterion, -2 log L up to constants); the best lambda's forms, one per pair, are refined
    together by golden section, whose parabola gives the standard error. The lens is adopted
    where it beats no lens by one parameter's penalty (of all the matches) and a tie; pass
    it to :func:`analyze` as ``lens``. Pairs that no form fits are left out
    (``evidence["pairs_used"]``).
    """
    s, criterion, threshold_px, min_noise_px, options = _arguments(
        seed, criterion, threshold_px, min_noise_px, options
    )
    try:
        pairs = [tuple(p) for p in pairs]
    except TypeError:
        raise InvalidInputError("pairs must be a sequence of (x1, x2) matches") from None
    if len(pairs) < 1:
        raise InvalidInputError("pairs must be a non-empty sequence of (x1, x2) matches")
    odd = next((i for i, p in enumerate(pairs) if len(p) != 2), None)
    if odd is not None:
        raise InvalidInputError(
            f"pair {odd} has {len(pairs[odd])} items: each pair must be (x1, x2), the matches "
            "in pixels (match_images returns the image size as a third)"
        )
    lens = options.lens
    data = []
    for x1, x2 in pairs:
        x1, x2, sizes, _, pps = _validate(x1, x2, image_size, None, principal_point)
        x1, x2 = _unique_matches(x1, x2)
        data.append((x1, x2))
    size = sizes[0]
    coords = Coordinates.for_image(size, None, pps[0], sizes[1], pps[1])
    opts = dict(criterion=criterion, threshold=threshold_px / coords.scale,
                min_sigma=min_noise_px / coords.scale, options=options.robust)  # fmt: skip
    grid = _lens_grid(size, coords, lens)
    used, table, n_total = [], [], 0
    for j, (x1, x2) in enumerate(data):
        if _degeneracy(x1, x2, coords.scale):
            continue
        a, b = coords.to_internal(x1), coords.to_internal2(x2)
        try:
            res = fit_forms(_frozen(a), _frozen(b), np.random.default_rng(s), **opts)
        except NoModelError:
            continue
        fits = _over_grid(res, a, b, res.candidates[0].kind, grid, criterion, s, opts)
        used.append(j)
        table.append((a, b, res.sigma, fits))
        n_total += len(a)
    if not table:
        raise NoModelError("no pair of matches could be fitted: no lens can be estimated")
    totals = [sum(t[3][lam][1] for t in table) for lam in grid]
    penalty = parameter_penalty(criterion, n_total)
    evidence = {
        "pairs_used": used,
        "search": {
            "lambda_per_px2": [lam / coords.scale**2 for lam in grid],
            "criterion": [round(v, 4) if np.isfinite(v) else None for v in totals],
            "penalty": round(penalty, 4),
        },
    }
    none = SharedLens(0.0, 0.0, False, evidence)
    i = int(np.argmin(totals))
    if grid[i] == 0.0 or not 0 < i < len(grid) - 1 or not np.isfinite(totals[i]):
        return none  # no lens better, or the best at the edge: not determined
    one: dict[float, float] = {}
    refine_points = options.robust.refine_points

    def joint_at(lam: float) -> float:  # each pair's best form at the best lambda, refined
        if lam not in one:
            total = 0.0
            for a, b, sigma, fits in table:
                cand = fits[grid[i]][0]
                au, bu = undistort(a, lam), undistort(b, lam)
                c = refine(cand, bank(cand.kind).forms[cand.form], au, bu, sigma, criterion,
                           refine_points=refine_points)  # fmt: skip
                total += float(criterion_value(criterion, c.residuals, sigma, c.kind, c.dof))
            one[lam] = total
        return one[lam]

    best, curvature = _golden_section(joint_at, one, grid[i - 1], grid[i + 1], lens.search_steps)
    without = totals[grid.index(0.0)]
    evidence["search"].update(lambda_per_px2_best=float(best / coords.scale**2),
                              criterion_best=round(float(one[best]), 4))  # fmt: skip
    if not (curvature > 0 and one[best] + penalty < without - options.selection.tie):
        return none
    std = float(np.sqrt(2 / curvature))
    return SharedLens(float(best / coords.scale**2), std / coords.scale**2, True, evidence)
