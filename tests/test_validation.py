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
