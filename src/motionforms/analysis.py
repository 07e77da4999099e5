"""``analyze``: point matches in, the particular case of motion and camera out."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import StrEnum

import numpy as np

from . import catalog
from .errors import InvalidInputError, LimitExceededError, NoModelError, TooFewMatchesError
from .estimation.coordinates import Coordinates, printable
from .estimation.distortion import (
    Distortion,
    distort,
    epipolar_division_residuals,
    fit_fundamental_division,
    fit_homography_division,
    transfer_residuals,
    undistort,
)
from .estimation.linear import bank
from .estimation.pipeline import (
    Candidate,
    FitResult,
    fit_forms,
    linear_best_moved,
    moved_general,
    polish,
    refine,
)
from .interpretation.backtrack import backtrack
from .options import (
    DEFAULT,
    AnalyzeOptions,
    LensOptions,
    RobustOptions,
    SelectionOptions,
    real_number,
    whole_number,
)
from .selection.criteria import (
    CAP,
    CHI2_99,
    CRITERIA,
    criterion_value,
    parameter_penalty,
    prefer_simpler,
)
from .selection.kinds import choose_kind, parallax, plane_noise

__all__ = [
    "Analysis",
    "Reason",
    "Status",
    "analyze",
    "analyze_images",
    "estimate_lens",
    "SharedLens",
    "MIN_MATCHES",
    "DEFAULT_CRITERION",
]

#: No form can be estimated robustly from fewer matches (the general H needs 4).
MIN_MATCHES = 4
#: Below this many matches the selection is reported as degenerate (too little evidence).
RELIABLE_MATCHES = 12
DEFAULT_CRITERION = "gric"
#: MSAC threshold of the robust general fits (Sampson distance, pixels); the noise level is
#: then estimated from the inliers, so the threshold only needs to be above the noise.
DEFAULT_THRESHOLD_PX = 3.0
#: Floor of the noise level (pixels), the same for every source of matches. The noise level
#: itself is estimated from the data (:mod:`.estimation.noise`); the floor stands for what the
#: residuals cannot show: detectors localise a feature with a systematic bias of a few tenths of
#: a pixel across a change of scale or viewpoint (the pyramid level it is found at), which is
#: not a model's evidence, and it stops the estimate collapsing onto matches that a model fits
#: exactly (a group of synthetic or repeated points).
DEFAULT_MIN_NOISE_PX = 0.25
#: The floor for matches found by the image front end (SIFT / ORB). NOT the same rule: with
#: the mixture's noise level and a 0.25 px floor, the real graffiti wall selected an F and the
#: rectified Aloe pair F28 (a 0.2 px tilt of its rectification); at 0.75 px a general H and F1.
#: Measured again with the parallax test in place (`bench/realdata.py --mode images --seeds
#: 2`): at 0.25, 15 and 15 right kinds of 21 and a median of the pairs' median ratios to MAGSAC
#: of 1.505; at 0.75, 17 and 15 and 1.212. Feature matches keep this floor.
FEATURE_MIN_NOISE_PX = 0.75
RANKING_SIZE = 10


class Status(StrEnum):
    """An analysis's outcome: a selected form, or data that determine none."""

    OK = "ok"
    DEGENERATE = "degenerate"


class Reason(StrEnum):
    """Why an analysis is degenerate (``Analysis.reason_code``; ``reason`` says it in words)."""

    TOO_FEW_MATCHES = "too_few_matches"
    ONE_POINT = "one_point"
    ON_A_LINE = "on_a_line"
    CHANCE = "no_better_than_chance"
    NO_MODEL = "no_model"


@dataclass
class Analysis:
    status: Status  # compares equal to "ok" / "degenerate"
    reason: str | None
    coordinates: Coordinates
    sigma: float  # noise level, internal units
    selected: Candidate | None
    ranking: list[Candidate]
    input: dict
    parameters: dict = field(default_factory=dict)
    h_vs_f: dict | None = None  # the choice between the best H and the best F
    x1: np.ndarray | None = None  # the matches, pixels
    x2: np.ndarray | None = None
    why: str | None = None  # why the selected form was selected
    distortion: dict | None = None  # the lens distortion test and, if adopted, its model
    reason_code: Reason | None = None  # why it is degenerate, as a code

    @property
    def form(self) -> catalog.Form | None:
        return catalog.form(self.selected.form) if self.selected else None

    def undistort_px(self, x: np.ndarray, view: int = 1) -> np.ndarray:
        """Pixel points of ``view`` (1 or 2) in the frame of :meth:`matrix_px`: undistorted by
        the adopted lens model (:attr:`distortion`), unchanged where none was adopted."""
        x = np.asarray(x, dtype=float)
        lam = (self.distortion or {}).get("lambda_per_px2")
        if not lam:
            return x
        c = np.array(self.coordinates.origin if view == 1 else self.coordinates.second_origin)
        return c + undistort(x - c, lam)

    def transfer_px(self, x: np.ndarray) -> np.ndarray:
        """First-view pixels mapped into the second view by the selected homography, through
        the adopted lens model where there is one (undistorted, mapped, distorted again)."""
        if self.selected is None or self.selected.kind != "H":
            raise ValueError("transfer_px needs a selected homography")
        p = np.c_[self.undistort_px(x, 1), np.ones(len(x))] @ self.matrix_px().T
        p = p[:, :2] / p[:, 2:]
        lam = (self.distortion or {}).get("lambda_per_px2")
        if not lam:
            return p
        c = np.array(self.coordinates.second_origin)
        return c + distort(p - c, lam)

    def matrix_px(self, cand: Candidate | None = None) -> np.ndarray:
        c = cand or self.selected
        if c.kind == "H":
            return self.coordinates.homography_to_pixels(c.M)
        return self.coordinates.fundamental_to_pixels(c.M)

    def _summary(self, c: Candidate) -> dict:
        inl = c.inliers(self.sigma)
        rms = None
        if inl.any():
            rms = float(np.sqrt(np.mean(c.residuals[inl]))) * self.coordinates.scale
        return {
            "form": c.form,
            "kind": c.kind,
            "dof": c.dof,
            "criterion": round(c.criterion, 4),
            "rms_px": None if rms is None else round(rms, 4),
            "inliers": int(inl.sum()),
        }

    def to_dict(self) -> dict:
        sel = None
        if self.selected is not None:
            c, f = self.selected, self.form
            sel = {
                **self._summary(c),
                "pattern": list(f.pattern),
                "matrix": printable(c.M),
                "matrix_px": printable(self.matrix_px()),
                "cases": _cases(f),
                "description": f.description,
            }
            if f.also:
                sel["also"] = f.also
            sel["criterion_name"] = self.input["criterion"]
            sel["why"] = self.why
        return _finite(
            {
                "status": str(self.status),
                "reason": self.reason,
                "reason_code": None if self.reason_code is None else str(self.reason_code),
                "selected": sel,
                "parameters": self.parameters,
                "ranking": [self._summary(c) for c in self.ranking[:RANKING_SIZE]],
                "h_vs_f": self.h_vs_f,
                "distortion": self.distortion,
                "noise_px": round(self.sigma * self.coordinates.scale, 4),
                "coordinates": self.coordinates.to_dict(),
                "input": self.input,
            }
        )


def _finite(obj):
    """JSON-safe: infinite or NaN numbers (undetermined standard errors) become None."""
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def _cases(f: catalog.Form) -> list[str]:
    text = f.cases or f.paper_cases
    return [t.strip() for t in text.split("⊕")] if text else []


#: The smallest inlier threshold taken (px): far below any keypoint's precision, far above the
#: float resolution of pixel coordinates (a threshold of 1e-300 px underflowed the noise fit).
MIN_THRESHOLD_PX = 1e-6


def _pixels(name: str, v, lo: float) -> float:
    """A number of pixels as a Python float (a numpy float16 or longdouble is not one the
    compiled kernels take), at least ``lo`` (0 allowed only when ``lo`` is 0)."""
    f = real_number(v)
    if f is None or f < lo or (lo > 0 and f <= 0):
        at_least = f"at least {lo:g}" if lo > 0 else "non-negative"
        raise InvalidInputError(f"{name} must be a finite number of pixels, {at_least}; got {v!r}")
    return f


def _real_array(x, name: str) -> np.ndarray:
    """``x`` as a float array; real numbers only (not complex, text or booleans), rows of
    equal length, each within a float's range."""
    try:
        a = np.asarray(x)
    except ValueError:  # ragged nested lists
        raise InvalidInputError(
            f"{name} must be an (N, 2) array of pixels; its rows differ in length"
        ) from None
    if a.dtype.kind in "iuf":
        out = a.astype(float)
        if a.dtype.kind == "f" or np.isfinite(out).all():
            return out
        raise InvalidInputError(f"{name} holds integers too large for pixels")
    if a.dtype.kind == "O":  # e.g. nested lists of mixed types, or integers beyond 64 bits
        try:
            return np.asarray(x, dtype=float)
        except OverflowError:
            raise InvalidInputError(f"{name} holds integers too large for pixels") from None
        except (TypeError, ValueError):
            pass
    raise InvalidInputError(f"{name} must hold real numbers (pixels), got {a.dtype} values")


def _validate(x1, x2, image_size, focal, principal_point, fov_deg=(1.0, 120.0)):
    x1 = _real_array(x1, "x1")
    x2 = _real_array(x2, "x2")
    if x1.ndim != 2 or x1.shape[1] != 2 or x2.shape != x1.shape:
        raise InvalidInputError(
            f"x1 and x2 must both have shape (N, 2); got {x1.shape} and {x2.shape}"
        )
    if not (np.isfinite(x1).all() and np.isfinite(x2).all()):
        bad = int((~np.isfinite(x1)).any(axis=1).sum() + (~np.isfinite(x2)).any(axis=1).sum())
        raise InvalidInputError(f"matches contain NaN or infinite values ({bad} rows); remove them")
    if len(x1) < MIN_MATCHES:
        raise TooFewMatchesError(
            f"got {len(x1)} matches; at least {MIN_MATCHES} are needed to estimate any form"
        )
    sizes = _per_view(image_size, "image_size", "(width, height)")
    for w, h in sizes:
        if not (np.isfinite([w, h]).all() and w > 0 and h > 0):
            raise InvalidInputError(f"image_size must be positive, got {image_size}")
    if focal is not None:
        f = real_number(focal)
        if f is None or f <= 0:
            raise InvalidInputError(f"focal must be a positive number of pixels, got {focal!r}")
        focal = f
        lo, hi = fov_deg
        w = sizes[0][0]
        fov = float(np.degrees(2 * np.arctan(w / (2 * focal))))
        if not lo <= fov <= hi:
            raise InvalidInputError(
                f"focal {focal:g} px gives a {w:g} px wide image a field of view of {fov:.3g} "
                f"degrees, outside a pinhole camera's {lo:g} to {hi:g} "
                "(PlausibilityOptions.fov_deg): check that the focal is in pixels"
            )
    for x, (w, h) in zip((x1, x2), sizes):
        outside = float(np.mean(far_outside(x, w, h)))
        if outside > 0.5:
            raise InvalidInputError(
                f"{100 * outside:.0f} % of the matches lie more than an image size outside the "
                f"{w:g} x {h:g} image: check image_size, and that the matches are in pixels"
            )
    pps = (None, None)
    if principal_point is not None:
        pps = _per_view(principal_point, "principal_point", "(cx, cy)")
        for (cx, cy), (w, h) in zip(pps, sizes):
            if far_outside((cx, cy), w, h):
                raise InvalidInputError(
                    f"principal_point ({cx:g}, {cy:g}) lies more than an image size outside "
                    f"the {w:g} x {h:g} image: give it in pixels of the image"
                )
        if sizes[0] != sizes[1] and pps[0] == pps[1] and np.ndim(principal_point) == 1:
            raise InvalidInputError(
                "the images differ in size: give principal_point for each view, "
                "((cx1, cy1), (cx2, cy2))"
            )
    return x1, x2, sizes, focal, pps


def far_outside(x, w: float, h: float) -> np.ndarray:
    """Which points (..., 2) lie more than an image size outside the w x h image: matches or a
    principal point there are not in that image's pixels."""
    x = np.asarray(x, dtype=float)
    return (x[..., 0] < -w) | (x[..., 0] > 2 * w) | (x[..., 1] < -h) | (x[..., 1] > 2 * h)


def _per_view(value, name: str, form: str) -> tuple[tuple[float, float], tuple[float, float]]:
    """(a, b) for both views, or ((a1, b1), (a2, b2)) for each: as two float pairs."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        v = np.zeros(0)
    if v.shape == (2,):
        v = np.stack([v, v])
    if v.shape != (2, 2) or not np.isfinite(v).all():
        raise InvalidInputError(
            f"{name} must be {form}, or one for each view ({form}, {form}); got {value!r}"
        )
    return (float(v[0, 0]), float(v[0, 1])), (float(v[1, 0]), float(v[1, 1]))


def _unique_matches(x1: np.ndarray, x2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The matches with exact repeats removed (first occurrences, in order). A repeated match
    (a keypoint detected twice with two orientations, a pair listed twice) is one observation:
    counted twice it doubles its weight in every criterion, and a model through a few repeated
    matches fits them exactly, which no noise level can describe."""
    rows = np.hstack([x1, x2])
    order = np.lexsort(rows.T[::-1])  # stable: equal rows keep their order
    r = rows[order]
    first = np.r_[True, (r[1:] != r[:-1]).any(axis=1)]
    if first.all():
        return x1, x2
    keep = np.sort(order[first])
    return x1[keep], x2[keep]


def _shared_points(x1: np.ndarray, x2: np.ndarray) -> dict | None:
    """How many matches share their point in one view with another match, and the largest
    number on one point (None if none do). Of a point matched to several, at most one match is
    right; a model through that point (a homography onto it, an F with its epipole there)
    explains all of them, which the minimal samples guard against
    (:func:`.estimation.kernels.minimal._degenerate_sample`)."""
    from .estimation.robust import point_ids

    shared = np.zeros(len(x1), bool)
    largest = 1
    for x in (x1, x2):
        inv, counts = point_ids(x)
        shared |= counts[inv] > 1
        largest = max(largest, int(counts.max(initial=1)))
    if not shared.any():
        return None
    return {"matches": int(shared.sum()), "largest_group": largest}


def _frozen(x: np.ndarray) -> np.ndarray:
    """The analysis's matches are read-only: the kernels' packed copy of them is then made
    once (:func:`.estimation.geometry.packed`)."""
    x.flags.writeable = False
    return x


def _undistorted(a: np.ndarray, b: np.ndarray, lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Both views' matches undistorted by the division model ``lam``, read-only."""
    return _frozen(undistort(a, lam)), _frozen(undistort(b, lam))


def _degeneracy(x1: np.ndarray, x2: np.ndarray, scale: float) -> tuple[Reason, str] | None:
    """Data that no form can be selected from: (the code, the reason in words), or None."""
    n = len(x1)
    if n < RELIABLE_MATCHES:
        return Reason.TOO_FEW_MATCHES, (f"too few matches ({n}) for a reliable selection "
                                        f"(at least {RELIABLE_MATCHES})")  # fmt: skip
    for name, x in (("first", x1), ("second", x2)):
        c = x - x.mean(axis=0)
        s = np.linalg.svd(c, compute_uv=False) / np.sqrt(n)
        if s[0] < 1e-6 * scale:
            return Reason.ONE_POINT, f"all matches are at one point in the {name} image"
        if s[1] < 1e-3 * s[0]:
            return Reason.ON_A_LINE, f"all matches lie on a line in the {name} image"
    return None


def _arguments(seed, criterion, threshold_px, min_noise_px, options):
    """The arguments :func:`analyze` and :func:`estimate_lens` share, checked: (seed,
    criterion, threshold_px, min_noise_px, options), with their defaults filled in."""
    s = whole_number(seed)  # a numpy integer is neither JSON nor safe from overflow in seed + 1
    if s is None or s < 0:
        raise InvalidInputError(f"seed must be a non-negative integer, got {seed!r}")
    threshold_px = _pixels("threshold_px", threshold_px, MIN_THRESHOLD_PX)
    min_noise_px = _pixels("min_noise_px", min_noise_px, 0.0)
    if options is None:
        options = DEFAULT
    elif not isinstance(options, AnalyzeOptions):
        raise InvalidInputError(f"options must be an AnalyzeOptions, got {type(options).__name__}")
    options.check()
    criterion = criterion or DEFAULT_CRITERION
    if not isinstance(criterion, str) or criterion not in CRITERIA:
        raise InvalidInputError(f"unknown criterion {criterion!r}; choose from {sorted(CRITERIA)}")
    return s, criterion, threshold_px, min_noise_px, options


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
            out.parameters = backtrack(out, a, b, seed, ref, options, lens=lens)
            _case_breaks_the_tie(out)
        return out
    except NoModelError as e:
        return Analysis(Status.DEGENERATE, str(e), coords, 0.0, None, [], inp, x1=x1, x2=x2,
                        reason_code=Reason.NO_MODEL)  # fmt: skip


def _case_breaks_the_tie(an: Analysis) -> None:
    """Where the reported case is one of another form that the data cannot tell from the
    selected one (a runner-up or the general form, backtracked because the selected form's
    cases do not explain the matches), that form is selected: the case's evidence breaks the
    tie, and the form, its description and its case then agree. The ranking's first and
    ``why`` say so."""
    cf = an.parameters.get("case_form")
    sel = an.selected
    if not cf or sel is None or cf == sel.form:
        return
    if cf not in an.parameters.get("forms_backtracked", []):
        return  # the constant-focal sibling of the selected form's case: the same motion
    alt = next((c for c in an.ranking if c.form == cf), None)
    if alt is None:
        return
    an.ranking = [alt] + [c for c in an.ranking if c is not alt]
    an.selected = alt
    an.why = (f"the data hardly tell it from {sel.form} ({sel.criterion:.4f}), none of whose "
              "cases explains the matches; its case does")  # fmt: skip


def _decide(res: FitResult, a, b, criterion: str, opts: dict, sel: SelectionOptions):
    """Every candidate that can still win gets its final estimate; candidates within noise of
    the best go to the one with fewer dof; then the H-or-F test. Returns the ranking, the
    polished estimates and the H-or-F evidence."""
    ranking, final = _final_estimates(res.candidates, a, b, res.sigma, criterion, sel,
                                      opts["options"])  # fmt: skip
    ranking = prefer_simpler(ranking, lambda c: c.criterion, lambda c: (c.dof, c.criterion),
                             sel.tie)  # fmt: skip
    ranking, h_vs_f = choose_kind(ranking, res.sigma, criterion, res.general, opts["min_sigma"],
                                  sel)  # fmt: skip
    return ranking, final, h_vs_f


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
    """Radial distortion (:mod:`.estimation.distortion`): the general H with a division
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
    undistorted matches still show parallax (:func:`.kinds.parallax`)."""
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


def _final_estimates(
    cands: list[Candidate],
    a,
    b,
    sigma: float,
    criterion: str,
    sel: SelectionOptions,
    robust: RobustOptions,
) -> tuple[list[Candidate], dict[str, Candidate]]:
    """The candidates that can still win polished (:func:`polish`: maximum likelihood on all
    their 99 % inliers, the accurate estimate), all ranked by the criterion. A polish that
    raises the criterion by more than one parameter's penalty (the resolution at which the
    criterion prefers one form to another) is not kept: the estimate it started from stands.
    Within it the polished estimate is kept: the criterion caps residuals at 4 sigma^2, which
    cuts off a seventh of an H's inliers, so its minimiser is fitted to the core of the
    inliers and is less accurate (a roll's form, 0.09 px from the truth polished against 0.14
    px not). "Can still win": the best ``sel.final_per_kind`` of each kind, then, until none
    is left, every candidate whose estimate before polishing is within ``sel.tie`` plus the
    largest gain a
    polish has given of the best, so that no form wins by having been polished while a rival
    was not. Also returns each polished form's final estimate (by form id): the reference its
    cases are held to, fitted as they are (on the 99 % inliers)."""
    cands = sorted(cands, key=lambda c: c.criterion)
    polished: set[int] = set()
    final: dict[str, Candidate] = {}
    tolerance = parameter_penalty(criterion, len(a))
    gain = 0.0
    first = []
    for kind in ("H", "F"):
        first += [i for i, c in enumerate(cands) if c.kind == kind][: sel.final_per_kind]
    todo = first
    while todo and len(polished) < sel.max_polished:
        for i in todo[: sel.max_polished - len(polished)]:
            c = cands[i]
            p = polish(c, bank(c.kind).forms[c.form], a, b, sigma, criterion, options=robust)
            gain = max(gain, c.criterion - p.criterion)
            cands[i] = final[c.form] = p if p.criterion <= c.criterion + tolerance else c
            polished.add(i)
        best = min(c.criterion for c in cands)
        todo = [i for i, c in enumerate(cands)
                if i not in polished and c.criterion < best + gain + sel.tie]  # fmt: skip
    return sorted(cands, key=lambda c: c.criterion), final


def _why_selected(ranking: list[Candidate], h_vs_f: dict | None, tie: float) -> str:
    """Why ranking[0] is the selected form: the lowest criterion, or the rule that put it
    before one with a lower criterion."""
    sel = ranking[0]
    low = min(ranking, key=lambda c: c.criterion)
    if low is sel:
        return "lowest criterion"
    if h_vs_f and h_vs_f["why"] == "planar" and sel.kind == "H":
        return (f"the best F ({h_vs_f['f']}) is a plane's degenerate F: "
                f"{100 * h_vs_f['planar_share']:.0f} % of its inliers are the H's")  # fmt: skip
    if h_vs_f and h_vs_f["why"] == "no parallax" and sel.kind == "H":
        par = h_vs_f["parallax"]
        return (f"the best F ({h_vs_f['f']}) shows no parallax: {par['matches']} matches off "
                f"the H on its epipolar lines, {par['chance']:g} by chance (a plane's "
                "degenerate F)")  # fmt: skip
    return (f"within {tie:g} of the lowest criterion ({low.form}, {low.criterion:.4f}) with "
            f"fewer parameters ({sel.dof} against {low.dof})")  # fmt: skip


def _centre_convention(res: FitResult, x1, x2, a, b, coords: Coordinates, sizes, opts: dict,
                       sel: SelectionOptions):  # fmt: skip
    """The image centre, the default principal point, is ((W - 1) / 2, (H - 1) / 2) where pixel
    centres are integers (OpenCV's keypoints) and (W / 2, H / 2) where pixel corners are (many
    a synthetic generator); with accurate matches the half pixel decides whether a form with
    the principal point known fits. The other centre is tried cheaply (the forms of the best's
    kind re-fitted linearly, no sampling) and adopted if it explains the matches better by
    ``sel.centre_margin`` of a parameter's penalty (re-fits alone move the criterion by a few
    units). Only where the best model is an H: an F's epipole is not located to half a pixel. ``a``,
    ``b``: the matches in ``coords``; returns the fit, its coordinates and matches in them."""
    if not res.candidates or res.candidates[0].kind != "H":
        return res, coords, a, b
    (w, h), (w2, h2) = sizes
    alt = Coordinates((w / 2.0, h / 2.0), coords.scale, coords.focal_given,
                      None if coords.origin2 is None else (w2 / 2.0, h2 / 2.0))  # fmt: skip
    shift = (np.array(alt.origin) - np.array(coords.origin)) / coords.scale
    shift2 = (np.array(alt.second_origin) - np.array(coords.second_origin)) / coords.scale
    a2, b2 = _frozen(alt.to_internal(x1)), _frozen(alt.to_internal2(x2))
    moved = linear_best_moved(res, a2, b2, (shift, shift2), "H", opts["criterion"],
                              opts["options"].shortlist)  # fmt: skip
    margin = sel.centre_margin * parameter_penalty(opts["criterion"], len(x1))
    if moved >= res.linear_best["H"] - margin:
        return res, coords, a, b
    moved_fits = moved_general(res.general, (shift, shift2))
    res2 = fit_forms(a2, b2, np.random.default_rng(0), general=moved_fits, **opts)
    if res2.candidates[0].criterion < res.candidates[0].criterion - margin:
        return res2, alt, a2, b2
    return res, coords, a, b


def analyze_images(
    image1, image2, *, features: str = "sift", min_noise_px: float = FEATURE_MIN_NOISE_PX, **kw
) -> Analysis:
    """Match features between two images (paths) and :func:`analyze` the matches; the image
    sizes come from the images (they may differ: each view's centre is its own default
    principal point), ``Analysis.input["matches"]`` counts the matches."""
    from .io import match_images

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


def _chance(
    a: np.ndarray,
    b: np.ndarray,
    best: Candidate,
    sigma: float,
    seed: int,
    threshold: float,
    sel: SelectionOptions,
    robust: RobustOptions = DEFAULT.robust,
) -> str | None:
    """Is the selection better than chance? Compare with the matches shuffled (pairs broken):
    the general model of the same kind, fitted the same way to re-paired matches (the same
    sampling budget as the analysis's own general fit: with fewer samples the re-paired fit
    finds less than the analysis could, and random matches passed), explains some matches by
    chance; the selected model must explain clearly more."""
    from .estimation.robust import robust_general

    real = int(best.inliers(sigma).sum())
    # the share of random matches that the gate takes by geometry alone: a disc about an H's
    # prediction, a band along an F's line, over the matches' extent; at least a band across
    # its shorter side, onto which a near-singular model collapses it (a 33 px wide strip)
    lo, hi = b.min(axis=0), b.max(axis=0)
    w, h = np.maximum(hi - lo, 1e-12)
    r = np.sqrt(CAP) * sigma
    p = np.pi * r**2 / (w * h) if best.kind == "H" else 2 * r * np.hypot(w, h) / (w * h)
    p = max(p, 2 * r / min(w, h))
    if p >= 0.5:  # the inliers' count cannot show structure: random matches fill the gate
        return (
            f"no form explains the matches better than chance ({best.form}: at the noise level "
            f"found, its gate alone takes {100 * min(p, 1):.0f} % of random matches)"
        )
    if real >= 0.5 * len(a) and 4 * p <= 0.25:
        # re-paired matches never reach a quarter of inliers (the test needs twice as many)
        # where the geometric share, with 4 times of headroom for a model's freedom (a
        # near-singular H's Sampson distance is small for many more), stays under it; in a
        # small image or at a large noise level it does not, and the re-pairing is tested
        return None
    rng = np.random.default_rng(seed + 1)
    m = min(len(a), 300)
    sub = rng.permutation(len(a))[:m]
    lo, hi = robust.hypotheses(best.kind)
    shuffled = robust_general(
        best.kind, a[sub], b[rng.permutation(len(b))[:m]], rng, threshold=threshold,
        max_hypotheses=hi, min_hypotheses=lo, local_optimisations=1,
    )  # fmt: skip
    null = int((shuffled.residuals < CAP * sigma**2).sum()) * len(a) / m
    if real < sel.chance_ratio * null + sel.chance_margin:
        return (
            f"no form explains the matches better than chance ({best.form}: {real} inliers; "
            f"randomly re-paired matches: {null:.0f})"
        )
    return None
