"""Heavy-tailed noise in the final estimates (issue 10, item 2): the Student t's degrees of
freedom chosen by the residuals, and the per-match weights of the compiled
Levenberg-Marquardt that reweight by it."""

import numpy as np
import pytest

from motionforms import catalog
from motionforms.estimation import lm
from motionforms.estimation.coordinates import Coordinates
from motionforms.estimation.geometry import packed, sampson
from motionforms.estimation.pipeline import Candidate, reweighted, tail_dof
from motionforms.selection.criteria import criterion_value
from motionforms.synthetic import scene


@pytest.mark.parametrize("d", [1, 2])
def test_the_residuals_choose_the_gaussian_or_their_tail(d):
    """Squared residuals of Gaussian noise choose the Gaussian (no reweighting); those of a
    Student t of 3 degrees of freedom choose 3 (d: the residual's dimension, 1 for F, 2 for
    H)."""
    rng = np.random.default_rng(0)
    assert np.isinf(tail_dof((rng.normal(size=(3000, d)) ** 2).sum(axis=1), d))
    t = rng.standard_t(3, size=(3000, d)) if d == 1 else (
        rng.normal(size=(3000, d)) / np.sqrt(rng.chisquare(3, size=(3000, 1)) / 3))  # fmt: skip
    assert tail_dof((t**2).sum(axis=1), d) == 3.0


@pytest.mark.parametrize("d", [1, 2])
def test_a_tail_needs_evidence_beyond_its_parameter(d):
    """With Schwarz's penalty (half ln n, as the mixture weights ask), a few hundred Gaussian
    residuals (a roll's 400 inliers) keep the Gaussian: the likelihood alone preferred a t of
    20-100 for a third of such samples, by less than one unit, which turned the case fits'
    mixture weights off; a t of 5 on as many is still recognised."""
    rng = np.random.default_rng(1)
    pen = 0.5 * np.log(400)
    samples = [(rng.normal(size=(400, d)) ** 2).sum(axis=1) for _ in range(30)]
    assert sum(np.isfinite(tail_dof(x, d, pen)) for x in samples) <= 1
    assert sum(np.isfinite(tail_dof(x, d)) for x in samples) >= 5  # what the penalty is for
    t = rng.normal(size=(400, d)) / np.sqrt(rng.chisquare(5, size=(400, 1)) / 5)
    assert tail_dof((t**2).sum(axis=1), d, pen) in (3.0, 5.0, 8.0)


def _general_f_scene():
    """A general motion's matches (internal coordinates, 0.5 px of Gaussian noise), its noise
    level there and its true F (unit norm)."""
    sc = scene("g1f2s1c2t4R4u12Z3a2", np.random.default_rng(1), n=200, noise=0.5)
    c = Coordinates.for_image(sc.image_size)
    a, b = c.to_internal(sc.x1), c.to_internal(sc.x2)
    M = np.linalg.inv(c.T).T @ sc.M_px @ np.linalg.inv(c.T)
    return a, b, 0.5 / c.scale, M / np.linalg.norm(M)


def test_unit_weights_are_no_weights_and_a_null_weight_drops_a_match():
    """The weighted Levenberg-Marquardt: weights of 1 give the unweighted fit, and a match of
    (almost) no weight leaves the fit as it is without that match."""
    a, b, s, M = _general_f_scene()
    E, C, x0 = np.eye(9, dtype=np.int64), np.eye(9), M.ravel()  # the general F: M = x
    b = b.copy()
    b[0] += 0.05  # one gross outlier
    plain, _ = lm.fit_sampson("F", E, C, x0, packed(a, b), s, 200, homogeneous=True)
    ones, _ = lm.fit_sampson("F", E, C, x0, packed(a, b), s, 200, homogeneous=True,
                             weights=np.ones(len(a)))  # fmt: skip
    assert np.allclose(ones, plain, atol=1e-12)
    w = np.ones(len(a))
    w[0] = 1e-16
    dropped, _ = lm.fit_sampson("F", E, C, plain, packed(a, b), s, 200, homogeneous=True,
                                weights=w)  # fmt: skip
    without, _ = lm.fit_sampson("F", E, C, plain, packed(a[1:], b[1:]), s, 200,
                                homogeneous=True)  # fmt: skip
    sign = np.sign(dropped @ without)
    assert np.allclose(sign * dropped, without, atol=1e-6)
    assert not np.allclose(np.sign(plain @ without) * plain, without, atol=1e-4)


def test_a_gaussian_final_estimate_is_not_reweighted():
    """On Gaussian noise the residuals choose the Gaussian: the candidate comes back as it
    was (the synthetic benchmarks keep their least-squares estimates)."""
    a, b, s, M = _general_f_scene()
    form = catalog.form("F251")
    e2 = sampson("F", M, a, b)
    cand = Candidate("F251", "F", 7, M, e2, float(criterion_value("gric", e2, s, "F", 7)))
    assert reweighted(cand, form, a, b, s, "gric", 5, 3) is cand


def test_a_heavy_tailed_final_estimate_is_reweighted():
    """Noise with a Student t's tails (2 degrees of freedom, as real matches' few-px errors)
    chooses a t: the candidate is refitted, and its criterion is that of its new matrix."""
    sc = scene("g1f2s1c2t4R4u12Z3a2", np.random.default_rng(1), n=300, noise=0.0)
    g = np.random.default_rng(7)
    c = Coordinates.for_image(sc.image_size)
    x1 = sc.x1 + 0.5 * g.standard_t(2, sc.x1.shape)
    x2 = sc.x2 + 0.5 * g.standard_t(2, sc.x2.shape)
    a, b, s = c.to_internal(x1), c.to_internal(x2), 0.5 / c.scale
    M = np.linalg.inv(c.T).T @ sc.M_px @ np.linalg.inv(c.T)
    M = M / np.linalg.norm(M)
    e2 = sampson("F", M, a, b)
    cand = Candidate("F251", "F", 7, M, e2, float(criterion_value("gric", e2, s, "F", 7)))
    out = reweighted(cand, catalog.form("F251"), a, b, s, "gric", 5, 3)
    assert out is not cand and not np.allclose(out.M, M)
    assert out.criterion == pytest.approx(
        float(criterion_value("gric", sampson("F", out.M, a, b), s, "F", 7))
    )


def test_inlier_posterior_of_a_known_mixture():
    """Gaussian inliers (sigma 1, 2-D residuals) and uniform outliers over a 200 x 200 box: the
    mixture's sigma and share come back, the weights average to the share, the core's are near
    1 and the far outliers' near 0."""
    from motionforms.estimation.noise import inlier_posterior, mixture_scale

    rng = np.random.default_rng(3)
    inl = rng.normal(size=(800, 2))
    out = rng.uniform(-100, 100, size=(200, 2))
    r = np.concatenate([(inl**2).sum(1), (out**2).sum(1)])
    sigma, share = mixture_scale("H", r, 1.5, 1 / 200**2)
    assert abs(share - 0.8) < 0.02 and abs(sigma - 1.0) < 0.05
    w = inlier_posterior("H", r, sigma, share, 1 / 200**2)
    assert abs(w.mean() - share) < 0.01
    assert (w[:800][r[:800] < 4] > 0.99).all()
    assert (w[800:][r[800:] > 100] < 1e-6).all()


@pytest.mark.parametrize("tails", ["gaussian", "heavy"])
def test_cases_take_the_mixture_weights_where_the_residuals_are_gaussian(tails, monkeypatch):
    """A pan's case is fitted with each match weighted by its inlier probability where the
    noise is Gaussian (no gate cuts the tail), and to the gated matches, unweighted, where the
    residuals choose a Student t."""
    from motionforms import analyze

    seen = []
    fit = lm.fit_sampson

    def spy(kind, E, C, th, P, sigma, iters, *args, **kw):
        if "homogeneous" not in kw:  # a case's fit
            seen.append(kw.get("weights") is not None)
        return fit(kind, E, C, th, P, sigma, iters, *args, **kw)

    monkeypatch.setattr(lm, "fit_sampson", spy)
    sc = scene("p3g1f2b1B1c1T1t13R4u1Z3a2", np.random.default_rng(2), n=400,
               noise=0.5 if tails == "gaussian" else 0.0, outliers=0.2)  # fmt: skip
    x1, x2 = sc.x1, sc.x2
    if tails == "heavy":
        g = np.random.default_rng(5)
        x1 = x1 + 0.5 * g.standard_t(2, size=x1.shape)
        x2 = x2 + 0.5 * g.standard_t(2, size=x2.shape)
    a = analyze(x1, x2, image_size=sc.image_size)
    assert a.parameters.get("case") is not None and seen
    assert all(seen) if tails == "gaussian" else not any(seen)


def test_a_gaussian_final_estimate_is_the_mixtures_maximum_likelihood():
    """On Gaussian noise with outliers, the polished estimate is refitted by the mixture's
    weights (nearly every inlier weighs nearly 1, none is cut at the 99 % gate): it differs
    from the gated least squares (``mixture_steps=0``). Heavy-tailed residuals take the
    gate's path."""
    from dataclasses import replace

    from motionforms.estimation.pipeline import mixture_weights, polish
    from motionforms.options import RobustOptions

    sc = scene("g1f2s1c2t4R4u12Z3a2", np.random.default_rng(1), n=400, noise=0.5, outliers=0.2)
    c = Coordinates.for_image(sc.image_size)
    a, b, s = c.to_internal(sc.x1), c.to_internal(sc.x2), 0.5 / c.scale
    M = np.linalg.inv(c.T).T @ sc.M_px @ np.linalg.inv(c.T)
    M = M / np.linalg.norm(M)
    e2 = sampson("F", M, a, b)
    w = mixture_weights("F", e2, s, b, 0.01)
    assert w is not None and (w[~sc.outlier] > 0.5).mean() > 0.99
    form = catalog.form("F251")
    cand = Candidate("F251", "F", 7, M, e2, float(criterion_value("gric", e2, s, "F", 7)))
    gated = polish(cand, form, a, b, s, "gric", options=replace(RobustOptions(), mixture_steps=0))
    mixed = polish(cand, form, a, b, s, "gric")
    assert not np.allclose(gated.M, mixed.M)
    heavy = e2 + s**2 * np.random.default_rng(2).standard_t(2, len(e2)) ** 2
    assert mixture_weights("F", heavy, s, b, 0.01) is None  # a t: the gate's path


@pytest.mark.parametrize("seed", [24, 55])
def test_a_gaussian_roll_s_case_is_fitted_as_its_true_inliers_give(seed):
    """A roll (one parameter, 500 matches, 1 px of Gaussian noise, 20 % outliers) whose
    residuals a t of 100 fitted marginally better than the Gaussian: its case was fitted to
    the form's 99 % gate, whose cut tail left it 4x (seed 24) and 1.4x (seed 55) as far from the
    truth as the same case fitted to the true inliers. With the mixture's weights it is within
    5 % of that."""
    from motionforms.analysis import analyze
    from motionforms.interpretation.fitting import fit_case

    label = "p3g1f1b1B1c1T1t13R4u9Z3a2"
    sc = scene(label, np.random.default_rng(seed), n=500, noise=1.0, outliers=0.2)
    an = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=seed)
    c = an.coordinates
    a, b = c.to_internal(sc.x1), c.to_internal(sc.x2)
    sel = an.selected
    oracle = fit_case(catalog.form(sel.form), an.parameters["case"], sel.M, a, b, ~sc.outlier,
                      an.sigma, "gric", seed=seed)  # fmt: skip

    def error(M):  # rms transfer error over a grid of the image, px
        w, h = sc.image_size
        g = np.stack(np.meshgrid(np.linspace(0, w, 20), np.linspace(0, h, 20)), -1)
        X = np.c_[g.reshape(-1, 2), np.ones(400)]
        p, q = X @ M.T, X @ sc.M_px.T
        return np.sqrt(np.mean(np.sum((p[:, :2] / p[:, 2:] - q[:, :2] / q[:, 2:]) ** 2, 1)))

    ours = error(np.array(an.parameters["matrix_px"]))
    assert ours <= 1.05 * error(c.homography_to_pixels(oracle.M))
