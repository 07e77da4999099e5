"""The video camera's motion cases, the primitives' conventions, the phases' change points.

The scenes are built from the conventions as the issue states them (x right, y down, z
forward; pan right = the camera turns right), with :mod:`motionforms.rotations`, not with the
code under test.
"""

import numpy as np
import pytest

from motionforms.rotations import rotation
from motionforms.video.motion import fit_rotation, fit_translation
from motionforms.video.phases import change_points, combine
from motionforms.video.primitives import name_primitives

W, H, F = 640, 448, 560.0
CENTRE = np.array([(W - 1) / 2, (H - 1) / 2])
K = np.array([[F, 0, CENTRE[0]], [0, F, CENTRE[1]], [0, 0, 1.0]])


def _scene(n=600, seed=0):
    rng = np.random.default_rng(seed)
    d = np.column_stack([rng.uniform(-0.5, 0.5, (n, 2)), np.ones(n)])
    return d * rng.uniform(2.0, 5.0, (n, 1)), rng  # points 2 to 5 m in front


def _view(X, orientation=None, centre=None, f=F):
    """Pixels of world points seen by a camera of ``orientation`` (its axes in the world,
    columns) placed at ``centre``."""
    orientation = np.eye(3) if orientation is None else orientation
    Xc = (X - (0 if centre is None else centre)) @ orientation  # orientation^T (X - centre)
    q = Xc @ np.array([[f, 0, CENTRE[0]], [0, f, CENTRE[1]], [0, 0, 1.0]]).T
    return q[:, :2] / q[:, 2:]


# the camera's turns, as the issue defines them (y points down, so "up" is -y)
PAN_RIGHT = rotation([0, 1, 0], 1.0)  # z turns towards +x
TILT_UP = rotation([1, 0, 0], 1.0)  # z turns towards -y
ROLL_CW = rotation([0, 0, 1], 1.0)  # x turns towards +y: clockwise seen from behind


@pytest.mark.parametrize(
    "orientation,key",
    [(PAN_RIGHT, "pan"), (TILT_UP, "tilt"), (ROLL_CW, "roll"), (PAN_RIGHT.T, "pan-")],
)
def test_rotation_signs_follow_the_conventions(orientation, key):
    X, rng = _scene()
    x1 = _view(X)
    x2 = _view(X, orientation) + rng.normal(0, 0.1, x1.shape)
    m = fit_rotation(x1, x2, CENTRE, F)
    deg = np.degrees(m.rho)  # (tilt, pan, roll)
    want = {"pan": [0, 1, 0], "tilt": [1, 0, 0], "roll": [0, 0, 1], "pan-": [0, -1, 0]}[key]
    assert np.allclose(deg, want, atol=0.01)
    assert abs(m.s - 1) < 1e-4 and m.inliers.all()
    z = (deg - want) / np.degrees(m.std[:3])
    assert np.all(np.abs(z) < 5)  # honest standard errors
    if key == "pan":  # the content moves left when the camera pans right
        assert np.median(x2[:, 0] - x1[:, 0]) < -5


def test_zoom_and_outliers():
    X, rng = _scene()
    x1 = _view(X)
    x2 = _view(X, PAN_RIGHT, f=F * 1.01) + rng.normal(0, 0.2, x1.shape)
    x2[:150] = rng.uniform(0, W, (150, 2))  # a quarter of mismatches
    m = fit_rotation(x1, x2, CENTRE, F)
    assert abs(m.s - 1.01) < 2e-4 and abs(np.degrees(m.rho[1]) - 1) < 0.02
    assert m.inliers[:150].sum() < 5 and m.inliers[150:].mean() > 0.97


def test_focal_from_a_long_baseline():
    """Hartley: a rotating camera's images determine its focal."""
    X, rng = _scene(900)
    x1 = _view(X)
    x2 = _view(X, rotation([0.1, 1, 0], 8.0)) + rng.normal(0, 0.2, x1.shape)
    m = fit_rotation(x1, x2, CENTRE, 800.0, estimate_focal=True)  # start 40 % off
    assert abs(m.focal - F) < 3 * m.focal_std and m.focal_std < 0.02 * F


@pytest.mark.parametrize(
    "centre,want",
    [([0.03, 0, 0], [1, 0, 0]), ([0, 0, 0.03], [0, 0, 1]), ([0, -0.03, 0], [0, -1, 0])],
    ids=["truck-right", "dolly-in", "pedestal-up"],
)
def test_translation_direction(centre, want):
    cv2 = pytest.importorskip("cv2")
    X, rng = _scene(800)
    x1 = _view(X)
    x2 = _view(X, rotation([0, 1, 0], 0.3), np.array(centre)) + rng.normal(0, 0.1, x1.shape)
    Fm, _ = cv2.findFundamentalMat(x1, x2, cv2.FM_8POINT)
    t = fit_translation(x1, x2, CENTRE, F, Fm)
    assert np.degrees(np.arccos(np.clip(t.C @ want, -1, 1))) < 3
    assert abs(np.degrees(t.rho[1]) - 0.3) < 0.05


def test_primitives_significance_and_floors():
    r = {"pan_deg": {"value": 0.2, "std": 0.01}, "tilt_deg": {"value": -0.02, "std": 0.01},
         "roll_deg": {"value": -0.05, "std": 0.01},
         "zoom": {"value": 1.004, "std": 0.001}}  # fmt: skip
    assert name_primitives(r, 3.0) == ["pan-right", "roll-ccw", "zoom-in"]
    assert name_primitives(r, 3.0, {"roll_deg": 0.1}) == ["pan-right", "zoom-in"]
    tr = {"translation_direction": {"value": [-0.1, -0.99, 0.05], "std": [0.01, 0.01, 0.02]}}
    assert name_primitives(tr, 3.0) == ["truck-left", "pedestal-up"]
    assert name_primitives({"pan_deg": {"value": 0.01, "std": 0.01}}, 3.0) == ["static"]


def test_change_points_find_the_phases():
    rng = np.random.default_rng(3)
    y = np.zeros((90, 4))
    y[20:50, 0] = 2.0  # a pan
    y[50:, 3] = 1.5  # then a zoom
    y += rng.normal(0, 0.1, y.shape)
    y[70, 2] += 3.0  # one jump (a codec's key frame): no phase of its own
    assert change_points(y, np.full(y.shape, 0.1)) == [(0, 20), (20, 50), (50, 90)]


def test_combine_inflates_by_the_dispersion():
    tot, se, ratio = combine(np.ones(10), np.full(10, 0.1))
    assert tot == pytest.approx(10) and se == pytest.approx(0.1 * np.sqrt(10)) and ratio == 1
    v = np.r_[np.zeros(5), np.full(5, 2.0)]
    tot, se, ratio = combine(v, np.full(10, 0.1))
    assert tot == pytest.approx(10) and ratio > 5 and se > 5 * 0.1 * np.sqrt(10)


def test_key_pair_ladder():
    """Shorter baselines in half-octave steps: a slow dolly's F wins in a window of them."""
    from motionforms.video.sequence import Sequence

    assert Sequence.ladder(48) == [34, 24, 17, 12, 8, 6, 4, 3, 2]
    assert Sequence.ladder(3) == [2] and Sequence.ladder(2) == []
