"""The principal point a case assumes at the image centre: its share of the uncertainty
(``std_centre``), and the quantities it leaves without information."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from motionforms.analysis import analyze, analyze_images
from motionforms.interpretation.choice import uninformative
from motionforms.options import PlausibilityOptions
from physics import general_motion

W, H = 1280, 720
RIG = Path(__file__).resolve().parents[2] / "shared" / "realdata" / "opencv_samples"


@pytest.mark.slow
def test_an_assumed_principal_point_is_counted_in_the_uncertainty():
    """A real camera's principal point is off the image centre by a few per cent; a case that
    takes it at the centre fits the motion with that error. With the point 2 % off on each
    axis, the angle of a general motion is 3-6 of its noise's standard errors from the truth;
    with the centre's share (``std_centre``, for 2 %: ``PlausibilityOptions.centre_std``) the
    errors are within 2 of them."""
    off = (0.02 * W, -0.02 * H)
    z, z_centre = [], []
    for trial in range(4):
        centre = ((W - 1) / 2 + off[0], (H - 1) / 2 + off[1])
        x1, x2 = general_motion(np.random.default_rng(1000 + trial), centre=centre)
        q = analyze(x1, x2, image_size=(W, H), seed=trial).parameters["rotation_angle_deg"]
        z.append((q["value"] - 8.0) / q["std"])
        z_centre.append((q["value"] - 8.0) / np.hypot(q["std"], q["std_centre"]))
    assert min(np.abs(z)) > 3, z
    assert max(np.abs(z_centre)) < 2, z_centre


def test_a_given_principal_point_has_no_share_of_the_uncertainty():
    """Where the user gives the principal point nothing is assumed: no ``std_centre``, and the
    same standard errors."""
    centre = ((W - 1) / 2 + 20, (H - 1) / 2 - 10)
    x1, x2 = general_motion(np.random.default_rng(7), centre=centre)
    p = analyze(x1, x2, image_size=(W, H), seed=0, principal_point=centre).parameters
    q = p["rotation_angle_deg"]
    assert "std_centre" not in q and "assumed" not in p
    assert abs(q["value"] - 8.0) < 4 * q["std"]


def test_a_quantity_as_uncertain_as_its_whole_range_is_uninformative():
    """No information: a standard error no smaller than a uniform distribution's over the
    quantity's range (checked against samples of it): an angle's half turn, a unit vector's
    sphere, the logarithm of a focal over the lens range."""
    rng = np.random.default_rng(0)
    angle = np.std(rng.uniform(0, 180, 200_000))
    assert uninformative("rotation_angle_deg", 10.0, 1.01 * angle, 640)
    assert not uninformative("rotation_angle_deg", 10.0, 0.99 * angle, 640)
    v = rng.normal(size=(200_000, 3))
    unit = np.std(v / np.linalg.norm(v, axis=1, keepdims=True), axis=0).max()
    assert uninformative("translation_direction", [1, 0, 0], [0.1, 1.01 * unit, 0.1], 640)
    assert not uninformative("translation_direction", [1, 0, 0], [0.1, 0.99 * unit, 0.1], 640)
    lo, hi = (640 / 2 / np.tan(np.radians(a) / 2) for a in PlausibilityOptions().fov_deg[::-1])
    log_focal = np.std(rng.uniform(np.log(lo), np.log(hi), 200_000))
    assert uninformative("focal_px", 500.0, 1.01 * log_focal * 500.0, 640)
    assert not uninformative("focal_px", 500.0, 0.99 * log_focal * 500.0, 640)


def test_the_text_gives_the_error_with_the_centres_share():
    """The analyze command's text: each value with its standard error, then the error with the
    principal point's share where the case assumes it; a value that share leaves open says so
    rather than "not determined by the data"."""
    from motionforms.cli.text import _parameters_text

    p = {
        "case": "p3g1f2s1b1B1c1R4r1a2u4W3T2t4D3Z3",
        "rotation_angle_deg": {"value": 7.81, "std": 0.046, "std_centre": 0.25},
        "focal_px": {"value": None, "std": float("inf"), "std_centre": 3e4},
        "translation_direction": {"value": [0.9, 0.1, 0.4], "std": [0.01, 0.02, 0.01]},
    }
    text = _parameters_text(p)
    assert "rotation angle: 7.81 ± 0.046° (± 0.25 with the principal point's uncertainty)" in text
    assert "focal: not determined (the principal point's uncertainty leaves it open)" in text
    assert "translation direction: (0.9, 0.1, 0.4) ± 0.02\n" in text + "\n"


def test_the_report_gives_the_error_with_the_centres_share():
    """The HTML report's parameter table has a column of the errors with the principal point's
    share, where the case assumes it, and none where it does not."""
    from motionforms.report import _parameters_table

    with_centre = _parameters_table(
        {"rotation_angle_deg": {"value": 7.81, "std": 0.3, "std_centre": 0.4}}
    )
    assert "with the principal point's uncertainty" in with_centre
    assert "<td>± 0.5</td>" in with_centre  # hypot(0.3, 0.4)
    plain = _parameters_table({"rotation_angle_deg": {"value": 7.81, "std": 0.3}})
    assert "principal point" not in plain


@pytest.mark.slow
def test_the_rigs_two_focal_reading_determines_nothing():
    """OpenCV's stereo rig, pair 03, seed 0, images through the front end: the general F's
    case of two focal lengths with the principal points at the centres had been reported with
    308 and 198 px and 11.3 +- 0.46 degrees, for a rig whose calibration gives 535 px and a
    turn of about 1 degree. That decomposition is known to hang on the principal points
    (Bougnoux, ICCV 1998): with theirs uncertain by 2 %, none of its quantities is
    determined, and no rotation is reported (the case, which explains the matches, is)."""
    rig = RIG / "stereo_rig_chessboard"
    an = analyze_images(rig / "left03.jpg", rig / "right03.jpg", seed=0)
    p = an.parameters
    assert an.selected.kind == "F"
    angle = (p.get("rotation_angle_deg") or {}).get("value")
    assert angle is None or angle < 5
    for key in ("focal_1_px", "focal_2_px"):
        if key in p:
            assert p[key]["value"] is None and "std_centre" in p[key]
