"""The compiled Levenberg-Marquardt of the homography with a division parameter
(``distortion._lm_division``) against the pure-numpy reference it replaced."""

import numpy as np
import pytest

from motionforms.estimation.distortion import (
    _division_jacobian,
    _fit_homography_division_numpy,
    _transfer,
    distort,
    fit_homography_division,
    undistort,
)


def _scene(seed, n=150, noise=1e-3, outliers=0, lam=None):
    """Points in [-0.6, 0.6]^2 (internal units) through a lens of division parameter lam (drawn
    in [-0.3, 0.3]), mapped by a homography near the identity, Gaussian noise in both views;
    the first ``outliers`` matches replaced by random points. Returns (a start for the fit,
    a, b, the true lambda)."""
    rng = np.random.default_rng(seed)
    H = np.eye(3) + 0.05 * rng.normal(size=(3, 3))
    H[2, :2] *= 0.5
    lam = rng.uniform(-0.3, 0.3) if lam is None else lam
    a = rng.uniform(-0.6, 0.6, (n, 2))
    p = np.c_[undistort(a, lam), np.ones(n)] @ H.T
    b = distort(p[:, :2] / p[:, 2:], lam)
    a = a + rng.normal(0, noise, a.shape)
    b = b + rng.normal(0, noise, b.shape)
    if outliers:
        b[:outliers] = rng.uniform(-0.6, 0.6, (outliers, 2))
    return H + 0.01 * rng.normal(size=(3, 3)), a, b, lam


def _cost(H, lam, a, b):
    r = _transfer(H.ravel(), a, b, lam)
    return float(r @ r)


def _same_fit(M, a, b, **kw):
    """The compiled fit and the reference agree: H up to sign, lambda, its standard error,
    and the compiled fit's cost is no higher."""
    H, lam, std = fit_homography_division(M, a, b, **kw)
    Hr, lamr, stdr = _fit_homography_division_numpy(M, a, b, **kw)
    assert abs(np.linalg.norm(H) - 1) < 1e-12
    sign = np.sign(np.vdot(H, Hr))
    assert np.linalg.norm(H - sign * Hr) < 1e-6
    assert abs(lam - lamr) < 1e-6
    if np.isinf(stdr):
        assert np.isinf(std)
    else:
        assert abs(std - stdr) < 1e-3 * stdr
    assert _cost(H, lam, a, b) <= _cost(Hr, lamr, a, b) * (1 + 1e-6)
    return H, lam, std


@pytest.mark.parametrize("seed", range(6))
def test_compiled_fit_matches_the_reference(seed):
    M, a, b, _ = _scene(seed)
    H, lam, std = _same_fit(M, a, b)
    assert np.isfinite(std) and lam != 0.0


@pytest.mark.parametrize("seed", range(6))
def test_compiled_fit_of_h_alone_matches_the_reference(seed):
    M, a, b, _ = _scene(seed)
    _, lam, std = _same_fit(M, a, b, free_lambda=False)
    assert lam == 0.0 and np.isinf(std)


@pytest.mark.parametrize("seed", range(6))
def test_compiled_fit_with_outliers_matches_the_reference(seed):
    M, a, b, _ = _scene(seed, outliers=3)
    _same_fit(M, a, b)
    _same_fit(M, a, b, free_lambda=False)


def test_compiled_fit_clips_lambda_as_the_reference():
    """Lambda pushed against a bound below the truth: the same clipped fit, no standard
    error (its column of the Jacobian is zero)."""
    M, a, b, _ = _scene(11, lam=0.25)
    H, lam, std = _same_fit(M, a, b, max_lambda=0.05)
    assert lam == 0.05 and np.isinf(std)


def test_compiled_fit_honours_iters():
    M, a, b, _ = _scene(12)
    for iters in (0, 1, 2):
        _same_fit(M, a, b, iters=iters)
    H, lam, std = fit_homography_division(M, a, b, iters=0)
    assert lam == 0.0 and np.isinf(std)
    assert np.allclose(np.abs(H), np.abs(M / np.linalg.norm(M)))


@pytest.mark.parametrize("seed", range(4))
def test_compiled_fit_recovers_lambda(seed):
    """Noise-free-ish data (1e-5): the true lambda within 4 standard errors (std times the
    residuals' scale), and the residuals are the noise's."""
    M, a, b, lam_true = _scene(seed, noise=1e-5)
    H, lam, std = _same_fit(M, a, b)
    n = len(a)
    sigma = np.sqrt(_cost(H, lam, a, b) / (2 * n - 9))
    assert sigma < 3e-5
    assert abs(lam - lam_true) < 4 * std * sigma


def test_analytic_jacobian_matches_finite_differences():
    """Over all 9 entries of h and lambda (rows 0-9 of the transposed Jacobian), and with f
    held at 1e6 where the distortion's root is not real."""
    rng = np.random.default_rng(5)
    a = rng.uniform(-0.6, 0.6, (40, 2))
    b = rng.uniform(-0.6, 0.6, (40, 2))
    h = (np.eye(3) + 0.05 * rng.normal(size=(3, 3))).ravel()
    for lam, scale in ((0.27, 1.0), (-0.3, 1.0), (0.4, 2.0)):
        hs = h.copy()
        hs[:6] *= scale  # scale > 1: some points beyond the distortion's real roots
        JT = np.empty((10, 2 * len(a)))
        _division_jacobian(hs, lam, a, JT)
        r = _transfer(hs, a, b, lam)
        far = np.abs(r) > 1e3
        if scale > 1:
            assert far.any() and not far.all()
        for k in range(10):
            e = 1e-7
            hk, lk = hs.copy(), lam
            if k < 9:
                hk[k] += e
            else:
                lk += e
            num = (_transfer(hk, a, b, lk) - r) / e
            tol = 1e-5 * (1 + np.abs(num))
            tol[far] = 1e-6 * np.abs(num[far]) + 1e-3  # f = 1e6 there
            assert np.all(np.abs(JT[k] - num) < tol), k
