"""Which of the cases that explain the data to report: plausible camera parameters, exact
rotations before their expansions."""

from __future__ import annotations

import numpy as np

from ..options import DEFAULT, PlausibilityOptions
from ..selection.criteria import TIE

__all__ = [
    "at_a_limit",
    "determines_nothing",
    "implausible",
    "no_evidence",
    "reported_case",
    "undetermined",
]


def implausible(p: dict, size, size2=None, perspective: bool = True,
                options: PlausibilityOptions = DEFAULT.plausibility,
                given_focal: float | None = None) -> str | None:  # fmt: skip
    """Why a case's physical parameters are not a real camera's, or None: a determined
    principal point far outside the image (the cases of a general F include some that fit with
    one thousands of pixels away), a determined focal length out of any lens's range, or, where
    the user gave the focal (``given_focal``), a constant focal estimated more than
    ``options.given_focal_z`` standard errors from it, or a determined skew of a sizeable share
    of the focal (a plane's H fits a rotation with a skew of 0.6 focal lengths).
    Undetermined values (the common scale of a zoom's focal lengths, principal points of which
    only a combination enters the matrix) are not judged: they are arbitrary, and reported as
    not determined. Only perspective cases are judged."""
    if not perspective:  # an affine camera's scale and centre are not a lens's
        return None
    for key in ("principal_point_px", "principal_point_1_px", "principal_point_2_px"):
        w, h = size2 if key == "principal_point_2_px" and size2 is not None else size
        if key in p and not undetermined(p[key]["std"]):
            x, y = p[key]["value"]
            if abs(x - (w - 1) / 2) > options.centre * w or abs(y - (h - 1) / 2) > (
                options.centre * h
            ):
                return f"principal point at ({x:.0f}, {y:.0f}) px, the image being {w:g} x {h:g}"
    w, h = size
    focal = (w + h) / 2
    lo, hi = _focal_range(w, options)
    for key in ("focal_px", "focal_1_px", "focal_2_px"):
        if key in p and not undetermined(p[key]["std"]):
            f = focal = p[key]["value"]
            if not lo <= f <= hi:
                fov = np.degrees(2 * np.arctan(w / 2 / abs(f))) if f else 180.0
                return (f"focal length {f:.4g} px, a horizontal field of view of {fov:.3g} "
                        f"degrees for a {w:g} x {h:g} image (a pinhole lens has "
                        f"{options.fov_deg[0]:g}-{options.fov_deg[1]:g})")  # fmt: skip
    q = p.get("focal_px")
    if given_focal and q is not None and not undetermined(q["std"]):
        z = abs(q["value"] - given_focal) / max(q["std"], 1e-12)
        if z > options.given_focal_z:
            return (f"focal length {q['value']:.4g} +- {q['std']:.2g} px, {z:.3g} standard errors "
                    f"from the given {given_focal:g} px")  # fmt: skip
    for key in ("skew_px", "skew_1_px", "skew_2_px"):
        if key in p and not undetermined(p[key]["std"]):
            g = p[key]["value"]
            if abs(g) > options.skew * focal:
                return f"skew {g:.4g} px for a focal length of {focal:.4g} px"
    return None


def _focal_range(w: float, options: PlausibilityOptions) -> tuple[float, float]:
    """The focal lengths (px) of the field-of-view range for an image ``w`` px wide."""
    lo, hi = (w / 2 / np.tan(np.radians(fov) / 2) for fov in options.fov_deg[::-1])
    return lo, hi


def at_a_limit(raw: dict, size, options: PlausibilityOptions = DEFAULT.plausibility) -> str | None:
    """Why a perspective case's own intrinsic symbols (``raw``: name -> value, std) are no
    camera's, or None: the pixel aspect ratio alpha_u / alpha_v. A determined one must lie in
    ``options.aspect``. One the data leave open is an arbitrary value (where the fit left it),
    but only within the span of the focal lengths cameras have (the field-of-view range of an
    image ``size[0]`` wide: a factor of about 200): beyond it alpha_u is no lens's relative to
    alpha_v, and the fit was carried there by an optimum at infinity (a limit of the case's
    matrices that no finite camera gives: the stereo rig's alpha_u of 10^7 focal lengths), so
    the other parameters, fitted with it, describe no camera either."""
    lo_f, hi_f = _focal_range(size[0], options)
    value = {k: q["value"] for k, q in raw.items()}
    for frame in ("1", "2"):
        av = value.get(f"f_{frame}", value.get("f", 1.0))
        name = f"fu_{frame}" if f"fu_{frame}" in raw else "k"  # alpha_u, or its ratio k
        if name not in raw or not av:
            continue
        ratio = abs(value[name] / av) if name != "k" else abs(value["k"])
        lo, hi = (
            options.aspect if not undetermined(raw[name]["std"]) else (lo_f / hi_f, hi_f / lo_f)
        )
        if not lo <= ratio <= hi:
            return (f"pixel aspect ratio alpha_u / alpha_v = {ratio:.4g} in view {frame} (a "
                    f"camera's is within {options.aspect[0]:g}-{options.aspect[1]:g}; "
                    f"undetermined, within {lo_f / hi_f:.3g}-{hi_f / lo_f:.3g})")  # fmt: skip
    return None


def no_evidence(fit, general_h_dof: int) -> str | None:
    """Why a case that explains the matches is no evidence of itself, or None: an H case with
    as many effective parameters (symbols less undetermined directions) as the general H
    explains any homography, as a plane seen from a general motion does."""
    if fit.semantics.kind == "H" and len(fit.symbols) - fit.null.shape[1] >= general_h_dof:
        return f"{general_h_dof} effective parameters, as many as a general homography"
    return None


def determines_nothing(p: dict) -> str | None:
    """Why a case's physical parameters say nothing, or None: some are not determined by the
    data and none is (values the case fixes, with a standard error of 0, are the case's, not
    the data's). Such a case names a motion (a rotation about the x-axis) whose every
    quantity the matches leave open: no evidence of that motion over another."""
    stds = [q["std"] for q in p.values() if isinstance(q, dict) and "std" in q]
    if not any(undetermined(s) for s in stds):
        return None
    fixed = [s for s in stds if not undetermined(s) and not np.any(np.asarray(s, float))]
    if len(fixed) + sum(undetermined(s) for s in stds) < len(stds):
        return None  # something is determined by the data
    return "none of its parameters is determined by the matches"


def undetermined(std) -> bool:
    """Not (wholly) determined by the data: None or infinite, in any component."""
    if isinstance(std, (list, tuple, np.ndarray)):
        return any(x is None or not np.isfinite(x) for x in std)
    return std is None or not np.isfinite(std)


def reported_case(fitting: list):
    """The case to report among those that explain the data (best first): the best, except
    that a first- or second-order rotation (R2, R3) is an approximation, so an exact rotation
    with no more parameters that explains the matches too is reported instead, and that of
    cases tied (as many parameters, criteria within TIE) one with the principal point known
    goes first."""
    best = fitting[0]
    if best.semantics.displacement.R in (2, 3):
        exact = [f for f in fitting if f.semantics.displacement.R == 4
                 and len(f.symbols) <= len(best.symbols)]  # fmt: skip
        best = exact[0] if exact else best
    # cases the data cannot tell apart (as many parameters, criteria within noise): the one
    # with the principal point at the image centre, the usual prior (a varying focal explains
    # some general F exactly as well as a displaced principal point does)
    ties = [f for f in fitting if len(f.symbols) == len(best.symbols)
            and f.semantics.displacement.R == best.semantics.displacement.R
            and abs(f.criterion - best.criterion) < TIE]  # fmt: skip
    if best.semantics.intrinsics.c != 1:
        best = next((f for f in ties if f.semantics.intrinsics.c == 1), best)
    return best
