"""Which of the cases that explain the data to report: plausible camera parameters, exact
rotations before their expansions."""

from __future__ import annotations

import numpy as np

from ..options import DEFAULT, PlausibilityOptions
from ..rotations import cross_matrix, rotation_vector
from ..selection.criteria import CHI2_99, TIE

__all__ = [
    "at_a_limit",
    "beyond_its_order",
    "determines_nothing",
    "implausible",
    "NOTHING_DETERMINED",
    "no_evidence",
    "reported_case",
    "undetermined",
    "uninformative",
]


def implausible(p: dict, size, size2=None, perspective: bool = True,
                options: PlausibilityOptions = DEFAULT.plausibility,
                given_focal: float | None = None) -> str | None:  # fmt: skip
    """Why a case's physical parameters are not a real camera's, or None: a determined
    principal point far outside the image (the cases of a general F include some that fit with
    one thousands of pixels away), a determined focal length out of any lens's range, or, where
    the user gave the focal (``given_focal``), a constant focal (or a first view's) estimated
    more than ``options.given_focal_z`` standard errors from it (its own combined with the
    given one's, ``options.given_focal_std``), or a determined skew of a sizeable share
    of the focal (a plane's H fits a rotation with a skew of 0.6 focal lengths).
    Undetermined values (the common scale of a zoom's focal lengths, principal points of which
    only a combination enters the matrix) are not judged: they are arbitrary, and reported as
    not determined. Only perspective cases are judged."""
    if not perspective:  # an affine camera's scale and centre are not a lens's
        return None
    for key in ("principal_point_px", "principal_point_1_px", "principal_point_2_px"):
        w, h = size2 if key == "principal_point_2_px" and size2 is not None else size
        if key not in p:
            continue
        # each coordinate the data determine is judged (one determined 990 px above an image
        # 480 high is no camera's, whatever the other)
        for v, s, extent in zip(p[key]["value"], p[key]["std"], (w, h)):
            if (
                v is not None
                and not undetermined(s)
                and abs(v - (extent - 1) / 2) > (options.centre * extent)
            ):
                shown = ", ".join("not determined" if u is None or undetermined(t) else f"{u:.0f}"
                                  for u, t in zip(p[key]["value"], p[key]["std"]))  # fmt: skip
                return f"principal point at ({shown}) px, the image being {w:g} x {h:g}"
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
    judged = ("focal_px", "focal_1_px") if options.given_focal_first_view else ("focal_px",)
    for key in judged:
        q = p.get(key)
        if given_focal and q is not None and q["value"] is not None and not undetermined(q["std"]):
            both = np.hypot(q["std"], options.given_focal_std * given_focal)
            z = abs(q["value"] - given_focal) / max(both, 1e-12)
            if z > options.given_focal_z:
                which = "" if key == "focal_px" else " (first view)"
                return (f"focal length{which} {q['value']:.4g} +- {q['std']:.2g} px, {z:.3g} "
                        f"standard errors from the given {given_focal:g} px")  # fmt: skip
    for key in ("skew_px", "skew_1_px", "skew_2_px"):
        if key in p and not undetermined(p[key]["std"]):
            g = p[key]["value"]
            if abs(g) > options.skew * focal:
                return f"skew {g:.4g} px for a focal length of {focal:.4g} px"
    return None


#: The inliers judged by :func:`beyond_its_order`, at most (evenly spread over them).
JUDGED_POINTS = 100


def beyond_its_order(
    p: dict,
    order: int,
    kind: str,
    x1_px: np.ndarray,
    sigma_px: float,
    size,
    size2=None,
    given_focal: float | None = None,
    options: PlausibilityOptions = DEFAULT.plausibility,
) -> str | None:
    """Why a first- or second-order rotation's angle contradicts the expansion it comes from,
    or None. A first-order case takes R = I + [r]x and a second-order one adds [r]x^2 / 2, an
    approximation of a small rotation: had the camera turned by the angle reported (less three
    standard errors), the terms they drop would move the matches (the inliers' first-view
    points ``x1_px``; nine in ten of them) by more than the noise's 99 % gate, across their
    epipolar lines for an F with a determined translation: the matches would not fit the
    expansion, so the angle is not the rotation's (the stereo rig's pair 08, with its focal
    given: a first-order pan of 12 degrees whose dropped terms are 4 px and more at any focal,
    for a noise of 0.75 px). Judged with the camera the case recovers: its focal lengths and
    principal points where they are determined, else the given focal, else the focal within
    the field-of-view range that makes the effect least; the image centre otherwise."""
    if order not in (2, 3) or len(x1_px) == 0 or not sigma_px > 0:
        return None
    ang, ax = p.get("rotation_angle_deg"), p.get("rotation_axis")
    if not ang or not ax or ang["value"] is None or undetermined(ang["std"]):
        return None
    axes = _unit_axes(ax["value"])
    if not axes:
        return None
    theta = np.radians(abs(ang["value"]) - 3 * ang["std"])
    if not theta > 0:
        return None
    sizes = (size, size2 if size2 is not None else size)

    def determined(*keys):
        for key in keys:
            q = p.get(key)
            if q is not None and q["value"] is not None and not undetermined(q["std"]):
                return q["value"]
        return None

    centres = [
        determined(pre, "principal_point_px") or ((w - 1) / 2, (h - 1) / 2)
        for pre, (w, h) in zip(("principal_point_1_px", "principal_point_2_px"), sizes)
    ]
    f1, f2 = determined("focal_1_px", "focal_px"), determined("focal_2_px", "focal_px")
    f1, f2 = (f2 if f1 is None else f1), (f1 if f2 is None else f2)  # one view's for both
    if f1 is not None:
        focals = [(abs(f1), abs(f2))]
    elif given_focal:
        focals = [(given_focal, given_focal)]
    else:
        focals = [(f, f) for f in np.geomspace(*_focal_range(size[0], options), 9)]
    t = p.get("translation_direction")
    t = (np.asarray(t["value"], dtype=float)
         if kind == "F" and t and None not in t["value"] and not undetermined(t["std"])
         else None)  # fmt: skip
    x1_px = np.asarray(x1_px, dtype=float)
    x = np.c_[x1_px, np.ones(len(x1_px))][:: max(1, len(x1_px) // JUDGED_POINTS)].T
    Ks = [cross_matrix(theta * u) for u in axes]
    exact = np.array([rotation_vector(theta * u) for u in axes])
    dropped = np.array([np.eye(3) + K + (K @ K / 2 if order == 3 else 0.0) for K in Ks])
    f1, f2 = np.array(focals, dtype=float).T
    K1i = np.zeros((len(focals), 3, 3))  # K1^-1 and K2 of each focal
    K1i[:, 0, 0] = K1i[:, 1, 1] = 1 / f1
    K1i[:, :2, 2] = -np.array(centres[0]) / f1[:, None]
    K1i[:, 2, 2] = 1.0
    K2 = np.zeros((len(focals), 3, 3))
    K2[:, 0, 0] = K2[:, 1, 1] = f2
    K2[:, :2, 2] = centres[1]
    K2[:, 2, 2] = 1.0
    # (focals, axes, 3, points): the points at infinity by the rotation and by its expansion
    ye, ya = ((K2[:, None] @ R[None] @ K1i[:, None]) @ x for R in (exact, dropped))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if t is not None and np.linalg.norm(t) > 0:  # across the expansion's epipolar line
            e = np.broadcast_to((K2 @ t)[:, None, :, None], ya.shape)  # the epipoles
            lines = np.cross(e, ya, axis=2)
            d = np.abs(np.sum(lines * ye, axis=2)) / (
                np.hypot(lines[:, :, 0], lines[:, :, 1]) * np.abs(ye[:, :, 2])
            )
        else:
            d = np.hypot(*(ye[:, :, i] / ye[:, :, 2] - ya[:, :, i] / ya[:, :, 2] for i in (0, 1)))
    d = np.where(np.isfinite(d), d, 0.0).reshape(-1, d.shape[-1])
    effects = np.sort(d, axis=1)[:, int(0.9 * (d.shape[1] - 1))]  # nine in ten within
    effect, gate = float(effects.min()), float(np.sqrt(CHI2_99[kind])) * sigma_px
    if effect <= gate:
        return None
    return (f"a {'first' if order == 2 else 'second'}-order rotation of {abs(ang['value']):.3g} "
            f"+- {ang['std']:.2g} degrees, whose dropped terms would move the matches by "
            f"{effect:.2g} px (the noise's 99 % gate {gate:.2g} px): the expansion does not hold "
            "at that angle")  # fmt: skip


def _unit_axes(value) -> list[np.ndarray]:
    """The unit axes a reported axis can be: itself where determined; where one component is
    not (the sign a case leaves open, as about the y-axis with an undetermined focal), that
    component of either sign, with the length the others leave it."""
    if value is None or len(value) != 3:
        return []
    open_ = [i for i, v in enumerate(value) if v is None]
    if len(open_) > 1:
        return []
    u = np.array([0.0 if v is None else v for v in value], dtype=float)
    if not np.isfinite(u).all():
        return []
    if not open_:
        n = np.linalg.norm(u)
        return [u / n] if n > 0 else []
    rest = 1.0 - float(u @ u)
    if rest <= 0:
        return []
    out = []
    for sign in (1.0, -1.0):
        v = u.copy()
        v[open_[0]] = sign * np.sqrt(rest)
        out.append(v)
    return out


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


#: Why a case whose physical parameters the matches leave all open is not reported.
NOTHING_DETERMINED = "none of its parameters is determined by the matches"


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
    return NOTHING_DETERMINED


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


def uninformative(
    name: str, value, std, width: float, options: PlausibilityOptions = DEFAULT.plausibility
) -> bool:
    """Whether a physical quantity of standard error ``std`` says nothing of it: the error is
    no smaller than a uniform distribution's over the quantity's whole range (an angle's half
    turn, a unit vector's sphere, the logarithm of a focal length over the lens range of an
    image ``width`` px wide, of a ratio of two such focals)."""
    std = np.asarray(std, float)
    if name == "rotation_angle_deg":
        return bool(std >= 180 / np.sqrt(12))
    if name in ("rotation_axis", "translation_direction"):
        return bool(std.max() >= 1 / np.sqrt(3))
    span = np.log(np.divide(*_focal_range(width, options)[::-1]))
    if name in ("focal_px", "focal_1_px", "focal_2_px") and value:
        return bool(std / abs(value) >= span / np.sqrt(12))
    if name == "focal_ratio" and value:
        return bool(std / abs(value) >= span / np.sqrt(6))
    return False
