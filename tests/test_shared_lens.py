"""One lens for several pairs of one camera, and a lens the user knows (issue 10, item 5)."""

from pathlib import Path

import numpy as np
import pytest

from motionforms.analysis import SharedLens, analyze, estimate_lens
from motionforms.errors import InvalidInputError
from motionforms.estimation.distortion import distort
from motionforms.synthetic import scene

LAM = -7.3e-7  # per px^2: a barrel lens (the rig: -9.4e-7), between the grid's lambdas


def _pairs(lam: float, labels=("g1f2s1c1t1R1u24Z3a2", "g1f2s1c2t4R4u12Z3a2"), n=200):
    """Pairs of one camera (the scenes' 800 x 600 images) through one division-model lens
    ``lam`` about the image centre: the pixel matches and the image size."""
    out, size = [], None
    for i, label in enumerate(labels):
        sc = scene(label, np.random.default_rng(10 + i), n=n, noise=0.5, outliers=0.2)
        size = sc.image_size
        c = np.array([(size[0] - 1) / 2, (size[1] - 1) / 2])
        out.append((c + distort(sc.x1 - c, lam), c + distort(sc.x2 - c, lam)))
    return out, size


def test_pairs_of_one_lens_give_it_back():
    """Two 3-D scenes through one lens: the pairs' criteria summed over a grid of lambdas and
    refined together give the lens within 5 %, with a standard error, adopted; the same
    scenes without a lens adopt none (lambda 0)."""
    pairs, size = _pairs(LAM)
    lens = estimate_lens(pairs, image_size=size, seed=0)
    assert lens.adopted and abs(lens.lambda_per_px2 - LAM) < 0.05 * abs(LAM)
    assert 0 < lens.lambda_per_px2_std < 0.2 * abs(LAM)
    assert lens.evidence["pairs_used"] == [0, 1]
    crit = lens.evidence["search"]["criterion"]
    grid = lens.evidence["search"]["lambda_per_px2"]
    assert crit[grid.index(0.0)] > lens.evidence["search"]["criterion_best"]
    clean, _ = _pairs(0.0)
    none = estimate_lens(clean, image_size=size, seed=0)
    assert not none.adopted and none.lambda_per_px2 == 0.0
    again = estimate_lens(pairs, image_size=size, seed=0)
    assert again.to_dict() == lens.to_dict()  # the same seed, the same lens


def test_aknown_lens_replaces_the_tests():
    """``analyze(lens=...)``: the matches undistorted by the given lens before every form is
    fitted, no lens test or search run. Rectified stereo through the lens, given its true
    lambda, is F1 with its case (a 0-parameter form no bent F fits); a SharedLens's standard
    error enters the parameters' (``std_lens``)."""
    (rect, _), size = _pairs(LAM)
    an = analyze(*rect, image_size=size, seed=0, lens=LAM)
    d = an.distortion
    assert d["given"] and d["lambda_per_px2"] == pytest.approx(LAM)
    assert "search" not in d and "h_criterion" not in d
    assert an.selected.form == "F1"
    assert an.parameters["case"] == "p3g1f1s1b1B1c1R1r1a2u1W3T2t1D3Z3"
    shared = SharedLens(LAM, 0.05 * abs(LAM), True)
    an2 = analyze(*rect, image_size=size, seed=0, lens=shared)
    assert an2.distortion["lambda_per_px2_std"] == pytest.approx(0.05 * abs(LAM))
    assert an2.selected.form == "F1"
    moved = [q for q in an2.parameters.values() if isinstance(q, dict) and "std_lens" in q]
    assert moved, "the shared lens's standard error should enter the parameters'"


@pytest.mark.parametrize(
    "lens, words",
    [
        ("strong", "lambda per px^2"),
        (float("nan"), "lambda per px^2"),
        (1e-3, "LensOptions.max_lambda"),
        (SharedLens(-8e-7, -1.0, True), "not a lens"),
    ],  # fmt: skip
)
def test_a_lens_that_is_not_one_is_refused(lens, words):
    (rect, _), size = _pairs(LAM, n=60)
    with pytest.raises(InvalidInputError, match=words.replace("^", r"\^")):
        analyze(*rect, image_size=size, lens=lens)


def test_estimate_lens_refuses_bad_input():
    with pytest.raises(InvalidInputError, match="pairs"):
        estimate_lens([], image_size=(800, 600))
    with pytest.raises(InvalidInputError, match="shape"):
        estimate_lens([(np.zeros((10, 3)), np.zeros((10, 3)))], image_size=(800, 600))
    with pytest.raises(InvalidInputError, match="pair 0 has 3 items"):
        estimate_lens([(np.zeros((10, 2)), np.zeros((10, 2)), (800, 600))], image_size=(800, 600))


def test_the_command_line_takes_a_known_lens(tmp_path, capsys):
    """``analyze --lens=LAMBDA``: the text says the lens was given, the JSON holds it."""
    from motionforms.cli import main

    (rect, _), size = _pairs(LAM)
    f = tmp_path / "m.npy"
    np.save(f, np.hstack(rect))
    argv = ["analyze", "--matches", str(f), "--image-size", *map(str, size), f"--lens={LAM}"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "lens distortion (division model, given): lambda -7.3e-07 / px^2" in out
    assert main([*argv, "--json"]) == 0
    d = __import__("json").loads(capsys.readouterr().out)
    assert d["distortion"]["given"] and d["distortion"]["lambda_per_px2"] == pytest.approx(LAM)


@pytest.mark.slow
def test_the_lens_command_reads_pairs_of_images(tmp_path, capsys):
    """``motionforms lens A1 B1 A2 B2``: each pair's features matched, one lens for them all;
    an odd number of images is refused with a message."""
    from motionforms.cli import main

    rig = Path(__file__).resolve().parents[2] / "shared" / "realdata" / "opencv_samples"
    rig = rig / "stereo_rig_chessboard"
    if not rig.exists():
        pytest.skip("shared/realdata is not beside the repo")
    imgs = [str(rig / f"{side}{n}.jpg") for n in ("01", "07", "13") for side in ("left", "right")]
    assert main(["lens", *imgs, "--json"]) == 0
    d = __import__("json").loads(capsys.readouterr().out)
    assert d["adopted"] and -1.1e-6 < d["lambda_per_px2"] < -7e-7  # the rig's: about -9.4e-7
    assert d["pairs_used"] == [0, 1, 2]
    assert main(["lens", imgs[0]]) != 0
    assert "give pairs of images" in capsys.readouterr().err
