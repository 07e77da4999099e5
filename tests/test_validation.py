"""Bad input to the API gets the project's own error, before any work (issue 13): each test
is named by the cause a fuzz run found."""

import json

import numpy as np
import pytest

from motionforms import analysis as analysis_module
from motionforms import analyze
from motionforms.analysis import Reason, Status
from motionforms.errors import InvalidInputError, NoModelError

SIZE = (640, 480)


@pytest.fixture(scope="module")
def matches():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 600, (60, 2))
    return x, x + rng.normal(0, 0.3, x.shape) + [3.0, 1.0]


def test_ragged_rows(matches):
    x, y = matches
    with pytest.raises(InvalidInputError, match="rows differ in length"):
        analyze([[1, 2], [3]], [[1, 2], [3, 4]], image_size=SIZE)


def test_integers_beyond_a_float(matches):
    with pytest.raises(InvalidInputError, match="too large"):
        analyze([[10**400, 2]] * 10, [[1, 2]] * 10, image_size=SIZE)
    x, y = matches
    with pytest.raises(InvalidInputError, match="image_size"):
        analyze(x, y, image_size=(10**400, 480))


@pytest.mark.parametrize(
    "kw,message",
    [({"criterion": ["gric"]}, "unknown criterion"), ({"seed": -1}, "non-negative integer"),
     ({"scorer": "ransac"}, "scorer must be"), ({"threshold_px": float("nan")}, "threshold_px"),
     ({"min_noise_px": -1.0}, "min_noise_px"), ({"principal_point": (1e9, 1e9)}, "outside"),
     ({"focal": 1e-300}, "field of view"), ({"focal": 1e9}, "field of view")],
    ids=["unhashable-criterion", "negative-seed", "unknown-scorer", "nan-threshold",
         "negative-noise-floor", "principal-point-far-away", "focal-tiny", "focal-huge"],
)  # fmt: skip
def test_bad_arguments_before_any_work(matches, kw, message):
    x, y = matches
    with pytest.raises(InvalidInputError, match=message):
        analyze(x, y, image_size=SIZE, **kw)


def test_numpy_scalar_focal_serialises(matches):
    x, y = matches
    d = analyze(x, y, image_size=SIZE, focal=np.float32(700), cases=False).to_dict()
    assert json.loads(json.dumps(d))["input"]["focal"] == 700.0


def test_no_model_fitted_is_degenerate_not_a_crash(matches, monkeypatch):
    """When no form can be fitted at all, the analysis says so (it had been an IndexError)."""

    def nothing(*args, **kwargs):
        raise NoModelError("no form could be fitted to the matches")

    monkeypatch.setattr(analysis_module, "fit_forms", nothing)
    x, y = matches
    a = analyze(x, y, image_size=SIZE)
    assert a.status == Status.DEGENERATE and a.reason_code == Reason.NO_MODEL
    assert a.selected is None and "no form" in a.reason
    assert json.dumps(a.to_dict())


@pytest.mark.parametrize(
    "label",
    ["g1f1c1R2u[1-1000000000]", "g1f1c1R2u[1-10000000000000000000]", "u[²]", "u" + "9" * 4300],
    ids=["range-of-a-billion", "range-beyond-64-bits", "superscript-digit", "4300-digit-number"],
)
def test_labels_refused_before_expanding(label):
    """A range is checked against the family's atomic cases before it is expanded (a billion
    had been expanded first: 1.2 GB before the MemoryError)."""
    import tracemalloc

    from motionforms.cases.labels import LabelError, parse_set

    tracemalloc.start()
    with pytest.raises(LabelError, match="not an atomic case|cannot read"):
        parse_set(label)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 10_000_000


@pytest.mark.parametrize("size,n", [((32, 32), 100), ((64, 64), 1000)], ids=["32px", "64px"])
def test_random_matches_in_a_small_image_are_not_ok(size, n):
    """In a small image a model's gate takes most random matches: the re-paired comparison is
    made, not skipped for their share of inliers (all of 20 had been "ok")."""
    for seed in range(4):
        rng = np.random.default_rng(seed)
        x1, x2 = rng.uniform(0, size, (n, 2)), rng.uniform(0, size, (n, 2))
        a = analyze(x1, x2, image_size=size, seed=seed, cases=False)
        assert a.status == Status.DEGENERATE and a.reason_code == Reason.CHANCE


@pytest.mark.slow
def test_same_input_same_json_across_runs_and_processes():
    """Ties are broken by a stable rule (criteria rounded, then the simpler, then the label),
    so the whole JSON, the cases tried included, is the same in every run and process."""
    import subprocess
    import sys

    code = (
        "import json, numpy as np, motionforms\n"
        "s = motionforms.synthetic.scene('p3g1f2s1b1B1c1R2r1a2u1W3T1t1D3Z3', "
        "np.random.default_rng(4))\n"
        "a = motionforms.analyze(s.x1, s.x2, image_size=s.image_size, seed=0)\n"
        "print(json.dumps(a.to_dict(), sort_keys=True))\n"
    )
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True).stdout for _ in range(2)]  # fmt: skip
    import motionforms

    s = motionforms.synthetic.scene("p3g1f2s1b1B1c1R2r1a2u1W3T1t1D3Z3", np.random.default_rng(4))
    here = [json.dumps(motionforms.analyze(s.x1, s.x2, image_size=s.image_size, seed=0).to_dict(),
                       sort_keys=True) for _ in range(2)]  # fmt: skip
    assert runs[0] == runs[1] == here[0] + "\n" == here[1] + "\n"
    assert json.loads(here[0])["parameters"]["cases_tried"]


def test_random_matches_in_a_thin_or_coarse_image_are_not_ok():
    """A near-singular model collapses a 33 px wide strip onto a line, and a noise level of
    14 px in a 128 x 96 image lets the gate take most random matches: neither is "ok"."""
    for seed in range(4):
        for size, n in (((33, 700), 400), ((128, 96), 300)):
            rng = np.random.default_rng(100 + seed)
            x1, x2 = rng.uniform(0, size, (n, 2)), rng.uniform(0, size, (n, 2))
            a = analyze(x1, x2, image_size=size, seed=seed, cases=False)
            assert a.status == Status.DEGENERATE, (size, seed, a.selected and a.selected.form)


@pytest.mark.slow
def test_a_few_real_matches_among_many_wrong_ones_pass_the_chance_test():
    """15 matches of a zoom with a roll among 30 random ones: the H explains 10 to 14 of the
    45 at the noise level found, the general H fitted to the matches re-paired 4 or 5, of
    which 4 are its own minimal sample, which any data give. Counted with the samples (12
    against 2 x 5 + 5), the real H had been "no better than chance" at every seed; beyond
    them (8 against 2 x 1 + 5) it passes, and the random matches alone still do not."""
    from motionforms.synthetic import scene

    ok = 0
    for seed in range(8):
        rng = np.random.default_rng(seed)
        sc = scene("p3g1f3b1B1c1T1t13R4u9Z3a2", rng, n=15, noise=0.5, outliers=0.0)
        junk = rng.uniform(0, 1, size=(2, 30, 2)) * sc.image_size
        a = analyze(np.vstack([sc.x1, junk[0]]), np.vstack([sc.x2, junk[1]]),
                    image_size=sc.image_size, seed=seed, cases=False)  # fmt: skip
        ok += a.status == Status.OK and a.selected.kind == "H"
        r = analyze(junk[0], junk[1][rng.permutation(30)], image_size=sc.image_size, seed=seed,
                    cases=False)  # fmt: skip
        assert r.status == Status.DEGENERATE, (seed, r.selected and r.selected.form)
    assert ok >= 6


def test_random_matches_the_fuzzer_found_ok_are_not_ok(tmp_path):
    """bench/fuzz.py seed 3, random_matches:36: 1149 random matches in a 121 x 107 image. A
    near-singular H34 took 1147 of them at a noise level of 17 px; the re-paired matches'
    fit, with 64 samples of which the sample checks refuse many, found half as many, and the
    selection passed as better than chance. The re-paired fit now has the analysis's own
    sampling budget."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).parents[1] / "bench"))
    import fuzz

    rng = np.random.default_rng([3, fuzz.TARGET_ID["random_matches"], 36])
    a = fuzz.gen_random_matches(rng, tmp_path).call()
    assert a.status == Status.DEGENERATE, a.selected and a.selected.form


# ----------------------------------------------------------------- limits and the readers


def test_more_matches_than_the_limit_refused_before_any_work(matches):
    from motionforms.errors import LimitExceededError
    from motionforms.options import AnalyzeOptions, LimitOptions

    opts = AnalyzeOptions(limits=LimitOptions(max_matches=59))
    with pytest.raises(LimitExceededError, match="60 matches, over the limit of 59"):
        analyze(*matches, image_size=SIZE, options=opts)
    raised = AnalyzeOptions(limits=LimitOptions(max_matches=60))
    assert analyze(*matches, image_size=SIZE, options=raised, cases=False).status == Status.OK


def test_axis_renormalised_where_the_translation_is_tied_to_it():
    """A KeyError 'ty' on random matches: a general axis normalised on y that is refitted on
    z renames the case, but a translation orthogonal to the axis takes other parameters."""
    from motionforms import catalog
    from motionforms.cases.labels import complete, parse_case
    from motionforms.derivation.semantics import semantics
    from motionforms.interpretation.fitting import renormalised_axis
    from motionforms.interpretation.model import case_model

    for label, big, renamed in (
        ("p3g1f1s1b1B1c1R2r1a2u24W3T2t4D3Z1", "uz", False),  # t orthogonal to the axis
        ("p3g1f1s1b1B1c1R2r1a2u4W3T2t2D3Z3", "ux", True),  # no relation: a renaming
    ):
        info = catalog.case(label)
        sem = semantics(complete(parse_case(info.label)), "F")
        sym = list(case_model(sem).symbols)
        th = np.full(len(sym), 0.1)
        th[sym.index(big)] = 5.0
        out = renormalised_axis(sem, case_model(sem).symbols, th, info.label, info.forms[0])
        assert (out is not None) == renamed, label
        if renamed:
            new_sem, new_th, new_label = out
            assert new_label != info.label
            # the same rotation vector: th * axis, before and after
            idx = {n: i for i, n in enumerate(case_model(new_sem).symbols)}
            assert np.isclose(new_th[idx["th"]], 0.1 * 5.0)


def _textured(h: int, w: int, seed: int = 0) -> np.ndarray:
    import cv2

    rng = np.random.default_rng(seed)
    img = cv2.GaussianBlur(rng.uniform(0, 255, (h, w)), (0, 0), 1.5)
    return cv2.normalize(img, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)


def test_features_of_a_large_image_detected_reduced_and_mapped_back():
    """Over LimitOptions.feature_pixels the image is reduced for the detection; the keypoints
    come back at full resolution: a known shift of 12.5 px is found within a pixel."""
    import cv2

    from motionforms.io.images import match_features

    big = _textured(600, 800)
    shifted = cv2.warpAffine(big, np.float32([[1, 0, 12.5], [0, 1, -7.0]]), (800, 600))
    x1, x2 = match_features(big, shifted, feature_pixels=120_000)  # reduced 2x
    assert len(x1) > 100
    d = np.median(x2 - x1, axis=0)
    assert np.allclose(d, [12.5, -7.0], atol=0.5)
    assert x1[:, 0].max() > 700  # full-resolution coordinates, not the reduced image's


@pytest.mark.parametrize("shape", [(1, 1), (15, 400), (0, 0)])
def test_images_too_small_for_features_refused(shape):
    from motionforms.errors import ImageError
    from motionforms.io.images import match_features

    img = np.zeros(shape, np.uint8)
    for method in ("sift", "orb"):
        with pytest.raises(ImageError, match="too small to detect features|uint8"):
            match_features(img, img, method=method)


def test_truncated_jpeg_refused_not_filled_grey(tmp_path):
    import cv2

    from motionforms.errors import ImageError
    from motionforms.io import read_image

    cv2.imwrite(str(tmp_path / "ok.jpg"), _textured(200, 300))
    data = (tmp_path / "ok.jpg").read_bytes()
    (tmp_path / "cut.jpg").write_bytes(data[: len(data) // 2])
    (tmp_path / "tail.jpg").write_bytes(data + b"trailing data after the end marker")
    assert read_image(tmp_path / "ok.jpg").shape == (200, 300)
    assert read_image(tmp_path / "tail.jpg").shape == (200, 300)
    with pytest.raises(ImageError, match="truncated JPEG"):
        read_image(tmp_path / "cut.jpg")


def test_video_frames_past_the_streams_end_are_not_bad_frames(tmp_path):
    """A header that claims 2^31 - 1 frames of which 3 exist: the read stops after
    VideoOptions.max_unreadable failures in a row, and those are the stream's end."""
    import struct
    import time

    import cv2

    from motionforms.errors import TooFewFramesError
    from motionforms.video import analyze_video

    path = tmp_path / "liar.avi"
    w = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 25, (64, 48))
    for i in range(3):
        w.write(cv2.cvtColor(_textured(48, 64, i), cv2.COLOR_GRAY2BGR))
    w.release()
    b = bytearray(path.read_bytes())
    for tag, offset in ((b"avih", 16), (b"strh", 32)):
        i = b.find(tag) + 8 + offset
        b[i : i + 4] = struct.pack("<I", 2**31 - 1)
    path.write_bytes(bytes(b))
    t = time.perf_counter()
    try:
        v = analyze_video(path, cases=False, progress=False)
    except TooFewFramesError:
        pytest.skip("this OpenCV build reads none of the patched file's frames")
    assert time.perf_counter() - t < 30
    assert v.frames_read == 3
    assert v.bad_frames == []


def test_a_file_that_is_not_a_catalog(tmp_path):
    from motionforms import catalog
    from motionforms.errors import CatalogFileError

    (tmp_path / "junk.sqlite").write_text("not a database")
    try:
        for path in (tmp_path / "junk.sqlite", tmp_path):
            catalog.use(path)
            with pytest.raises(CatalogFileError, match="is not a motionforms catalog"):
                catalog.form("F59")
    finally:
        catalog.use(None)
    assert catalog.form("F59").id == "F59"


@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(rng=None), "rng must be a numpy Generator"),
        (dict(rng=5), "rng must be a numpy Generator"),
        (dict(n=3), "n must be an integer of at least 8"),
        (dict(noise=-1.0), "noise must be a number"),
        (dict(outliers=1.5), "outliers must be a number"),
    ],
)
def test_synthetic_scene_arguments(kw, message):
    from motionforms import synthetic

    args = {"rng": np.random.default_rng(0), **kw}
    with pytest.raises(InvalidInputError, match=message):
        synthetic.scene("p3g1f1s1b1B1c1R2r1a2u9W3T1t1D3Z3", **args)


@pytest.mark.parametrize("fov", [5.0, (1.0,), ("a", "b"), (1.0, float("nan")), (30.0, 10.0)])
def test_a_field_of_view_option_that_is_not_two_degrees(matches, fov):
    """A float had raised TypeError (cannot unpack) in PlausibilityOptions.check (fuzz seed 1,
    api:2414)."""
    from motionforms.options import AnalyzeOptions, PlausibilityOptions

    opts = AnalyzeOptions(plausibility=PlausibilityOptions(fov_deg=fov))
    with pytest.raises(InvalidInputError, match="fov_deg must be two numbers"):
        analyze(*matches, image_size=SIZE, options=opts)


def _option_classes():
    from motionforms import options

    return [getattr(options, n) for n in options.__all__]


@pytest.mark.parametrize("cls", _option_classes(), ids=lambda c: c.__name__)
@pytest.mark.parametrize("bad", [("x",), "x", None, float("nan"), 10**400], ids=repr)
def test_every_option_field_is_checked(cls, bad):
    """Every field of every options class, given a value of the wrong type, is refused by
    check() with the project's error (fuzz seed 2, api:628: a tuple for
    SelectionOptions.planar_share had raised TypeError from a comparison; an integer beyond
    a float, OverflowError from math.isfinite)."""
    import dataclasses

    for f in dataclasses.fields(cls):
        broken = dataclasses.replace(cls(), **{f.name: bad})
        with pytest.raises(InvalidInputError):
            broken.check()


def test_error_messages_cut_what_they_echo():
    """A 145 000-character label (fuzz seed 3, cli:192) had been echoed whole in the one
    error line; a form id likewise."""
    from motionforms import catalog
    from motionforms.cases.labels import parse_set
    from motionforms.errors import LabelError, UnknownFormError

    for label in ("g1Q" + "x" * 100_000, "g1u[" + "9" * 100_000 + "]", "u[" + "a;" * 50_000 + "]"):
        with pytest.raises(LabelError) as e:
            parse_set(label)
        assert len(str(e.value)) < 400
    with pytest.raises(UnknownFormError) as e:
        catalog.form("F" + "9" * 100_000)
    assert len(str(e.value)) < 400
