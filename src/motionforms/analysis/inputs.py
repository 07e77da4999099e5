"""The inputs of an analysis checked, and what is read off them before any model: the
defaults, repeated and shared matches, a degenerate configuration."""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError, TooFewMatchesError
from ..options import DEFAULT, AnalyzeOptions, real_number, whole_number
from ..selection.criteria import CRITERIA
from .result import Reason

__all__ = [
    "DEFAULT_CRITERION",
    "DEFAULT_MIN_NOISE_PX",
    "DEFAULT_THRESHOLD_PX",
    "FEATURE_MIN_NOISE_PX",
    "MIN_MATCHES",
    "MIN_THRESHOLD_PX",
    "RELIABLE_MATCHES",
    "far_outside",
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
#: itself is estimated from the data (:mod:`..estimation.noise`); the floor stands for what the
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
    (:func:`..estimation.kernels.minimal._degenerate_sample`)."""
    from ..estimation.robust import point_ids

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
    once (:func:`..estimation.geometry.packed`)."""
    x.flags.writeable = False
    return x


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
