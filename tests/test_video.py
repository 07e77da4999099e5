"""motionforms video: pairs, segments (motion phases), bad input."""

from pathlib import Path

import numpy as np
import pytest

from motionforms.cli import main
from motionforms.options import VideoOptions
from motionforms.video import TooFewFramesError, VideoError, analyze_video

DATA = Path(__file__).resolve().parents[2] / "shared" / "realdata"
PHOTO = DATA / "cmp_kusvod2_F" / "bookshA.png"


def _rot(deg):
    t = np.radians(deg)
    return np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1.0]])


@pytest.fixture(scope="module")
def phases_video(tmp_path_factory):
    """8 frames turning about the image centre, then 8 frames zooming in."""
    cv2 = pytest.importorskip("cv2")
    if not PHOTO.exists():
        pytest.skip("shared/realdata is not beside the repo")
    img = cv2.imread(str(PHOTO))
    h, w = img.shape[:2]
    C = np.array([[1, 0, (w - 1) / 2], [0, 1, (h - 1) / 2], [0, 0, 1.0]])
    H = np.eye(3)
    frames = []
    for k in range(16):
        step = _rot(2.0) if k < 8 else np.diag([1.03, 1.03, 1.0])
        if k:
            H = C @ step @ np.linalg.inv(C) @ H
        frames.append(cv2.warpPerspective(img, H, (w, h)))
    path = tmp_path_factory.mktemp("video") / "phases.avi"
    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (w, h))
    for f in frames:
        out.write(f)
    out.release()
    return path


@pytest.mark.slow
def test_segments_follow_the_motion_phases(phases_video):
    """The content turns clockwise on screen by 2 degrees a frame (the camera rolls
    counter-clockwise), then grows by 3 % a frame (zoom in)."""
    v = analyze_video(phases_video, pairs="both", cases=True, progress=False)
    d = v.to_dict()
    assert d["video"]["frames_read"] == 16
    segs = v.segments
    assert [s["frames"] for s in segs] == [[0, 7], [7, 15]]
    assert [s["primitives"] for s in segs] == [["roll-ccw"], ["zoom-in"]]
    roll, zoom = segs[0], segs[1]
    assert abs(roll["rates"]["roll_deg"]["value"] + 2.0) < 0.02
    assert abs(roll["totals"]["roll_deg"]["value"] + 14.0) < 0.1
    assert abs(zoom["rates"]["zoom"]["value"] - 1.03) < 0.001
    assert abs(zoom["totals"]["zoom"]["value"] - 1.03**8) < 0.01
    assert "rotation about the optical axis" in roll["description"]
    assert "free focal" in zoom["description"] and "no rotation" in zoom["description"]
    assert "roll counter-clockwise 2 deg/frame" in v.summary()
    kinds = [p["kind_of_pair"] for p in d["pairs"]]
    assert kinds.count("consecutive") == 15 and kinds.count("first-last") == 1
    assert kinds.count("key") >= 2
    for p in d["pairs"]:  # the JSON contract: every pair names its moves and rates
        assert p["primitives"] and {"pan_deg", "tilt_deg", "roll_deg"} <= set(p["rates"])
    rot = [p for p in d["pairs"] if p["frames"] == [0, 1]][0]
    assert abs(rot["rates"]["roll_deg"]["value"] + 2.0) < 0.02
    assert d["timing"]["frames_per_s"] > 0


def test_video_errors(tmp_path, capsys):
    with pytest.raises(VideoError, match="no such video"):
        analyze_video(tmp_path / "none.avi")
    bad = tmp_path / "bad.avi"
    bad.write_text("not a video at all")
    with pytest.raises(VideoError, match="cannot be opened|no frame"):
        analyze_video(bad)
    assert main(["video", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.slow
def test_truncated_video_keeps_the_frames_that_decode(phases_video, tmp_path):
    data = phases_video.read_bytes()
    cut = tmp_path / "cut.avi"
    cut.write_bytes(data[: len(data) // 2])
    v = analyze_video(cut, pairs="consecutive", cases=False, progress=False)
    d = v.to_dict()
    assert 2 <= d["video"]["frames_read"] < 16
    assert len(d["pairs"]) == len(v.pairs) >= 1 and all("status" in p for p in d["pairs"])


def test_video_step_and_max_frames(phases_video):
    v = analyze_video(phases_video, step=2, max_frames=4, cases=False, progress=False)
    cons = [p["frames"] for p in v.pairs if p["kind_of_pair"] == "consecutive"]
    assert cons == [[0, 2], [2, 4], [4, 6]]


def test_a_single_image_is_not_a_video(tmp_path, capsys):
    """OpenCV reads a still image as a one-frame video: an error, not "1 frames read"."""
    cv2 = pytest.importorskip("cv2")
    png = tmp_path / "one.png"
    cv2.imwrite(str(png), np.full((120, 160, 3), 128, np.uint8))
    with pytest.raises(TooFewFramesError, match="only 1 frame could be read.*needs 2"):
        analyze_video(png, progress=False)
    assert main(["video", str(png)]) == 2
    out, err = capsys.readouterr()
    assert not out and err.count("\n") == 1 and "a pair needs 2" in err
    assert issubclass(TooFewFramesError, VideoError)


def test_video_step_leaving_one_frame(phases_video):
    with pytest.raises(TooFewFramesError, match="step 20 keeps only 1 of the 16 frames"):
        analyze_video(phases_video, step=20, cases=False, progress=False)
    with pytest.raises(VideoError, match="max_frames must be an integer of at least 2"):
        analyze_video(phases_video, max_frames=1, cases=False, progress=False)


def _layered_clip(path, n, centre_step=(0.0, 0.0, 0.0), zoom=1.0, poster=0.5):
    """A scene of two planes (a wall at 5 m, a poster at 2 m in front of its centre, ``poster``
    of the view wide), the camera moving by ``centre_step`` metres a frame (x right, y down,
    z forward) or zooming: real parallax between the two depths, rendered exactly by a
    homography per plane."""
    cv2 = pytest.importorskip("cv2")
    wall = cv2.imread(str(PHOTO))
    w, h, f = 480, 336, 420.0
    C = np.array([[1, 0, (w - 1) / 2], [0, 1, (h - 1) / 2], [0, 0, 1.0]])

    # the wall's texture seen from frame 0 (scaled to cover the view), the poster half the view
    def texture(img, width, height):
        return cv2.resize(img, (width, height), interpolation=cv2.INTER_AREA)

    W0 = texture(wall, int(w * 1.6), int(h * 1.6))
    P0 = texture(
        cv2.imread(str(DATA / "cmp_kusvod2_F" / "bookshB.png")), int(w * poster), int(h * poster)
    )
    to_w = np.array([[1, 0, -(W0.shape[1] - 1) / 2], [0, 1, -(W0.shape[0] - 1) / 2], [0, 0, 1]])
    to_p = np.array([[1, 0, -(P0.shape[1] - 1) / 2], [0, 1, -(P0.shape[0] - 1) / 2], [0, 0, 1]])
    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 25.0, (w, h))
    for k in range(n):
        c = np.array(centre_step) * k
        s = zoom**k
        frame = None
        for tex, shift, d in ((W0, to_w, 5.0), (P0, to_p, 2.0)):
            # centred pixel u in frame 0 -> s * (u d - f c_xy) / (d - c_z) in frame k
            Hc = np.array([[s * d, 0, -s * f * c[0]], [0, s * d, -s * f * c[1]], [0, 0, d - c[2]]])
            H = C @ Hc @ shift
            img = cv2.warpPerspective(tex, H, (w, h), flags=cv2.INTER_LINEAR)
            mask = cv2.warpPerspective(np.full(tex.shape[:2], 255, np.uint8), H, (w, h))
            frame = img if frame is None else np.where(mask[..., None] > 127, img, frame)
        out.write(frame)
    out.release()
    return path


@pytest.mark.slow
@pytest.mark.parametrize(
    "move,want",
    [
        ({"centre_step": (0.02, 0, 0)}, ["truck-right"]),
        ({"centre_step": (0, 0, 0.02)}, ["dolly-in"]),
        ({"zoom": 1.006}, ["zoom-in"]),
    ],
    ids=["truck-right", "dolly-in", "zoom-in"],
)
def test_translation_and_zoom_told_apart(tmp_path, move, want):
    """CameraBench's confusion: between consecutive frames a dolly is a zoom and a truck a pan;
    the parallax over the key pairs tells them apart."""
    if not PHOTO.exists():
        pytest.skip("shared/realdata is not beside the repo")
    clip = _layered_clip(tmp_path / "clip.avi", 30, **move)
    v = analyze_video(clip, progress=False)
    assert [s["primitives"] for s in v.segments] == [want]
    seg = v.segments[0]
    if "zoom" in move:
        assert abs(seg["rates"]["zoom"]["value"] - 1.006) < 0.0005
    else:
        d = np.array(seg["rates"]["translation_direction"]["value"])
        truth = np.array(move["centre_step"]) / np.linalg.norm(move["centre_step"])
        assert np.degrees(np.arccos(d @ truth)) < 5


@pytest.mark.slow
def test_a_slow_dolly_is_measured_again_and_not_a_zoom(tmp_path):
    """A dolly of 1 cm a frame towards a wall at 5 m with a small poster at 2 m (0.3 of the
    view): the poster's tracks carry the parallax, too few for the criterion, which keeps a
    zoom's H; the chained tracks' own drift under the scale change is parallax-like too.
    Measured again across each key pair (the first frame warped by its H, one Lucas-Kanade
    step), the parallax stands out from the noise: a dolly. Without it: a zoom."""
    if not PHOTO.exists():
        pytest.skip("shared/realdata is not beside the repo")
    from motionforms.options import VideoOptions

    clip = _layered_clip(tmp_path / "clip.avi", 30, centre_step=(0, 0, 0.01), poster=0.3)
    names = {}
    for again in (False, True):
        v = analyze_video(clip, progress=False, cases=False, options=VideoOptions(remeasure=again))
        names[again] = [s["primitives"] for s in v.segments]
    assert names == {False: [["zoom-in"]], True: [["dolly-in"]]}
    keys = [p for p in v.pairs if p["kind_of_pair"] == "key"]
    assert any("remeasured" in p for p in keys)


def test_corners_on_a_repeated_texture_are_not_tracked():
    """A weave repeats within a Lucas-Kanade window, and the tracker can slip by a period the
    same way forward and backward (the fabric of a held-out clip's photo gave an exact
    homography a parallax z of 7.7). Corners of a 5-px checkerboard are all refused; corners of
    random blobs, which repeat nowhere, are all kept; a corner too near the border is kept
    untested."""
    from motionforms.video.tracking import distinct

    yy, xx = np.mgrid[0:200, 0:200]
    weave = (((xx // 5) + (yy // 5)) % 2 * 200 + 20).astype(np.uint8)
    rng = np.random.default_rng(0)
    blobs = np.zeros((200, 200))
    for _ in range(300):
        cx, cy, s = rng.uniform(0, 200), rng.uniform(0, 200), rng.uniform(1.5, 4)
        blobs += rng.uniform(-1, 1) * np.exp(-((xx - cx) ** 2 + (yy - cy) ** 2) / (2 * s**2))
    blobs = np.clip(128 + 60 * blobs, 0, 255).astype(np.uint8)
    inner = np.array([[50.0, 50.0], [100.0, 100.0], [150.0, 120.0], [77.0, 133.0]])
    assert not distinct(weave, inner, 10).any()
    assert distinct(blobs, inner, 10).all()
    assert distinct(weave, np.array([[5.0, 5.0]]), 10).all()
    assert distinct(weave, inner, 1).all()  # a 3-px window reaches no shift of 2 px


@pytest.mark.slow
def test_a_focal_no_turn_determines_is_said_to_be_assumed(phases_video, capsys):
    """A roll about the optical axis and a zoom fix no focal (Hartley's needs a pan or a
    tilt): the JSON's source is the plain word the docs name, the text says what it means."""
    import json

    assert main(["video", str(phases_video), "--json"]) == 0
    focal = json.loads(capsys.readouterr().out)["focal"]
    assert focal["source"] == "assumed" and focal["std_px"] is None
    assert main(["video", str(phases_video)]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert "(assumed: the image diagonal; angles uncertain)" in first


@pytest.mark.slow
def test_a_lens_that_hurts_the_f_is_not_adopted(tmp_path, capsys):
    """Held-out clip 6 of ``bench/camera_moves.py``: a truck right over the Aloe scene
    (depth-image-based rendering, no lens). Its key pair's H with a division parameter of
    73 px at the corner beat the F by 180 and the truck read as a pan; undistorted that way,
    the best F fits 33 worse than on the matches as they are, which a true lens cannot do:
    the lens is refused and the truck named."""
    spec = _render_moves().variant_specs(6)["truck-right"]
    path = _rendered(spec, tmp_path / "truck-right.mp4")
    v = analyze_video(path, progress=False, cases=False)
    assert [s["primitives"] for s in v.segments] == [["truck-right"]]
    d = np.array(v.segments[0]["rates"]["translation_direction"]["value"])
    assert d[0] > 0.95
    # the key pair's tracks, analysed as a user would: the refused lens is said
    import cv2

    from motionforms.video.tracking import Tracker

    cap, tracker, k = cv2.VideoCapture(str(path)), None, 0
    while (r := cap.read())[0]:
        grey = cv2.cvtColor(r[1], cv2.COLOR_BGR2GRAY)
        tracker = tracker or Tracker(grey.shape[::-1])
        tracker.add(k, grey)
        k += 1
    x1, x2 = tracker.tracks.matches(0, k - 1)
    csv = tmp_path / "key.csv"
    np.savetxt(csv, np.c_[x1, x2], delimiter=",", header="x1,y1,x2,y2", comments="")
    rm = _render_moves()
    capsys.readouterr()
    assert main(["analyze", "--matches", str(csv), "--image-size", str(rm.W), str(rm.H)]) == 0
    out = capsys.readouterr().out
    assert "no lens model: the H's division model makes the F fit worse" in out
    assert out.splitlines()[1].startswith("selected F")


def _render_moves():
    """``bench/render_moves.py`` (the benchmark's clips), where the Aloe scene is at hand."""
    import sys

    pytest.importorskip("cv2")
    if not (DATA / "opencv_samples" / "aloe_rectified_stereo").exists():
        pytest.skip("shared/realdata is not beside the repo")
    sys.path.insert(0, str(Path(__file__).parents[1] / "bench"))
    import render_moves

    return render_moves


def _rendered(spec: dict, path: Path) -> Path:
    rm = _render_moves()
    rm.write_video(path, rm.render_clip(spec))
    return path


@pytest.mark.slow
def test_a_key_pair_measured_again_adopts_no_lens(tmp_path):
    """The benchmark's dolly out (Aloe, 1 cm a frame): measured again across its 4-frame key
    pair 11-15, the tracks had adopted a division model of 25 px at the corner that took all
    their parallax (z 5.25 -> -2.88), and the clip read as a dolly, a zoom out, a dolly. The
    frames and their lens are those of the tracks' analysis, which adopted none."""
    spec = _render_moves().clip_specs()["dolly-out"]
    v = analyze_video(_rendered(spec, tmp_path / "dolly-out.mp4"), progress=False, cases=False)
    assert [s["primitives"] for s in v.segments] == [["dolly-out"]]


@pytest.mark.slow
def test_a_clip_s_lens_given_or_found_by_its_turns(tmp_path):
    """The benchmark's pan right (0.3 deg a frame) rendered through a barrel lens of -5e-7 per
    px^2 (32 px at the corner; ``render_moves.through_lens``). Read as it is
    (``VideoOptions(clip_lens=False)``), its pairs' rotations are fitted to bent tracks (the
    default clips through that lens: the pans' rates 25-28 % off, ``docs/benchmarks.md``).
    Given the camera's lens, every track is undistorted first: named a pan right, its rate
    within 5 %. Not given, the pan's key pairs (homographies) find the lens within 10 %, and the
    clip read again through it has its rate within 5 %. A lens beyond the model's bounds is
    refused."""
    rm = _render_moves()
    spec = rm.clip_specs()["pan-right"]
    path = tmp_path / "pan-lens.mp4"
    rm.write_video(path, rm.through_lens(rm.render_clip(spec), -5e-7))
    v = analyze_video(path, progress=False, cases=False, lens=-5e-7)
    assert v.lens["source"] == "given" and v.lens["lambda_per_px2"] == -5e-7
    assert [s["primitives"] for s in v.segments] == [["pan-right"]]
    assert abs(v.segments[0]["rates"]["pan_deg"]["value"] / 0.3 - 1) < 0.05
    assert v.to_dict()["lens"] == v.lens
    # not given: the pan's key pairs, homographies, adopt the lens, and the clip is read
    # again through it (VideoOptions.clip_lens); without that, the rate as the bent tracks
    # give it
    found = analyze_video(path, progress=False, cases=False)
    assert found.lens["source"] == "rotations" and found.lens["pairs"]
    assert abs(found.lens["lambda_per_px2"] / -5e-7 - 1) < 0.1
    assert abs(found.segments[0]["rates"]["pan_deg"]["value"] / 0.3 - 1) < 0.05
    bent = analyze_video(path, progress=False, cases=False,
                         options=VideoOptions(clip_lens=False))  # fmt: skip
    assert bent.lens is None
    assert abs(bent.segments[0]["rates"]["pan_deg"]["value"] / 0.3 - 1) > 0.1
    with pytest.raises(VideoError, match="max_lambda"):
        analyze_video(path, progress=False, lens=1e-3)
    with pytest.raises(VideoError, match="lens must be"):
        analyze_video(path, progress=False, lens="estimate")
