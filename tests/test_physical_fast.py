"""The batched physical_parameters (every quantity at the parameters and at their central
differences' steps in one evaluation) gives the outputs of the one-vector-at-a-time version
it replaced, kept here as the reference: the same keys in the same order, the same None for
the undetermined, values to 1e-12 and standard errors to 1e-9 relative, on the fits of real
analyses and on variants of them (mirrored scales, rotations near 0 and 180 degrees)."""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest

import motionforms
import motionforms.interpretation.backtrack as backtrack
from motionforms import rotations
from motionforms.derivation.semantics import Semantics
from motionforms.estimation.coordinates import Coordinates
from motionforms.interpretation import physical, store
from motionforms.interpretation.fitting import CaseFit, variance
from motionforms.interpretation.model import PolynomialMap, polynomial_map, symbols_of
from motionforms.interpretation.physical import (
    PROBE_REACH,
    PROBE_TOL,
    _intrinsic_factors,
    physical_parameters,
)
from motionforms.synthetic import scene

# ---- the reference: the previous implementation, verbatim but for its helpers' names ----


@lru_cache(maxsize=1024)
def _ref_displacement_functions(sem: Semantics):
    """th -> the rotation axis (th u's direction, unnormalised) and th -> the translation, of
    the displacement's first branch: polynomials, compiled once per parameterisation. One
    that involves symbols the matrix does not have (an axis that does not enter it) is not
    defined and raises ValueError if called."""

    def compute():
        from motionforms.derivation.matrices import displacement_branches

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


def _ref_in_front(R: np.ndarray, t: np.ndarray, r1: np.ndarray, r2: np.ndarray) -> int:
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


def _ref_rays(M: np.ndarray, x: np.ndarray) -> np.ndarray:
    r = np.c_[x, np.ones(len(x))] @ M.T
    z = r[:, 2:]
    return r / np.where(np.abs(z) > 1e-12, z, 1e-12)


def _reference_physical_parameters(fit: CaseFit, coords: Coordinates, points=None) -> dict:
    """physical_parameters as it was before its quantities were computed in one batch (a
    frozen copy, the reference of the batched one).

    The case's parameters in physical units, each ``{"value", "std"}``.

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
        # moved along a direction the data do not determine (by 1.5 times its component, at least 1,
        # both ways), a quantity that changes is not determined either
        for j in range(fit.null.shape[1]):
            n = fit.null[:, j]
            for sgn in (1, -1):
                with np.errstate(invalid="ignore"):
                    at = x + sgn * PROBE_REACH * max(abs(x @ n), 1.0) * n
                    w = np.atleast_1d(fn(at)).astype(float)
                    moved = ~np.isfinite(w) | (np.abs(w - v) > PROBE_TOL * (np.abs(v) + 1))
                std = np.where(moved, np.inf, std)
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
    axis_of, translation_of = _ref_displacement_functions(fit.semantics)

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
        r1, r2 = _ref_rays(Q, points[0]), _ref_rays(P.T, points[1])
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
        counts = [_ref_in_front(rotations.half_turn(t0) @ R0 if tw else R0, sg * t0, r1, r2)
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
    if intr.p != 3:  # an affine camera's magnifications: their ratio only
        for label in ("focal_px", "focal_1_px", "focal_2_px"):
            if label in out:
                out[label] = {"value": None, "std": float("inf")}
    return out


# ---- the fits of real analyses ----

# scenes of varied semantics: rotations exact, first and second order, none and quarter
# turns; translations; focal lengths known, constant and varying; skews, aspect ratios and
# principal points
LABELS = [
    "g1f2s1c2t4R4u12Z3a2",
    "p3g1f1b1B1c1T1t13R4u9Z3a2",
    "p3g1f2b1B1c1T1t13R4u1Z3a2",
    "p3g1f3b1B1c1T1t13R1u4Z3a2",
    "g1f2s1c1t1R1u24Z3a2",
    "g1f2s1c1t9R1u24Z3a2",
    "g1f3s1c1t1R2u1Z3a2",
    "p3g1f2b1B1c2T1t13R4u4Z3a2",
]
MORE = [
    "p3g1f1b1B1c1T1t13R4u9Z3a1",
    "g1f2s3c1t9R3u1Z3a2",
    "g3f3s2c3t12R4u12Z3a2",
    "g1f2s1c1t4R1u24Z3a2",  # a translation whose F the focal enters
]


@pytest.fixture(scope="module")
def fits():
    """Every (fit, coords, points) that analyses pass to physical_parameters."""
    seen = []

    def keep(fit, coords, points=None, centre_cov=None):
        seen.append((fit, coords, points))
        return physical_parameters(fit, coords, points, centre_cov)

    runs = [(label, seed) for label in LABELS for seed in (0, 1)] + [(m, 0) for m in MORE]
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(backtrack, "physical_parameters", keep)
        for label, seed in runs:
            sc = scene(label, np.random.default_rng(seed), n=400, noise=0.5, outliers=0.2)
            motionforms.analyze(sc.x1, sc.x2, image_size=sc.image_size)
    return seen


def _same(got: dict, want: dict, where) -> None:
    assert list(got) == list(want), where
    for key, w in want.items():
        g = got[key]
        assert list(g) == list(w), (where, key)
        gv, wv = np.atleast_1d(np.array(g["value"], dtype=object)), np.atleast_1d(
            np.array(w["value"], dtype=object))  # fmt: skip
        assert type(g["value"]) is type(w["value"]) and len(gv) == len(wv), (where, key)
        assert [u is None for u in gv] == [u is None for u in wv], (where, key, g, w)
        known = [u is not None for u in wv]
        assert np.allclose(gv[known].astype(float), wv[known].astype(float), rtol=1e-12,
                           atol=1e-12), (where, key, g, w)  # fmt: skip
        assert type(g["std"]) is type(w["std"]), (where, key)
        assert np.allclose(g["std"], w["std"], rtol=1e-9, atol=0.0), (where, key, g, w)


@pytest.mark.slow
def test_batched_parameters_match_the_reference_on_analysed_fits(fits):
    sems = [f.semantics for f, _, _ in fits]
    kinds = {(m.kind, m.displacement.R, m.displacement.a, m.intrinsics.f, bool(m.displacement.t))
             for m in sems}  # fmt: skip
    assert len(fits) >= 50 and len(kinds) >= 12
    assert {R for _, R, _, _, _ in kinds} == {1, 2, 3, 4}
    assert {f for _, _, _, f, _ in kinds} == {1, 2, 3}
    assert any(a == "quarter" for _, _, a, _, _ in kinds)
    assert any(f.null.size for f, _, _ in fits)  # undetermined values (None)
    for i, (fit, coords, points) in enumerate(fits):
        want = _reference_physical_parameters(fit, coords, points)
        _same(physical_parameters(fit, coords, points), want, (i, fit.label))
        _same(physical_parameters(fit, coords, None), _reference_physical_parameters(
            fit, coords, None), (i, fit.label, "no points"))  # fmt: skip


def _variants(fit):
    """The fit with scales negated (mirrored parameterisations), and for a rotation its angle
    near 0 and near 180 degrees (where the axis is an eigenvector), tiny and zero."""
    sym = list(fit.symbols)
    out = []
    scales = [i for i, n in enumerate(sym) if n in ("f", "f_1", "f_2", "k", "fu_1", "fu_2")]
    for i in scales:
        v = fit.values.copy()
        v[i] = -v[i]
        out.append(replace(fit, values=v))
    if "th" in sym and fit.semantics.displacement.a == "free":
        j = sym.index("th")
        for th in (0.0, 3e-9, 3e-7, 6e-7, -2e-7, 1e7, -3e9):
            v = fit.values.copy()
            v[j] = th
            out.append(replace(fit, values=v))
    return out


@pytest.mark.slow
def test_batched_parameters_match_the_reference_on_variants(fits):
    n = near_fallback = 0
    for i, (fit, coords, points) in enumerate(fits):
        for variant in _variants(fit):
            with np.errstate(all="ignore"):
                try:
                    want = _reference_physical_parameters(variant, coords, points)
                except np.linalg.LinAlgError:  # th = 0: the old code zeroed the axis (a crash)
                    got = physical_parameters(variant, coords, points)
                    ang = got.get("rotation_angle_deg", {}).get("value")
                    assert ang is None or abs(ang) < 1e-3
                    continue
                got = physical_parameters(variant, coords, points)
            if "th" in variant.symbols and variant.values[variant.symbols.index("th")] == 0:
                # an angle of exactly 0: the old code zeroed the axis; it is now a unit vector
                ax = got.get("rotation_axis", {}).get("value")
                assert ax is None or None in ax or abs(np.linalg.norm(ax) - 1) < 1e-9
                got.pop("rotation_axis", None)
                want.pop("rotation_axis", None)
            _same(got, want, (i, fit.label, variant.values))
            n += 1
            near_fallback += variant.semantics.displacement.R == 4 and "th" in variant.symbols
    assert n >= 100 and near_fallback >= 20


def test_batched_rotations_are_the_rotations_of_each_row():
    rng = np.random.default_rng(0)
    axes = rng.normal(size=(200, 3)) * rng.uniform(1e-3, 1e3, (200, 1))
    angles = np.r_[rng.uniform(-360, 360, 194), 0.0, 1e-8, 180.0, 180 - 1e-8, -180.0, 90.0]
    R = physical._rotation(axes, angles)
    for a, ang, Ri in zip(axes, angles, R):
        assert np.allclose(Ri, rotations.rotation(a, ang), rtol=0, atol=1e-15)
    for t, H in zip(axes, physical._half_turn(axes)):
        assert np.allclose(H, rotations.half_turn(t), rtol=0, atol=1e-15)
    Rs = np.r_[R, physical._half_turn(axes[:5])]  # half turns: the eigenvector fallback
    for Ri, row in zip(Rs, physical._angle_axis(Rs)):
        ang, ax = rotations.angle_axis(Ri)
        assert np.allclose(row, np.r_[ang, ax], rtol=1e-15, atol=1e-15)


def test_cheirality_counts_of_both_signs_are_those_of_each():
    rng = np.random.default_rng(1)
    X1 = np.c_[rng.uniform(-2, 2, (60, 2)), rng.uniform(4, 9, 60)]
    R = rotations.rotation([0.2, 1.0, 0.1], 12.0)
    t = np.array([0.6, 0.1, 0.3])
    X2 = X1 @ R.T + t
    r1, r2 = X1 / X1[:, 2:], X2 / X2[:, 2:] + rng.normal(0, 0.05, (60, 3))
    r2[:, 2] = 1.0
    for Rt in (R, rotations.half_turn(t) @ R, R.T, np.eye(3)):
        for tt in (t, -t, t[::-1]):
            both = physical._in_front_counts(np.array([Rt, R]), tt, r1, r2)
            assert both[:2] == [_ref_in_front(Rt, tt, r1, r2), _ref_in_front(Rt, -tt, r1, r2)]
            assert both[2:] == [_ref_in_front(R, tt, r1, r2), _ref_in_front(R, -tt, r1, r2)]
            assert physical._in_front(Rt, tt, r1, r2) == both[0]


def test_an_affine_cameras_magnifications_are_not_focal_lengths():
    """An orthographic camera's alpha is pixels per unit of the scene, whose scale no match
    fixes: CMP boat had reported focal lengths of 6.8 and 2.9 px for an 850 px image (its unit
    translation set the scale). They are not reported (a ratio of two would be)."""
    from motionforms import catalog
    from motionforms.interpretation.search import interpret

    label = "p1g1f2s1b1B1c1R4r1a2u9W3T2t5D3Z3"  # orthographic, constant alpha, roll, t along y
    form = catalog.form(catalog.case(label).form)
    rng = np.random.default_rng(0)
    a = rng.uniform(-0.5, 0.5, size=(200, 2))
    c, s_ = np.cos(np.radians(7.8)), np.sin(np.radians(7.8))
    A = np.array([[c, -s_], [s_, c]])
    b = a @ A.T + np.array([0.0, 0.05]) + rng.normal(scale=1e-4, size=(200, 2))
    M = np.eye(3)
    M[:2, :2], M[:2, 2] = A, (0.0, 0.05)
    bt = interpret(form, M, a, b, np.ones(200, bool), 1e-4, "gric")
    fit = next(f for f in bt.fits if f.label == label)
    assert fit.rms < 3e-4  # it explains the matches
    got = physical_parameters(fit, Coordinates.for_image((850, 680), None, None))
    assert got["focal_px"]["value"] is None and got["focal_px"]["std"] == np.inf
    assert abs(got["rotation_angle_deg"]["value"] - 7.8) < 0.05
