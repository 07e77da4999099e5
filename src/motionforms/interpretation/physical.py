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
    """th (m, k) -> the rotation axis (th u's direction, unnormalised) and th -> the
    translation (m, 3), of the displacement's first branch: polynomials, compiled once per
    parameterisation. One that involves symbols the matrix does not have (an axis that does
    not enter it) is not defined and raises ValueError if called."""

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
        return PolynomialMap(*parts).values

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


def _in_front_counts(Rs: np.ndarray, t: np.ndarray, r1: np.ndarray, r2: np.ndarray) -> list:
    """How many matches (rays r1, r2 of the two cameras, (N, 3)) triangulate in front of both
    cameras for X2 = R X1 + t and for X2 = R X1 - t, R each of Rs (n, 3, 3): [R_0 and t, R_0
    and -t, R_1 and t, ...] (depths by least squares; those of -t are those of t negated,
    exactly)."""
    a = r1 @ Rs.transpose(0, 2, 1)  # (n, N, 3)
    A11, A12, A22 = (a * a).sum(2), -(a * r2).sum(2), (r2 * r2).sum(1)
    b1, b2 = -(a @ t), r2 @ t
    det = A11 * A22 - A12**2
    ok = np.abs(det) > 1e-12
    l1 = np.where(ok, (b1 * A22 - A12 * b2) / np.where(ok, det, 1.0), 0.0)
    l2 = np.where(ok, (A11 * b2 - A12 * b1) / np.where(ok, det, 1.0), 0.0)
    front, back = ((l1 > 0) & (l2 > 0)).sum(1), ((l1 < 0) & (l2 < 0)).sum(1)
    return [int(c) for pair in zip(front, back) for c in pair]


def _in_front(R: np.ndarray, t: np.ndarray, r1: np.ndarray, r2: np.ndarray) -> int:
    """How many matches (rays r1, r2 of the two cameras, (N, 3)) triangulate in front of both
    cameras for X2 = R X1 + t (depths by least squares)."""
    return _in_front_counts(R[None], t, r1, r2)[0]


def _rays(M: np.ndarray, x: np.ndarray) -> np.ndarray:
    r = np.concatenate([x, np.ones((len(x), 1))], 1) @ M.T
    z = r[:, 2:]
    return r / np.where(np.abs(z) > 1e-12, z, 1e-12)


# Batched versions of the functions of one vector or matrix, row by row the same arithmetic
# (the same BLAS calls, through stacked matmuls): the quantities at the steps differ from
# those at one vector by no rounding, and what a parameter does not enter differs by 0


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a_i . b_i of the rows of a and b (m, n): (m,)."""
    return (a[:, None, :] @ b[:, :, None])[:, 0, 0]


def _norm(v: np.ndarray) -> np.ndarray:
    """np.linalg.norm of the rows of v (m, n): (m,)."""
    return np.sqrt(_dot(v, v))


def _cross(v: np.ndarray) -> np.ndarray:
    """:func:`rotations.cross_matrix` of the rows of v (m, 3): (m, 3, 3)."""
    k = np.zeros((len(v), 3, 3))
    k[:, 2, 1], k[:, 0, 2], k[:, 1, 0] = v.T
    k[:, 1, 2], k[:, 2, 0], k[:, 0, 1] = -v.T
    return k


def _rotation(axis: np.ndarray, angle_deg: np.ndarray) -> np.ndarray:
    """:func:`rotations.rotation` of the rows of axis (m, 3), angles (m,): (m, 3, 3)."""
    k = _cross(axis / _norm(axis)[:, None])
    t = np.radians(angle_deg)[:, None, None]
    return np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * k @ k


def _half_turn(t: np.ndarray) -> np.ndarray:
    """:func:`rotations.half_turn` of the rows of t (m, 3): (m, 3, 3)."""
    return 2 * (t[:, :, None] * t[:, None, :]) / _dot(t, t)[:, None, None] - np.eye(3)


def _angle_axis(R: np.ndarray) -> np.ndarray:
    """:func:`rotations.angle_axis` of a stack of rotations (m, 3, 3): rows (angle, axis)
    (m, 4); near 0 or 180 degrees (the eigenvector of eigenvalue 1) by that function."""
    w = R[:, [2, 0, 1], [1, 2, 0]] - R[:, [1, 2, 0], [2, 0, 1]]
    c = np.clip((np.trace(R, axis1=1, axis2=2) - 1) / 2, -1.0, 1.0)
    n = _norm(w)
    big = n > 1e-6
    out = np.empty((len(R), 4))
    out[:, 0] = np.degrees(np.arctan2(n / 2, c))
    out[:, 1:] = w / np.where(big, n, 1.0)[:, None]
    for i in np.flatnonzero(~big):
        ang, ax = rotations.angle_axis(R[i])
        out[i] = np.r_[ang, ax]
    return out


#: A quantity is not determined when moving x along a direction the data do not determine
#: changes it by more than this, relative to its value (plus 1).
PROBE_TOL = 1e-6
#: How far along such a direction, in units of the fit's component there.
PROBE_REACH = 1.5


def _variances(G: np.ndarray, cov: np.ndarray, null: np.ndarray) -> np.ndarray:
    """:func:`fitting.variance` of the gradients, rows of G (n, k), row by row its arithmetic;
    0 for a zero gradient."""
    var = (G[:, None, :] @ cov @ G[:, :, None])[:, 0, 0]
    if null.size:
        seen = np.abs(G[:, None, :] @ null)[:, 0].max(1) > 1e-6 * np.maximum(_norm(G), 1e-300)
        var = np.where(seen, np.inf, var)
    return np.where(G.any(1), var, 0.0)


def physical_parameters(fit: CaseFit, coords: Coordinates, points=None,
                        centre_cov: np.ndarray | None = None) -> dict:  # fmt: skip
    """The case's parameters in physical units, each ``{"value", "std"}``.

    Focal lengths, principal point and skew in pixels (internal unit = ``coords.scale``);
    rotation angle in degrees with the axis as a unit vector; translation as a unit direction.
    Standard errors are propagated from the parameter covariance by finite differences.
    ``points``: the inliers (internal coordinates of both views); for an F they choose, of the
    displacements that give the same matrix (the translation's sign; for an exact rotation
    the twisted pair, turned half a turn about the translation), the one that puts the most
    matches in front of both cameras. ``centre_cov``: a second covariance of the parameters
    (the assumed principal point's share, :func:`.backtrack.centre_error`), propagated the same
    way to each determined quantity's ``std_centre``.
    """
    sym = list(fit.symbols)
    x, cov = fit.values, fit.cov  # in units of the normalised residuals' variance
    idx = {s: i for i, s in enumerate(sym)}
    d = fit.semantics.displacement
    intr = fit.semantics.intrinsics
    s = coords.scale
    out: dict = {}
    # the parameters and their central differences' steps (relative to the parameters), as
    # one batch X (2k + 1 + 2m, k): x, x + step_j e_j (j < k), x - step_j e_j, then two probes
    # per undetermined direction (m of them, below); every quantity is computed at all of them
    # at once, row by row the arithmetic of one vector
    k = len(x)
    step = 1e-6 * np.maximum(np.abs(x), 1e-3)
    # and, along each direction the data do not determine, x moved by 1.5 times its component
    # there (at least 1; not 1: a parameter alone in its direction would land on 0) both ways: a
    # quantity that changes along it is not determined, however flat it is at x (an optimum at
    # infinity of a rotation's parameter gives half a turn, where the angle saturates: its local
    # gradient vanishes although its value is the parameter's arbitrary one)
    null = fit.null
    reach = PROBE_REACH * np.maximum(np.abs(x @ null), 1.0) if null.size else np.zeros(0)
    probes = [x + sgn * reach[j] * null[:, j] for j in range(null.shape[1]) for sgn in (1, -1)]
    X = np.vstack([x, x + np.diag(step), x - np.diag(step), *probes])

    quantities: list = []  # (name, its values at X (2k + 1, size), scalar)

    def put(name, V):
        """The quantity ``name`` of values V at X, (2k + 1,) for a scalar, (2k + 1, size) for a
        vector; all are propagated at once, at the end."""
        V = np.asarray(V, float)
        quantities.append((name, V.reshape(len(X), -1), V.ndim == 1))

    def propagate():
        """The quantities with their standard errors (the one propagator: central
        differences)."""
        if not quantities:
            return
        V = np.concatenate([q[1] for q in quantities], 1)
        g = np.ascontiguousarray(((V[1 : k + 1] - V[k + 1 : 2 * k + 1]) / (2 * step)[:, None]).T)
        std = np.sqrt(np.maximum(_variances(g, cov, fit.null), 0))
        if len(V) > 2 * k + 1:
            with np.errstate(invalid="ignore"):
                moved = np.abs(V[2 * k + 1 :] - V[0]).max(0) > PROBE_TOL * (np.abs(V[0]) + 1)
            std = np.where(moved | ~np.isfinite(V[2 * k + 1 :]).all(0), np.inf, std)
        extra = None
        if centre_cov is not None:
            extra = np.sqrt(np.maximum(_variances(g, centre_cov, fit.null[:, :0]), 0))
        # a value the data do not determine (infinite std) is arbitrary: not reported
        vals = [float(u) if np.isfinite(e) else None for u, e in zip(V[0], std)]
        at = 0
        for name, q, scalar in quantities:
            size = q.shape[1]
            part = slice(at, at + size)
            if scalar:
                out[name] = {"value": vals[at], "std": float(std[at])}
            else:
                out[name] = {"value": vals[part], "std": std[part].tolist()}
            if extra is not None and np.isfinite(std[part]).all():
                out[name]["std_centre"] = float(extra[at]) if scalar else extra[part].tolist()
            at += size

    def val(name, default):  # a parameter at X (2k + 1,), or its default
        return X[:, idx[name]] if name in idx else np.full(len(X), default)

    # matrices are defined up to sign: focal lengths are reported positive
    for name, label in (("f", "focal_px"), ("f_1", "focal_1_px"), ("f_2", "focal_2_px")):
        if name in idx:
            put(label, s * np.abs(val(name, 0.0)))
    if "f_1" in idx and "f_2" in idx:
        put("focal_ratio", np.abs(val("f_2", 0.0) / val("f_1", 0.0)))
    for pre, label in (("", "principal_point_px"), ("_1", "principal_point_1_px"),
                       ("_2", "principal_point_2_px")):  # fmt: skip
        if "u0" + pre in idx or "v0" + pre in idx:
            o = coords.second_origin if pre == "_2" else coords.origin
            put(label, np.array(o) + s * np.stack([val("u0" + pre, 0.0), val("v0" + pre, 0.0)], 1))

    # K and K D, D = diag(+-1, +-1, 1), give the same matrices up to D acting on the
    # displacement (K D R D K^-1 = K R' K^-1, R' = D R D a rotation): the scale of each image
    # axis (alpha_u, alpha_v) is reported positive, with the skew, the rotation and the
    # translation transformed by D (for a reflection, D [r]x D = -[D r]x)
    def signs(frame):  # the signs (1 for 0) of (alpha_u, alpha_v) of a frame at X
        av = val("f", 1.0) if intr.f == 2 else val(f"f_{frame}", 1.0)
        if intr.s == "equal":
            au = av
        elif intr.s == "one":
            au = np.ones(len(X))
        elif intr.s == "ratio":
            au = val("k", 1.0) * av
        else:
            au = val(f"fu_{frame}", 1.0)
        return np.where(au != 0, np.sign(au), 1.0), np.where(av != 0, np.sign(av), 1.0)

    D: dict = {}

    def S_of(frame):  # D of a frame at X (2k + 1, 3, 3)
        if frame not in D:
            D[frame] = np.zeros((len(X), 3, 3))
            D[frame][:, 0, 0], D[frame][:, 1, 1] = signs(frame)
            D[frame][:, 2, 2] = 1.0
        return D[frame]

    for name in ("g", "g_1", "g_2"):
        if name in idx:
            put("skew" + name[1:] + "_px", s * val(name, 0.0) * signs(2 if name == "g_2" else 1)[1])
    axis_of, translation_of = _displacement_functions(fit.semantics)
    free_angle = d.R != 1 and "th" in idx and d.a == "free"
    has_t = d.t and d.a != "quarter"
    t = translation_of(X) if has_t else None
    if free_angle:  # the angle (signed, degrees) and the unit axis at X
        u = axis_of(X)
        r = val("th", 0.0) * _norm(u)
        angle = np.degrees(r if d.R in (2, 3) else 2 * np.arctan(r / 2))
        # the axis signed by the angle; an angle of exactly 0 keeps it (np.sign would zero it)
        unit_axis = np.where(val("th", 0.0) < 0, -1.0, 1.0)[:, None] * u / _norm(u)[:, None]
        if d.R == 4:
            R = _rotation(unit_axis, np.abs(angle))

    # the displacement of the same F that puts the matches in front of both cameras (chosen
    # at x, not differentiated)
    t_sign, twist = 1.0, False
    if fit.semantics.kind == "F" and has_t and points is not None:
        P, Q = _intrinsic_factors(fit.semantics)(x)
        r1, r2 = _rays(Q, points[0]), _rays(P.T, points[1])
        R0 = np.eye(3)
        if free_angle and d.R == 4:
            R0 = R[0]
        elif free_angle:  # the expansion's matrix, for the depths only
            kx = np.cross(np.eye(3), x[idx["th"]] * u[0])  # [r]x
            R0 = np.eye(3) + kx + (kx @ kx / 2 if d.R == 3 else 0.0)
        options, Rs = [(1.0, False), (-1.0, False)], [R0]
        if free_angle and d.R == 4:
            options += [(1.0, True), (-1.0, True)]
            Rs.append(rotations.half_turn(t[0]) @ R0)
        counts = _in_front_counts(np.array(Rs), t[0], r1, r2)
        t_sign, twist = options[int(np.argmax(counts))]

    if has_t:
        tt = t_sign * (S_of(2) @ t[:, :, None])[:, :, 0]
        put("translation_direction", tt / _norm(tt)[:, None] + 0.0)  # no negative zeros
    if free_angle and d.R == 4:  # exact: R = S2 R' S1 (a half turn about z if they differ)
        if twist:  # half a turn about the translation: the same F
            R = _half_turn(t) @ R
        angle_axis = _angle_axis(S_of(2) @ R @ S_of(1))
        put("rotation_angle_deg", angle_axis[:, 0])
        put("rotation_axis", angle_axis[:, 1:])
    elif free_angle:  # the expansion's rotation vector th * u: angle >= 0, axis signed
        put("rotation_angle_deg", np.abs(angle))
        S = S_of(2)
        det = S[:, 0, 0] * S[:, 1, 1]  # np.linalg.det(S), +-1
        put("rotation_axis", (det[:, None, None] * S @ unit_axis[:, :, None])[:, :, 0])
    propagate()
    if d.R != 1 and d.a == "quarter":  # not free_angle
        out["rotation_angle_deg"] = {"value": 90.0, "std": 0.0}
    if intr.p != 3:
        # an affine camera's alpha is a magnification, pixels per unit of the scene, whose
        # scale no match fixes (a unit translation fixes it in the parameterisation only):
        # its ratio is the zoom, its value is not a focal length
        for label in ("focal_px", "focal_1_px", "focal_2_px"):
            if label in out:
                out[label] = {"value": None, "std": float("inf")}
    return out
