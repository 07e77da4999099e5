"""The radial fundamental matrix: a 3-D scene seen through a distorting lens (issue 10)."""

import numpy as np
import pytest

from motionforms.analysis import analyze
from motionforms.estimation.distortion import (
    distort,
    epipolar_division_residuals,
    fit_fundamental_division,
    undistort,
)
from motionforms.estimation.geometry import sampson_f
from motionforms.options import AnalyzeOptions, LensOptions
from motionforms.rotations import cross_matrix, rotation
from motionforms.synthetic import scene

W, H, FOCAL = 800, 600, 600.0
CENTRE = np.array([(W - 1) / 2, (H - 1) / 2])
SCALE = (W + H) / 2  # the analysis's internal unit without a focal: lambda_px2 * SCALE^2


def _stereo(rng, lam_px2, n=400, noise=0.4, outliers=0.15):
    """Points 3 to 8 m away, the second camera 30 cm to the right and turned by 2 degrees about
    y, both through one lens of division model ``lam_px2`` (per px^2) about the image centre.
    Returns the pixel matches, the true F of the undistorted internal coordinates and the
    outlier mask."""
    K = np.array([[FOCAL, 0, CENTRE[0]], [0, FOCAL, CENTRE[1]], [0, 0, 1]])
    R = rotation([0.0, 1.0, 0.0], 2.0)
    t = np.array([-0.3, 0.02, 0.05])
    m = 6 * n
    X = np.c_[rng.uniform(-4, 4, m), rng.uniform(-3, 3, m), rng.uniform(3, 8, m)]
    p1 = X @ K.T
    p2 = (X @ R.T + t) @ K.T
    u1, u2 = p1[:, :2] / p1[:, 2:], p2[:, :2] / p2[:, 2:]
    lam = lam_px2 * SCALE**2
    x1 = CENTRE + SCALE * distort((u1 - CENTRE) / SCALE, lam)
    x2 = CENTRE + SCALE * distort((u2 - CENTRE) / SCALE, lam)
    keep = ((x1 > 0) & (x1 < [W, H]) & (x2 > 0) & (x2 < [W, H])).all(1)
    x1, x2 = (
        x1[keep][:n] + rng.normal(0, noise, (n, 2)),
        x2[keep][:n] + rng.normal(0, noise, (n, 2)),
    )
    bad = rng.random(n) < outliers
    x2[bad] = np.c_[rng.uniform(0, W, bad.sum()), rng.uniform(0, H, bad.sum())]
    Ki = np.array([[FOCAL / SCALE, 0, 0], [0, FOCAL / SCALE, 0], [0, 0, 1]])  # internal K
    F = np.linalg.inv(Ki).T @ cross_matrix(t) @ R @ np.linalg.inv(Ki)
    return x1, x2, F / np.linalg.norm(F), bad


def _internal(x):
    return (x - CENTRE) / SCALE


def test_residuals_are_sampson_distances_in_the_distorted_images():
    """The constraint x2u' F x1u as a function of the four distorted coordinates: its value over
    the norm of its numerical gradient is the residual; with lambda 0, the plain Sampson."""
    rng = np.random.default_rng(0)
    x1, x2, F, bad = _stereo(rng, -4e-7, n=50, outliers=0.0)
    a, b, lam = _internal(x1), _internal(x2), -4e-7 * SCALE**2

    def constraint(p):
        u1, u2 = undistort(p[:, :2], lam), undistort(p[:, 2:], lam)
        return np.einsum("ni,ij,nj->n", np.c_[u2, np.ones(len(p))], F, np.c_[u1, np.ones(len(p))])

    P, h = np.c_[a, b], 1e-7
    grad = np.stack([(constraint(P + h * e) - constraint(P - h * e)) / (2 * h)
                     for e in np.eye(4)], axis=1)  # fmt: skip
    expected = constraint(P) ** 2 / (grad**2).sum(1)
    assert np.allclose(epipolar_division_residuals(F, lam, a, b), expected, rtol=1e-5)
    assert np.allclose(epipolar_division_residuals(F, 0.0, a, b), sampson_f(F, a, b), rtol=1e-10)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_radial_f_recovers_the_lens(seed):
    """From the true F and lambda 0 on the inliers: lambda within 4 of its standard errors
    (about 13 % of a lens of 30 px at the corners), an F of rank 2, residuals at the noise's
    level; the same fit without lambda leaves a residual sum that lambda's penalty under GRIC
    (ln 4n) is far from explaining."""
    lam_px2, noise = -5e-7, 0.4
    x1, x2, F, bad = _stereo(np.random.default_rng(seed), lam_px2, noise=noise)
    a, b = _internal(x1[~bad]), _internal(x2[~bad])
    Fd, lam, std = fit_fundamental_division(F, a, b)
    truth = lam_px2 * SCALE**2
    assert abs(lam - truth) < 4 * std * noise / SCALE and abs(lam - truth) < 0.25 * abs(truth)
    s = np.linalg.svd(Fd, compute_uv=False)
    assert s[2] < 1e-12 * s[0]
    chi2 = epipolar_division_residuals(Fd, lam, a, b).sum() * (SCALE / noise) ** 2
    F0, _, _ = fit_fundamental_division(F, a, b, free_lambda=False)
    chi2_0 = epipolar_division_residuals(F0, 0.0, a, b).sum() * (SCALE / noise) ** 2
    # the noise alone: each residual a distance of variance about noise^2, n - 8 of them
    assert abs(chi2 - len(a)) < 4 * np.sqrt(2 * len(a))
    assert chi2_0 - chi2 > 4 * np.log(4 * len(a))


def test_distorted_3d_scene_adopts_the_lens_with_the_f():
    """A 3-D scene through a barrel lens: no plane explains it, the radial F pays its
    parameter, lambda is recovered, and the kind stays F."""
    lam_px2 = -5e-7
    x1, x2, _, _ = _stereo(np.random.default_rng(4), lam_px2)
    an = analyze(x1, x2, image_size=(W, H), seed=0, cases=False)
    d = an.to_dict()["distortion"]
    assert d["adopted"] and d["f_division_criterion"] < d["f_criterion"]
    assert abs(d["lambda_per_px2"] - lam_px2) < 0.15 * abs(lam_px2)
    assert an.selected.kind == "F"
    assert an.sigma * an.coordinates.scale < 0.6  # the 0.4 px noise, not the lens


@pytest.mark.parametrize("seed", [5, 6, 7])
def test_undistorted_3d_scene_keeps_no_lens(seed):
    """The same scene without distortion: lambda does not pay its penalty."""
    x1, x2, _, _ = _stereo(np.random.default_rng(seed), 0.0)
    an = analyze(x1, x2, image_size=(W, H), seed=0, cases=False)
    d = an.to_dict()["distortion"]
    assert d["f_criterion"] is not None and not d["adopted"] and an.selected.kind == "F"


@pytest.mark.parametrize("seed", [0, 1])
def test_a_lens_the_general_f_absorbs_is_found_through_the_forms(seed):
    """Rectified stereo (a translation along x, no rotation) through a barrel lens of -8e-7
    per px^2: the general F bends its epipolar lines to the lens, and its own radial test
    takes too little of it (-5.9 to -7.6e-7 on seeds 0-3, the form then F8 or F27). Searched
    through the forms (``LensOptions.search``), the lens is the one that lets the 0-parameter
    form of rectified stereo, F1, explain the matches: lambda within 5 % of the truth, F1 and
    its case. Without the lens the search adopts none."""
    lam = -8e-7
    sc = scene("g1f2s1c1t1R1u24Z3a2", np.random.default_rng(seed), n=300, noise=0.5,
               outliers=0.2)  # fmt: skip
    w, h = sc.image_size
    c = np.array([(w - 1) / 2, (h - 1) / 2])
    searched = AnalyzeOptions(lens=LensOptions(search="always"))
    x1, x2 = c + distort(sc.x1 - c, lam), c + distort(sc.x2 - c, lam)
    an = analyze(x1, x2, image_size=(w, h), seed=seed, options=searched)
    d = an.distortion
    assert d["adopted"] and abs(d["lambda_per_px2"] - lam) < 0.05 * abs(lam)
    assert "search" in d and an.selected.form == "F1"
    assert an.parameters["case"] == "p3g1f1s1b1B1c1R1r1a2u1W3T2t1D3Z3"
    clean = analyze(sc.x1, sc.x2, image_size=(w, h), seed=seed, options=searched)
    assert not clean.distortion["adopted"] and clean.selected.form == "F1"
