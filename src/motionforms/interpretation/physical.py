"""A case's parameters in physical units, with standard errors propagated from the fit's
covariance: focal lengths, principal point and skew in pixels, rotation angle (degrees) and
axis, translation direction; the displacement of an F chosen by cheirality."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .. import rotations
from ..derivation.semantics import Semantics
from ..estimation.coordinates import Coordinates
from . import store
from .fitting import CaseFit, variance
from .model import PolynomialMap, polynomial_map, symbols_of

__all__ = ["physical_parameters", "raw_parameters"]


@lru_cache(maxsize=1024)
def _displacement_functions(sem: Semantics):
    """th -> the rotation axis (th u's direction, unnormalised) and th -> the translation, of
    the displacement's first branch: polynomials, compiled once per parameterisation. One
    that involves symbols the matrix does not have (an axis that does not enter it) is not
    defined and raises ValueError if called."""

    def compute():
        from ..derivation.matrices import displacement_branches

        d = sem.displacement
        u, t, _ = displacement_branches(d.R, d.u, d.t, d.Z)[0]
        out = []
        for exprs in (u, t):
            try:
                out.append(polynomial_map(list(exprs), symbols_of(sem)))
            except ValueError:
                out.append(None)
        return tuple(out)

    def function(parts):
        if parts is None:

            def undefined(th):
                raise ValueError(f"the displacement of {sem} is not a function of its matrix")

            return undefined
        f = PolynomialMap(*parts)
        return f.values

    u, t = store.cached(f"displacement:{sem!r}", compute)
    return function(u), function(t)


def raw_parameters(fit: CaseFit) -> dict:
    """The case's own symbols with standard errors (None where not determined)."""
    out = {}
    for i, name in enumerate(fit.symbols):
        e = np.zeros(len(fit.symbols))
        e[i] = 1.0
        var = variance(e, fit.cov, fit.null)
        out[name] = {"value": float(fit.values[i]), "std": float(np.sqrt(var))}
    return out


@lru_cache(maxsize=1024)
def _intrinsic_factors(sem: Semantics):
    """th -> (P, Q) of the case matrix M = P E Q, numerically (F: x2' M x1 = (P' x2)' E (Q x1),
    so Q x1 and P' x2 are the matches' rays in the cameras' frames, up to scale)."""

    def compute():
        from ..derivation.engine import symbolic_factors

        P, _, Q = symbolic_factors(sem, 0)
        return polynomial_map([e for m in (P, Q) for row in m for e in row], symbols_of(sem))

    f = PolynomialMap(*store.cached(f"intrinsics:{sem!r}", compute))

    def PQ(th):
        v = f.values(np.asarray(th, float)).reshape(2, 3, 3)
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


def _rays(M: np.ndarray, x: np.ndarray) -> np.ndarray:
    r = np.c_[x, np.ones(len(x))] @ M.T
    z = r[:, 2:]
    return r / np.where(np.abs(z) > 1e-12, z, 1e-12)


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

    def put(name, fn, sizes=None):
        """The quantity fn(th) with its standard errors (the one propagator: central
        differences, steps relative to the parameters). With ``sizes``, fn returns several
        quantities concatenated, ``name`` a tuple of their names: one evaluation for all."""
        raw = fn(x)
        v = np.atleast_1d(raw).astype(float)
        g = np.zeros((v.size, len(x)))
        for j in range(len(x)):
            e = np.zeros(len(x))
            e[j] = 1e-6 * max(abs(x[j]), 1e-3)
            g[:, j] = (np.atleast_1d(fn(x + e)) - np.atleast_1d(fn(x - e))) / (2 * e[j])
        var = np.array([variance(gi, cov, fit.null) if np.any(gi) else 0.0 for gi in g])
        std = np.sqrt(np.maximum(var, 0))
        # a value the data do not determine (infinite std) is arbitrary: not reported
        vals = [float(u) if np.isfinite(e) else None for u, e in zip(v, std)]
        names = (name,) if sizes is None else name
        sizes = (None if np.ndim(raw) == 0 else v.size,) if sizes is None else sizes
        at = 0
        for n, size in zip(names, sizes):
            if size is None:  # a scalar
                out[n] = {"value": vals[at], "std": float(std[at])}
                at += 1
            else:
                out[n] = {"value": vals[at : at + size], "std": std[at : at + size].tolist()}
                at += size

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
    axis_of, translation_of = _displacement_functions(fit.semantics)

    # the displacement of the same F that puts the matches in front of both cameras
    free_angle = d.R != 1 and "th" in idx and d.a == "free"
    if free_angle:

        def axis(th):
            return axis_of(th)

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
            R0 = rotations.rotation(unit_axis(x), abs(angle(x)))
        elif free_angle:  # the expansion's matrix, for the depths only
            k = np.cross(np.eye(3), x[idx["th"]] * axis(x))  # [r]x
            R0 = np.eye(3) + k + (k @ k / 2 if d.R == 3 else 0.0)
        t0 = translation_of(x)
        options = [(1.0, False), (-1.0, False)]
        if free_angle and d.R == 4:
            options += [(1.0, True), (-1.0, True)]
        counts = [_in_front(rotations.half_turn(t0) @ R0 if tw else R0, sg * t0, r1, r2)
                  for sg, tw in options]  # fmt: skip
        sign, twist = options[int(np.argmax(counts))]

    if d.t and d.a != "quarter":

        def direction(th):
            t = sign * (S_of(th, 2) @ translation_of(th))
            return t / np.linalg.norm(t) + 0.0  # no negative zeros

        put("translation_direction", direction)
    if free_angle and d.R == 4:  # exact: R = S2 R' S1 (a half turn about z if they differ)

        def rotation(th):
            R = rotations.rotation(unit_axis(th), abs(angle(th)))
            if twist:  # half a turn about the translation: the same F
                R = rotations.half_turn(translation_of(th)) @ R
            return S_of(th, 2) @ R @ S_of(th, 1)

        def angle_and_axis(th):
            ang, ax = rotations.angle_axis(rotation(th))
            return np.r_[ang, ax]

        put(("rotation_angle_deg", "rotation_axis"), angle_and_axis, (None, 3))
    elif free_angle:  # the expansion's rotation vector th * u: angle >= 0, axis signed
        put("rotation_angle_deg", lambda th: abs(angle(th)))
        put("rotation_axis", lambda th: np.linalg.det(S_of(th, 2)) * S_of(th, 2) @ unit_axis(th))
    elif d.R != 1 and d.a == "quarter":
        out["rotation_angle_deg"] = {"value": 90.0, "std": 0.0}
    return out
