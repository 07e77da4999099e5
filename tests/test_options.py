"""The option dataclasses: checked before any work, and read by the stages they name."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from motionforms import analyze
from motionforms.errors import InvalidInputError
from motionforms.options import (
    DEFAULT,
    AnalyzeOptions,
    BacktrackOptions,
    LensOptions,
    PlausibilityOptions,
    RobustOptions,
    SelectionOptions,
)
from motionforms.synthetic import scene


@pytest.mark.parametrize(
    "bad",
    [
        AnalyzeOptions(backtrack=BacktrackOptions(starts=0)),
        AnalyzeOptions(backtrack=BacktrackOptions(screen_margin=float("nan"))),
        AnalyzeOptions(backtrack=BacktrackOptions(max_regated=1.5)),
        AnalyzeOptions(backtrack=BacktrackOptions(max_fits=2.5)),
        AnalyzeOptions(backtrack=BacktrackOptions(case_gate=1.0)),
        AnalyzeOptions(backtrack=BacktrackOptions(case_gate=0.0)),
        AnalyzeOptions(backtrack=BacktrackOptions(fit_steps=0)),
        AnalyzeOptions(robust=RobustOptions(min_inlier_weight=1.0)),
        AnalyzeOptions(robust=RobustOptions(min_inlier_weight="0.01")),
        AnalyzeOptions(robust=RobustOptions(mixture_steps=-1)),
        AnalyzeOptions(robust=RobustOptions(tail_steps=0)),
        AnalyzeOptions(robust=RobustOptions(local_optimisations=0)),
        AnalyzeOptions(backtrack=BacktrackOptions(screen_steps=2.5)),
        AnalyzeOptions(plausibility=PlausibilityOptions(fov_deg=(120.0, 1.0))),
        AnalyzeOptions(selection=SelectionOptions(planar_share=0.0)),
        AnalyzeOptions(selection=SelectionOptions(max_polished=True)),
        AnalyzeOptions(robust=RobustOptions(min_hypotheses=(64, 4096), max_hypotheses=(32, 128))),
        AnalyzeOptions(robust=RobustOptions(max_hypotheses=(10,))),
        AnalyzeOptions(lens=LensOptions(points=-1)),
        AnalyzeOptions(lens=LensOptions(search="yes")),
        AnalyzeOptions(lens=LensOptions(search=True)),
        AnalyzeOptions(lens=LensOptions(search_corners=(-0.1, 0.1))),
        AnalyzeOptions(lens=LensOptions(search_corners=(-0.1, 0.0, 0.1))),
        AnalyzeOptions(lens=LensOptions(search_corners=(-1.5, -0.1, 0.1))),
        AnalyzeOptions(lens=LensOptions(search_steps=0)),
        AnalyzeOptions(selection=BacktrackOptions()),
    ],
)
def test_bad_options_are_refused_before_any_work(bad):
    with pytest.raises(InvalidInputError):
        analyze(np.zeros((10, 2)), np.zeros((10, 2)), image_size=(640, 480), options=bad)


def test_options_must_be_analyze_options():
    with pytest.raises(InvalidInputError, match="AnalyzeOptions"):
        analyze(np.zeros((10, 2)), np.zeros((10, 2)), image_size=(640, 480), options={"tie": 1})


def test_defaults_are_the_defaults():
    sc = scene("p3g1f1b1B1c1T1t13R4u9Z3a2", np.random.default_rng(2), n=300, noise=0.5,
               outliers=0.2)  # fmt: skip
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size).to_dict()
    b = analyze(sc.x1, sc.x2, image_size=sc.image_size, options=AnalyzeOptions()).to_dict()
    assert a == b and DEFAULT == AnalyzeOptions()


def test_backtrack_options_reach_the_search():
    """A roll is backtracked through the simplest parameterisations of its form first; with
    one of them only, fewer are tried."""
    sc = scene("p3g1f1b1B1c1T1t13R4u9Z3a2", np.random.default_rng(2), n=400, noise=0.5,
               outliers=0.2)  # fmt: skip
    full = analyze(sc.x1, sc.x2, image_size=sc.image_size).parameters
    opts = AnalyzeOptions(backtrack=replace(BacktrackOptions(), simplest=1, max_screen=1))
    one = analyze(sc.x1, sc.x2, image_size=sc.image_size, options=opts).parameters
    assert len(full["cases_tried"]) > 1
    assert len(one["cases_tried"]) == 1


def test_step_budgets_reach_the_fits(monkeypatch):
    """The screening's and the case fits' Levenberg-Marquardt run at most the options' steps
    per parameter plus one (a pan: its case has an angle and a focal)."""
    from motionforms.estimation import lm

    seen = {"screen": set(), "fit": set()}
    screen_fit, fit_sampson = lm.screen_fit, lm.fit_sampson

    def spy_screen(E, C, starts, target, L, tol, agreeing, iters_target, iters_data):
        seen["screen"].add((iters_target // (starts.shape[1] + 1),
                            iters_data // (starts.shape[1] + 1)))  # fmt: skip
        return screen_fit(E, C, starts, target, L, tol, agreeing, iters_target, iters_data)

    def spy_fit(kind, E, C, th, P, sigma, iters, *args, **kw):
        if "homogeneous" not in kw:  # a case's fit (a form's passes its scale, and det weight)
            seen["fit"].add(iters // (len(th) + 1))
        return fit_sampson(kind, E, C, th, P, sigma, iters, *args, **kw)

    monkeypatch.setattr(lm, "screen_fit", spy_screen)
    monkeypatch.setattr(lm, "fit_sampson", spy_fit)
    sc = scene("p3g1f2b1B1c1T1t13R4u1Z3a2", np.random.default_rng(2), n=300, noise=0.5,
               outliers=0.2)  # fmt: skip
    opts = AnalyzeOptions(
        backtrack=replace(BacktrackOptions(), screen_steps=7, linearised_steps=5, fit_steps=11)
    )
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, options=opts)
    assert a.parameters["case"] is not None
    assert seen["screen"] == {(7, 5)}
    assert seen["fit"] == {11}


def test_local_optimisations_reach_the_general_fits(monkeypatch):
    """``RobustOptions.local_optimisations``: LO-RANSAC from that many of the best sampled
    hypotheses of each general fit; more never leaves a higher truncated cost."""
    from motionforms.estimation import pipeline

    seen, costs = [], {}
    robust_general = pipeline.robust_general

    def spy(kind, x1, x2, rng, **kw):
        seen.append(kw["local_optimisations"])
        fit = robust_general(kind, x1, x2, rng, **kw)
        t2 = kw["threshold"] ** 2
        costs.setdefault(kw["local_optimisations"], []).append(
            float(np.minimum(fit.residuals, t2).sum())
        )
        return fit

    monkeypatch.setattr(pipeline, "robust_general", spy)
    sc = scene("p3g1f2b1B1c1T2t4R4u4Z3a2", np.random.default_rng(3), n=120, noise=1.0,
               outliers=0.4)  # fmt: skip
    for lo in (1, 4):
        opts = AnalyzeOptions(robust=replace(RobustOptions(), local_optimisations=lo))
        analyze(sc.x1, sc.x2, image_size=sc.image_size, options=opts, cases=False)
    assert set(seen) == {1, 4}
    # the general F is fitted first: the same samples (one seed), LO from the same best one
    # first, then from three more: no higher truncated cost
    assert costs[4][0] <= costs[1][0] * (1 + 1e-9)


@pytest.mark.parametrize("kind", ["H", "F"])
def test_chi2_quantile_is_the_chi_square_s(kind):
    """The gates are chi-square quantiles of the kind's codimension (scipy's, independently)."""
    from scipy.stats import chi2

    from motionforms.kind import KINDS

    k = KINDS[kind]
    for q in (0.5, 0.9, 0.999, 0.9999):
        assert k.chi2_quantile(q) == pytest.approx(chi2.ppf(q, k.codimension), rel=1e-9)
    # at 0.99 the constant the final estimates' gate uses, rounded as it is
    assert k.chi2_quantile(0.99) == k.chi2_99
    assert k.chi2_99 == pytest.approx(chi2.ppf(0.99, k.codimension), abs=6e-3)


def test_case_gate_reaches_the_case_fit():
    """A roll's case fitted to the matches within the 99.9 % gate instead of the 99 % one:
    the same case, on more matches, its angle moved by a fraction of its standard error. The
    noise is a Student t of 3 degrees of freedom: the gate is for heavy tails (a Gaussian's
    cases are fitted with the mixture's weights)."""
    rng = np.random.default_rng(3)
    sc = scene("p3g1f1b1B1c1T1t13R4u9Z3a2", rng, n=400, noise=0.0, outliers=0.2)
    x2 = sc.x2 + np.where(sc.outlier[:, None], 0.0, 0.7 * rng.standard_t(3, size=sc.x2.shape))
    p = analyze(sc.x1, x2, image_size=sc.image_size).parameters
    opts = AnalyzeOptions(backtrack=replace(BacktrackOptions(), case_gate=0.999))
    q = analyze(sc.x1, x2, image_size=sc.image_size, options=opts).parameters
    assert p["case"] == q["case"]
    a, b = p["rotation_angle_deg"], q["rotation_angle_deg"]
    assert a["value"] != b["value"]
    assert abs(a["value"] - b["value"]) < a["std"]


def test_plausibility_options_reach_the_choice():
    """A pan's recovered focal (a 1.0-degree field of view is not a lens of 1-120 when the
    range starts at 170 px of focal) is refused under a range that excludes it."""
    sc = scene("p3g1f2b1B1c1T1t13R4u1Z3a2", np.random.default_rng(1), n=400, noise=0.5,
               outliers=0.2)  # fmt: skip
    p = analyze(sc.x1, sc.x2, image_size=sc.image_size).parameters
    f = p.get("focal_px", {}).get("value")
    assert f is not None
    w = sc.image_size[0]
    fov = float(np.degrees(2 * np.arctan(w / 2 / f)))
    narrow = PlausibilityOptions(fov_deg=(fov + 5, 170.0))  # the recovered focal is too long
    q = analyze(sc.x1, sc.x2, image_size=sc.image_size,
                options=AnalyzeOptions(plausibility=narrow)).parameters  # fmt: skip
    assert q.get("focal_px", {}).get("value") != pytest.approx(f)


def test_selection_options_reach_the_decision():
    """A general motion's F shows parallax far beyond chance; under a parallax test that no F
    can pass, the H is selected, and the H-or-F evidence says why."""
    sc = scene("g1f2s1c2t4R4u12Z3a2", np.random.default_rng(5), n=400, noise=0.5, outliers=0.2)
    base = analyze(sc.x1, sc.x2, image_size=sc.image_size, cases=False)
    opts = AnalyzeOptions(selection=SelectionOptions(parallax_z=1e9))
    strict = analyze(sc.x1, sc.x2, image_size=sc.image_size, cases=False, options=opts)
    assert base.selected.kind == "F" and base.h_vs_f["parallax"]["z"] > 3
    assert strict.selected.kind == "H" and strict.h_vs_f["why"] == "no parallax"


def test_status_and_reason_codes():
    """The outcome is a Status that compares with its string; degenerate data carry a reason
    code; a case not recovered says why as a code too."""
    from motionforms import Reason, Status

    rng = np.random.default_rng(0)
    few = analyze(rng.uniform(0, 100, (8, 2)), rng.uniform(0, 100, (8, 2)), image_size=(100, 100))
    assert few.status is Status.DEGENERATE and few.status == "degenerate"
    assert few.reason_code is Reason.TOO_FEW_MATCHES
    d = few.to_dict()
    assert d["status"] == "degenerate" and d["reason_code"] == "too_few_matches"
    line = np.c_[np.linspace(0, 99, 50), np.full(50, 40.0)]
    assert analyze(line, line + 1, image_size=(100, 100)).reason_code is Reason.ON_A_LINE
    sc = scene("p3g1f2b1B1c1T1t13R4u1Z3a2", np.random.default_rng(1), n=400, noise=0.5,
               outliers=0.2)  # fmt: skip
    ok = analyze(sc.x1, sc.x2, image_size=sc.image_size).to_dict()
    assert ok["reason_code"] is None and ok["parameters"]["case"] is not None
    # a pan's 708 px focal (a 59-degree field of view) under lenses of 1-1.5 degrees only
    opts = AnalyzeOptions(plausibility=PlausibilityOptions(fov_deg=(1.0, 1.5)))
    p = analyze(sc.x1, sc.x2, image_size=sc.image_size, options=opts).to_dict()["parameters"]
    assert p["case"] is None and p["reason_code"] == "implausible" and "focal" in p["reason"]
