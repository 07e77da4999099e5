"""analyze(): exact recovery, selection on particular scenes, determinism, bad input."""

import inspect
import json

import numpy as np
import pytest

import motionforms
from motionforms import catalog
from motionforms.analysis import analyze
from motionforms.errors import InvalidInputError, TooFewMatchesError
from motionforms.estimation.geometry import sampson
from motionforms.estimation.linear import bank
from motionforms.synthetic import scene
from physics import general_motion

# a dozen forms of both kinds, as labels (their forms come from the catalog)
EXACT = [
    "p3g1f1b1B1c1T1t13R1u4Z3a2",  # static: identity
    "p3g1f3b1B1c1T1t13R1u4Z3a2",  # zoom
    "p3g1f1b1B1c1T1t13R4u9Z3a2",  # rotation about the optical axis
    "p3g1f1b1B1c2T1t13R2u9Z3a2",  # H51
    "p3g1f2b1B1c1T1t13R4u1Z3a2",  # pan, constant focal
    "p3g2f2b1B1c2T1t13R4u4Z3a2",  # general rotation, constant intrinsics
    "g1f1s1c1t1R1u24Z3a2",  # F1: x-translation
    "g1f1s1c1t9R1u24Z3a2",  # forward translation
    "g1f3s1c1t1R1u24Z3a2",  # x-translation with zoom
    "g1f2s1c1t1R2u19Z3a2",  # x-translation, small rotation
    "g1f1s1c2t4R3u12Z3a2",
    "g3f3s2c3t12R4u12Z3a2",  # general F
]


@pytest.mark.parametrize("label", EXACT)
def test_exact_recovery_without_noise(label):
    """Noise-free data of a case: the case's form fits exactly (residuals ~ 0)."""
    rng = np.random.default_rng(1)
    sc = scene(label, rng, n=120, noise=0.0, exact_model=True)
    form = catalog.form(catalog.case(label).form)
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size)
    cands = {c.form: c for c in a.ranking}
    assert form.id in cands
    c = cands[form.id]
    rms_px = np.sqrt(np.mean(c.residuals)) * a.coordinates.scale
    assert rms_px < 1e-6
    # and the matrix is the true one, up to scale and sign
    M = a.matrix_px(c)
    T = sc.M_px
    assert min(np.linalg.norm(M - T), np.linalg.norm(M + T)) < 1e-6


CLEAN = [
    ("p3g1f1b1B1c1T1t13R1u4Z3a2", "static camera"),
    ("p3g1f1b1B1c1T1t13R4u9Z3a2", "rotation about the optical axis"),
    ("p3g1f3b1B1c1T1t13R1u4Z3a2", "zoom only"),
    ("g1f1s1c1t1R1u24Z3a2", "rectified stereo"),
    ("g1f1s1c1t9R1u24Z3a2", "forward motion"),
]


@pytest.mark.parametrize("label, what", CLEAN)
def test_selection_on_particular_scenes(label, what):
    want = catalog.case(label).form
    hits = 0
    for seed in range(3):
        sc = scene(label, np.random.default_rng(seed), n=400, noise=0.5, outliers=0.2)
        a = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=seed)
        hits += a.status == "ok" and a.selected.form == want
    assert hits >= 2, what


@pytest.mark.parametrize("label", ["p3g1f3b1B1c1T1t13R1u4Z3a2", "p3g1f1b1B1c1T1t13R4u9Z3a2"])
@pytest.mark.parametrize("seed", range(6))
def test_image_centre_in_either_pixel_convention(label, seed):
    """A zoom and a rotation about the optical axis made with the principal point at (W/2, H/2)
    (the pixel-corner convention, half a pixel off the default centre) still select their
    forms; the centre the data favour is reported."""
    sc = scene(label, np.random.default_rng(seed), n=500, noise=0.5, outliers=0.2,
               principal_point=(400.0, 300.0))  # fmt: skip
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=seed, cases=False)
    assert sc.image_size == (800, 600) and a.selected.form == catalog.case(label).form
    assert a.to_dict()["coordinates"]["origin"] in ([400.0, 300.0], [399.5, 299.5])


def test_pan_with_focal_given():
    sc = scene("p3g1f1b1B1c1T1t13R4u1Z3a2", np.random.default_rng(4), n=400, noise=0.5,
               outliers=0.1, focal=650.0)  # fmt: skip
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, focal=650.0)
    assert a.selected.form == catalog.case("p3g1f1b1B1c1T1t13R4u1Z3a2").form
    p = a.to_dict()["parameters"]
    assert abs(abs(p["rotation_angle_deg"]["value"]) - abs(sc.truth["angle_deg"])) < 0.2


def _rotation_vector(angle_deg, axis):
    return np.radians(angle_deg) * np.asarray(axis, float)


def _camera_matches(rng, K, R, t=None, n=500, noise=0.5, depth=(8, 30), height=5):
    """n noisy matches of random points of a box in front of a camera K moved by (R, t), both
    projections inside the image (its size from K's principal point)."""
    w, h = 2 * K[0, 2] + 1, 2 * K[1, 2] + 1
    m = 8 * n
    X = np.c_[rng.uniform(-8, 8, m), rng.uniform(-height, height, m), rng.uniform(*depth, m)]
    p1, p2 = X @ K.T, (X @ R.T + (0 if t is None else t)) @ K.T
    p1, p2 = p1[:, :2] / p1[:, 2:], p2[:, :2] / p2[:, 2:]
    inside = (p1 > 0).all(1) & (p1 < [w, h]).all(1) & (p2 > 0).all(1) & (p2 < [w, h]).all(1)
    p1, p2 = p1[inside][:n], p2[inside][:n]
    return p1 + rng.normal(0, noise, p1.shape), p2 + rng.normal(0, noise, p2.shape)


@pytest.mark.parametrize(
    "label",
    [
        "p3g1f2b1B1c1T1t13R4u4Z3a2",  # general rotation, unknown constant focal: the general H
        "p3g1f2b1B1c2T1t13R4u4Z3a2",  # ... and unknown principal point
        "g1f2s1c1t4R4u12Z3a2",  # general motion, unknown constant focal: the general F
    ],
)
def test_general_forms_backtrack_to_the_camera_model(label):
    """A general form's simplest cases (quarter turns, axis-aligned motions) do not fit; the
    common camera models are tried and the true one recovers the rotation (signed, with
    its axis), the translation direction and the focal."""
    sc = scene(label, np.random.default_rng(2), n=500, noise=0.5, outliers=0.1)
    d = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=2).to_dict()
    p = d["parameters"]
    assert p["case"] is not None, p.get("reason")
    got = _rotation_vector(p["rotation_angle_deg"]["value"], p["rotation_axis"]["value"])
    want = _rotation_vector(sc.truth["angle_deg"], sc.truth["axis"])
    assert np.degrees(np.linalg.norm(got - want)) < 0.3
    f = p["focal_px"]
    assert abs(f["value"] - sc.K1[1, 1]) < 5 * f["std"] + 1.0
    if "principal_point_px" in label or "c2" in label:
        pp = np.array(p["principal_point_px"]["value"])
        assert np.linalg.norm(pp - sc.K1[:2, 2]) < 10
    if sc.kind == "F":
        t = np.array(p["translation_direction"]["value"])
        assert min(np.linalg.norm(t - sc.t), np.linalg.norm(t + sc.t)) < 0.02


@pytest.mark.parametrize("seed", [0, 3])
def test_zoom_with_rotation_about_the_optical_axis_backtracks_to_its_case(seed):
    """A similarity's form (H71) has over a thousand cases, the simplest of them rigid; the
    zoom with a rotation about the optical axis and an unknown principal point is one of its
    common camera models and recovers the focal ratio, the signed rotation and the point."""
    sc = scene("p3g1f3b1B1c2T1t13R4u9Z3a2", np.random.default_rng(seed), n=300, noise=0.5,
               outliers=0.2)  # fmt: skip
    d = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=seed).to_dict()
    p = d["parameters"]
    own = catalog.case("p3g1f3b1B1c2T1t13R4u9Z3a2").form  # H71, a similarity
    assert d["selected"]["form"] == own and p["case"] is not None, p.get("reason")
    ratio = p["focal_ratio"]
    assert abs(ratio["value"] - sc.K2[0, 0] / sc.K1[0, 0]) < 5 * ratio["std"] + 1e-3
    got = _rotation_vector(p["rotation_angle_deg"]["value"], p["rotation_axis"]["value"])
    want = _rotation_vector(sc.truth["angle_deg"], sc.truth["axis"])
    assert np.degrees(np.linalg.norm(got - want)) < 0.1
    assert np.linalg.norm(np.array(p["principal_point_px"]["value"]) - sc.K1[:2, 2]) < 1.5


def test_parameters_have_standard_errors():
    sc = scene("p3g1f2b1B1c1T1t13R4u1Z3a2", np.random.default_rng(2), n=400, noise=0.5)
    d = analyze(sc.x1, sc.x2, image_size=sc.image_size).to_dict()
    f = d["parameters"]["focal_px"]
    assert abs(f["value"] - sc.K1[1, 1]) < 5 * f["std"] + 1.0
    assert 0 < f["std"] < 20


def test_determinism():
    sc = scene("g1f2s1c1t1R2u19Z3a2", np.random.default_rng(3), n=300, noise=0.5, outliers=0.2)
    d1 = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=7).to_dict()
    d2 = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=7).to_dict()
    assert json.dumps(d1, sort_keys=True) == json.dumps(d2, sort_keys=True)


def test_top_level_api():
    """The contract's entry point: motionforms.analyze with keyword-only options."""
    params = inspect.signature(motionforms.analyze).parameters
    for k in ("image_size", "focal", "principal_point", "seed", "criterion"):
        assert params[k].kind is inspect.Parameter.KEYWORD_ONLY
    assert params["seed"].default == 0 and params["focal"].default is None
    assert issubclass(motionforms.TooFewMatchesError, motionforms.InvalidInputError)
    with pytest.raises(motionforms.InvalidInputError, match="finite"):
        motionforms.analyze(np.full((10, 2), np.nan), np.zeros((10, 2)), image_size=(640, 480))
    with pytest.raises(AttributeError):
        motionforms.no_such_thing  # noqa: B018


def test_json_contract():
    sc = scene("p3g1f1b1B1c1T1t13R4u9Z3a2", np.random.default_rng(5), n=200, noise=0.5)
    d = motionforms.analyze(sc.x1, sc.x2, image_size=sc.image_size).to_dict()
    assert isinstance(motionforms.analyze(sc.x1, sc.x2, image_size=sc.image_size),
                      motionforms.Analysis)  # fmt: skip
    json.dumps(d)  # serialisable, no NaN / inf
    s = d["selected"]
    for k in ("form", "kind", "pattern", "dof", "matrix", "matrix_px", "inliers", "criterion",
              "cases", "description"):  # fmt: skip
        assert k in s
    assert d["status"] == "ok" and len(s["pattern"]) == 9 and np.shape(s["matrix_px"]) == (3, 3)
    for r in d["ranking"]:
        assert {"form", "kind", "dof", "criterion", "rms_px", "inliers"} <= set(r)
    assert set(d["coordinates"]) == {"origin", "scale"}
    hf = d["h_vs_f"]  # the evidence for the kind: an H scene, chosen by the criterion
    assert hf["chosen"] == "H" == s["kind"] and hf["h_criterion"] < hf["f_criterion"]
    # matrix_px maps pixels: x2 ~ H x1 for the inliers
    H = np.array(s["matrix_px"])
    x1h = np.c_[sc.x1, np.ones(len(sc.x1))]
    p = (H @ x1h.T).T
    err = np.linalg.norm(p[:, :2] / p[:, 2:] - sc.x2, axis=1)
    assert np.median(err) < 2.0


def test_degenerate_inputs_are_reported():
    rng = np.random.default_rng(0)
    x = np.c_[np.linspace(0, 700, 50), np.full(50, 300.0)]  # all on a line
    a = analyze(x, x + rng.normal(0, 0.3, x.shape), image_size=(800, 600))
    assert a.status == "degenerate" and "line" in a.reason and a.selected is None
    x1 = rng.uniform(0, 800, (200, 2))
    x2 = rng.uniform(0, 800, (200, 2))  # no relation at all
    a = analyze(x1, x2, image_size=(800, 600))
    assert a.status == "degenerate" and a.selected is None
    a = analyze(x1[:6], x1[:6] + 1, image_size=(800, 600))
    assert a.status == "degenerate" and "too few" in a.reason


@pytest.mark.parametrize(
    "x1, x2, kw, err, part",
    [
        (np.zeros((10, 3)), np.zeros((10, 3)), {}, InvalidInputError, r"shape \(N, 2\)"),
        (np.zeros((10, 2)), np.zeros((9, 2)), {}, InvalidInputError, "shape"),
        (np.full((10, 2), np.nan), np.zeros((10, 2)), {}, InvalidInputError, "NaN"),
        (np.zeros((3, 2)), np.zeros((3, 2)), {}, TooFewMatchesError, "at least 4"),
        (np.zeros((10, 2)), np.zeros((10, 2)), {"focal": -1.0}, InvalidInputError, "focal"),
        (
            np.zeros((10, 2)),
            np.zeros((10, 2)),
            {"image_size": (0, 5)},
            InvalidInputError,
            "positive",
        ),
        ([["a", "b"]] * 5, [["a", "b"]] * 5, {}, InvalidInputError, "real numbers"),
        (np.ones((10, 2), complex), np.ones((10, 2)), {}, InvalidInputError, "real numbers"),
        (np.zeros((10, 2)), np.zeros((10, 2)), {"focal": "700"}, InvalidInputError, "focal"),
        (np.zeros((10, 2)), np.zeros((10, 2)), {"seed": "a"}, InvalidInputError, "seed"),
        # matches in other units than the image's pixels
        (np.full((10, 2), 1e5), np.full((10, 2), 1e5), {}, InvalidInputError, "outside"),
    ],
)
def test_bad_input_raises_specific_errors(x1, x2, kw, err, part):
    kw = {"image_size": (800, 600), **kw}
    with pytest.raises(err, match=part):
        analyze(x1, x2, **kw)


def test_sampson_is_a_distance():
    # a point moved by d off the epipolar line of F1 has Sampson distance ~ d / sqrt(2)
    F = np.array([[0, 0, 0], [0, 0, -1], [0, 1, 0.0]])
    x1 = np.array([[0.1, 0.2]])
    x2 = np.array([[0.3, 0.2 + 0.01]])
    assert np.isclose(np.sqrt(sampson("F", F, x1, x2))[0], 0.01 / np.sqrt(2))


def test_selected_fundamental_matrix_has_rank_two():
    """det F = 0 is enforced where the form does not make it identical (the general F)."""
    sc = scene("g1f2s1c2t4R4u12Z3a2", np.random.default_rng(1), n=400, noise=1.0, outliers=0.2)
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, cases=False)
    assert a.selected.kind == "F" and not a.form.det_zero
    s = np.linalg.svd(a.selected.M, compute_uv=False)
    assert s[2] < 1e-9 * s[1]
    s = np.linalg.svd(a.matrix_px(), compute_uv=False)
    assert s[2] < 1e-9 * s[1]


def test_an_exact_rotation_is_reported_before_an_expansion():
    """Of the cases that explain the data, a second-order rotation gives way to an exact one
    with no more parameters; an exact rotation with more parameters does not replace it."""
    from types import SimpleNamespace

    from motionforms.interpretation.choice import reported_case

    def fit(R, k, c=1, criterion=0.0):
        return SimpleNamespace(
            semantics=SimpleNamespace(displacement=SimpleNamespace(R=R),
                                      intrinsics=SimpleNamespace(c=c)),
            symbols=("x",) * k, criterion=criterion)  # fmt: skip

    second, exact, bigger = fit(3, 1), fit(4, 1), fit(4, 2)
    assert reported_case([second, bigger, exact]) is exact
    assert reported_case([second, bigger]) is second
    assert reported_case([bigger, second]) is bigger
    # tied cases (a displaced principal point or a varying focal explain an F equally): the
    # principal point at the centre goes first; a clear difference keeps the order
    moved, centred = fit(4, 7, c=2, criterion=10.0), fit(4, 7, c=1, criterion=10.0)
    assert reported_case([moved, centred]) is centred
    assert reported_case([moved, fit(4, 7, c=1, criterion=15.0)]) is moved


def test_implausible_camera_parameters():
    """A case that explains the matches is still not reported with a (determined) principal
    point far outside the image or focal length out of any lens's range."""
    from motionforms.interpretation.choice import implausible

    size = (800, 600)

    def q(value, std):
        return {"value": value, "std": std}

    assert "principal point" in implausible({"principal_point_px": q([-3000, 200], [5, 5])}, size)
    assert "principal point" in implausible({"principal_point_2_px": q([400, 1300], [1, 1])}, size)
    assert implausible({"principal_point_px": q([350, 280], [2, 2])}, size) is None
    assert "focal" in implausible({"focal_px": q(3.0, 0.1)}, size)
    assert "focal" in implausible({"focal_px": q(1e6, 10.0)}, size)
    # a skew of a sizeable share of the focal is not a camera's
    assert "skew" in implausible({"focal_px": q(2800, 17), "skew_px": q(-1751, 11)}, size)
    assert implausible({"focal_px": q(2800, 17), "skew_px": q(3.0, 2.0)}, size) is None
    # where the focal is given, a first view's own focal (two per case) far from it contradicts
    # the user, unless the options say the first view may have zoomed (a video's key pairs)
    from motionforms.options import PlausibilityOptions

    two = {"focal_1_px": q(3446.0, 558.0), "focal_2_px": q(3085.0, 387.0)}
    why = implausible(two, size, given_focal=534.8)
    assert why and "focal length (first view) 3446" in why and "5.22 standard errors" in why
    zoomed = PlausibilityOptions(given_focal_first_view=False)
    assert implausible(two, size, given_focal=534.8, options=zoomed) is None
    assert implausible({"focal_1_px": q(577.0, 88.0)}, size, given_focal=534.8) is None
    # a zoom: the focal lengths are not determined, their ratio is
    zoom = {"focal_1_px": q(1e7, np.inf), "focal_2_px": q(1.2e7, None), "focal_ratio": q(1.2, 1e-4)}
    assert implausible(zoom, size) is None
    # undetermined principal points are arbitrary values, not judged; a determined coordinate
    # is, whatever the other (the rig's pair 09: y at -988 px for an image 480 high)
    assert implausible({"principal_point_px": q([-9000, 200], [None, None])}, size) is None
    assert implausible({"principal_point_px": q([-9000, 290], [None, 3.0])}, size) is None
    why = implausible({"principal_point_px": q([None, -988.0], [None, 3.0])}, (640, 480))
    assert why == "principal point at (not determined, -988) px, the image being 640 x 480"
    # a case with no free parameter (pure x-translation) is fully determined
    assert implausible({"translation_direction": q([1, 0, 0], [0, 0, 0])}, size) is None


def test_a_first_order_rotation_beyond_its_approximation_is_implausible():
    """R = I + [r]x describes a small rotation only: on the image column through the centre
    (x = 0, y = +-0.4 focal lengths) a pan by theta about y moves a point at infinity to
    f (tan theta, y / cos theta), the expansion to f (theta, y): closed form. At 0.2 rad and a
    500 px focal the dropped terms are 4.27 px (4.08 of it vertical, across the horizontal
    epipolar lines of a translation along x): beyond the 99 % gate of a 1 px noise for an H
    (3.03 px) and of a 1.5 px noise for an F (3.86), within that of 2 and 1.7 px."""
    from motionforms.interpretation.choice import beyond_its_order
    from motionforms.selection.criteria import CHI2_99

    size, f, theta, y = (640, 480), 500.0, 0.2, 0.4
    c = np.array([(size[0] - 1) / 2, (size[1] - 1) / 2])
    pts = c + f * np.array([[0.0, y], [0.0, -y]])
    total = f * np.hypot(np.tan(theta) - theta, y * (1 / np.cos(theta) - 1))
    across = f * y * (1 / np.cos(theta) - 1)
    assert np.sqrt(CHI2_99["H"]) * 1.0 < total < np.sqrt(CHI2_99["H"]) * 2.0
    assert np.sqrt(CHI2_99["F"]) * 1.5 < across < np.sqrt(CHI2_99["F"]) * 1.7

    def q(value, std):
        return {"value": value, "std": std}

    p = {"rotation_angle_deg": q(np.degrees(theta), 0.0), "rotation_axis": q([0, 1, 0], [0] * 3),
         "focal_px": q(f, 2.0)}  # fmt: skip
    why = beyond_its_order(p, 2, "H", pts, 1.0, size)
    assert why and "first-order rotation" in why and f"{total:.2g} px" in why
    assert beyond_its_order(p, 2, "H", pts, 2.0, size) is None
    pf = {**p, "translation_direction": q([1, 0, 0], [0.01] * 3)}
    assert f"{across:.2g} px" in beyond_its_order(pf, 2, "F", pts, 1.5, size)
    assert beyond_its_order(pf, 2, "F", pts, 1.7, size) is None
    # an angle three standard errors from 0, a second-order expansion (theta^3 / 6 dropped),
    # an exact rotation: nothing to judge
    vague = {**p, "rotation_angle_deg": q(11.5, 4.0)}
    assert beyond_its_order(vague, 2, "H", pts, 1.0, size) is None
    assert beyond_its_order(p, 3, "H", pts, 1.0, size) is None
    assert beyond_its_order(p, 4, "H", pts, 0.01, size) is None
    # the axis's sign left open (None) is either sign
    open_sign = {**p, "rotation_axis": q([0, None, 0], [0, None, 0])}
    assert beyond_its_order(open_sign, 2, "H", pts, 1.0, size) == why
    # the focal neither determined nor given: the least effect over the field-of-view range.
    # At the image centre the dropped terms are f (tan theta - theta): 0.50 px for the widest
    # lens (185 px), 5.4 px at a given 2000 px
    wide, centre = {**p, "focal_px": q(None, None)}, c[None]
    assert beyond_its_order(wide, 2, "H", centre, 1.0, size) is None
    assert "5.4 px" in beyond_its_order(wide, 2, "H", centre, 1.0, size, given_focal=2000.0)
    # off the centre's row the vertical term y (1 / cos theta - 1) does not depend on f: 4.1 px
    assert "4.1 px" in beyond_its_order(wide, 2, "H", pts, 1.0, size)


def test_intrinsic_symbols_at_a_limit():
    """A case's pixel aspect ratio: a determined one must be a camera's (0.5-2); an
    undetermined one is arbitrary within the span of the focal lengths of the field-of-view
    range (about 200 for an 800 px image), and refused beyond it."""
    from motionforms.interpretation.choice import at_a_limit

    size = (800, 600)

    def q(value, std):
        return {"value": value, "std": std}

    # the stereo rig's pair 11 after the radial F: alpha_u of 10^7 focal lengths, undetermined
    assert "aspect" in at_a_limit({"fu_1": q(-8.4e7, np.inf), "ty": q(10.8, 0.3)}, size)
    assert "aspect" in at_a_limit({"f": q(1.0, 0.01), "k": q(2.6, 0.02)}, size)
    assert "aspect" in at_a_limit({"fu_1": q(0.3, 0.01), "fu_2": q(1.0, 0.01)}, size)
    assert at_a_limit({"f": q(1.2, 0.01), "k": q(1.09, 0.002)}, size) is None
    # undetermined within the span: arbitrary, not judged (a synthetic case's fit leaves 1/72)
    assert at_a_limit({"fu_1": q(0.0138, np.inf), "fu_2": q(3.0, np.inf)}, size) is None
    assert at_a_limit({"f_1": q(0.01, np.inf), "f_2": q(0.05, np.inf)}, size) is None


@pytest.mark.parametrize("deg, form", [(90, "H111"), (-90, "H112"), (80, "H24")])
def test_quarter_turn_to_a_portrait_frame(deg, form):
    """A camera turned about its optical axis whose second frame is portrait (its own centre the
    principal point): each view has its own origin, and a quarter turn selects the papers'
    quarter-turn forms (0 dof), another angle the rotation about the optical axis."""
    rng = np.random.default_rng(3)
    w, h, f = 800, 600, 700.0
    K1 = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1]])
    K2 = np.array([[f, 0, (h - 1) / 2], [0, f, (w - 1) / 2], [0, 0, 1]])
    t = np.radians(deg)
    R = np.array([[np.cos(t), -np.sin(t), 0], [np.sin(t), np.cos(t), 0], [0, 0, 1]])
    X = np.c_[rng.uniform(-6, 6, 3000), rng.uniform(-6, 6, 3000), rng.uniform(5, 20, 3000)]
    p1 = (K1 @ X.T).T
    p2 = (K2 @ R @ X.T).T
    p1, p2 = p1[:, :2] / p1[:, 2:], p2[:, :2] / p2[:, 2:]
    inside = (p1 > 0).all(1) & (p1 < [w, h]).all(1) & (p2 > 0).all(1) & (p2 < [h, w]).all(1)
    p1, p2 = p1[inside][:400], p2[inside][:400]
    p1 = p1 + rng.normal(0, 0.5, p1.shape)
    p2 = p2 + rng.normal(0, 0.5, p2.shape)
    p2[:80] = np.c_[rng.uniform(0, h, 80), rng.uniform(0, w, 80)]  # outliers
    d = analyze(p1, p2, image_size=((w, h), (h, w))).to_dict()
    assert d["selected"]["form"] == form and d["coordinates"]["origin_2"] == [299.5, 399.5]
    p = d["parameters"]
    assert abs(p["rotation_angle_deg"]["value"] - abs(deg)) < 0.05
    assert d["input"]["image_size_2"] == [h, w]


def test_per_view_sizes_and_principal_points_are_checked():
    x = np.random.default_rng(0).uniform(0, 500, (20, 2))
    with pytest.raises(InvalidInputError, match="for each view"):
        analyze(x, x, image_size=((800, 600), (600, 800)), principal_point=(400, 300))
    with pytest.raises(InvalidInputError, match="image_size must be"):
        analyze(x, x, image_size=((800, 600), (600,)))
    # one principal point per view is accepted
    a = analyze(x, x + 1, image_size=((800, 600), (600, 800)),
                principal_point=((400, 300), (300, 400)), cases=False)  # fmt: skip
    assert a.coordinates.origin == (400.0, 300.0) and a.coordinates.origin2 == (300.0, 400.0)


@pytest.mark.parametrize(
    "label", ["g1f1s1c1t9R1u24Z3a2", "g1f1s1c1t1R1u24Z3a2", "g1f2s1c1t4R4u12Z3a2"]
)
def test_translation_direction_has_the_sign_that_puts_the_scene_in_front(label):
    """F fixes the translation up to sign; a case normalises one component to +1. With the
    views swapped (backward, leftward motion) the reported direction is still the truth's:
    the sign, and for an exact rotation the twisted pair, that put the matches in front of
    both cameras (cheirality)."""
    sc = scene(label, np.random.default_rng(0), n=400, noise=0.5, outliers=0.1)
    for x1, x2, t in ((sc.x1, sc.x2, sc.t), (sc.x2, sc.x1, -sc.R.T @ sc.t)):
        p = analyze(x1, x2, image_size=sc.image_size).to_dict()["parameters"]
        got = np.array(p["translation_direction"]["value"])
        assert np.linalg.norm(got - t / np.linalg.norm(t)) < 0.02


def test_cheirality_count():
    """Of the four displacements of one essential matrix only the true one puts points in front
    of both cameras."""
    from motionforms.interpretation.physical import _in_front
    from motionforms.rotations import rotation as _rodrigues

    rng = np.random.default_rng(1)
    X1 = np.c_[rng.uniform(-2, 2, (50, 2)), rng.uniform(4, 9, 50)]
    R, t = _rodrigues(np.array([0.2, 1.0, 0.1]) / np.linalg.norm([0.2, 1.0, 0.1]), 12.0), np.array(
        [0.6, 0.1, 0.3])  # fmt: skip
    X2 = X1 @ R.T + t
    r1, r2 = X1 / X1[:, 2:], X2 / X2[:, 2:]
    tn = t / np.linalg.norm(t)
    half = 2 * np.outer(tn, tn) - np.eye(3)
    assert _in_front(R, t, r1, r2) == 50
    assert _in_front(R, -t, r1, r2) == 0
    assert _in_front(half @ R, t, r1, r2) < 50 and _in_front(half @ R, -t, r1, r2) < 50


@pytest.mark.parametrize("seed", [2, 4, 5])
def test_general_motion_near_a_pattern_recovers_its_motion(seed):
    """A general motion whose F nearly has a zero entry (not made by motionforms.synthetic):
    the criterion cannot tell it from a pattern one parameter short of the general F, which
    it may select; the general F's cases are backtracked too, and the motion and focal are
    the truth's."""
    from motionforms.rotations import rotation as _rodrigues

    w, h, f = 1280, 720, 1150.0
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1]])
    axis = np.array([-0.756, -0.249, 0.605]) / np.linalg.norm([-0.756, -0.249, 0.605])
    R = _rodrigues(axis, 2.18)
    t = np.array([-0.017, 0.961, 0.277]) / np.linalg.norm([-0.017, 0.961, 0.277])
    rng = np.random.default_rng(seed)
    X = np.c_[rng.uniform(-8, 8, 5000), rng.uniform(-5, 5, 5000), rng.uniform(8, 30, 5000)]
    p1, p2 = X @ K.T, (X @ R.T + 2 * t) @ K.T
    p1, p2 = p1[:, :2] / p1[:, 2:], p2[:, :2] / p2[:, 2:]
    inside = (p1 > 0).all(1) & (p1 < [w, h]).all(1) & (p2 > 0).all(1) & (p2 < [w, h]).all(1)
    p1, p2 = p1[inside][:500], p2[inside][:500]
    p1 = p1 + rng.normal(0, 0.5, p1.shape)
    p2 = p2 + rng.normal(0, 0.5, p2.shape)
    p2[:100] = np.c_[rng.uniform(0, w, 100), rng.uniform(0, h, 100)]
    p = analyze(p1, p2, image_size=(w, h), seed=seed).to_dict()["parameters"]
    assert p["case"] is not None, p.get("reason")
    got = _rotation_vector(p["rotation_angle_deg"]["value"], p["rotation_axis"]["value"])
    assert np.degrees(np.linalg.norm(got - _rotation_vector(2.18, axis))) < 0.2
    assert np.linalg.norm(np.array(p["translation_direction"]["value"]) - t) < 0.03
    assert abs(p["focal_px"]["value"] - f) < 5 * p["focal_px"]["std"] + 5


def test_affine_cases_are_not_judged_as_lenses():
    """An orthographic case's scale is not a focal length: it is not judged implausible."""
    from motionforms.interpretation.choice import implausible

    p = {"focal_px": {"value": 3.0, "std": 0.1}}
    assert implausible(p, (800, 600)) is not None
    assert implausible(p, (800, 600), perspective=False) is None


def test_focal_is_estimated_not_assumed_when_not_given():
    """With no focal given, a focal "known" (f1) means the internal scale (W + H) / 2. A
    general motion filmed with exactly that focal is explained by the f1 case; its sibling with
    an unknown constant focal is reported instead, with the focal estimated."""
    from motionforms.rotations import rotation as _rodrigues

    w, h = 1920, 1080
    f = (w + h) / 2
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1]])
    R, t = _rodrigues(np.array([0.2, 1, 0.1]) / np.linalg.norm([0.2, 1, 0.1]), 8.0), np.array(
        [0.8, 0.1, 0.3])  # fmt: skip
    p1, p2 = _camera_matches(np.random.default_rng(7), K, R, t, n=600)
    p = analyze(p1, p2, image_size=(w, h), seed=1).to_dict()["parameters"]
    assert "f2" in p["case"] and abs(p["focal_px"]["value"] - f) < 5 * p["focal_px"]["std"] + 5


def test_focal_sibling_of_another_form():
    """A pan filmed at exactly the internal scale's focal selects the focal-known pan form
    (H23); the constant-focal sibling belongs to another form (H148), is fitted there and
    reported with the focal estimated, and ``case_form`` names that form."""
    from motionforms.rotations import rotation as _rodrigues

    w, h = 1280, 720
    f = (w + h) / 2
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1]])
    R = _rodrigues(np.array([0.0, 1.0, 0.0]), 5.0)
    p1, p2 = _camera_matches(np.random.default_rng(3), K, R, n=600)
    d = analyze(p1, p2, image_size=(w, h)).to_dict()
    p = d["parameters"]
    assert d["selected"]["form"] == catalog.case("p3g1f1b1B1c1T1t13R4u1Z3a2").form  # H23
    assert "f2" in p["case"] and p["case_form"] == catalog.case("p3g1f2b1B1c1T1t13R4u1Z3a2").form
    assert abs(p["focal_px"]["value"] - f) < 4 * p["focal_px"]["std"] + 2
    assert abs(p["rotation_angle_deg"]["value"] - 5.0) < 0.05


@pytest.mark.parametrize("axis, deg", [((1, 0, 0), -1.25), ((1, 0, 0), 1.25), ((0, 1, 0), -0.8),
                                       ((0.5, 0.6, 0.6), -1.5)])  # fmt: skip
def test_first_order_rotation_keeps_its_sign(axis, deg):
    """A small rotation selects a first-order form (I + [r]x); the reported angle times axis
    is the true rotation vector, whichever its sign (it had been reported negated)."""
    from motionforms.rotations import rotation as _rodrigues

    w, h, f = 640, 480, 1700.0
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1]])
    u = np.array(axis, float) / np.linalg.norm(axis)
    p1, p2 = _camera_matches(np.random.default_rng(5), K, _rodrigues(u, deg))
    p = analyze(p1, p2, image_size=(w, h), focal=f).to_dict()["parameters"]
    got = _rotation_vector(p["rotation_angle_deg"]["value"], p["rotation_axis"]["value"])
    assert np.degrees(np.linalg.norm(got - np.radians(deg) * u)) < 0.1 * abs(deg)


def test_mirrored_parameterisation_reports_the_true_rotation(monkeypatch):
    """A case can explain the matches with an image axis's scale negative (K D, D a
    reflection such as diag(1, -1, 1) where alpha_u = 1 and alpha_v = f < 0); its rotation is
    then D R D, a rotation vector -D r. The same matrix read either way reports the true
    rotation (the negative scale had been undone as diag(-1, -1, 1), two components negated)."""
    from dataclasses import replace

    import motionforms.interpretation.backtrack as backtrack
    from motionforms.interpretation import case_model, physical_parameters
    from motionforms.interpretation.screening import unit
    from motionforms.rotations import rotation as _rodrigues

    seen = []
    original = physical_parameters

    def keep(fit, coords, points=None, centre_cov=None):
        seen.append((fit, coords, points))
        return original(fit, coords, points, centre_cov)

    monkeypatch.setattr(backtrack, "physical_parameters", keep)
    w, h, f = 640, 480, 560.0
    rng = np.random.default_rng(3)
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1]])
    r = np.radians([2.117, 2.571, 2.346])
    R = _rodrigues(r / np.linalg.norm(r), np.degrees(np.linalg.norm(r)))
    p1, p2 = _camera_matches(rng, K, R, n=560, noise=0.46, depth=(6, 30), height=6)
    p2[:168] = np.c_[rng.uniform(0, w, 168), rng.uniform(0, h, 168)]
    p = analyze(p1, p2, image_size=(w, h)).to_dict()["parameters"]
    fit, coords, points = next(x for x in seen if x[0].label == p["case"])
    assert fit.semantics.intrinsics.s == "one" and fit.symbols == ("f", "th", "ux", "uz")
    # the same matrix with alpha_v negative: f -> -f, r -> -D r (uy = 1 kept, th kept)
    mirrored = replace(fit, values=fit.values * np.array([-1.0, 1.0, -1.0, -1.0]))
    model = case_model(fit.semantics)
    a, b = unit(model.matrix(mirrored.values)), unit(model.matrix(fit.values))
    assert np.allclose(a * np.sign(np.vdot(a, b)), b)  # matrices are defined up to scale
    for q in (p, original(mirrored, coords, points)):
        got = _rotation_vector(q["rotation_angle_deg"]["value"], q["rotation_axis"]["value"])
        assert np.degrees(np.linalg.norm(got - r)) < 0.2


def test_undetermined_values_are_not_reported():
    """A zoom determines the ratio of its focal lengths, not the focal lengths: their values
    are null (they are arbitrary along the undetermined direction), the ratio is reported with
    its standard error."""
    sc = scene("p3g1f3b1B1c1T1t13R1u4Z3a2", np.random.default_rng(4), n=500, noise=0.5,
               outliers=0.2)  # fmt: skip
    p = analyze(sc.x1, sc.x2, image_size=sc.image_size).to_dict()["parameters"]
    truth = sc.K2[0, 0] / sc.K1[0, 0]
    assert p["focal_1_px"]["value"] is None and p["focal_2_px"]["value"] is None
    ratio = p["focal_ratio"]
    assert ratio["std"] is not None and abs(ratio["value"] - truth) < 5 * ratio["std"] + 1e-4


def test_runner_up_form_backtracked_when_the_selected_has_no_case():
    """A roll of 3.5 degrees (independent generator, bench/particular.py, roll trial 4) had
    selected a 3-dof form over the roll's H24 by a fluctuation of 1.2 (only the selected form
    was polished), and the runners-up within a parameter's penalty recovered the roll; with
    every contender polished before the decision it selects H24 itself. Either way the
    reported case is the roll, with its angle."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[1] / "bench"))
    import particular

    gi = list(particular.SCENARIOS).index("roll")
    rng = np.random.default_rng([0, gi, 4])
    cfg = particular.make_config(rng, "roll", 4, gi)
    x1, x2 = particular.make_scene(rng, cfg)
    d = analyze(x1, x2, image_size=tuple(cfg["size"]), seed=1009 * gi + 4).to_dict()
    p = d["parameters"]
    assert p["case_form"] == catalog.case("p3g1f1b1B1c1T1t13R4u9Z3a2").form  # H24, a roll
    assert abs(p["rotation_angle_deg"]["value"] - abs(cfg["rotvec_deg"][2])) < 0.02


def test_outliers_absorbed_by_the_form_do_not_bias_the_case():
    """Two outliers near the epipolar lines of a general motion (bench/uncertainty.py, general
    motion, trial 17) are inliers of the general F but carry most of the weight of the focal
    in the case's fit (leverage 0.66 and 0.80, where inliers have at most 0.08): dropped, the
    focal is within its standard error of the truth (it was 7 standard errors off)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[1] / "bench"))
    import uncertainty

    f, axis, deg, t, f2 = uncertainty.SCENARIOS["general motion"]
    x1, x2 = uncertainty.matches(np.random.default_rng(1017), f, axis, deg, t, f2, 500, 0.5, 0.2)
    p = analyze(x1, x2, image_size=(uncertainty.W, uncertainty.H), seed=17).to_dict()["parameters"]
    assert abs(p["focal_px"]["value"] - f) < 3 * p["focal_px"]["std"]
    assert abs(p["rotation_angle_deg"]["value"] - deg) < 3 * p["rotation_angle_deg"]["std"]


def test_poorly_scaled_parameters_are_not_called_undetermined():
    """The directions the data do not determine are found on relative changes of the
    parameters: an angle of 0.001 with axis components of 100 (an axis normalised on a small
    component) is poorly scaled, not undetermined; a true null direction still is."""
    from motionforms.interpretation.fitting import covariance as _covariance
    from motionforms.interpretation.fitting import variance as _variance

    x = np.array([1e-3, 100.0, 100.0])
    J = np.random.default_rng(0).normal(size=(200, 3)) / x  # well conditioned in x's scale
    cov, null = _covariance(J, np.maximum(np.abs(x), 1e-3))
    assert null.shape[1] == 0 and np.isfinite(_variance(np.ones(3), cov, null))
    assert _covariance(J)[1].shape[1] >= 1  # absolute scaling: spurious null directions
    J2 = np.c_[J, 2 * J[:, 1]]  # the last parameter only ever moves with the second
    cov2, null2 = _covariance(J2, np.r_[x, 50.0])
    assert null2.shape[1] == 1 and np.isinf(_variance(np.array([0, 1.0, 0, 0]), cov2, null2))


@pytest.mark.parametrize("seed, trial", [(0, 5), (1, 3)])
def test_a_plane_seen_from_a_general_motion_has_no_case(seed, trial):
    """The papers' perspective H cases are rotations: a plane seen from a general motion
    (bench/particular.py's planar scenes) selects the general H and reports no case, not a
    rotation whose parameters explain any H (as many effective parameters as the general H,
    or a skew of 0.6 focal lengths, or a runner-up form's case)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[1] / "bench"))
    import particular

    gi = list(particular.SCENARIOS).index("planar_scene")
    rng = np.random.default_rng([seed, gi, trial])
    cfg = particular.make_config(rng, "planar_scene", trial, gi)
    x1, x2 = particular.make_scene(rng, cfg)
    focal = cfg["f1"] if cfg["focal_mode"] == "given" else None
    d = analyze(x1, x2, image_size=tuple(cfg["size"]), focal=focal,
                seed=seed * 100003 + 1009 * gi + trial).to_dict()  # fmt: skip
    general = bank("H").general.id  # H108
    assert d["selected"]["form"] == general and d["parameters"]["case"] is None


def test_assumptions_of_the_reported_case_are_said():
    """A case that takes the focal or the principal point as known, where the user gave
    neither, says what it assumed (the internal scale, the image centre); given, nothing is
    assumed."""
    sc = scene("g1f2s1c1t1R1u24Z3a2", np.random.default_rng(0))  # rectified stereo
    p = analyze(sc.x1, sc.x2, image_size=sc.image_size).to_dict()["parameters"]
    w, h = sc.image_size
    assert "f1" in p["case"] and "c1" in p["case"]
    assert p["assumed"] == {
        "focal_px": (w + h) / 2,
        "principal_point_px": [(w - 1) / 2, (h - 1) / 2],
    }
    given = analyze(sc.x1, sc.x2, image_size=sc.image_size, focal=(w + h) / 2,
                    principal_point=((w - 1) / 2, (h - 1) / 2)).to_dict()["parameters"]  # fmt: skip
    assert "assumed" not in given


def test_a_form_without_inliers_is_backtracked_to_no_case():
    """A runner-up form can have no inlier at the selection's noise level (real matches whose
    duplicates were set aside: CMP plant); its backtracking finds no case instead of failing
    on an empty system."""
    from motionforms.interpretation.search import interpret

    sc = scene("p3g1f1b1B1c1T1t13R4u9Z3a2", np.random.default_rng(2), n=80, noise=0.5)
    an = analyze(sc.x1, sc.x2, image_size=sc.image_size, cases=False)
    c = an.selected
    a, b = an.coordinates.to_internal(sc.x1), an.coordinates.to_internal(sc.x2)
    none = np.zeros(len(a), bool)
    bt = interpret(catalog.form(c.form), c.M, a, b, none, an.sigma, "gric")
    assert bt.fits == [] and bt.screened == 0
    some = interpret(catalog.form(c.form), c.M, a, b, c.final_inliers(an.sigma), an.sigma, "gric")
    assert some.fits  # the same form with its inliers is backtracked


def test_matches_sharing_a_point_are_reported():
    sc = scene("p3g1f1b1B1c1T1t13R4u9Z3a2", np.random.default_rng(4), n=60, noise=0.5)
    x1, x2 = sc.x1.copy(), sc.x2.copy()
    x2[[5, 9, 12]] = x2[3]  # four points of the first image matched to one of the second
    d = analyze(x1, x2, image_size=sc.image_size, cases=False).to_dict()
    assert d["input"]["shared_points"] == {"matches": 4, "largest_group": 4}
    assert "shared_points" not in analyze(sc.x1, sc.x2, image_size=sc.image_size,
                                          cases=False).to_dict()["input"]  # fmt: skip


@pytest.mark.parametrize("seed", [4, 6])
def test_a_case_that_determines_nothing_is_said_to_be_undetermined(seed):
    """A static camera whose skew changes (p3g3: H = K2 K1^-1, a shear): the matches fix the
    change of skew over the focal, not any of the case's own symbols, so no case is reported,
    and the reason says they are undetermined, not that the camera is implausible (skews of
    31 -> 0.8 and 2.7 -> -11 px; at seed 5, 21.35 -> 21.56, the identity H1 is selected)."""
    label = "p3g3f1s1b1B1c1R1r1a2u1W3T1t1D3Z3"
    sc = scene(label, np.random.default_rng(seed), n=500, noise=0.5, outliers=0.2)
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=seed)
    assert a.selected.form == catalog.case(label).form
    p = a.parameters
    assert p["case"] is None and p["reason_code"] == "undetermined"
    assert "implausible" not in p["reason"] and "determine none" in p["reason"]


def test_whether_a_symbol_enters_a_case_matrix():
    """A focal does not enter K R K^-1 for a rotation about the optical axis, nor the F of a
    translation along x; it does for a pan. Known from the matrices' algebra."""
    from motionforms.interpretation.fitting import case_in_form, enters
    from motionforms.interpretation.model import case_model

    def model(label):
        return case_model(case_in_form(catalog.form(catalog.case(label).form), label)[2])

    roll = model("p3g1f2s1b1B1c1R4r1a2u9W3T1t1D3Z3")
    pan = model("p3g1f2s1b1B1c1R4r1a2u1W3T1t1D3Z3")
    stereo = model("p3g1f2s1b1B1c1R1r1a2u1W3T2t1D3Z3")
    assert not enters(roll, "f") and enters(roll, "th")
    assert enters(pan, "f") and enters(pan, "th")
    assert not enters(stereo, "f")
    assert not enters(pan, "no such symbol")


def test_a_focal_that_cannot_enter_is_not_fitted(monkeypatch):
    """Without a given focal, a case with the focal known gives way to its constant-focal
    sibling where that determines the focal. A roll's sibling cannot (the focal does not enter
    its matrix) and is not fitted: the roll is reported with the focal it assumed; a pan's
    sibling is fitted and reported with its focal."""
    from motionforms.interpretation import backtrack

    fitted = []
    fit_case = backtrack.fit_case

    def spy(form, label, *a, **kw):
        fitted.append(label)
        return fit_case(form, label, *a, **kw)

    monkeypatch.setattr(backtrack, "fit_case", spy)
    roll = scene("p3g1f1s1b1B1c1R4r1a2u9W3T1t1D3Z3", np.random.default_rng(1), n=300,
                 noise=0.5, outliers=0.2)  # fmt: skip
    p = analyze(roll.x1, roll.x2, image_size=roll.image_size, seed=1).parameters
    assert p["case"].startswith("p3g1f1") and "u9" in p["case"] and "focal_px" in p["assumed"]
    assert fitted == []
    # a pan whose focal is the internal scale: its form's case has the focal known (H23),
    # the sibling with a constant focal (H148) determines it
    pan = scene("p3g1f1s1b1B1c1R4r1a2u1W3T1t1D3Z3", np.random.default_rng(1), n=300,
                noise=0.5, outliers=0.2)  # fmt: skip
    p = analyze(pan.x1, pan.x2, image_size=pan.image_size, seed=1).parameters
    assert fitted and all("f2" in label for label in fitted)
    assert p["case"].startswith("p3g1f2") and p["focal_px"]["std"] > 0


def _weak_general_motion(seed: int):
    """80 matches of a general motion (:func:`physics.general_motion`), half of them outliers,
    1.5 px of noise, focal 1100 px not given, 1280 x 720."""
    return (*general_motion(np.random.default_rng(seed), n=80, noise=1.5, outliers=0.5),
            (1280, 720))  # fmt: skip


def test_a_runner_ups_case_is_judged_against_an_estimate_no_worse_than_its_ranked_one():
    """Weak data: many 4-dof patterns tie. The selected one (F140) has no case that explains
    the matches, so the runners-up are backtracked, each from its final estimate. F138's
    polish went from 501.2 to 511.1, and against that worse estimate its case (a rotation of
    1.93 +- 0.03 deg about x, the focal assumed) passed as explaining the matches, for a
    camera turning by 8 deg about an axis near y. A polish that raises the criterion by more
    than a parameter's penalty is not kept, as in the decision: no case is reported. Any
    rotation that is reported must be within 3 standard errors of the truth."""
    x1, x2, size = _weak_general_motion(1003)
    p = analyze(x1, x2, image_size=size, seed=3).parameters
    ang = p.get("rotation_angle_deg")
    if ang and ang["value"] is not None and ang["std"]:
        assert abs(abs(ang["value"]) - 8.0) < 3 * ang["std"], (p["case"], ang)
    assert p.get("case_form") != "F138"


def test_a_polish_that_raises_the_criterion_is_not_kept_for_the_backtracking(monkeypatch):
    """The backtracking's final estimates of the general form and the runners-up keep a polish
    only where it does not raise the criterion by more than a parameter's penalty, as the
    decision's own do."""
    from dataclasses import replace

    from motionforms.estimation import pipeline
    from motionforms.interpretation import backtrack
    from motionforms.options import RobustOptions

    sc = scene("p3g1f2b1B1c1T1t13R4u1Z3a2", np.random.default_rng(0), n=200, noise=0.5,
               outliers=0.1)  # fmt: skip
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, cases=False)
    r = a.ranking[1]
    form = catalog.form(r.form)
    robust = RobustOptions(tail_rounds=0)
    for worse, kept in ((20.0, r), (1.0, None)):
        p = replace(r, criterion=r.criterion + worse)
        seen = []

        def fake(*args, p=p, seen=seen, **kw):
            seen.append(kw.get("options"))
            return p

        monkeypatch.setattr(pipeline, "polish", fake)
        got = backtrack._final(a, r, form, a.x1, a.x2, 5.0, robust)
        assert got is (kept if kept is not None else p)
        assert seen == [robust]  # the analysis's own options reach the polish
