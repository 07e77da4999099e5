"""Property-based tests (hypothesis): the compiled case models and their analytic Jacobians,
the compiled Levenberg-Marquardt against an independent solver, label round trips, coordinate
maps and their inverses, invariances of the Sampson distance."""

from __future__ import annotations

import numpy as np
import pytest
import symengine as se
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import least_squares

from motionforms import catalog
from motionforms.cases.families import FAMILY_ORDER
from motionforms.cases.labels import Case, format_case, parse_case
from motionforms.derivation.engine import polynomial_entries
from motionforms.estimation import lm
from motionforms.estimation.coordinates import Coordinates
from motionforms.estimation.geometry import packed, sampson, sampson_residuals
from motionforms.interpretation import case_model
from motionforms.interpretation.candidates import ordered
from motionforms.interpretation.model import symbols_of

SETTINGS = settings(max_examples=40, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])  # fmt: skip


def _parameterisations():
    """Parameterisations of forms of every kind of motion: rotations (exact and expanded),
    translations, zooms, the general F's common models."""
    sems = []
    for fid in ("H24", "H120", "H148", "H71", "F1", "F3", "F59", "F251"):
        sems += [s for s, _ in ordered(fid)[:6]]
    return [s for s in dict.fromkeys(sems) if case_model(s).k > 0]


SEMS = _parameterisations()
floats = st.floats(-2.0, 2.0, allow_nan=False)


@st.composite
def model_and_point(draw):
    sem = draw(st.sampled_from(SEMS))
    m = case_model(sem)
    th = np.array(draw(st.lists(floats, min_size=m.k, max_size=m.k)))
    return sem, m, th


@SETTINGS
@given(model_and_point())
def test_case_model_is_the_symbolic_matrix(x):
    """The polynomial model evaluates to the symbolic derivation's entries (symengine's own
    substitution) at any parameter vector."""
    sem, m, th = x
    syms = symbols_of(sem)
    sub = dict(zip(syms, th.tolist()))
    want = np.array([float(se.sympify(e).subs(sub)) for e in polynomial_entries(sem)])
    got = m.matrices(th)
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(want).max()))


@SETTINGS
@given(model_and_point())
def test_analytic_jacobian_matches_finite_differences(x):
    _, m, th = x
    J = m.jacobian(th)
    h = 1e-6
    fd = np.stack([(m.matrices(th + h * e) - m.matrices(th - h * e)) / (2 * h)
                   for e in np.eye(m.k)], axis=1)  # fmt: skip
    assert np.allclose(J, fd, atol=1e-6 * max(1.0, np.abs(fd).max()))


def _matches(kind, M, rng, n=60, noise=0.0):
    """Matches (internal units) on the model M: H maps x1; for F, x2 on x1's epipolar line."""
    x1 = rng.uniform(-0.6, 0.6, (n, 2))
    X1 = np.c_[x1, np.ones(n)]
    if kind == "H":
        y = X1 @ M.T
        x2 = y[:, :2] / y[:, 2:]
    else:
        line = X1 @ M.T  # x2' l = 0
        t = rng.uniform(-0.6, 0.6, n)
        # a point on each line: the foot of the perpendicular from (t, 0) ... moved along it
        d = np.c_[-line[:, 1], line[:, 0]]
        p0 = -line[:, 2:] * line[:, :2] / np.sum(line[:, :2] ** 2, 1, keepdims=True)
        x2 = p0 + t[:, None] * d / np.linalg.norm(d, axis=1, keepdims=True)
    return x1, x2 + noise * rng.normal(size=x2.shape)


@SETTINGS
@given(model_and_point(), st.integers(0, 2**31 - 1))
def test_sampson_jacobian_matches_numpy_residuals(x, seed):
    """The kernel's residuals are :func:`sampson_residuals` (the numpy implementation), and
    its Jacobian their finite differences."""
    sem, m, th = x
    M = m.matrix(th)
    if not np.isfinite(M).all() or np.abs(M).max() < 1e-6:
        return
    rng = np.random.default_rng(seed)
    kind = sem.kind
    x1, x2 = _matches(kind, M / np.abs(M).max(), rng, noise=0.01)
    if not (np.isfinite(x2).all() and np.abs(x2).max() < 1e3):
        return
    r, J = lm.sampson_jacobian(kind, m.exponents, m.coefficients, th, packed(x1, x2), 0.01)
    want = sampson_residuals(kind, M, x1, x2) / 0.01
    if not np.isfinite(want).all():
        return
    assert np.allclose(np.abs(r), np.abs(want), rtol=1e-8, atol=1e-8)

    def res(t):
        return lm.sampson_jacobian(kind, m.exponents, m.coefficients, t, packed(x1, x2), 0.01)[0]

    h = 1e-6 * np.maximum(1.0, np.abs(th))
    fd = np.stack([(res(th + h[j] * e) - res(th - h[j] * e)) / (2 * h[j])
                   for j, e in enumerate(np.eye(m.k))], axis=1)  # fmt: skip
    scale = max(1.0, np.abs(fd).max())
    assert np.abs(J - fd).max() < 1e-4 * scale


@pytest.mark.parametrize("i", range(0, len(SEMS), max(1, len(SEMS) // 12)))
def test_compiled_lm_reaches_scipys_optimum(i):
    """On noisy matches of a model, the compiled Levenberg-Marquardt ends at a cost no higher
    than scipy's MINPACK from the same start (an independent solver)."""
    sem = SEMS[i]
    m = case_model(sem)
    rng = np.random.default_rng(i)
    th_true = rng.uniform(-0.5, 0.5, m.k)
    M = m.matrix(th_true)
    x1, x2 = _matches(sem.kind, M / np.abs(M).max(), rng, n=120, noise=2e-3)
    P = packed(x1, x2)
    th0 = th_true + rng.normal(0, 0.02, m.k)
    th, cost = lm.fit_sampson(sem.kind, m.exponents, m.coefficients, th0, P, 2e-3, 100 * (m.k + 1))
    ref = least_squares(lambda t: sampson_residuals(sem.kind, m.matrix(t), x1, x2) / 2e-3, th0,
                        method="lm" if len(x1) > m.k else "trf")  # fmt: skip
    assert cost <= np.sum(ref.fun**2) * (1 + 1e-6) + 1e-9
    assert cost == pytest.approx(np.sum(sampson(sem.kind, m.matrix(th), x1, x2)) / 4e-6)


@SETTINGS
@given(model_and_point())
def test_fit_linear_reaches_a_model_matrix(x):
    """Fitted to the unit matrix of the model at th (the screening's first step), from a start
    near th, the cost reaches zero."""
    _, m, th = x
    M = m.matrices(th)
    if not np.isfinite(M).all() or np.linalg.norm(M) < 1e-6:
        return
    target = M / np.linalg.norm(M)
    th0 = th + 1e-3 * np.cos(np.arange(m.k))
    out, cost = lm.fit_linear(m.exponents, m.coefficients, th0, np.eye(9), target, target, 200)
    start = np.sum((m.matrices(th0) / np.linalg.norm(m.matrices(th0)) - target) ** 2)
    assert cost <= start + 1e-20 and cost < 1e-10 + 1e-3 * start


_LABELS = [c.label for f in ("H24", "H108", "F1", "F251") for c in catalog.cases_of(f)[:200]]


@SETTINGS
@given(st.sampled_from(_LABELS))
def test_label_round_trip(label):
    case = parse_case(label)
    assert format_case(case) == label and parse_case(format_case(case)) == case
    assert Case.from_mapping(case.as_dict()) == case
    assert set(case.as_dict()) <= set(FAMILY_ORDER)


@SETTINGS
@given(
    st.tuples(st.integers(2, 5000), st.integers(2, 5000)),
    st.one_of(st.none(), st.floats(10, 1e4)),
    st.lists(st.tuples(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4)), min_size=1, max_size=8),
)
def test_coordinates_and_their_inverse(size, focal, pts):
    c = Coordinates.for_image(size, focal)
    x = np.array(pts)
    assert np.allclose(c.to_pixels(c.to_internal(x)), x, rtol=1e-12, atol=1e-9)
    H = np.array([[1.0, 0.01, 0.02], [-0.01, 1.0, 0.03], [0.001, 0.002, 1.0]])
    Hp = c.homography_to_pixels(H)
    X = np.c_[x, np.ones(len(x))]
    y_int = np.c_[c.to_internal(x), np.ones(len(x))] @ H.T
    y_px = X @ Hp.T
    ok = np.abs(y_int[:, 2]) > 1e-6
    assert np.allclose(c.to_pixels(y_int[ok, :2] / y_int[ok, 2:]), y_px[ok, :2] / y_px[ok, 2:],
                       rtol=1e-6, atol=1e-6 * max(size))  # fmt: skip


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(-50, 50).filter(lambda s: abs(s) > 1e-3))
def test_sampson_distance_invariances(seed, scale):
    """The Sampson distance does not change with the matrix's scale (sign included), and that
    of an F is that of F' with the views exchanged."""
    rng = np.random.default_rng(seed)
    x1, x2 = rng.uniform(-1, 1, (30, 2)), rng.uniform(-1, 1, (30, 2))
    F = rng.normal(size=(3, 3))
    H = np.eye(3) + 0.1 * rng.normal(size=(3, 3))
    for kind, M in (("F", F), ("H", H)):
        assert np.allclose(sampson(kind, scale * M, x1, x2), sampson(kind, M, x1, x2),
                           rtol=1e-9, atol=1e-15)  # fmt: skip
    assert np.allclose(sampson("F", F.T, x2, x1), sampson("F", F, x1, x2), rtol=1e-9)
