"""The noise model of real matches, the radial lens distortion and repeated matches (issue 10)."""

import numpy as np
import pytest

from motionforms.analysis import analyze
from motionforms.estimation.distortion import (
    distort,
    fit_homography_division,
    transfer_residuals,
    undistort,
)
from motionforms.estimation.noise import mixture_scale, outlier_density


def test_mixture_scale_recovers_the_noise_and_the_inlier_share():
    """Gaussian residual vectors (sigma 0.01) mixed with 30 % outliers uniform over the box:
    EM gives back sigma and the share, for H (2-vectors) and F (signed distances)."""
    rng = np.random.default_rng(0)
    box = rng.uniform(-1, 1, (4000, 2))
    for kind, dim in (("H", 2), ("F", 1)):
        inl = rng.normal(0, 0.01, (2800, dim))
        out = rng.uniform(-1, 1, (1200, dim)) * (1 if dim == 2 else np.hypot(2, 2) / 2)
        r = np.r_[(inl**2).sum(1), (out**2).sum(1)]
        s, share = mixture_scale(kind, r, 0.05, outlier_density(kind, box))
        assert abs(s - 0.01) < 0.0006 and abs(share - 0.7) < 0.03


def test_mixture_scale_widens_with_heavy_tails():
    """Inliers with a heavy tail (t with 3 degrees of freedom): the mixture's sigma is above
    the median-based scale of the core (which the noise floors had to make up for), and below
    the tail-dominated standard deviation (the far tail goes to the outliers)."""
    rng = np.random.default_rng(1)
    e = 0.01 * rng.standard_t(3, (3000, 2))
    r = (e**2).sum(1)
    s, _ = mixture_scale("H", r, 0.01, 0.25)
    median_scale = np.sqrt(np.median(r) / 1.386294)
    assert 1.1 * median_scale < s < 0.9 * float(np.sqrt((e**2).mean()))


def test_division_model_round_trip():
    x = np.random.default_rng(2).uniform(-0.7, 0.7, (100, 2))
    for lam in (-0.3, 0.0, 0.2):
        assert np.allclose(undistort(distort(x, lam), lam), x, atol=1e-12)


def test_division_fit_recovers_the_lens_of_a_distorted_rotation():
    """A camera turning about its centre seen through a barrel lens (12 px at the corners):
    H with a division parameter, fitted from the undistorted truth's H with lambda 0, recovers
    lambda, and its transfer residuals are the noise's; H alone cannot fit them."""
    rng = np.random.default_rng(3)
    w, h, f, s = 800, 600, 600.0, 700.0
    c = np.array([(w - 1) / 2, (h - 1) / 2])
    K = np.array([[f, 0, c[0]], [0, f, c[1]], [0, 0, 1]])
    a_, b_ = np.radians(6.0), np.radians(3.0)
    R = np.array([[np.cos(a_), 0, np.sin(a_)], [0, 1, 0], [-np.sin(a_), 0, np.cos(a_)]])
    R = R @ np.array([[np.cos(b_), -np.sin(b_), 0], [np.sin(b_), np.cos(b_), 0], [0, 0, 1]])
    Hp = K @ R @ np.linalg.inv(K)
    u1 = np.c_[rng.uniform(0, w, 600), rng.uniform(0, h, 600)]
    p = np.c_[u1, np.ones(600)] @ Hp.T
    u2 = p[:, :2] / p[:, 2:]
    T = np.array([[1 / s, 0, -c[0] / s], [0, 1 / s, -c[1] / s], [0, 0, 1]])
    Hi = T @ Hp @ np.linalg.inv(T)  # the homography in internal units
    lam = -2.0e-7 * s * s
    a = distort((u1 - c) / s, lam) + rng.normal(0, 0.4 / s, (600, 2))
    b = distort((u2 - c) / s, lam) + rng.normal(0, 0.4 / s, (600, 2))
    H, got, std = fit_homography_division(Hi, a, b)
    assert abs(got - lam) < 0.05 * abs(lam) and abs(got - lam) < 4 * std * 0.4 / s
    rms = np.sqrt(2 * transfer_residuals(H, got, a, b).mean()) * s
    H0, _, _ = fit_homography_division(Hi, a, b, free_lambda=False)
    rms0 = np.sqrt(2 * transfer_residuals(H0, 0.0, a, b).mean()) * s
    # the noise alone: 0.4 px in each view, a 2-D transfer error of rms 0.4 * 2 = 0.8 px
    assert rms < 0.9 and rms0 > 1.1 * rms


def _rotation_scene(rng, lam_px2, n=400, w=800, h=600, f=600.0, noise=0.4):
    """A camera turning about its centre (pan and roll) seen through a lens of division model
    lam_px2 (per px^2) about the image centre: the truth is an H of the undistorted points."""
    c = np.array([(w - 1) / 2, (h - 1) / 2])
    K = np.array([[f, 0, c[0]], [0, f, c[1]], [0, 0, 1]])
    a, b = np.radians(6.0), np.radians(3.0)
    R = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    R = R @ np.array([[np.cos(b), -np.sin(b), 0], [np.sin(b), np.cos(b), 0], [0, 0, 1]])
    H = K @ R @ np.linalg.inv(K)
    u1 = np.c_[rng.uniform(0, w, 4 * n), rng.uniform(0, h, 4 * n)]
    p = np.c_[u1, np.ones(len(u1))] @ H.T
    u2 = p[:, :2] / p[:, 2:]
    s = (w + h) / 2  # the internal scale: lambda per px^2 times s^2
    x1 = c + s * distort((u1 - c) / s, lam_px2 * s * s)
    x2 = c + s * distort((u2 - c) / s, lam_px2 * s * s)
    keep = ((x1 > 0) & (x1 < [w, h]) & (x2 > 0) & (x2 < [w, h])).all(1)
    x1, x2 = x1[keep][:n], x2[keep][:n]
    x1 = x1 + rng.normal(0, noise, x1.shape)
    x2 = x2 + rng.normal(0, noise, x2.shape)
    return x1, x2, (w, h)


def test_distorted_rotation_is_an_h_with_the_lens_recovered():
    """Barrel distortion of 12 px at the corners turns a pure rotation into matches no
    homography fits; the division model is adopted, its lambda recovered, and the kind is H."""
    lam = -2.0e-7
    x1, x2, size = _rotation_scene(np.random.default_rng(3), lam)
    a = analyze(x1, x2, image_size=size, seed=0, cases=False)
    d = a.to_dict()["distortion"]
    assert d["adopted"] and a.selected.kind == "H"
    assert abs(d["lambda_per_px2"] - lam) < 0.1 * abs(lam)
    assert a.sigma * a.coordinates.scale < 0.6  # the 0.4 px noise, not the distortion


def test_no_distortion_is_not_adopted():
    """The same rotation without distortion: one parameter more does not pay its penalty."""
    x1, x2, size = _rotation_scene(np.random.default_rng(4), 0.0)
    a = analyze(x1, x2, image_size=size, seed=0, cases=False)
    assert not a.to_dict()["distortion"]["adopted"] and a.selected.kind == "H"


def test_repeated_matches_count_once():
    """A match listed three times is one observation: the analysis of the repeated list is
    that of the list without repeats."""
    x1, x2, size = _rotation_scene(np.random.default_rng(5), 0.0, n=200)
    rep1, rep2 = np.r_[x1, x1[:50], x1[:50]], np.r_[x2, x2[:50], x2[:50]]
    a, b = analyze(rep1, rep2, image_size=size, cases=False), analyze(x1, x2, image_size=size,
                                                                      cases=False)  # fmt: skip
    assert a.to_dict()["input"]["duplicate_matches"] == 100
    assert a.selected.form == b.selected.form and np.isclose(a.sigma, b.sigma)


@pytest.mark.slow
def test_the_lens_error_enters_the_parameters_standard_errors():
    """A pan and roll (6.7 deg) through a barrel lens, the focal given: the division model is
    adopted, and the rotation angle's standard error includes the lens model's own (its
    ``std_lens``). That part is what the angle does when the matches are undistorted with
    lambda moved by its standard error: measured here on analyses of matches we undistort
    ourselves (no lens model in them), it agrees within a factor of two."""
    lam = -4.0e-7
    x1, x2, size = _rotation_scene(np.random.default_rng(5), lam)
    a = analyze(x1, x2, image_size=size, focal=600.0, seed=0)
    d, p = a.to_dict()["distortion"], a.parameters
    assert d["adopted"] and p["case"] is not None
    q = p["rotation_angle_deg"]
    assert abs(q["value"] - 6.7) < 0.5
    assert q["std_lens"] > 0 and q["std"] >= q["std_lens"]
    c = np.array([(size[0] - 1) / 2, (size[1] - 1) / 2])
    angles = []
    for l2 in (d["lambda_per_px2"] + d["lambda_per_px2_std"],
               d["lambda_per_px2"] - d["lambda_per_px2_std"]):  # fmt: skip
        u1, u2 = c + undistort(x1 - c, l2), c + undistort(x2 - c, l2)
        b = analyze(u1, u2, image_size=size, focal=600.0, seed=0, distortion=False)
        angles.append(b.parameters["rotation_angle_deg"]["value"])
    moved = abs(angles[0] - angles[1]) / 2
    assert 0.5 * moved <= q["std_lens"] <= 2 * moved, (q, angles)
