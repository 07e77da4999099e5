"""The compiled kernels against independent numpy computations."""

import numpy as np
import pytest

from motionforms import catalog
from motionforms.estimation import kernels as K
from motionforms.estimation.geometry import (
    capped_sums,
    gram,
    gram_numpy,
    packed,
    sampson,
    sampson_f,
    sampson_h,
    sampson_weights,
    weighted_gram,
)
from motionforms.estimation.linear import EXACT_FACTOR, bank
from motionforms.synthetic import scene


@pytest.fixture
def rng():
    return np.random.default_rng(7)


@pytest.mark.parametrize("kind", ["H", "F"])
def test_sampson_and_gram_match_numpy(kind, rng):
    x1, x2 = rng.normal(size=(300, 2)), rng.normal(size=(300, 2))
    M = rng.normal(size=(6, 3, 3))
    ref = sampson_h(M, x1, x2) if kind == "H" else sampson_f(M, x1, x2)
    np.testing.assert_allclose(sampson(kind, M, x1, x2), ref, rtol=1e-10)
    np.testing.assert_allclose(capped_sums(kind, M, x1, x2, 0.5), np.minimum(ref, 0.5).sum(1))
    w = rng.random(300)
    np.testing.assert_allclose(gram(kind, x1, x2, w), gram_numpy(kind, x1, x2, w), rtol=1e-12)
    gate = np.median(ref[0])
    inl = ref[0] < gate
    G, count = weighted_gram(kind, M[0], x1, x2, gate)
    a, b = x1[inl], x2[inl]
    assert count == inl.sum()
    np.testing.assert_allclose(G, gram_numpy(kind, a, b, sampson_weights(kind, M[0], a, b)))


@pytest.mark.parametrize("kind", ["H", "F"])
def test_every_form_fit_is_the_smallest_eigenvector(kind, rng):
    """The inverse-iteration fit of each form equals the eigen-solution of B'GB; with
    exact=False only forms that provably cannot compete may differ."""
    fb = bank(kind)
    for trial in range(4):
        A = rng.normal(size=(40, 9))
        if trial % 2:  # a nearly exact model
            v = rng.normal(size=9)
            A -= np.outer(A @ v, v) / (v @ v) * (1 - 1e-4)
        G = A.T @ A
        ids, M, cost = fb.fit_all(G, rng.normal(size=9))
        _, _, loose = fb.fit_all(G, rng.normal(size=9), exact=False)
        general = np.linalg.eigvalsh(G)[0]
        for k, i in enumerate(ids):
            B = catalog.form(i).basis.astype(float)
            Bn = B / np.sqrt((B * B).sum(0))
            w = np.linalg.eigvalsh(Bn.T @ G @ Bn)[0]
            m = M[k].ravel()
            assert abs(np.linalg.norm(m) - 1) < 1e-12
            assert np.isclose(m @ G @ m, cost[k], rtol=1e-9, atol=1e-12 * np.trace(G))
            assert cost[k] <= w * (1 + 1e-8) + 1e-12 * np.trace(G)
            if loose[k] > w * (1 + 1e-8) + 1e-12 * np.trace(G):
                assert w >= EXACT_FACTOR * general


def test_seven_point_solutions_contain_the_true_f(rng):
    sc = scene("g1f2s1c2t4R4u12Z3a2", rng, n=40, noise=0.0, outliers=0.0, exact_model=True)
    s = sum(sc.image_size) / 2
    a, b = sc.x1 / s, sc.x2 / s
    out = np.empty((3, 9))
    k = K._minimal(1, packed(a, b), np.arange(7), out)
    assert 1 <= k <= 3
    for j in range(k):
        assert abs(np.linalg.det(out[j].reshape(3, 3))) < 1e-10
        assert abs(np.linalg.norm(out[j]) - 1) < 1e-12
    # the true F explains all 40 matches; exactly that solution does
    worst = [sampson("F", out[j].reshape(3, 3), a, b).max() for j in range(k)]
    assert min(worst) < 1e-20


def test_four_point_homography_and_degenerate_sample(rng):
    H = np.array([[1.1, 0.05, 0.2], [-0.03, 0.95, -0.1], [0.02, 0.01, 1.0]])
    a = rng.uniform(-1, 1, size=(10, 2))
    p = np.c_[a, np.ones(10)] @ H.T
    b = p[:, :2] / p[:, 2:]
    out = np.empty((3, 9))
    assert K._minimal(0, packed(a, b), np.arange(4), out) == 1
    est = out[0] * np.sign(out[0][8])
    np.testing.assert_allclose(est, H.ravel() / np.linalg.norm(H), atol=1e-12)
    line = np.c_[np.linspace(-1, 1, 4), np.linspace(-1, 1, 4) * 0.5]  # collinear
    assert K._minimal(0, packed(line, line), np.arange(4), out) == 0


def test_samples_sharing_a_point_or_with_a_twist_are_degenerate(rng):
    """A point matched twice (at most one of its matches is right) gives no model, H or F; an
    H sample whose triangles the views orient differently (a twisted quadrilateral: no plane
    in front of both cameras maps so) or with three points on a line gives none either."""
    H = np.array([[1.1, 0.05, 0.2], [-0.03, 0.95, -0.1], [0.02, 0.01, 1.0]])
    a = np.array([[-0.8, -0.7], [0.9, -0.6], [0.7, 0.8], [-0.6, 0.9], [0.1, 0.2], [-0.3, 0.4],
                  [0.5, -0.2]])  # fmt: skip
    p = np.c_[a, np.ones(7)] @ H.T
    b = p[:, :2] / p[:, 2:]
    out = np.empty((3, 9))
    assert K._minimal(0, packed(a[:4], b[:4]), np.arange(4), out) == 1
    twisted = b[[0, 1, 3, 2]][:4]  # the last two images swapped: the quadrilateral crosses
    assert K._minimal(0, packed(a[:4], twisted), np.arange(4), out) == 0
    shared = b[:4].copy()
    shared[3] = shared[0]  # two points of view 1 matched to one point of view 2
    assert K._minimal(0, packed(a[:4], shared), np.arange(4), out) == 0
    on_line = a[:4].copy()
    on_line[2] = 0.5 * (on_line[0] + on_line[1])
    assert K._minimal(0, packed(on_line, b[:4]), np.arange(4), out) == 0
    sc = scene("g1f2s1c2t4R4u12Z3a2", rng, n=8, noise=0.0)
    f1, f2 = sc.x1[:7] / 500, sc.x2[:7] / 500
    assert K._minimal(1, packed(f1, f2), np.arange(7), out) >= 1
    f2[5] = f2[2]
    assert K._minimal(1, packed(f1, f2), np.arange(7), out) == 0


@pytest.mark.parametrize("coef", [(1, -6, 11, -6), (2, 0, -2, 0), (0, 1, -3, 2), (1, 0, 0, 1)])
def test_cubic_roots(coef):
    got = np.sort(K._real_cubic_roots(*map(float, coef)))
    want = np.sort([r.real for r in np.roots(coef) if abs(r.imag) < 1e-9])
    np.testing.assert_allclose(got, want, atol=1e-10)


@pytest.mark.parametrize("kind", ["H", "F"])
def test_sampling_loop_bailout_keeps_the_exhaustive_best(kind, rng):
    """Dropping a model once its partial cost passes the best kept one must not change the
    winner: compare with every sample's models scored in full."""
    sc = scene("g1f2s1c2t4R4u12Z3a2", rng, n=300, noise=1.0, outliers=0.3)
    s = sum(sc.image_size) / 2
    P = packed(sc.x1 / s, sc.x2 / s)
    m = 4 if kind == "H" else 7
    n = 60
    samples = K.draw_samples(11, 300, m, n)
    assert all(len(set(r)) == m for r in samples)  # distinct matches in every sample
    t2 = (2.0 / s) ** 2
    k = K.KIND[kind]
    best, costs, drawn = K.sample_loop(k, P, 11, m, P, t2, False, np.log(0.01), 2.5, 1.0,
                                       8, n, n, 1, 0.0)  # fmt: skip
    assert drawn == n
    out = np.empty((3, 9))
    allM = []
    for row in samples:
        c = K._minimal(k, P, row, out)
        allM += [out[j].copy() for j in range(c)]
    full = K.capped_sums(k, np.array(allM), P, t2)
    assert np.isclose(costs[0], full.min(), rtol=1e-12)


@pytest.mark.parametrize("kind", ["F", "H"])
def test_sampson_jacobian_of_a_form_is_the_derivative(kind, rng):
    """The compiled LM's residuals of a linear model (a form: M = B x, here B = I) are the
    Sampson distances, with the det residual appended, and its Jacobian their derivative."""
    from motionforms.estimation import lm

    sc = scene("g1f2s1c2t4R4u12Z3a2", rng, n=50, noise=1.0, outliers=0.0)
    s = sum(sc.image_size) / 2
    P = packed(sc.x1 / s, sc.x2 / s)
    M = rng.normal(size=9)
    E, B = np.eye(9, dtype=np.int64), np.eye(9)
    r0, J = lm.sampson_jacobian(kind, E, B, M, P, 0.01, w_det=3.0)
    num = np.empty_like(J)
    for j in range(9):
        h = 1e-7
        Mp = M.copy()
        Mp[j] += h
        num[:, j] = (lm.sampson_jacobian(kind, E, B, Mp, P, 0.01, w_det=3.0)[0] - r0) / h
    np.testing.assert_allclose(J, num, rtol=1e-4, atol=1e-4 * np.abs(num).max())
    dist = np.sqrt(sampson(kind, M.reshape(3, 3), sc.x1 / s, sc.x2 / s))
    n = len(sc.x1)
    got = np.abs(r0[:n]) if kind == "F" else np.hypot(r0[:n], r0[n : 2 * n])
    np.testing.assert_allclose(got * 0.01, dist, rtol=1e-9)
    Mn = M / np.linalg.norm(M)
    assert r0[-1] == pytest.approx(3.0 * np.linalg.det(Mn.reshape(3, 3)), rel=1e-9)


def test_median_is_numpys(rng):
    for n in (1, 2, 5, 8, 256, 257):
        r = rng.normal(size=n)
        r[: n // 3] = r[0]  # ties
        assert K._median(r, np.empty(n)) == np.median(r)


@pytest.mark.parametrize("kind", ["H", "F"])
def test_smooth_residuals_square_to_sampson(kind, rng):
    from motionforms.estimation.geometry import sampson_residuals

    x1, x2 = rng.normal(size=(80, 2)), rng.normal(size=(80, 2))
    M = rng.normal(size=(3, 3))
    r = sampson_residuals(kind, M, x1, x2)
    sq = r**2 if kind == "F" else r[:80] ** 2 + r[80:] ** 2
    np.testing.assert_allclose(sq, sampson(kind, M, x1, x2), rtol=1e-10)


def test_public_minimal_solvers_recover_the_truth():
    """homography_4pt recovers an exact H from 4 matches; one of fundamental_7pt's roots is the
    true F of a two-camera scene (7 exact matches), all of them rank 2 and through the
    matches."""
    rng = np.random.default_rng(7)
    H = np.array([[1.0, 0.1, 0.2], [-0.05, 1.1, -0.1], [0.05, 0.02, 1.0]])
    x1 = rng.uniform(-1, 1, (4, 2))
    y = np.c_[x1, np.ones(4)] @ H.T
    Hh = K.homography_4pt(x1, y[:, :2] / y[:, 2:])
    assert np.allclose(Hh / Hh[2, 2], H / H[2, 2], atol=1e-10)
    assert K.homography_4pt(np.zeros((4, 2)), np.zeros((4, 2))) is None
    X = np.c_[rng.uniform(-1, 1, (7, 2)), rng.uniform(3, 6, 7)]
    th = 0.1
    R = np.array([[np.cos(th), 0, np.sin(th)], [0, 1, 0], [-np.sin(th), 0, np.cos(th)]])
    t = np.array([0.5, 0.1, 0.05])
    X2 = X @ R.T + t
    a, b = X[:, :2] / X[:, 2:], X2[:, :2] / X2[:, 2:]
    tx = np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])
    F = tx @ R
    F /= np.linalg.norm(F)
    Fs = K.fundamental_7pt(a, b)
    assert 1 <= len(Fs) <= 3
    for G in Fs:
        assert abs(np.linalg.det(G)) < 1e-10
        assert np.abs(np.sum((np.c_[b, np.ones(7)] @ G) * np.c_[a, np.ones(7)], 1)).max() < 1e-10
    assert min(min(np.linalg.norm(G - F), np.linalg.norm(G + F)) for G in Fs) < 1e-8
    with pytest.raises(ValueError, match="7, 2"):
        K.fundamental_7pt(a[:6], b[:6])


def test_kind_descriptors_hold_the_chi_square_of_their_codimension():
    """Each kind's quantiles are those of a chi-square with its codimension's degrees of
    freedom (scipy's), and the per-kind tables of the modules are read off the descriptors."""
    from scipy.stats import chi2

    from motionforms.estimation.noise import CODIM
    from motionforms.kind import KINDS, kind
    from motionforms.selection.criteria import CHI2_99

    for name, K_ in KINDS.items():
        assert K_.chi2_99 == pytest.approx(chi2.ppf(0.99, K_.codimension), abs=5e-3)
        assert K_.chi2_median == pytest.approx(chi2.ppf(0.5, K_.codimension), rel=1e-5)
        assert CHI2_99[name] == K_.chi2_99 and CODIM[name] == K_.codimension
        assert bank(name).general.dof == K_.general_dof  # the catalog's general form
        assert K.KIND[name] == K_.code and kind(name) is K_
    with pytest.raises(ValueError, match="unknown kind"):
        kind("E")


@pytest.mark.parametrize("kind", ["H", "F"])
def test_msac_cost_does_not_depend_on_where_the_arrays_lie(kind, rng):
    """Fuzz seed 3's one determinism failure (a parallax chance of 2.8 against 2.67 for the same
    random matches): LLVM's vectorised loop falls back to a scalar one when a run-time check
    cannot rule out that the residuals overlap the matches, which depends on where the
    allocator put them, and with licence to reassociate the two loops summed the costs in
    different orders. With the residuals at every position around the matches, the cost is one
    number, the one of the documented lane order."""
    from motionforms.estimation.kernels.sampling import _msac_cost

    n = 256
    Q = rng.uniform(0, 1, (4, n))
    m = tuple(rng.normal(size=9))
    t2 = float(np.quantile(K.sampson_many(K.KIND[kind], np.array([m]), Q), 0.3))
    costs = set()
    pad = 64  # doubles each side: the overlap checks are about a vector loop's reach
    buf = np.zeros(6 * n + 2 * pad)
    Qv = buf[n + pad : 5 * n + pad].reshape(4, n)
    Qv[...] = Q
    for start in [*range(0, pad + 1), *range(5 * n + pad, 5 * n + 2 * pad + 1)]:
        costs.add(_msac_cost(K.KIND[kind], m, Qv, buf[start : start + n], t2, np.inf))
    capped = np.minimum(K.sampson_many(K.KIND[kind], np.array([m]), Q)[0], t2)
    lanes = [0.0] * 8
    for i, v in enumerate(capped):
        lanes[i % 8] += v
    want = ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) + (
        (lanes[4] + lanes[5]) + (lanes[6] + lanes[7])
    )
    assert costs == {want}
    assert K.capped_sums(K.KIND[kind], np.array([m]), Q, t2)[0] == want


def test_a_changed_kernel_source_drops_the_caches(tmp_path, monkeypatch):
    """numba keys a cache on its own file; a kernel inlining another file's function would keep
    its old code: a change to any compiled source drops every kernel cache, once."""
    from motionforms.estimation.kernels import cache

    src = tmp_path / "kernel.py"
    src.write_text("x = 1\n")
    pyc = tmp_path / "__pycache__"
    pyc.mkdir()
    monkeypatch.setattr(cache, "SOURCES", (src,))
    monkeypatch.setattr(cache, "STAMP", pyc / "stamp")
    (pyc / "kernel.f-1.py312.nbi").write_text("")
    assert cache.drop_stale() and not list(pyc.glob("*.nbi"))  # no stamp yet: dropped
    (pyc / "kernel.f-1.py312.nbi").write_text("")
    assert not cache.drop_stale() and list(pyc.glob("*.nbi"))  # sources unchanged: kept
    src.write_text("x = 2\n")
    assert cache.drop_stale() and not list(pyc.glob("*.nbi"))


def test_a_sample_against_the_oriented_epipolar_constraint_gives_not_its_f(rng):
    """A match moved along its epipolar line to the other side of the epipole still satisfies
    x2' F x1 = 0, but no scene in front of both cameras gives it (Chum, Werner and Matas): the
    7-point solver keeps the true F for the scene's sample and drops it for the moved one."""
    sc = scene("g1f2s1c2t4R4u12Z3a2", rng, n=40, noise=0.0)
    a, b = sc.x1 / 500, sc.x2 / 500
    out = np.empty((3, 9))
    k = K._minimal(1, packed(a, b), np.arange(7), out)
    worst = [sampson("F", out[j].reshape(3, 3), a, b).max() for j in range(k)]
    assert min(worst) < 1e-16
    F = out[int(np.argmin(worst))].reshape(3, 3)
    e2 = np.linalg.svd(F.T)[2][-1]
    moved = b.copy()
    moved[0] = 2 * e2[:2] / e2[2] - b[0]  # through the epipole, on the same line
    assert abs(np.r_[moved[0], 1] @ F @ np.r_[a[0], 1]) < 1e-9
    k = K._minimal(1, packed(a, moved), np.arange(7), out)
    assert all(sampson("F", out[j].reshape(3, 3), a[1:], b[1:]).max() > 1e-12 for j in range(k))


def test_a_singular_homography_explains_no_match(rng):
    """A rank-1 matrix maps every point onto one: its Sampson distances are small near that
    point although it is no homography (random matches in a small image selected one)."""
    x1, x2 = rng.normal(size=(50, 2)) * 0.1, rng.normal(size=(50, 2)) * 0.1
    rank1 = np.outer([0.0, 0.0, 1.0], [0.49, 0.87, 0.0])  # everything onto the origin
    good = np.array([[1.0, 0.02, 0.01], [-0.01, 0.98, 0.0], [0.0, 0.01, 1.0]])
    assert np.isinf(sampson("H", rank1, x1, x2)).all()
    assert np.isfinite(sampson("H", good, x1, x2)).all()
    both = np.stack([rank1, good]).reshape(-1, 9)
    r = K.sampson_many(0, both, packed(x1, x2))
    assert np.isinf(r[0]).all() and np.isfinite(r[1]).all()
    sums = K.capped_sums(0, both, packed(x1, x2), 0.5)
    assert sums[0] == 50 * 0.5 and sums[1] < 50 * 0.5
