"""One consistent final decision and plausible cases (issue 10, items 1 and 4)."""

import numpy as np
import pytest

from motionforms.analysis import analyze
from motionforms.analysis.decision import _final_estimates
from motionforms.estimation.coordinates import Coordinates
from motionforms.estimation.pipeline import fit_forms
from motionforms.interpretation.choice import determines_nothing, implausible
from motionforms.options import DEFAULT
from motionforms.selection.criteria import parameter_penalty
from motionforms.synthetic import scene

LABELS = ["p3g1f1b1B1c1T1t13R4u9Z3a2", "p3g1f2b1B1c1T1t13R4u1Z3a2", "g1f2s1c1t4R4u12Z3a2",
          "g1f2s1c1t1R1u24Z3a2"]  # fmt: skip


@pytest.mark.parametrize("label", LABELS)
def test_final_estimates_never_raise_a_criterion(label):
    """Every candidate that comes out of the final estimation has a criterion no higher than
    the estimate it went in with by more than one parameter's penalty (a polish that would
    raise it more is not kept)."""
    sc = scene(label, np.random.default_rng(1), n=400, noise=0.5, outliers=0.2)
    c = Coordinates.for_image(sc.image_size)
    a, b = c.to_internal(sc.x1), c.to_internal(sc.x2)
    res = fit_forms(a, b, np.random.default_rng(0), threshold=3 / c.scale)
    before = {x.form: x.criterion for x in res.candidates}
    after, final = _final_estimates(res.candidates, a, b, res.sigma, "gric", DEFAULT.selection,
                                    DEFAULT.robust)  # fmt: skip
    one = parameter_penalty("gric", len(a))
    assert final and all(x.criterion <= before[x.form] + one for x in after)
    assert [x.criterion for x in after] == sorted(x.criterion for x in after)


@pytest.mark.parametrize("label", LABELS)
def test_every_candidate_that_can_still_win_is_polished(label):
    """The best of each kind is polished, and every candidate left as it was could not have
    won: its estimate is at least the tie plus the largest gain a polish gave above the best."""
    sc = scene(label, np.random.default_rng(3), n=400, noise=0.5, outliers=0.2)
    c = Coordinates.for_image(sc.image_size)
    a, b = c.to_internal(sc.x1), c.to_internal(sc.x2)
    res = fit_forms(a, b, np.random.default_rng(0), threshold=3 / c.scale)
    before = {x.form: x.criterion for x in res.candidates}
    sel = DEFAULT.selection
    after, final = _final_estimates(res.candidates, a, b, res.sigma, "gric", sel, DEFAULT.robust)
    for kind in ("H", "F"):
        of_kind = [x for x in res.candidates if x.kind == kind]
        if of_kind:
            assert min(of_kind, key=lambda x: x.criterion).form in final
    gain = max(before[f] - p.criterion for f, p in final.items())
    best = min(x.criterion for x in after)
    if len(final) < sel.max_polished:
        assert all(before[x.form] >= best + gain + sel.tie for x in after if x.form not in final)


@pytest.mark.parametrize("label", LABELS)
def test_selected_form_is_the_first_of_the_table(label):
    """The ranking, the H-or-F line and the selection agree: the selected form heads the table,
    its kind is the H-or-F line's, and where it is not the lowest criterion ``why`` says which
    rule put it first."""
    sc = scene(label, np.random.default_rng(2), n=400, noise=0.5, outliers=0.2)
    d = analyze(sc.x1, sc.x2, image_size=sc.image_size).to_dict()
    sel, table = d["selected"], d["ranking"]
    assert table[0]["form"] == sel["form"] and table[0]["criterion"] == sel["criterion"]
    if d["h_vs_f"]:
        assert d["h_vs_f"]["chosen"] == sel["kind"] or "case" in sel["why"]
    if sel["why"] == "lowest criterion":
        assert all(r["criterion"] >= sel["criterion"] for r in table)
    else:
        assert any(r["criterion"] < sel["criterion"] for r in table)


def test_a_focal_outside_a_pinhole_lens_is_implausible():
    """adam (CMP) had reported a rotation with a 147 px focal for a 600 px wide image: a
    horizontal field of view of 2 atan(300 / 147) = 128 degrees, wider than a rectilinear
    lens; 560 px (56 degrees) is a camera's."""
    why = implausible({"focal_px": {"value": 147.0, "std": 3.0}}, (600, 450))
    assert why is not None and "128 degrees" in why
    assert implausible({"focal_px": {"value": 560.0, "std": 3.0}}, (600, 450)) is None
    # a long telephoto (0.9 degrees) is outside, an undetermined focal is not judged
    assert implausible({"focal_px": {"value": 40000.0, "std": 900.0}}, (600, 450))
    assert implausible({"focal_px": {"value": 40000.0, "std": None}}, (600, 450)) is None


def test_principal_point_far_from_the_centre_is_implausible():
    p = {"principal_point_px": {"value": [1740.0, 322.0], "std": [40.0, 30.0]}}
    assert implausible(p, (1600, 1200)) is not None  # leafs (CMP) had reported this
    p = {"principal_point_px": {"value": [830.0, 580.0], "std": [40.0, 30.0]}}
    assert implausible(p, (1600, 1200)) is None


def test_a_case_that_determines_nothing_is_no_evidence():
    """A case with its rotation, translation and focal all undetermined and only the axis its
    label fixes says nothing; a case whose values are all fixed by its label (rectified
    stereo: no rotation, translation along x) is an answer; one determined value is too."""
    fixed = {"value": [-1.0, 0.0, 0.0], "std": [0.0, 0.0, 0.0]}
    none = {"value": None, "std": None}
    nothing = {"rotation_axis": fixed, "rotation_angle_deg": none, "focal_px": none,
               "translation_direction": {"value": [None] * 3, "std": [None] * 3}}  # fmt: skip
    assert determines_nothing(nothing) is not None
    assert determines_nothing({"translation_direction": fixed}) is None
    some = {**nothing, "focal_px": {"value": 1200.0, "std": 25.0}}
    assert determines_nothing(some) is None


def test_a_focal_that_contradicts_the_given_one_is_implausible():
    """The stereo rig's pair 08 with its focal given (534.8 px): a case with a free constant
    focal fitted 2144 +- 169 px, absorbing the lens error, and reported a 12.5 deg rotation
    for a rig that turns by 1. More than 3 standard errors from what the user said is not
    this camera; within them, or without a given focal, the same case stands."""
    size = (640, 480)
    far = {"focal_px": {"value": 2144.0, "std": 169.0}}
    near = {"focal_px": {"value": 600.0, "std": 169.0}}
    why = implausible(far, size, given_focal=534.8)
    assert why is not None and "from the given 534.8 px" in why
    assert implausible(near, size, given_focal=534.8) is None
    assert implausible(far, size) is None
    # a focal the data do not determine is not judged
    assert (
        implausible({"focal_px": {"value": 2144.0, "std": None}}, size, given_focal=534.8) is None
    )
