"""The tuned numbers of the analysis, in one place: documented option dataclasses.

As PoseLib's ``RansacOptions`` or COLMAP's ``TwoViewGeometryOptions``: each stage reads its
numbers from its own options, :class:`AnalyzeOptions` combines them, and ``check()`` says what
is wrong with a value before any work. ``analyze(..., options=AnalyzeOptions(...))``; the
benchmarks sweep them with :func:`dataclasses.replace`. The defaults are the values every
figure in ``docs/benchmarks.md`` was measured with; ``docs/estimation.md`` says which rule
each rests on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from .errors import InvalidInputError

__all__ = [
    "AnalyzeOptions",
    "BacktrackOptions",
    "LensOptions",
    "LimitOptions",
    "PlausibilityOptions",
    "RobustOptions",
    "SelectionOptions",
    "TrackingOptions",
    "VideoOptions",
]


def real_number(v) -> float | None:
    """``v`` as a finite float where it is a real number (an int or a float, numpy's too, not a
    bool); None for anything else: text, None, NaN, infinities, an integer beyond a float."""
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        return None
    try:
        f = float(v)
    except OverflowError:
        return None
    return f if math.isfinite(f) else None


def whole_number(v) -> int | None:
    """``v`` as a Python int where it is an integer (an int, numpy's too, not a bool); None
    for anything else."""
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        return None
    return int(v)


def _range(obj, name: str, ok, rule: str) -> None:
    """An option that is a (low, high) tuple of two numbers (ints or floats, not bools) for
    which ``ok(low, high)`` holds, ``rule`` saying what that is."""
    v = getattr(obj, name)
    numbers = (
        isinstance(v, tuple)
        and len(v) == 2
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
    )
    if not numbers or not ok(*v):
        raise InvalidInputError(
            f"{type(obj).__name__}.{name} must be two numbers (low, high) {rule}; got {v!r}"
        )


def _positive(obj, *names: str, integer: bool = False, zero: bool = False) -> None:
    for n in names:
        v = getattr(obj, n)
        kind = int if integer else (int, float)
        if not isinstance(v, kind) or real_number(v) is None:
            raise InvalidInputError(
                f"{type(obj).__name__}.{n} must be a finite {'integer' if integer else 'number'},"
                f" got {v!r}"
            )
        if v < 0 or (v == 0 and not zero):
            raise InvalidInputError(
                f"{type(obj).__name__}.{n} must be {'>= 0' if zero else '> 0'}, got {v!r}"
            )


@dataclass(frozen=True)
class BacktrackOptions:
    """From the selected form to its cases (:func:`motionforms.interpretation.interpret`)."""

    #: The simplest parameterisations of a form fitted first.
    simplest: int = 8
    #: A form of more cases than this (the general F: 87 000) keeps only its simplest ones as
    #: candidates (whole parameterisations).
    max_candidate_cases: int = 2000
    #: Random starts of the fit of a parameterisation to the form's estimate, at most; they
    #: stop once ``agreeing_starts`` of them have ended at the same lowest cost (within 1e-6 of
    #: it: the basin found again), or one has reached the form's estimate.
    starts: int = 6
    agreeing_starts: int = 2
    #: Half the squared distance between unit-norm matrices below which a start has reached
    #: the form's estimate (whose own noise is about 1e-4 per entry): no other start needed.
    algebraic_tol: float = 1e-6
    #: Levenberg-Marquardt steps, per parameter plus one: of a parameterisation's fit to the
    #: form's estimate from each start (``screen_steps``), of its fit from there to the
    #: linearised data (``linearised_steps``), and of a case's fit to the matches
    #: (``fit_steps``), as Ceres' ``max_num_iterations``. A parameterisation whose best fit
    #: lies at infinity (a case that becomes another in a limit: the focal growing towards an
    #: affine camera) crawls towards it at a percent of its cost a step for hundreds of steps;
    #: at 50, 30 and 100 these crawls took a third of the slowest analyses' time, and 15, 15
    #: and 30 recover the same cases with the same standard errors (docs/benchmarks.md).
    screen_steps: int = 15
    linearised_steps: int = 15
    fit_steps: int = 30
    #: Common camera models tried when none of the simplest parameterisations explains.
    max_common: int = 16
    #: A parameterisation is fitted in full only if its fit to the linearised data comes
    #: within this many parameter penalties (ln 4n for GRIC) of the form's.
    screen_margin: float = 4.0
    #: A case is refitted without the form's inliers it cannot explain if they are at most
    #: this share of them: outliers the form's extra freedom absorbed (more: it does not fit).
    max_regated: float = 0.05
    #: Such a match lies beyond ``gross`` times the 99 % gate (4.5 sigma for F), where no
    #: Gaussian inlier of the case is (p < 1e-5).
    gross: float = 3.0
    #: Where the form's residuals are heavy-tailed (a Student t chosen: real matches), the
    #: cases are fitted to the matches within this chi-square quantile of the form's final
    #: estimate (its squared Sampson distance over sigma^2); where they are Gaussian, by the
    #: mixture's maximum likelihood (``RobustOptions.min_inlier_weight``). A gate drops the
    #: inliers farthest from the form's less accurate estimate, and so pulls a case of few
    #: parameters towards the form; on the real rig's heavy-tailed matches 0.999 lost two
    #: cases (one within 0.3 degree of the calibration) over seeds 0-3, so 0.99 is kept
    #: (docs/benchmarks.md).
    case_gate: float = 0.99
    #: A match that alone carries more than this leverage in some direction (inliers have
    #: about k / n) is dropped and the case refitted.
    max_leverage: float = 0.5
    #: A screened parameterisation between one and this many screening margins above the form
    #: is refitted on ``subsets`` random thirds of the inliers (one outlier missed: p = 0.2).
    subset_range: float = 10.0
    subsets: int = 4
    #: At most this many parameterisations screened, and this many fitted, for one form.
    max_screen: int = 96
    max_fits: int = 24
    #: A fitted general axis whose largest component is this many times its normalised one is
    #: refitted normalised on the largest (ill-conditioned otherwise: angle 1e-5, axis 1e4).
    renormalise: float = 2.0
    #: The general form is backtracked too when the selected one is at most this many
    #: parameters short of it and the data hardly tell them apart.
    alternative_short: int = 2
    #: At most this many runners-up are backtracked when the selected form's cases do not
    #: explain the matches.
    runners_up: int = 2

    def check(self) -> BacktrackOptions:
        _positive(self, "simplest", "max_candidate_cases", "starts", "agreeing_starts",
                  "max_common", "screen_steps", "linearised_steps", "fit_steps",
                  "max_screen", "max_fits", integer=True)  # fmt: skip
        _positive(self, "subsets", "alternative_short", "runners_up", integer=True, zero=True)
        _positive(self, "algebraic_tol", "screen_margin", "gross", "subset_range", "renormalise",
                  "case_gate")  # fmt: skip
        _positive(self, "max_regated", "max_leverage", zero=True)
        if not 0 < self.case_gate < 1:
            raise InvalidInputError(
                f"BacktrackOptions.case_gate must be in (0, 1), got {self.case_gate!r}"
            )
        if self.max_regated >= 1 or self.max_leverage > 1:
            raise InvalidInputError(
                "BacktrackOptions.max_regated must be < 1 and max_leverage <= 1"
            )
        return self


@dataclass(frozen=True)
class PlausibilityOptions:
    """What a reported case's physical parameters must be for a real camera."""

    #: The horizontal field of view (degrees) of a rectilinear lens, which the pinhole model
    #: describes: from a long telephoto's (about 1 degree: 57 image widths of focal) to an
    #: ultra-wide's (120 degrees: 0.29 image widths); wider lenses are fisheyes, not pinhole
    #: cameras. A determined focal length outside this range is not a camera's.
    fov_deg: tuple[float, float] = (1.0, 120.0)
    #: A recovered principal point more than this share of the image size from the centre is
    #: not a camera's: lenses are centred on their sensor to a few per cent, and a crop that
    #: moved the centre further is not what a user analyses as a video frame.
    centre: float = 0.2
    #: Where a case takes the principal point as the image centre and the user gave none, the
    #: real point's standard deviation about it, a share of the image's width and height on
    #: each axis: lenses are centred on their sensors to a few per cent (the stereo rig's
    #: cameras: 16 px of 640 and 1-3 px of 480). Its share of each quantity's uncertainty is
    #: reported (``std_centre``); a quantity it leaves without information is not determined
    #: (:func:`motionforms.interpretation.backtrack.centre_error`). 0: not counted.
    centre_std: float = 0.02
    #: A determined skew beyond this share of the focal length (of the image size where the
    #: focal is not determined) is not a camera's (real pixels are square to a part in 1000).
    skew: float = 0.1
    #: The pixel aspect ratio alpha_u / alpha_v of a camera: square pixels (1) for nearly every
    #: sensor; video formats' non-square pixels (DV NTSC 0.91, PAL 1.09, anamorphic 16:9 up to
    #: 1.46) and a 2x anamorphic lens stay within (0.5, 2).
    aspect: tuple[float, float] = (0.5, 2.0)
    #: Where the user gave the focal, a case's own estimate of one constant focal more than
    #: this many standard errors from it contradicts the user (a case with a free focal 4
    #: times the given one had absorbed the lens error of the stereo rig's pairs 06 and 08).
    given_focal_z: float = 3.0
    #: The given focal's own standard error, a share of it, combined with the estimate's in
    #: that test: a focal a user knows is known to a per cent or two (the rig's calibrations
    #: give 534.8 to 542.3 px for one lens), and a lens model's error, not in the estimate's
    #: standard error when the case is judged, moves a focal by as much (a synthetic pan
    #: through a lens: 614.7 +- 1.1 px for a true 600).
    given_focal_std: float = 0.02
    #: The same for the first view's own focal where a case has one per view (a zoom's): the
    #: user's focal is the first image's at least (the rig's pair 08 with its focal given, a
    #: two-focal case of 3446 +- 558 px and 13 degrees for 534.8 and 1). A video's key pairs
    #: carry the frame-0 focal to first views that may have zoomed, and do not judge it.
    given_focal_first_view: bool = True

    def check(self) -> PlausibilityOptions:
        _range(
            self, "fov_deg", lambda lo, hi: 0 < lo < hi < 180, "of degrees, 0 < low < high < 180"
        )
        _range(self, "aspect", lambda lo, hi: 0 < lo <= 1 <= hi, "with 0 < low <= 1 <= high")
        _positive(self, "centre", "skew", "given_focal_z")
        _positive(self, "given_focal_std", "centre_std", zero=True)
        if not isinstance(self.given_focal_first_view, bool):
            raise InvalidInputError(
                "PlausibilityOptions.given_focal_first_view must be True or False, got "
                f"{self.given_focal_first_view!r}"
            )
        return self


@dataclass(frozen=True)
class SelectionOptions:
    """H or F, and the decision between forms (:mod:`motionforms.selection`, ``analysis``)."""

    #: Criterion differences within this are ties, which the simpler form (fewer dof) takes.
    tie: float = 1.0
    #: An F whose inliers are this share within the best H's 99 % gate is a plane's degenerate
    #: F whatever its parallax (COLMAP's ``max_H_inlier_ratio``; the chance model of the
    #: parallax test takes the direction of an H's error as random, which a strong change of
    #: viewpoint makes it not: the graffiti wall's matches are 3.1 standard deviations above),
    #: unless the F beats the H by more than a parameter's penalty (it explains clearly more).
    planar_share: float = 0.8
    #: Parallax is significant when the matches that the F explains and the H does not exceed
    #: what chance puts in the F's band by this many standard deviations (one-sided 99.9 %).
    parallax_z: float = 3.0
    #: Under the plane hypothesis the H's noise level is the matches' own, which the F's bounds
    #: from below; heavy tails and lens distortion widen an H's more (up to 2.9 times on the
    #: real CMP homography pairs), parallax without bound (13 px on exact matches of a general
    #: motion). The test takes the H's level up to this many times the F's.
    noise_ratio: float = 3.0
    #: Candidates of each kind given their final estimate first (the best by the criterion
    #: after the refinement of the fit); then any other that could still catch up (within
    #: ``tie`` plus the largest gain a polish has given of the best). The best of each kind
    #: alone (1; it had been 3): the same identification (97.05 %), CMP matches' right kinds
    #: (23.2 over seeds 0-4) and rig; median error over MAGSAC's lower at each of the five
    #: seeds (1.066-1.120, against 1.096-1.141); 1-7 ms less an analysis (docs/benchmarks.md).
    final_per_kind: int = 1
    #: At most this many candidates are polished (each costs 0.5-1 ms at 1000 matches): where
    #: dozens of forms are tied (rectified stereo: 30 within 1 of F1, which nest in each
    #: other), the rest keep their refined estimates.
    max_polished: int = 12
    #: The other image-centre convention must win by this share of one parameter's penalty:
    #: on scenes made with it, a roll or a zoom wins by 7-14 (n = 600); on scenes made with the
    #: default centre, re-fitting alone gave up to 4.
    centre_margin: float = 0.75
    #: The best model must have this many times more inliers than the same estimator finds in
    #: randomly re-paired matches, plus ``chance_margin`` matches (both counted beyond the
    #: kind's minimal sample, whose matches any data give).
    chance_ratio: float = 2.0
    chance_margin: int = 5

    def check(self) -> SelectionOptions:
        _positive(self, "tie", "parallax_z", "noise_ratio", "centre_margin", "chance_ratio")
        _positive(self, "final_per_kind", "max_polished", integer=True)
        _positive(self, "chance_margin", integer=True, zero=True)
        _positive(self, "planar_share")
        if not 0 < self.planar_share <= 1:
            raise InvalidInputError(
                f"SelectionOptions.planar_share must be in (0, 1], got {self.planar_share!r}"
            )
        return self


@dataclass(frozen=True)
class RobustOptions:
    """The robust fits of the general H and F and of every form (:mod:`motionforms.estimation`).

    The threshold and the noise floor are arguments of ``analyze`` (``threshold_px``,
    ``min_noise_px``), not options: a user sets them for their data."""

    #: Hypotheses drawn at least and at most, for H and for F (the stopping rule decides in
    #: between, from the inlier ratio).
    min_hypotheses: tuple[int, int] = (32, 128)
    max_hypotheses: tuple[int, int] = (4096, 20000)
    #: The H's sampling stops no later than for an inlier ratio of this share of the F's: the
    #: smallest plane the analysis uses, the dominant plane from which the plane-and-parallax
    #: step recovers an F (it takes an H holding half of the F's inliers). At 0.75 a real
    #: plane holding 72 % of the F's inliers (the CMP pair BostonLib) was missed: the general
    #: H had a noise level of 38 px.
    h_ratio_of_f: float = 0.5
    #: Forms refined per kind after the linear fits, by their linear criterion.
    shortlist: int = 40
    #: The refinement of a form uses at most this many inliers (spread over them).
    refine_points: int = 400
    #: LO-RANSAC's inner sampling: this many subsets of ``inner_size`` minimal samples' matches.
    inner_subsets: int = 4
    inner_size: int = 7
    #: LO-RANSAC's local optimisation is run from this many of the best sampled hypotheses
    #: of each general fit, and the best outcome kept (a lower truncated cost, never a higher
    #: one). 3 fits the CMP kusvod2 F pairs better, but moves the pairs at the boundary of
    #: the H-or-F choice and the stereo rig's forms; 1 is kept (docs/benchmarks.md).
    local_optimisations: int = 1
    #: Heavy tails in a final estimate: rounds of reweighting by a Student t whose degrees of
    #: freedom the residuals choose by maximum likelihood (Gaussian among them: then none), on
    #: the matches within ``BacktrackOptions.gross`` (3) times the 99 % gate (0: no
    #: reweighting). The CMP matches choose nu of 2 to 20: their errors at the validation
    #: points fall by 8 % in the median over the pairs (docs/benchmarks.md).
    tail_rounds: int = 3
    #: Levenberg-Marquardt steps of each reweighting round (from the polished estimate, which
    #: the weights move little).
    tail_steps: int = 5
    #: Where the residuals are Gaussian (no t chosen), a final estimate and its cases are
    #: instead the maximum-likelihood fit of the Gaussian-and-uniform mixture fitted to the
    #: residuals (:func:`..estimation.noise.mixture_scale`): each match weighted by its
    #: probability of being an inlier (:func:`..estimation.noise.inlier_posterior`), those
    #: above ``min_inlier_weight`` taken (the weight falls from 1 to 0 within about a sigma),
    #: with ``mixture_steps`` Levenberg-Marquardt steps for a form from its gated estimate
    #: (0: the 99 % gate's least squares kept; 3 gave the same accuracy figures, and one form
    #: and one case fewer in bench/backtracking.py). The 99 % gate had cut 1 % of the inliers,
    #: those farthest from the estimate: the cases' rms errors came 1-3 % closer to the bound
    #: in the accuracy scenarios, and 5 more forms are identified exactly (docs/benchmarks.md).
    mixture_steps: int = 10
    min_inlier_weight: float = 0.01

    def hypotheses(self, kind: str) -> tuple[int, int]:
        i = 0 if kind == "H" else 1
        return self.min_hypotheses[i], self.max_hypotheses[i]

    def check(self) -> RobustOptions:
        for name in ("min_hypotheses", "max_hypotheses"):
            v = getattr(self, name)
            if (not isinstance(v, tuple) or len(v) != 2
                    or not all(isinstance(x, int) and not isinstance(x, bool) and x > 0
                               for x in v)):  # fmt: skip
                raise InvalidInputError(
                    f"RobustOptions.{name} must be two positive integers (H, F), got {v!r}"
                )
        if any(lo > hi for lo, hi in zip(self.min_hypotheses, self.max_hypotheses)):
            raise InvalidInputError("RobustOptions.min_hypotheses exceed max_hypotheses")
        _positive(self, "h_ratio_of_f")
        _positive(self, "shortlist", "refine_points", "inner_subsets", "inner_size", "tail_steps",
                  "local_optimisations", integer=True)  # fmt: skip
        _positive(self, "tail_rounds", "mixture_steps", integer=True, zero=True)
        _positive(self, "min_inlier_weight")
        if not self.min_inlier_weight < 1:
            raise InvalidInputError(
                f"RobustOptions.min_inlier_weight must be in (0, 1), got {self.min_inlier_weight!r}"
            )
        return self


#: Where the lens is searched through the forms (:attr:`LensOptions.search`).
LENS_SEARCH = ("images", "always", "never")


@dataclass(frozen=True)
class LensOptions:
    """The radial distortion tests: a division model with the general H, with the general F
    where the decision is an F, and searched through the forms (``search``)."""

    #: The lens is tested on at most this many of the general H's (or F's) inliers (spread over
    #: them); a lens that is kept is fitted again on all of them.
    points: int = 150
    #: The F's test needs this many inliers: 8 parameters (7 of an F of rank 2, lambda) and
    #: enough matches beyond them for the criterion to judge one parameter more.
    min_f_inliers: int = 30
    #: The F's test on at most this many of its inliers: a radial F's parameter is weaker than
    #: a plane's (the epipolar constraint sees one component of each match's error), so it takes
    #: more of them; at 0.5 ms per 300 matches it is cheap.
    f_points: int = 600
    #: |lambda| is searched within this bound (internal units, where the image corner is at
    #: about 0.7): a corner moved by a quarter of its radius, more than any lens the pinhole
    #: model can describe at all. It bounds the search; the criterion decides.
    max_lambda: float = 0.5
    #: The lens searched through the forms (``analysis.lens._lens_search``), where the decision is
    #: an F: a general F bends its epipolar lines to a lens that a form of few parameters
    #: cannot follow (the stereo rig: its radial test takes a quarter of the lens). Every form
    #: is fitted to the matches undistorted by each lambda of ``search_corners`` (lambda r^2
    #: at the image corner: -0.08 takes the corner out by 1 / 0.92), the best lambda's best
    #: form refined over the interval between its neighbours in ``search_steps`` golden-section
    #: steps; adopted where it pays its parameter beyond a tie. ``"images"``: for image pairs
    #: (``analyze_images``, whose feature detection costs far more than the 9 fits) and not
    #: for matches (a video's tracks); ``"always"``; ``"never"``.
    search: str = "images"
    search_corners: tuple[float, ...] = (-0.24, -0.2, -0.16, -0.12, -0.08, -0.04, 0.04, 0.08)
    #: Golden-section steps of the best form's lambda (each a refinement of one form).
    search_steps: int = 8

    def check(self) -> LensOptions:
        _positive(self, "points", "min_f_inliers", "f_points", "search_steps", integer=True)
        _positive(self, "max_lambda")
        if not isinstance(self.search, str) or self.search not in LENS_SEARCH:
            raise InvalidInputError(
                f"LensOptions.search must be one of {', '.join(LENS_SEARCH)}, got {self.search!r}"
            )
        c = self.search_corners
        if (not isinstance(c, tuple) or len(c) < 3
                or any(real_number(x) is None or not -1 < x < 1 or x == 0 for x in c)
                or len(set(c)) < len(c)):  # fmt: skip
            raise InvalidInputError(
                "LensOptions.search_corners must be a tuple of at least 3 distinct non-zero "
                f"numbers in (-1, 1), got {c!r}"
            )
        return self


@dataclass(frozen=True)
class LimitOptions:
    """Sizes refused (or reduced) before any work, so that no single input takes the machine:
    each bound comes from a measured cost (``docs/benchmarks.md``, "Hostile input") and may be
    raised for a larger machine. A size over a bound is a
    :class:`~motionforms.errors.LimitExceededError` that names the option."""

    #: Matches one analysis takes: its memory grows by about 1.6 kB a match (a peak of 1 GB at
    #: 5 x 10^5, 1.7 to 2.0 GB at 10^6: ``bench/limits.py``); SIFT pairs give 10^3 to 10^4.
    max_matches: int = 500_000
    #: Pixels of one image or video frame, read from the file's header before it is decoded
    #: (a 70 kB PNG may decode to 8000 x 8000).
    max_pixels: int = 100_000_000
    #: Features are detected on at most this many pixels: a larger image is reduced (area
    #: averaging) for the detection and its keypoints mapped back to full resolution. OpenCV's
    #: SIFT takes about 230 bytes a pixel (0.96 GB at 4 MP, 1.41 GB at 6 MP: an 8000 x 8000
    #: pair reduced to 6 MP peaked at 1.76 GB, too near 2 GB); COLMAP likewise reduces images
    #: to 3200 px a side.
    feature_pixels: int = 4_000_000

    def check(self) -> LimitOptions:
        _positive(self, "max_matches", "max_pixels", "feature_pixels", integer=True)
        return self


@dataclass(frozen=True)
class AnalyzeOptions:
    """Every option of :func:`motionforms.analyze`, by stage."""

    backtrack: BacktrackOptions = field(default_factory=BacktrackOptions)
    plausibility: PlausibilityOptions = field(default_factory=PlausibilityOptions)
    selection: SelectionOptions = field(default_factory=SelectionOptions)
    robust: RobustOptions = field(default_factory=RobustOptions)
    lens: LensOptions = field(default_factory=LensOptions)
    limits: LimitOptions = field(default_factory=LimitOptions)

    def check(self) -> AnalyzeOptions:
        for f in fields(self):
            part = getattr(self, f.name)
            if not isinstance(part, f.default_factory):
                raise InvalidInputError(
                    f"AnalyzeOptions.{f.name} must be a {f.default_factory.__name__}, got "
                    f"{type(part).__name__}"
                )
            part.check()
        return self


DEFAULT = AnalyzeOptions()


@dataclass(frozen=True)
class TrackingOptions:
    """Lucas–Kanade tracks through a video (:mod:`motionforms.video.tracking`)."""

    #: Corners wanted (Shi–Tomasi, ``cv2.goodFeaturesToTrack``) and their quality level.
    corners: int = 800
    quality: float = 0.01
    #: Smallest distance between corners, as a share of the image's larger side.
    min_distance: float = 0.015
    block: int = 7
    #: Lucas–Kanade window (px) and pyramid levels above the image.
    window: int = 21
    levels: int = 3
    #: A track is kept when tracking it back returns within this many pixels (the
    #: forward-backward check; codec noise leaves good tracks under 0.1 px).
    fb_max_px: float = 1.0
    #: New corners are detected when fewer than this share of ``corners`` survive.
    redetect_share: float = 0.7
    #: Drop new corners whose window repeats nearby (:func:`.video.tracking.distinct`): on a
    #: repeated texture (a weave, tiles, windows) Lucas–Kanade can slip by a period, the same
    #: way forward and backward, and the slips read as parallax.
    distinct: bool = True

    def check(self) -> TrackingOptions:
        _positive(self, "corners", "window", "block", integer=True)
        _positive(self, "levels", integer=True, zero=True)
        _positive(self, "quality", "min_distance", "fb_max_px", "redetect_share")
        if not isinstance(self.distinct, bool):
            raise InvalidInputError(
                f"TrackingOptions.distinct must be True or False, got {self.distinct!r}"
            )
        if self.redetect_share > 1:
            raise InvalidInputError(
                f"TrackingOptions.redetect_share must be <= 1, got {self.redetect_share!r}"
            )
        return self


@dataclass(frozen=True)
class VideoOptions:
    """The camera moves of a video (:func:`motionforms.video.analyze_video`)."""

    tracking: TrackingOptions = field(default_factory=TrackingOptions)
    #: Each stage of the key pairs' analysis (the papers' forms, selection and cases).
    analysis: AnalyzeOptions = field(default_factory=AnalyzeOptions)
    #: A component of the motion is named when its rate is this many standard errors from 0.
    significance: float = 3.0
    #: A key pair spans frames that still share this share of the first key frame's tracks.
    key_shared: float = 0.5
    #: Where key pairs read as homographies (turns, zooms) adopt a lens, the whole clip is
    #: read again through it (the camera's: a translation cannot tell it from its parallax).
    clip_lens: bool = True
    #: Tracks a pair needs for its motion to be fitted.
    min_tracks: int = 12
    #: A phase's focal estimate is used when its relative standard error is below this.
    focal_rel_std: float = 0.1
    #: 2-point samples of the LMedS start of each pair's rotation fit.
    samples: int = 200
    #: The stream ends after this many unreadable frames in a row (a header may claim
    #: billions of frames of which a few exist: each is tried and fails).
    max_unreadable: int = 50
    #: Measure again a key pair whose parallax is beyond chance but whose criterion keeps
    #: the H (:func:`motionforms.video.tracking.remeasure`: the chained tracks' drift under
    #: a zoom or a roll reads as parallax); the frames are kept, JPEG-compressed at
    #: ``frame_quality`` (about 100 kB a 640 x 448 frame), for it, up to ``frame_memory_mb``
    #: (some 10 000 such frames, 6 minutes at 25 fps; later key pairs are not measured again).
    remeasure: bool = True
    frame_quality: int = 95
    frame_memory_mb: float = 1024.0

    def check(self) -> VideoOptions:
        if not isinstance(self.tracking, TrackingOptions):
            raise InvalidInputError("VideoOptions.tracking must be a TrackingOptions")
        if not isinstance(self.analysis, AnalyzeOptions):
            raise InvalidInputError("VideoOptions.analysis must be an AnalyzeOptions")
        self.tracking.check()
        self.analysis.check()
        _positive(self, "significance", "key_shared", "focal_rel_std", "frame_memory_mb")
        _positive(self, "min_tracks", "samples", "max_unreadable", integer=True)
        if not isinstance(self.clip_lens, bool):
            raise InvalidInputError(
                f"VideoOptions.clip_lens must be True or False, got {self.clip_lens!r}"
            )
        if not isinstance(self.remeasure, bool):
            raise InvalidInputError(
                f"VideoOptions.remeasure must be True or False, got {self.remeasure!r}"
            )
        if not (isinstance(self.frame_quality, int) and 1 <= self.frame_quality <= 100):
            raise InvalidInputError(
                f"VideoOptions.frame_quality must be an integer from 1 to 100, got "
                f"{self.frame_quality!r}"
            )
        if self.min_tracks < 6:
            raise InvalidInputError(f"VideoOptions.min_tracks must be >= 6, got {self.min_tracks}")
        return self
