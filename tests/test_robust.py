"""The robust general fits (LMedS and MSAC) and the criteria, against known truth."""

import numpy as np
import pytest

from motionforms import catalog
from motionforms.analysis import analyze
from motionforms.estimation.coordinates import Coordinates
from motionforms.estimation.robust import robust_general
from motionforms.selection.criteria import g_aic, gric
from motionforms.synthetic import scene

GENERAL = {"H": "p3g1f2b1B1c2T1t13R4u4Z3a2", "F": "g1f2s1c2t4R4u12Z3a2"}


def _internal(sc):
    c = Coordinates.for_image(sc.image_size, None, None)
    return c, c.to_internal(sc.x1), c.to_internal(sc.x2)


@pytest.mark.parametrize("kind", ["H", "F"])
@pytest.mark.parametrize("scorer,outliers", [("lmeds", 0.3), ("msac", 0.3), ("msac", 0.6)])
def test_general_fit_finds_the_inliers_and_the_noise(kind, scorer, outliers):
    """LMedS (the papers' scorer, up to 50 % outliers) and MSAC (a given threshold, beyond):
    the inlier set matches the truth and the noise level is estimated within 20 % (30 % for F
    among 60 % outliers: an F's residual is a distance to a line, and more random outliers fall
    near their epipolar lines than near a point)."""
    sc = scene(GENERAL[kind], np.random.default_rng(5), n=500, noise=0.7, outliers=outliers)
    c, a, b = _internal(sc)
    thr = 3.0 / c.scale if scorer == "msac" else None
    fit = robust_general(kind, a, b, np.random.default_rng(0), scorer=scorer, threshold=thr,
                         max_hypotheses=2000)  # fmt: skip
    truth = ~sc.outlier
    tp = (fit.inliers & truth).sum()
    assert tp / truth.sum() > 0.9  # recall
    assert tp / fit.inliers.sum() > 0.95  # precision (random outliers can fall near a model)
    assert abs(fit.sigma * c.scale / 0.7 - 1) < (0.3 if kind == "F" and outliers > 0.5 else 0.2)


def test_a_point_matched_many_times_does_not_make_a_singular_homography():
    """Real tentative matches can match one point of the second view from dozens of the
    first (a blob everything resembles). A rank-1 homography, everything onto that point,
    explains all of them exactly; with more of them than the plane has inliers, it won the
    sampling and its noise level was 0. The plane's H must be found, with its noise level."""
    rng = np.random.default_rng(8)
    sc = scene(GENERAL["H"], rng, n=60, noise=0.7, outliers=0.1)
    hub_x1 = rng.uniform(0, 1, size=(70, 2)) * sc.image_size
    hub_x2 = np.tile(sc.x2[~sc.outlier][0], (70, 1))
    c = Coordinates.for_image(sc.image_size, None, None)
    a = c.to_internal(np.vstack([sc.x1, hub_x1]))
    b = c.to_internal(np.vstack([sc.x2, hub_x2]))
    fit = robust_general("H", a, b, np.random.default_rng(0), threshold=3.0 / c.scale)
    sv = np.linalg.svd(fit.M, compute_uv=False)
    assert sv[2] / sv[0] > 1e-3  # not the singular H
    truth = np.r_[~sc.outlier, np.zeros(70, bool)]
    tp = (fit.inliers & truth).sum()
    assert tp / truth.sum() > 0.9 and fit.inliers[60:].sum() <= 1
    assert abs(fit.sigma * c.scale / 0.7 - 1) < 0.3


def test_general_fit_is_reproducible_with_a_seed():
    sc = scene(GENERAL["F"], np.random.default_rng(6), n=300, noise=0.5, outliers=0.3)
    _, a, b = _internal(sc)
    f1 = robust_general("F", a, b, np.random.default_rng(3), threshold=0.005)
    f2 = robust_general("F", a, b, np.random.default_rng(3), threshold=0.005)
    assert np.array_equal(f1.M, f2.M) and f1.hypotheses == f2.hypotheses


def test_criteria_formulas():
    """GRIC (Torr) and geometric AIC (Kanatani) by hand: 10 matches, residuals 1 sigma^2
    each but one outlier, capped at 4 for H and lower for F by the difference of the per-match
    term (ln 4 for GRIC, 2 for G-AIC), so that it costs both kinds alike; H (d = 2) with k = 3,
    F (d = 3) with k = 7."""
    e2 = np.r_[np.ones(9), 100.0] * 0.25  # sigma = 0.5
    assert np.isclose(gric(e2, 0.5, "H", 3), 9 + 4 + np.log(4) * 2 * 10 + np.log(40) * 3)
    f = 9 + 4 - np.log(4) + np.log(4) * 3 * 10 + np.log(40) * 7
    assert np.isclose(gric(e2, 0.5, "F", 7), f)
    assert np.isclose(g_aic(e2, 0.5, "H", 3), 9 + 4 + 2 * (2 * 10 + 3))
    assert np.isclose(g_aic(e2, 0.5, "F", 7), 9 + 4 - 2 + 2 * (3 * 10 + 7))
    # an outlier, per-match term included, costs H and F the same
    assert np.isclose(gric(e2[-1:], 0.5, "F", 0), gric(e2[-1:], 0.5, "H", 0))


@pytest.mark.parametrize(
    "label", ["p3g1f1b1B1c1T1t13R4u9Z3a2", "p3g1f3b1B1c1T1t13R1u4Z3a2", "g1f2s1c1t1R1u24Z3a2"]
)
def test_geometric_aic_selects_a_form_that_contains_the_truth(label):
    """Kanatani's AIC charges 2 per parameter (GRIC ln 4n): it may keep a form with more
    parameters than needed, but the form must contain the true one (its subspace holds the
    true form's), and GRIC must select the true form itself."""
    sc = scene(label, np.random.default_rng(1), n=400, noise=0.5, outliers=0.2)
    true = catalog.form(catalog.case(label).form)
    aic = analyze(sc.x1, sc.x2, image_size=sc.image_size, criterion="g-aic", cases=False)
    B = catalog.form(aic.selected.form).basis.astype(float)
    both = np.c_[B, true.basis.astype(float)]
    assert np.linalg.matrix_rank(both) == np.linalg.matrix_rank(B)
    g = analyze(sc.x1, sc.x2, image_size=sc.image_size, criterion="gric", cases=False)
    assert g.selected.form == true.id


def test_an_outlier_costs_h_and_f_the_same_between_kinds():
    """For the choice between H and F, a far outlier adds the same to both criteria."""
    from motionforms.selection.criteria import cross_kind_value

    e2 = np.ones(50) * 0.01
    far = np.r_[e2, 1e6]
    for name in ("gric", "g-aic"):
        dh = cross_kind_value(name, far, 0.1, "H", 8) - cross_kind_value(name, e2, 0.1, "H", 8)
        df = cross_kind_value(name, far, 0.1, "F", 7) - cross_kind_value(name, e2, 0.1, "F", 7)
        # one more match also raises the lambda2 k term through n: compare the outlier's part
        dh -= (np.log(4 * 51) - np.log(4 * 50)) * 8 * (name == "gric")
        df -= (np.log(4 * 51) - np.log(4 * 50)) * 7 * (name == "gric")
        assert np.isclose(dh, df)


@pytest.mark.parametrize("kind", ["H", "F"])
def test_many_outliers_keep_the_right_kind(kind):
    """70 % outliers: a general motion is still an F (an outlier costs an F no more than an
    H), and a rotating camera still an H (its H explains the F's inliers)."""
    sc = scene(GENERAL[kind], np.random.default_rng(2), n=500, noise=0.5, outliers=0.7)
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, cases=False)
    assert a.status == "ok" and a.selected.kind == kind
    inl = a.selected.inliers(a.sigma)
    assert (inl & ~sc.outlier).sum() > 0.8 * (~sc.outlier).sum()


def test_matches_sharing_a_point_are_grouped_and_credited_once():
    from motionforms.estimation.robust import best_of_each, credited, one_per_point

    x1 = np.array([[0, 0], [1, 0], [2, 0], [3, 0], [4, 0]], float)
    x2 = np.array([[0, 1], [0, 1], [5, 1], [6, 1], [7, 1]], float)
    assert one_per_point(x1, x1 + 1) is None  # every match its own points
    x1[3] = x1[2]  # match 3 shares match 2's first point; 0 and 1 share a second point
    g = one_per_point(x1, x2)
    assert g[0] == g[1] and g[2] == g[3] and len({g[0], g[2], g[4]}) == 3
    chain = x2.copy()
    chain[2] = chain[1]  # 1 shares with 0 (view 2) and now 2 with 1, 3 with 2 (view 1)
    assert len(set(one_per_point(x1, chain)[:4])) == 1
    r = np.array([4.0, 1.0, 2.0, 2.0, 9.0])
    assert best_of_each(r, g).tolist() == [False, True, True, False, True]  # ties: the first
    assert np.isinf(credited(r, g)[[0, 3]]).all() and credited(r, None) is r


def test_a_point_matched_many_times_does_not_pull_the_epipole():
    """An F with its epipole at a point matched from many others explains all those matches,
    whatever their first points; with more of them than the scene has inliers it won. Of the
    matches sharing a point only one is credited, and the scene's F is found."""
    rng = np.random.default_rng(3)
    sc = scene(GENERAL["F"], rng, n=100, noise=0.5, outliers=0.0)
    hub_x1 = rng.uniform(0, 1, size=(150, 2)) * sc.image_size
    hub_x2 = np.tile(rng.uniform(0.2, 0.8, size=2) * sc.image_size, (150, 1))
    c = Coordinates.for_image(sc.image_size, None, None)
    a = c.to_internal(np.vstack([sc.x1, hub_x1]))
    b = c.to_internal(np.vstack([sc.x2, hub_x2]))
    fit = robust_general("F", a, b, np.random.default_rng(0), threshold=3.0 / c.scale)
    assert fit.inliers[:100].sum() > 90 and fit.inliers[100:].sum() <= 1
    assert abs(fit.sigma * c.scale / 0.5 - 1) < 0.3


@pytest.mark.parametrize("seed", range(4))
def test_a_few_inliers_do_not_measure_a_noise_level_of_zero(seed):
    """With a dozen inliers among many outliers, the best F can be a 7-point sample's own,
    through 7 matches exactly. Those residuals are the fit's, not the noise: their median had
    given a noise level of 1e-9 px, at which the analysis found no inlier for any form (the
    CMP pair ExtremeZoom). With no more equations than the fit absorbs, the noise level is the
    threshold's prior, not zero."""
    rng = np.random.default_rng(seed)
    sc = scene(GENERAL["F"], rng, n=12, noise=1.0, outliers=0.0)
    c = Coordinates.for_image(sc.image_size, None, None)
    junk = rng.uniform(0, 1, size=(2, 40, 2)) * sc.image_size
    a = c.to_internal(np.vstack([sc.x1, junk[0]]))
    b = c.to_internal(np.vstack([sc.x2, junk[1]]))
    fit = robust_general("F", a, b, np.random.default_rng(0), threshold=3.0 / c.scale,
                         max_hypotheses=2000)  # fmt: skip
    assert 0.2 < fit.sigma * c.scale < 3.0
