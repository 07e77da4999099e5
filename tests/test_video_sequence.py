"""The reading of a sequence's phases from tracks: where a translation's phase ends.

The tracks are projected from a synthetic 3-D scene (a far wall, a near layer of points)
seen by a camera that moves and turns by the issue's conventions (x right, y down, z
forward), with noise; a point is tracked while it is in the image, as a re-detecting tracker
would (its id is the point's). No video, no tracker: what is tested is the sequence's reading.
"""

import numpy as np
import pytest

from motionforms.options import VideoOptions
from motionforms.rotations import rotation
from motionforms.video.motion import fit_rotation
from motionforms.video.sequence import Sequence
from motionforms.video.tracking import Tracks

W, H, F = 640, 448, 560.0
CENTRE = np.array([(W - 1) / 2, (H - 1) / 2])
UP = np.array([0.0, -1.0, 0.0])  # y points down
TILT_UP = np.array([1.0, 0.0, 0.0])  # about x, positive angles turn z towards -y


def _world(near_z, near_box, n_far=3000, n_near=600, far_z=5.0, seed=0):
    rng = np.random.default_rng(seed)
    far = np.column_stack([rng.uniform(-6, 6, (n_far, 2)), np.full(n_far, far_z)])
    near = np.column_stack([rng.uniform(*near_box[0], n_near), rng.uniform(*near_box[1], n_near),
                            np.full(n_near, near_z)])  # fmt: skip
    return np.vstack([far, near]), rng


def _sequence(poses, X, rng, noise=0.3, max_tracks=800) -> Sequence:
    """The tracks of the points in view at each pose (orientation R: the camera's axes in the
    world, columns; centre C), the consecutive pairs' fits, as ``analyze_video`` makes them."""
    ids, xy = [], []
    for R, C in poses:
        Xc = (X - C) @ R
        q = Xc[:, :2] / Xc[:, 2:] * F + CENTRE
        seen = (Xc[:, 2] > 0.1) & (q[:, 0] >= 0) & (q[:, 0] < W) & (q[:, 1] >= 0) & (q[:, 1] < H)
        idx = np.flatnonzero(seen)[:max_tracks]
        ids.append(idx)
        xy.append(q[idx] + rng.normal(0, noise, (len(idx), 2)))
    tracks = Tracks(list(range(len(poses))), ids, xy)
    f0 = float(np.hypot(W, H))
    opts = VideoOptions()
    motions = [fit_rotation(*tracks.matches(k, k + 1), CENTRE, f0, samples=opts.samples, seed=0)
               for k in range(len(poses) - 1)]  # fmt: skip
    return Sequence((W, H), 25.0, tracks, motions, CENTRE, f0, None, False, 0, opts)


def _phases(seq: Sequence) -> list:
    return [(r.segment["frames"], r.segment["primitives"]) for r in seq.phases()]


@pytest.mark.slow
def test_a_pedestal_whose_near_points_leave_stays_one_phase():
    """The camera rises 1 cm a frame: the near layer (2 m, the lower part of the view) moves
    down faster than the wall and leaves the image, so the last frames keep a few of the
    tracks that carry the parallax. Their key pair shows it beyond chance, but not enough
    for the criterion to prefer the F: the move went on, and it is one pedestal, not a
    pedestal then a tilt (a held-out clip had ended as a tilt)."""
    poses = [(np.eye(3), UP * 0.01 * k) for k in range(40)]
    for seed in range(8):  # at seed 7 the last 3 pairs had read as a tilt
        X, rng = _world(2.0, ((-1.2, 1.2), (0.3, 0.9)), seed=seed)
        phases = _phases(_sequence(poses, X, rng))
        first, rest = phases[0], phases[1:]
        assert first[1] == ["pedestal-up"] and first[0][0] == 0, (seed, phases)
        # at most the clip's last pair apart, as a transition (the benchmark allows 2)
        assert first[0][1] >= 38 and all(p[1] in (["static"], []) for p in rest), (seed, phases)


@pytest.mark.slow
def test_a_pedestal_then_a_tilt_are_two_phases():
    """The camera rises 6 mm a frame for 39 pairs, then tilts up 0.3 deg a frame for 12: the
    consecutive pairs of both read as a tilt up, and the tilt is shorter than the baseline at
    which the pedestal's F won. The pedestal's own key pair of the tilt's baseline shows its
    parallax far beyond chance, the tilt's none: the move stopped. The two had been one
    phase, read as a tilt with a pedestal down."""
    poses, R, C = [], np.eye(3), np.zeros(3)
    for _ in range(40):
        poses.append((R, C))
        C = C + UP * 0.006
    for _ in range(12):
        R = R @ rotation(TILT_UP, 0.3)
        poses.append((R, C))
    for seed in range(3):
        X, rng = _world(3.0, ((-1.5, 1.5), (-1.0, 1.0)), seed=seed)
        phases = _phases(_sequence(poses, X, rng))
        assert [p[1] for p in phases] == [["pedestal-up"], ["tilt-up"]], (seed, phases)
        assert abs(phases[0][0][1] - 39) <= 2, (seed, phases)


def _zoomed_pair(zoom=1.15, turn_deg=2.0):
    """The bundled photo and its exact homography image (a zoom about the centre and a roll),
    with the homography; cropped to 640 x 448."""
    cv2 = pytest.importorskip("cv2")
    from importlib.resources import files

    img = cv2.imread(str(files("motionforms.examples") / "aloeL.jpg"), cv2.IMREAD_GRAYSCALE)
    img = np.ascontiguousarray(img[:H, :W])
    K = np.array([[F, 0, CENTRE[0]], [0, F, CENTRE[1]], [0, 0, 1.0]])
    Hm = K @ np.diag([zoom, zoom, 1.0]) @ rotation([0, 0, 1], turn_deg) @ np.linalg.inv(K)
    return img, cv2.warpPerspective(img, Hm, (W, H), flags=cv2.INTER_LINEAR), Hm


def test_remeasure_finds_the_points_of_an_exact_homography():
    """Measured again across the pair, points of a zoomed and rolled photo land on their
    exact homography images, within a tenth of a pixel, from a prediction a pixel off (the
    chained tracks' drift); without the step they would stay where the prediction put them."""
    from motionforms.video.tracking import remeasure

    cv2 = pytest.importorskip("cv2")
    a, b, Hm = _zoomed_pair()
    x1 = cv2.goodFeaturesToTrack(a, 300, 0.01, 10, blockSize=7).reshape(-1, 2).astype(float)
    truth = np.c_[x1, np.ones(len(x1))] @ Hm.T
    truth = truth[:, :2] / truth[:, 2:]
    inner = np.all((truth > 30) & (truth < np.array([W, H]) - 30), axis=1)
    x1, truth = x1[inner], truth[inner]
    off = np.array([[1, 0, 0.8], [0, 1, -0.6], [0, 0, 1.0]]) @ Hm  # a prediction 1 px off
    q, keep = remeasure(a, b, x1, off)
    assert keep.mean() > 0.8
    err = np.linalg.norm(q[keep] - truth[keep], axis=1)
    assert np.median(err) < 0.1 and np.percentile(err, 90) < 0.3, np.percentile(err, [50, 90])


@pytest.mark.parametrize("bad", [{"remeasure": 1}, {"frame_quality": 0}, {"frame_quality": 95.0}])
def test_bad_remeasure_options_are_refused(bad, tmp_path):
    from motionforms.errors import InvalidInputError
    from motionforms.video import analyze_video

    with pytest.raises(InvalidInputError, match="VideoOptions"):
        analyze_video(tmp_path / "none.mp4", options=VideoOptions(**bad), progress=False)


def test_kept_frames_stop_at_their_memory_budget():
    """Frames are kept JPEG-compressed up to the budget, then no more (their key pairs are
    not measured again); a kept frame decodes to within a few grey levels of itself."""
    from motionforms.video.tracking import Frames

    a, b, _ = _zoomed_pair()
    one = Frames()
    one.add(0, a)
    size = one.nbytes
    frames = Frames(max_bytes=int(2.5 * size))
    for k, img in enumerate((a, a, a, b)):
        frames.add(k, img)
    assert 0 in frames and 1 in frames and 2 not in frames and 3 not in frames
    assert frames.nbytes <= 2.5 * size
    assert np.abs(frames[0].astype(int) - a).mean() < 2
