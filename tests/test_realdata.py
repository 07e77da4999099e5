"""Real images (../shared/realdata, see its README): the selected forms and parameters."""

from pathlib import Path

import numpy as np
import pytest

from motionforms import catalog
from motionforms.analysis import analyze, analyze_images
from motionforms.io import ImageError, match_features, match_images, read_image

DATA = Path(__file__).resolve().parents[2] / "shared" / "realdata"
OCV = DATA / "opencv_samples"
pytestmark = pytest.mark.skipif(not OCV.exists(), reason="shared/realdata is not beside the repo")


def _rot(axis, deg):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    t = np.radians(deg)
    return np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * k @ k


@pytest.fixture(scope="module")
def photo():
    return read_image(DATA / "cmp_kusvod2_F" / "bookshA.png")


def _warped(photo, H):
    import cv2

    h, w = photo.shape
    x1, x2 = match_features(photo, cv2.warpPerspective(photo, H, (w, h)))
    return x1, x2, (w, h)


def test_static_camera_first_and_last_frames_select_the_identity():
    import cv2

    cap = cv2.VideoCapture(str(OCV / "vtest_static_camera" / "vtest.avi"))
    _, f0 = cap.read()
    cap.set(cv2.CAP_PROP_POS_FRAMES, 794)
    _, f1 = cap.read()
    g = [cv2.cvtColor(f, cv2.COLOR_BGR2GRAY) for f in (f0, f1)]
    x1, x2 = match_features(*g)
    a = analyze(x1, x2, image_size=(768, 576), cases=False)
    assert a.status == "ok" and a.form.pattern == ("x1", "0", "0", "0", "x1", "0", "0", "0", "x1")


@pytest.mark.slow
def test_rectified_stereo_selects_f1():
    a = analyze_images(OCV / "aloe_rectified_stereo" / "aloeL.jpg",
                       OCV / "aloe_rectified_stereo" / "aloeR.jpg", cases=False)  # fmt: skip
    assert a.status == "ok" and a.selected.form == "F1"
    # with the floor of user-given matches (0.25 px) the 0.1 px vertical offset and 0.2 px tilt
    # of the rectification are evidence: still an x-translation (first row of F null)
    aloe = OCV / "aloe_rectified_stereo"
    b = analyze_images(aloe / "aloeL.jpg", aloe / "aloeR.jpg", cases=False, min_noise_px=0.25)
    assert b.form.kind == "F" and b.form.pattern[:3] == ("0", "0", "0")


@pytest.mark.slow
def test_planar_graffiti_selects_a_general_homography():
    a = analyze_images(OCV / "graffiti_H13" / "graf1.png", OCV / "graffiti_H13" / "graf3.png",
                       cases=False)  # fmt: skip
    assert a.status == "ok" and a.form.kind == "H" and a.form.dof == 8


@pytest.mark.slow
def test_general_motion_selects_an_f_whose_motion_the_essential_matrix_confirms():
    """Leuven (a street seen from a camera that turns by 24 degrees about y and moves
    forward, K known): an F of at least 5 parameters (the essential matrix's). With its lens
    searched through the forms (a 19 px pincushion at the corner) the form is the one of a
    translation orthogonal to the rotation axis with the focal and principal point known (the
    internal scale, 657 px, is the focal, 652); OpenCV's essential matrix from the known K on
    the same matches says the same: its translation is 89.5 degrees from its axis."""
    import cv2

    d = OCV / "leuven_calibrated_pair"
    a = analyze_images(d / "leuvenA.jpg", d / "leuvenB.jpg", cases=False)
    assert a.status == "ok" and a.form.kind == "F" and a.form.dof >= 5
    # a form of fewer parameters than the general F claims a motion: the essential matrix's
    assert a.form.dof == 7 or "translation orthogonal to the rotation axis" in a.form.description
    if a.form.dof < 7:
        K = np.loadtxt(d / "essential_mat_data.txt", skiprows=2)
        x1, x2, _ = match_images(d / "leuvenA.jpg", d / "leuvenB.jpg")
        cv2.setRNGSeed(0)
        E, mask = cv2.findEssentialMat(x1, x2, K, cv2.USAC_MAGSAC, 0.999, 1.0)
        _, R, t, _ = cv2.recoverPose(E, x1, x2, K, mask=mask)
        axis = cv2.Rodrigues(R)[0].ravel()
        cos = abs(axis @ t.ravel()) / np.linalg.norm(axis) / np.linalg.norm(t)
        assert np.degrees(np.arccos(cos)) > 88


def test_rotation_about_the_optical_axis(photo):
    h, w = photo.shape
    K = np.array([[700.0, 0, (w - 1) / 2], [0, 700.0, (h - 1) / 2], [0, 0, 1]])
    x1, x2, size = _warped(photo, K @ _rot((0, 0, 1), 10) @ np.linalg.inv(K))
    a = analyze(x1, x2, image_size=size)
    p = a.to_dict()["parameters"]
    assert (
        a.form.pattern[6:8] == ("0", "0") and a.form.pattern[3] == "-x2"
    )  # [a b .; -b a .; 0 0 .]
    assert abs(abs(p["rotation_angle_deg"]["value"]) - 10) < 0.05


def test_zoom(photo):
    h, w = photo.shape
    c = np.array([(w - 1) / 2, (h - 1) / 2])
    H = np.array([[1.2, 0, -0.2 * c[0]], [0, 1.2, -0.2 * c[1]], [0, 0, 1]])
    a = analyze(*_warped(photo, H)[:2], image_size=(w, h))
    assert a.form.pattern == ("x1", "0", "0", "0", "x1", "0", "0", "0", "x9")
    assert abs(a.to_dict()["parameters"]["focal_ratio"]["value"] - 1.2) < 1e-3


def test_pan_with_and_without_the_focal(photo):
    h, w = photo.shape
    K = np.array([[700.0, 0, (w - 1) / 2], [0, 700.0, (h - 1) / 2], [0, 0, 1]])
    x1, x2, size = _warped(photo, K @ _rot((0, 1, 0), 8) @ np.linalg.inv(K))
    known = analyze(x1, x2, image_size=size, focal=700.0)
    assert known.form.pattern == ("x1", "0", "x3", "0", "x5", "0", "-x3", "0", "x1")
    assert abs(known.to_dict()["parameters"]["rotation_angle_deg"]["value"] - 8) < 0.05
    free = analyze(x1, x2, image_size=size)
    p = free.to_dict()["parameters"]
    assert free.form.pattern == ("x1", "0", "x3", "0", "x5", "0", "x7", "0", "x1")
    assert abs(p["focal_px"]["value"] - 700) < 5 * p["focal_px"]["std"] + 2


def test_bad_images(tmp_path):
    (tmp_path / "empty.png").write_bytes(b"")
    (tmp_path / "text.png").write_text("not an image")
    good = OCV / "graffiti_H13" / "graf1.png"
    (tmp_path / "trunc.png").write_bytes(good.read_bytes()[:2000])
    with pytest.raises(ImageError, match="no such image"):
        read_image(tmp_path / "missing.png")
    with pytest.raises(ImageError, match="empty"):
        read_image(tmp_path / "empty.png")
    for name in ("text.png", "trunc.png"):
        with pytest.raises(ImageError, match="cannot decode|not an image"):
            read_image(tmp_path / name)
    with pytest.raises(ImageError, match="differ in size"):
        match_images(good, OCV / "aloe_rectified_stereo" / "aloeL.jpg")


def test_images_without_features_are_reported(tmp_path, capsys):
    import cv2

    from motionforms.cli import main

    blank = np.full((200, 300), 128, np.uint8)
    for n in ("a.png", "b.png"):
        cv2.imwrite(str(tmp_path / n), blank)
    code = main(["analyze", str(tmp_path / "a.png"), str(tmp_path / "b.png")])
    err = capsys.readouterr().err
    assert code == 2 and "features matched" in err and err.count("\n") == 1
    assert catalog.form("H1")  # the catalog is still usable after an error


def test_calibrated_general_motion_agrees_with_opencv_essential_matrix():
    """Leuven pair with its K: the general F backtracks to the calibrated case, whose rotation
    (signed, with its axis) and translation direction agree with OpenCV's essential matrix and
    recoverPose on the same matches; without K the constant-focal case estimates the focal."""
    import cv2

    from motionforms.analysis import FEATURE_MIN_NOISE_PX

    d = OCV / "leuven_calibrated_pair"
    K = np.loadtxt(d / "essential_mat_data.txt", skiprows=2)
    x1, x2, size = match_images(d / "leuvenA.jpg", d / "leuvenB.jpg")
    cv2.setRNGSeed(0)
    E, mask = cv2.findEssentialMat(x1, x2, K, cv2.USAC_MAGSAC, 0.999, 1.0)
    _, R, t, _ = cv2.recoverPose(E, x1, x2, K, mask=mask)
    focal = (K[0, 0] + K[1, 1]) / 2
    kw = {"image_size": size, "min_noise_px": FEATURE_MIN_NOISE_PX}  # feature matches
    p = analyze(x1, x2, focal=focal, principal_point=K[:2, 2], **kw).to_dict()["parameters"]
    assert "f1" in p["case"] and "c1" in p["case"]
    rot = np.radians(p["rotation_angle_deg"]["value"]) * np.array(p["rotation_axis"]["value"])
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    want = np.arccos((np.trace(R) - 1) / 2) * w / np.linalg.norm(w)
    assert np.degrees(np.linalg.norm(rot - want)) < 0.3
    assert np.linalg.norm(np.array(p["translation_direction"]["value"]) - t.ravel()) < 0.01
    free = analyze(x1, x2, **kw).to_dict()["parameters"]
    assert abs(free["focal_px"]["value"] - focal) < 0.1 * focal


@pytest.mark.slow
def test_real_zoom_backtracks_to_a_zoom_with_rotation_about_the_optical_axis():
    """CMP ExtremeZoom (a near-pure zoom): the similarity form, and its zoom case whose focal
    ratio and rotation agree with the dataset's manual homography (B -> A) at the image
    centre."""
    d = DATA / "cmp_homogr_H"
    a = analyze_images(d / "ExtremeZoomA.png", d / "ExtremeZoomB.png")
    p = a.to_dict()["parameters"]
    assert a.selected.form == "H71" and "f3" in p["case"], p.get("reason")
    H = np.linalg.inv(np.loadtxt(d / "ExtremeZoom_model.txt"))  # A -> B, as analysed
    c = np.array([a.input["image_size"][0] / 2, a.input["image_size"][1] / 2, 1.0])
    q = H @ c
    J = (H[:2, :2] * q[2] - np.outer(q[:2], H[2, :2])) / q[2] ** 2  # local Jacobian at c
    scale = np.sqrt(np.linalg.det(J))
    angle = np.degrees(np.arctan2(J[1, 0] - J[0, 1], J[0, 0] + J[1, 1]))
    assert abs(p["focal_ratio"]["value"] / scale - 1) < 0.02
    # the camera's rotation about its optical axis turns the image by the same signed angle
    got = p["rotation_angle_deg"]["value"] * p["rotation_axis"]["value"][2]
    assert abs(got - angle) < 0.3


@pytest.mark.slow
@pytest.mark.parametrize("pair", ["kampa", "zoom"])
def test_backtracked_cases_of_real_pairs_are_plausible(pair):
    """Several cases explain a real pair's general F, some only with a principal point
    thousands of pixels away (kampa: (-3149, -648) ± (394, 29) px); a principal point that is
    reported as determined lies near the image."""
    d = DATA / "cmp_kusvod2_F"
    a = analyze_images(d / f"{pair}A.png", d / f"{pair}B.png")
    p = a.to_dict()["parameters"]
    w, h = a.input["image_size"]
    assert p["case"] is not None or "parameters not recovered" in p["reason"]
    for key in ("principal_point_px", "principal_point_1_px", "principal_point_2_px"):
        if key in p and None not in p[key]["std"]:
            x, y = p[key]["value"]
            assert abs(x - w / 2) < w and abs(y - h / 2) < h


@pytest.mark.slow
def test_portrait_and_landscape_views_of_a_plane():
    """CMP WhiteBoard: the second photo is portrait (1000 x 1504 against 1504 x 1000). Each
    view keeps its own centre; the planar board selects a homography that agrees with the
    dataset's manual one."""
    d = DATA / "cmp_homogr_H"
    a = analyze_images(d / "WhiteBoardA.jpg", d / "WhiteBoardB.jpg")
    assert a.selected.kind == "H" and a.input["image_size_2"] == [1000, 1504]
    G = np.linalg.inv(np.loadtxt(d / "WhiteBoard_model.txt"))  # A -> B, as analysed
    inl = a.selected.inliers(a.sigma)
    X = np.c_[a.x1[inl], np.ones(inl.sum())]
    pg = (G @ X.T).T
    err = np.linalg.norm(pg[:, :2] / pg[:, 2:] - a.transfer_px(a.x1[inl]), axis=1)
    assert inl.sum() > 100 and np.median(err) < 2.0


@pytest.mark.slow
def test_a_rotation_the_data_do_not_determine_is_not_reported_as_half_a_turn():
    """OpenCV's stereo rig, pair 06, seed 2 (bench/stereo_rig.py): a case whose focal, rotation
    parameter and translation the data do not determine ran its rotation parameter to 2e5,
    where the angle saturates at half a turn, and reported 175.2 +- 0.18 degrees for a rig that
    turns by about 1. Along the undetermined directions the angle changes: it is not reported as
    determined, and whatever rotation is reported is the rig's small one."""
    rig = OCV / "stereo_rig_chessboard"
    an = analyze_images(rig / "left06.jpg", rig / "right06.jpg", seed=2)
    p = an.parameters or {}
    angle = (p.get("rotation_angle_deg") or {}).get("value")
    assert angle is None or angle < 20


@pytest.mark.slow
def test_a_first_order_rotation_is_not_reported_beyond_its_approximation():
    """OpenCV's stereo rig, pair 08, its focal and principal point given, seed 0
    (bench/stereo_rig.py --mode focal): a first-order pan (R = I + [r]x) of 12.1 +- 1.2 degrees
    had been reported for a rig that turns by about 1. Had the cameras turned by that much, the
    terms the expansion drops would move the matches by pixels, several times the noise: the
    angle is not the rotation's, and is not reported."""
    rig = OCV / "stereo_rig_chessboard"
    an = analyze_images(rig / "left08.jpg", rig / "right08.jpg", seed=0, focal=534.8,
                        principal_point=(335.7, 240.7))  # fmt: skip
    angle = (an.parameters.get("rotation_angle_deg") or {}).get("value")
    assert an.selected.kind == "F"
    assert angle is None or angle < 5


@pytest.mark.slow
def test_the_rigs_lens_is_found_through_the_forms():
    """OpenCV's stereo rig, pair 09, seed 0, images through the front end: its own calibration
    gives k1 of about -0.27 (a division lambda of about -9.4e-7 per px^2). The general F
    absorbs it (its radial test: no gain) and had reported a two-focal case turning by
    7.1 +- 0.27 degrees for a rig that turns by about 1. Searched through the forms, the lens
    adopted is within 25 % of the calibration's, and no rotation of 3 degrees or more is
    reported."""
    rig = OCV / "stereo_rig_chessboard"
    an = analyze_images(rig / "left09.jpg", rig / "right09.jpg", seed=0)
    d = an.distortion
    assert d["adopted"] and d["found_by"] == "forms"
    assert abs(d["lambda_per_px2"] + 9.4e-7) < 0.25 * 9.4e-7
    assert an.selected.kind == "F"
    angle = (an.parameters.get("rotation_angle_deg") or {}).get("value")
    assert angle is None or angle < 3


@pytest.mark.slow
def test_the_rigs_13_pairs_give_one_lens_near_its_calibration():
    """The stereo rig's 13 pairs, one camera pair: ``estimate_lens`` on their SIFT matches
    together. The cameras' own calibrations give k1 -0.265 and -0.281 at focals 536 and 542
    px (division lambda about k1 / f^2: -9.2e-7 and -9.6e-7 per px^2). A single pair's search
    adopts -7.1 to -11.4e-7 (seed 0), or none (pairs 03, 12); the 13 together, within 5 % of
    -9.4e-7 at seeds 0 and 1 (-9.3 to -9.8e-7 at seeds 0-3)."""
    from motionforms.analysis import FEATURE_MIN_NOISE_PX, estimate_lens

    rig = OCV / "stereo_rig_chessboard"
    names = sorted(p.name[4:6] for p in rig.glob("left*.jpg"))
    assert len(names) == 13
    ms = [match_images(rig / f"left{n}.jpg", rig / f"right{n}.jpg", method="sift")[:2]
          for n in names]  # fmt: skip
    for seed in (0, 1):
        lens = estimate_lens(
            ms, image_size=(640, 480), seed=seed, min_noise_px=FEATURE_MIN_NOISE_PX
        )
        assert lens.adopted and abs(lens.lambda_per_px2 + 9.4e-7) < 0.05 * 9.4e-7
        assert len(lens.evidence["pairs_used"]) == 13


@pytest.mark.slow
def test_a_corridors_forward_motion_is_an_f_although_most_matches_are_on_a_plane():
    """CMP kusvod2 corr (a camera moving down a corridor; the dataset's model is an F), SIFT
    matches, seed 0: 89 % of the F's inliers are within the best H's gate, and COLMAP's planar
    share had made it an H; the F beats the H by 157, with parallax 7 standard deviations
    beyond chance: it explains clearly more, and is kept."""
    d = DATA / "cmp_kusvod2_F"
    an = analyze_images(d / "corrA.png", d / "corrB.png", seed=0, cases=False)
    hf = an.h_vs_f
    assert hf["planar_share"] >= 0.8 and hf["parallax"]["z"] > 3
    assert an.selected.kind == "F" and hf["why"] == "criterion"


def _cmp_pair(name: str, dataset: str = "cmp_homogr_H"):
    """A CMP pair's tentative matches (flag 0 rows of ``*_pts.txt``) and its manual
    validation points (flag 1)."""
    P = np.loadtxt(DATA / dataset / f"{name}_pts.txt", ndmin=2)
    x = P[:, [0, 1]] / P[:, [2]], P[:, [3, 4]] / P[:, [5]]
    tent, val = P[:, 6] == 0, P[:, 6] == 1
    return (x[0][tent], x[1][tent]), (x[0][val], x[1][val])


def test_a_plane_with_under_three_quarters_of_the_fs_inliers_is_found():
    """CMP BostonLib: the plane holds about 50 of 194 tentative matches, 72 % of the general
    F's inliers. The H's sampling stopped as soon as an H of 75 % of the F's inlier ratio would
    have been found, and missed it in two seeds of four (no H at all: the best was H1 with
    no inlier). Now every seed's best H transfers the manual validation points as OpenCV's
    MAGSAC does (0.47 px), within 2 px."""
    (x1, x2), (v1, v2) = _cmp_pair("BostonLib")
    for seed in range(4):
        a = analyze(x1, x2, image_size=(1504, 1000), seed=seed, distortion=False, cases=False)
        h = next(c for c in a.ranking if c.kind == "H")
        p = np.c_[v1, np.ones(len(v1))] @ a.matrix_px(h).T
        err = np.linalg.norm(p[:, :2] / p[:, 2:] - v2, axis=1)
        assert np.median(err) < 2.0, (seed, h.form, np.median(err))


@pytest.mark.slow
def test_a_real_zoom_on_few_tentative_matches_is_not_called_chance():
    """CMP ExtremeZoom's own tentative matches: 42 distinct, of which the dataset's H explains
    12. Its F's noise level had come from its 7-point sample's exact fit (1e-9 px), and the
    chance test counted the re-paired fit's own 4-point sample as chance: "degenerate" at every
    seed. Now the zoom's form, whose zoom and roll match the dataset's homography, transfers
    the manual validation points better than OpenCV's MAGSAC on the same matches (0.87 px)."""
    (x1, x2), (v1, v2) = _cmp_pair("ExtremeZoom")
    a = analyze(x1, x2, image_size=(1519, 1006), seed=0)
    assert a.status == "ok" and a.selected.kind == "H", a.reason
    p = np.c_[v1, np.ones(len(v1))] @ a.matrix_px().T
    err = np.linalg.norm(p[:, :2] / p[:, 2:] - v2, axis=1)
    assert err.mean() < 0.87, (a.selected.form, err.mean())
    assert abs(a.parameters["focal_ratio"]["value"] - 0.159) < 0.01  # the dataset's scale


def test_the_form_a_case_selects_is_reported_as_its_final_estimate():
    """CMP kusvod2 leafs: F176 wins the decision, none of its cases explains the matches, and
    a case of the general F, which the data hardly tell from it, selects F251. The decision
    had not polished F251, which was reported as ranked (criterion 402.9 at seed 0) while its
    case was fitted from its final estimate (396.9). It is now reported as that estimate: the
    manual validation points' mean epipolar distance 1.81 -> 1.65 px at seed 0."""
    (x1, x2), (v1, v2) = _cmp_pair("leafs", "cmp_kusvod2_F")
    h, w = read_image(DATA / "cmp_kusvod2_F" / "leafsA.jpg").shape[:2]

    def error(F):  # mean symmetric epipolar distance of the validation points, px
        a, b = np.c_[v1, np.ones(len(v1))], np.c_[v2, np.ones(len(v2))]
        l2, l1 = a @ F.T, b @ F
        r = np.abs(np.sum(b * l2, 1))
        return np.mean(0.5 * (r / np.hypot(*l2[:, :2].T) + r / np.hypot(*l1[:, :2].T)))

    for seed in (0, 1):
        kw = dict(image_size=(w, h), seed=seed, distortion=False)
        decided = analyze(x1, x2, cases=False, **kw)
        a = analyze(x1, x2, **kw)
        assert a.parameters["case_form"] == a.selected.form != decided.selected.form
        ranked = next(c for c in decided.ranking if c.form == a.selected.form)
        assert a.selected.criterion < ranked.criterion - 1.0
        assert error(a.matrix_px()) < error(decided.matrix_px(ranked))
