"""Cases the matches cannot tell apart: reported beside the case (issue 10, item 4: "the
several cases that explain the data equally, with the evidence gap")."""

import numpy as np
import pytest

from motionforms.analysis import analyze
from motionforms.cli.text import _parameters_text
from motionforms.report import pair_report
from motionforms.synthetic import scene


def _alike(a) -> list[dict]:
    return a.to_dict()["parameters"].get("equally_explained_by", [])


def test_a_general_motion_reads_as_two_focals_or_as_a_displaced_principal_point():
    """Two unknown focals with the principal points known, and one known focal with an unknown
    common principal point, each take an F's 7 degrees of freedom with 5 of the motion: both
    fit any general F exactly (Bougnoux 1998), so the criterion cannot prefer either. The
    reported one (the principal point at the centre, the usual prior) names the other, here
    the truth: a known focal of 700 px, the principal point some 40 px off the centre."""
    for seed in (1, 3):
        sc = scene("g1f1s1c2t4R4u12Z3a2", np.random.default_rng(seed), n=500)
        a = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=0)
        p = a.to_dict()["parameters"]
        assert "free focal; principal point known" in p["case_description"]
        other = [q for q in _alike(a) if "constant principal point" in q["case_description"]]
        assert other and abs(other[0]["criterion_gap"]) < 1e-3, _alike(a)
        text = _parameters_text(p)
        assert f"cannot tell it from {other[0]['case']} (focal known; constant " in text


def test_a_roll_reads_as_a_perspective_or_an_orthographic_camera():
    """About the optical axis, with the focal and the principal point known, a perspective
    camera's homography K R K^-1 is the image's rotation about its centre, which an
    orthographic camera's rotation gives too."""
    sc = scene("p3g1f1b1B1c1T1t13R4u9Z3a2", np.random.default_rng(1), n=400)
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=0)
    assert "perspective projection" in a.to_dict()["parameters"]["case_description"]
    assert any(q["case_description"].startswith("orthographic projection") for q in _alike(a))


def test_a_pan_has_no_equal_reading():
    """A pan's homography is projective (its last row is not (0, 0, 1)): no affine camera
    explains it, and the axis's other sign is the same reading, not another."""
    sc = scene("p3g1f2b1B1c1T1t13R4u1Z3a2", np.random.default_rng(2), n=400)
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=0)
    assert "rotation about the y-axis" in a.to_dict()["parameters"]["case_description"]
    assert _alike(a) == []
    assert "cannot tell" not in _parameters_text(a.to_dict()["parameters"])


@pytest.mark.slow
def test_the_report_names_the_equal_readings(tmp_path):
    sc = scene("g1f1s1c2t4R4u12Z3a2", np.random.default_rng(1), n=500)
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=0)
    blank = np.zeros((sc.image_size[1], sc.image_size[0]), np.uint8)
    html = pair_report(tmp_path, a, blank, blank).read_text(encoding="utf-8")
    assert "The matches cannot tell it from <code>" in html
    assert "(focal known; constant principal point; criterion" in html


def test_a_rotations_expansions_are_not_other_readings():
    """A first- or second-order rotation (R2, R3) about the same axis is the exact rotation's
    expansion, not another reading of the matches (CMP boat had listed both beside the exact
    one); another projection is."""
    from types import SimpleNamespace

    from motionforms.interpretation.backtrack import _equally

    def fit(label, criterion):
        return SimpleNamespace(label=label, criterion=criterion)

    best = fit("p1g1f3s1b1B1c1R4r1a2u9W3T2t5D3Z3", 100.0)
    others = [fit("p1g1f3s1b1B1c1R2r1a2u9W3T2t5D3Z3", 100.0),
              fit("p1g1f3s1b1B1c1R3r1a2u13W3T2t5D3Z3", 100.0),
              fit("p3g1f3s1b1B1c1R4r1a2u9W3T2t5D3Z3", 100.4),
              fit("p2g1f3s1b1B1c1R4r1a2u9W3T2t5D3Z3", 101.5)]  # fmt: skip
    got = _equally(best, [best, *others], 1.0, {id(f): "H1" for f in [best, *others]})
    assert [q["case"] for q in got["equally_explained_by"]] == [others[2].label]
    assert got["equally_explained_by"][0]["criterion_gap"] == 0.4
    assert got["equally_explained_by"][0]["differs"] == "perspective projection"
    assert _equally(best, [best, *others[:2]], 1.0, {id(f): "H1" for f in others}) == {}
