"""Fuzzing in CI (issue 13): property tests (hypothesis) of the label parser, the catalog, the
match reader, the analysis and the command line (either a result or the project's own error,
never another exception), and regression tests named by the cause each fuzz finding had.

The long run is ``bench/fuzz.py`` (10 000 inputs, in worker processes with memory limits and
timeouts); these tests draw a few hundred inputs, reproducibly (``derandomize=True``).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import struct
import subprocess
import sys
import tempfile
import time
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from motionforms import analyze, catalog
from motionforms.cases.families import FAMILIES, FAMILY_ORDER
from motionforms.errors import MotionformsError


def _settings(n: int):
    return settings(
        max_examples=n,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    )


def _project_error(exc: BaseException) -> bool:
    return isinstance(exc, MotionformsError)


@contextlib.contextmanager
def _only_project_errors():
    """The block either returns or raises the project's own error with a message."""
    try:
        yield
    except Exception as exc:
        if not _project_error(exc):
            raise
        assert str(exc).strip(), f"{type(exc).__name__} without a message"
        with contextlib.suppress(Exception):  # outside a hypothesis test: no statistics
            event(type(exc).__name__)


# ------------------------------------------------------------------- labels and catalog

_LABEL_ALPHABET = "pgfsbBcRrauWTtDZ0123456789[]-;, ⊕+|²١Qx\t"


@_settings(150)
@given(st.text(max_size=120))
def test_parse_set_any_text(label):
    from motionforms.cases.labels import parse_set

    with _only_project_errors():
        cs = parse_set(label)
        assert len(cs) >= 1
        for i, c in enumerate(cs):
            assert c.label
            if i >= 3:
                break


#: each family's largest atomic number, and the tables' t13 (a null translation)
_ATOMS = {f: max(a.number for a in FAMILIES[f].atoms) for f in FAMILY_ORDER} | {"t": 13}


_KNOWN = ["g1f1s1c1t1R1u24Z3a2", "p3g1f1b1B1c2T1t13R2u9Z3a2", "g1f2s1c1t1R2u19Z3a2",
          "p3g1f1s1b1B1c1R2r1a2u4W3T2t4D3Z1", "g1f2s1c2t4R4u12Z3a2", "p3g1f1b1B1c1T1t13R4u9Z3a2",
          "p3g1f2s1b1B1c1R2r1a2u1W3T1t1D3Z3", "g1f2s1c1t9R1u24Z3a2"]  # fmt: skip


@st.composite
def _grammar_labels(draw):
    """Labels near the grammar: families with numbers in and out of range, brackets, ranges,
    unions, and characters from the label's alphabet."""
    if draw(st.integers(0, 3)) == 0:  # a case of the catalog, one number perhaps changed
        label = draw(st.sampled_from(_KNOWN))
        if draw(st.booleans()):
            at = draw(st.sampled_from([i for i, c in enumerate(label) if c.isdigit()]))
            label = label[:at] + str(draw(st.integers(0, 30))) + label[at + 1 :]
        return label
    parts = []
    clean = draw(st.booleans())  # half: every family once, each with a number in its range
    letters = list(_ATOMS) if clean else draw(st.permutations(list(_ATOMS)))
    for letter in letters[: 16 if clean else draw(st.integers(0, 16))]:
        top = _ATOMS[letter]
        kind = "n" if clean else draw(st.sampled_from(["n"] * 6 + ["out", "set", "range", "huge"]))
        if kind == "n":
            parts.append(f"{letter}{draw(st.integers(1, top))}")
        elif kind == "out":
            parts.append(f"{letter}{draw(st.integers(0, 10**6))}")
        elif kind == "set":
            nums = draw(st.lists(st.integers(0, top + 2), max_size=4))
            parts.append(f"{letter}[{';'.join(map(str, nums))}]")
        elif kind == "range":
            lo = draw(st.integers(0, top + 1))
            hi = draw(st.integers(lo - 1, 10**20))
            parts.append(f"{letter}[{lo}-{hi}]")
        else:
            parts.append(letter + "9" * draw(st.integers(19, 5000)))
    label = "".join(parts)
    if not clean and draw(st.booleans()):
        label += draw(st.sampled_from(["⊕", " + ", "|"])) + label[: len(label) // 2]
    if not clean and draw(st.integers(0, 3)) == 0:
        noise = draw(st.text(alphabet=_LABEL_ALPHABET, max_size=8))
        at = draw(st.integers(0, len(label)))
        label = label[:at] + noise + label[at:]
    return label


@_settings(200)
@given(_grammar_labels(), st.booleans())
def test_labels_near_the_grammar(label, paper):
    from motionforms.cases.labels import parse_set

    with _only_project_errors():
        parse_set(label)
    with _only_project_errors():
        info = catalog.case(label, paper=paper)
        assert json.dumps([info.label, list(info.forms), info.status])


@_settings(100)
@given(st.one_of(st.text(max_size=30), st.from_regex(r"\A[FfHh ]?[0-9]{0,6}\s?\Z")))
def test_catalog_form_any_string(fid):
    with _only_project_errors():
        f = catalog.form(fid)
        assert f.id[0] in "FH" and json.dumps(f.to_dict())


@pytest.mark.parametrize("fid", [["F1"], {"F1": 1}, b"F1", None, 59, 1.5], ids=repr)
def test_form_id_not_a_string(fid):
    """A list had raised TypeError (unhashable type) from the lookup's cache."""
    with pytest.raises(MotionformsError):
        catalog.form(fid)


# -------------------------------------------------------------------------- match files


def _check_matches(x1, x2):
    for a in (x1, x2):
        assert isinstance(a, np.ndarray) and a.ndim == 2 and a.shape[1] == 2
        assert a.dtype == np.float64
    assert x1.shape == x2.shape


@_settings(100)
@given(st.binary(max_size=3000), st.sampled_from([".csv", ".npy", ".txt", ".NPY"]))
def test_read_matches_any_bytes(data, suffix):
    from motionforms.io import read_matches

    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / f"m{suffix}"
        p.write_bytes(data)
        with _only_project_errors():
            _check_matches(*read_matches(p))


@_settings(100)
@given(st.text(max_size=300), st.sampled_from(["x1,y1,x2,y2\n", "x1,y1,x2,y2,s\n", ""]))
def test_read_matches_any_csv_text(text, header):
    from motionforms.io import read_matches

    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "m.csv"
        p.write_text(header + text, encoding="utf-8", errors="surrogatepass")
        with _only_project_errors():
            _check_matches(*read_matches(p))


@_settings(100)
@given(
    st.text(alphabet=st.characters(codec="latin-1"), max_size=200),
    st.binary(max_size=400),
    st.sampled_from([b"\x01\x00", b"\x02\x00", b"\x03\x00", b"\x09\x09"]),
)
def test_read_matches_any_npy_header(header, payload, version):
    """The .npy magic, then any header text and data."""
    from motionforms.io import read_matches

    h = header.encode("latin-1")
    size = struct.pack("<H" if version == b"\x01\x00" else "<I", len(h))
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "m.npy"
        p.write_bytes(b"\x93NUMPY" + version + size + h + payload)
        with _only_project_errors():
            _check_matches(*read_matches(p))


# ------------------------------------------------------------------------------ analyze

_WILD = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([1e300, -1e300, 5e-324, 1.7976931348623157e308, 0.0, -0.0]),
)


@st.composite
def _matches(draw):
    n = draw(st.integers(0, 150))
    if n < 8 and draw(st.integers(0, 3)):  # a quarter of the small counts kept: 0 to 7 matches
        n += 8
    cols = draw(st.sampled_from([2] * 10 + [3, 1]))
    dtype = draw(st.sampled_from(["f8"] * 6 + ["f4", "i8", "u1", "?", "c16", "f2"]))
    w, h = draw(st.integers(16, 4000)), draw(st.integers(16, 4000))
    if dtype == "f8":
        elements = st.floats(0, 1)
        if draw(st.integers(0, 3)) == 0:  # a quarter with NaN, inf, huge or tiny values
            elements = st.one_of(elements, elements, elements, _WILD)
        x1 = draw(hnp.arrays(np.float64, (n, cols), elements=elements, fill=st.nothing()))
        with np.errstate(all="ignore"):
            x1 = x1 * np.resize(np.array([w, h], float), cols)
    else:
        x1 = draw(hnp.arrays(dtype, (n, cols)))
    how = draw(st.sampled_from(["shift", "shift", "random", "same", "fewer", "list"]))
    with np.errstate(all="ignore"):
        if how == "shift":
            x2 = x1 + np.resize(draw(st.tuples(st.floats(-30, 30), st.floats(-30, 30))), cols)
        elif how == "random":
            x2 = np.random.default_rng(draw(st.integers(0, 2**32 - 1))).uniform(0, (w, h), (n, 2))
        elif how == "same":
            x2 = x1.copy()
        elif how == "fewer":
            x2 = x1[: max(n - 1, 0)]
        else:
            x1, x2 = x1.tolist(), (x1 + 1).tolist()
    return x1, x2, (w, h)


_NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-5, 10**30),
    st.sampled_from([np.float32(700), np.int64(3), np.float64("nan"), True, "1", None]),
)

_VALID_ARGUMENTS = st.fixed_dictionaries(
    {},
    optional={
        "focal": st.one_of(st.none(), st.floats(300, 3000)),
        "seed": st.integers(0, 2**31),
        "criterion": st.sampled_from([None, "gric", "g-aic"]),
        "scorer": st.sampled_from(["msac", "lmeds"]),
        "threshold_px": st.floats(0.5, 30),
        "min_noise_px": st.floats(0, 5),
        "distortion": st.booleans(),
    },
)

_ANY_ARGUMENTS = st.fixed_dictionaries(
    {},
    optional={
        "focal": st.one_of(st.none(), st.floats(100, 3000), _NUMBERS),
        "principal_point": st.one_of(
            st.none(), st.tuples(_NUMBERS, _NUMBERS), st.lists(st.floats(), max_size=3)
        ),
        "seed": st.one_of(st.integers(0, 2**31), st.integers(-3, 2**70), _NUMBERS),
        "criterion": st.one_of(st.sampled_from([None, "gric", "g-aic"]), st.text(max_size=6)),
        "scorer": st.one_of(st.sampled_from(["msac", "lmeds"]), st.text(max_size=6)),
        "threshold_px": st.one_of(st.floats(0.1, 30), _NUMBERS),
        "min_noise_px": st.one_of(st.floats(0, 10), _NUMBERS),
        "distortion": st.booleans(),
    },
)

_IMAGE_SIZES = st.one_of(
    st.tuples(st.integers(1, 5000), st.integers(1, 5000)),
    st.tuples(_WILD, _WILD),
    st.lists(st.integers(-10, 10**20), max_size=3),
    st.tuples(
        st.tuples(st.integers(1, 5000), st.integers(1, 5000)),
        st.tuples(st.integers(1, 5000), st.integers(1, 5000)),
    ),
    st.sampled_from([None, "640x480", (640, 480, 3)]),
)


def _check_analysis(a):
    from motionforms.analysis import Analysis, Status

    assert isinstance(a, Analysis)
    text = json.dumps(a.to_dict(), allow_nan=False)
    assert isinstance(a.status, Status)
    if a.status == Status.OK:
        assert a.selected is not None
        assert np.isfinite(np.asarray(a.selected.M, float)).all()
    return text


@pytest.mark.slow
@_settings(120)
@given(
    _matches(),
    st.one_of(st.none(), st.none(), _IMAGE_SIZES),
    st.one_of(_VALID_ARGUMENTS, _VALID_ARGUMENTS, _ANY_ARGUMENTS),
    st.sampled_from([False] * 5 + [True]),
)
def test_analyze_any_arrays_and_arguments(m, size, kw, cases):
    x1, x2, drawn_size = m
    with _only_project_errors():
        a = analyze(x1, x2, image_size=size or drawn_size, cases=cases, **kw)
        _check_analysis(a)
        event(f"analysis {a.status}")


# --------------------------------------------------------------------------------- CLI


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A few files for the command line: matches (valid and not), images, a tiny video."""
    import cv2

    d = tmp_path_factory.mktemp("fuzz-cli")
    rng = np.random.default_rng(0)
    x1 = rng.uniform(0, 600, (80, 2))
    x2 = x1 + rng.normal(0, 0.4, x1.shape) + [4.0, -2.0]
    (d / "good.csv").write_text(
        "x1,y1,x2,y2\n" + "".join(f"{a},{b},{c},{e}\n" for (a, b), (c, e) in zip(x1, x2))
    )
    (d / "bad.csv").write_text("x1,y1,x2,y2\n1,2,3\n")
    np.save(d / "m.npy", np.c_[x1, x2])
    img = cv2.GaussianBlur(rng.uniform(0, 255, (140, 180)).astype(np.uint8), (0, 0), 2)
    cv2.imwrite(str(d / "a.png"), img[:120, :160])
    cv2.imwrite(str(d / "b.png"), img[5:125, 7:167])
    (d / "trunc.png").write_bytes((d / "b.png").read_bytes()[:-20])
    vw = cv2.VideoWriter(str(d / "v.avi"), cv2.VideoWriter_fourcc(*"MJPG"), 10, (96, 72))
    for i in range(4):
        vw.write(
            cv2.cvtColor(
                np.ascontiguousarray(img[i : i + 72, 2 * i : 2 * i + 96]), cv2.COLOR_GRAY2BGR
            )
        )
    vw.release()
    return {
        k: str(d / k)
        for k in ("good.csv", "bad.csv", "m.npy", "a.png", "b.png", "trunc.png", "v.avi")
    } | {"missing": str(d / "none.csv")}


_CLI_TOKENS = [
    "catalog",
    "stats",
    "forms",
    "form",
    "case",
    "analyze",
    "video",
    "--json",
    "--kind",
    "H",
    "F",
    "--paper",
    "--matches",
    "--image-size",
    "640",
    "480",
    "-1",
    "nan",
    "1e400",
    "--focal",
    "700",
    "--seed",
    "--criterion",
    "gric",
    "--features",
    "orb",
    "sift",
    "--max-frames",
    "2",
    "--step",
    "--pairs",
    "both",
    "--no-cases",
    "--min-noise",
    "--image-size-2",
    "--principal-point",
    "F59",
    "H51",
    "g1f1s1c1t1R1u24Z3a2",
    "u[²]",
    "--",
    "-",
    "-h",
    "--version",
    "x",
]


@st.composite
def _argv(draw, files):
    """Argument lists: most a command with valid arguments and a few extra tokens (known
    flags and values, the files, any text), the rest tokens alone."""
    shape = draw(st.sampled_from(["free", "analyze", "images", "catalog", "catalog", "video"]))
    token = st.one_of(
        st.sampled_from(_CLI_TOKENS), st.sampled_from(sorted(files.values())), st.text(max_size=10)
    )
    extra = draw(st.lists(token, max_size=7 if shape == "free" else 3))
    if shape != "free" and draw(st.integers(0, 2)):
        extra = []  # two thirds: the command alone
    good = draw(st.integers(0, 2)) > 0
    if shape == "analyze":
        bad_sizes = [["0", "480"], ["nan", "64"], ["1e400", "1"], ["64", "-3"]]
        size = ["640", "480"] if good else draw(st.sampled_from(bad_sizes))
        matches = draw(
            st.sampled_from([files["good.csv"], files["m.npy"]] if good else sorted(files.values()))
        )
        argv = ["analyze", "--matches", matches, "--image-size", *size]
    elif shape == "images":
        second = files["b.png"] if good else draw(st.sampled_from(sorted(files.values())))
        argv = ["analyze", files["a.png"], second]
        argv += draw(st.sampled_from([[], ["--features", "orb"], ["--features", "sift"]]))
    elif shape == "catalog":
        argv = [
            "catalog",
            *draw(
                st.sampled_from(
                    [
                        ["stats"],
                        ["forms"],
                        ["forms", "--kind", "H"],
                        ["form", "F59"],
                        ["form", "h51"],
                        ["form", draw(st.text(max_size=8))],
                        ["case", draw(st.sampled_from(_KNOWN))],
                        ["case", draw(_grammar_labels())],
                        ["case", "--paper", draw(st.sampled_from(_KNOWN))],
                    ]
                )
            ),
        ]
    elif shape == "video":
        video = files["v.avi"] if good else draw(st.sampled_from(sorted(files.values())))
        frames = "3" if good else draw(st.sampled_from(["2", "0", "x", "-1"]))
        argv = ["video", video, "--max-frames", frames, "--no-cases"]
    else:
        argv = []
    argv += extra
    if draw(st.booleans()):
        argv.append("--json")
    return argv


def _helping(argv) -> bool:
    return any(a.startswith(("-h", "--h", "--v")) for a in argv)


def _check_cli_run(argv, run):
    """Exit 0, 1 or 2; a traceback never; a failure: the usage (for a usage error) and one
    error line on stderr; with --json, JSON on stdout."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = run(argv)
        except SystemExit as exc:
            assert exc.code == 0 and _helping(argv), (argv, exc.code)
            return
    assert code in (0, 1, 2), (argv, code)
    with contextlib.suppress(Exception):
        event(f"exit {code}" + (f" {argv[0]}" if argv else ""))
    lines = err.getvalue().splitlines()
    if code:
        i = 0
        if lines and lines[0].startswith("usage: "):
            i = 1
            while i < len(lines) and lines[i].startswith(" "):
                i += 1
        assert len(lines[i:]) == 1, (argv, lines)
        assert lines[i].startswith("motionforms") and ": error: " in lines[i], (argv, lines)
    if "--json" in argv and "--" not in argv and not _helping(argv):
        doc = json.loads(out.getvalue())
        if code:
            assert set(doc) == {"error"} and set(doc["error"]) == {"type", "message"}


@pytest.mark.slow
@_settings(120)
@given(st.data())
def test_cli_main_any_argv(files, data):
    from motionforms.cli import main

    argv = data.draw(_argv(files))
    assume(not any(a in ("build", "--example", "--report", "--in-package") for a in argv))
    _check_cli_run(argv, main)


# -------------------------------------------------------- regression: arrays and readers


def test_three_distinct_points_repeated():
    """Three distinct matches repeated 20 times: repeated matches count once, and 3 are fewer
    than the 4 any form needs; a refusal or a degenerate analysis, never "ok"."""
    base = np.array([[10.0, 20.0], [300.0, 40.0], [150.0, 400.0]])
    x1 = np.tile(base, (20, 1))
    with _only_project_errors():
        a = analyze(x1, x1 + [5.0, 3.0], image_size=(640, 480))
        _check_analysis(a)
        assert a.status != "ok", a.selected and a.selected.form


def test_coordinates_near_1e300():
    rng = np.random.default_rng(0)
    x1 = rng.uniform(1, 2, (30, 2)) * 1e300
    with pytest.raises(MotionformsError):
        analyze(x1, x1 * 0.5, image_size=(640, 480))


def test_csv_field_over_the_csv_modules_limit(tmp_path):
    """A field over 131 072 characters had raised _csv.Error."""
    from motionforms.errors import MatchesFileError
    from motionforms.io import read_matches

    p = tmp_path / "m.csv"
    p.write_text("x1,y1,x2,y2\n" + "1" * 140_000 + ",2,3,4\n" + "1,2,3,4\n" * 5)
    with pytest.raises(MatchesFileError, match=r"(?i)line 2|field|long|characters"):
        read_matches(p)


def test_csv_with_a_nul_byte(tmp_path):
    from motionforms.errors import MatchesFileError
    from motionforms.io import read_matches

    p = tmp_path / "m.csv"
    p.write_bytes(b"x1,y1,x2,y2\n1,2,3,4\n1,\x002,3,4\n" + b"5,6,7,8\n" * 8)
    with pytest.raises(MatchesFileError):
        read_matches(p)


def test_npz_renamed_npy(tmp_path):
    from motionforms.errors import MatchesFileError
    from motionforms.io import read_matches

    np.savez(tmp_path / "m.npz", np.zeros((10, 4)))
    (tmp_path / "m.npz").rename(tmp_path / "m.npy")
    with pytest.raises(MatchesFileError, match=r"(?i)npz|archive|zip"):
        read_matches(tmp_path / "m.npy")


def test_complex_npy_refused(tmp_path):
    """Complex values had been cast to real (a ComplexWarning), the imaginary parts lost."""
    from motionforms.errors import MatchesFileError
    from motionforms.io import read_matches

    np.save(tmp_path / "m.npy", np.zeros((10, 4), complex) + 1j)
    with pytest.raises(MatchesFileError, match="complex"):
        read_matches(tmp_path / "m.npy")


def _npy(header: str, payload: bytes = b"") -> bytes:
    h = header.encode("latin-1")
    h += b" " * ((-(10 + len(h) + 1)) % 64) + b"\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(h)) + h + payload


def test_npy_header_claiming_a_huge_shape(tmp_path):
    """A 128-byte file whose header claims (10^12, 4) float64 (29 TiB): refused from the
    header, no allocation tried (numpy's MemoryError had escaped)."""
    import tracemalloc

    from motionforms.io import read_matches

    p = tmp_path / "m.npy"
    p.write_bytes(
        _npy("{'descr': '<f8', 'fortran_order': False, 'shape': (1000000000000, 4), }", b"\0" * 64)
    )
    tracemalloc.start()
    t0 = time.perf_counter()
    with pytest.raises(MotionformsError, match=r"(?i)shape|size|large|limit|matches"):
        read_matches(p)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert time.perf_counter() - t0 < 2 and peak < 50_000_000


@pytest.mark.parametrize(
    "header",
    [
        "{",
        "{'descr': '<f8', 'fortran_order': False, 'shape': (5, 4), '__class__': 1}",
        "{'descr': 'xyz', 'fortran_order': False, 'shape': (5, 4), }",
        "{'descr': '<f8', 'fortran_order': False, 'shape': (10**30, 4), }",
    ],
    ids=["unclosed-brace", "extra-key", "unknown-dtype", "shape-expression"],
)
def test_npy_header_that_does_not_parse(tmp_path, header):
    """A header that is not a dict literal: numpy's tokenizer had raised TokenError."""
    from motionforms.errors import MatchesFileError
    from motionforms.io import read_matches

    p = tmp_path / "m.npy"
    p.write_bytes(_npy(header, b"\0" * 160))
    with pytest.raises(MatchesFileError):
        read_matches(p)


def test_path_too_long(tmp_path):
    """A file name over 255 characters had raised OSError (ENAMETOOLONG)."""
    from motionforms.errors import MatchesFileError
    from motionforms.io import read_image, read_matches

    name = "x" * 300
    with pytest.raises(MatchesFileError, match=r"(?i)too long|name"):
        read_matches(tmp_path / f"{name}.csv")
    with pytest.raises(MotionformsError, match=r"(?i)too long|name"):
        read_image(tmp_path / f"{name}.png")


def test_video_path_too_long(tmp_path):
    from motionforms.errors import VideoError
    from motionforms.video import analyze_video

    with pytest.raises(VideoError, match=r"(?i)too long|name"):
        analyze_video(tmp_path / ("v" * 300 + ".avi"), progress=False)


def _png(w: int, h: int, rows: bool = True) -> bytes:
    """A grey PNG claiming ``w`` x ``h``; with ``rows``, zero rows compressed as a stream (an
    8000 x 8000 image is a 60 kB file), else an empty IDAT."""

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)

    data = b""
    if rows:
        c = zlib.compressobj(9)
        row = b"\0" * (w + 1)
        data = b"".join(c.compress(row) for _ in range(h)) + c.flush()
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", data) + chunk(b"IEND", b"")


def test_png_header_over_the_pixel_limit(tmp_path):
    """An IHDR claiming 100 000 x 100 000: OpenCV's own limit had raised cv2.error."""
    from motionforms.io import read_image

    p = tmp_path / "huge.png"
    p.write_bytes(_png(100_000, 100_000, rows=False))
    with pytest.raises(MotionformsError, match=r"(?i)pixel|large|limit|size"):
        read_image(p)


def test_one_pixel_image_with_orb(tmp_path):
    """A 1x1 image: ORB's pyramid had raised cv2.error (resize: inv_scale_x > 0)."""
    import cv2

    from motionforms import analyze_images

    p = tmp_path / "one.png"
    cv2.imwrite(str(p), np.full((1, 1), 128, np.uint8))
    for features in ("orb", "sift"):
        with pytest.raises(MotionformsError, match=r"(?i)match|feature|small|pixel"):
            analyze_images(p, p, features=features)


def _run_peak(code: str, timeout: float = 120):
    """Run ``code`` in a fresh interpreter: (exit code, stdout, stderr, peak RSS bytes, s)."""
    t0 = time.monotonic()
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        p = subprocess.Popen([sys.executable, "-c", code], stdout=out, stderr=err)
        deadline = t0 + timeout
        while True:
            pid, status, ru = os.wait4(p.pid, os.WNOHANG)
            if pid:
                break
            if time.monotonic() > deadline:
                p.kill()
                pid, status, ru = os.wait4(p.pid, 0)
                break
            time.sleep(0.05)
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        return (
            p.returncode,
            out.read().decode(),
            err.read().decode(),
            ru.ru_maxrss * 1024,
            time.monotonic() - t0,
        )


@pytest.mark.slow
def test_png_decoding_to_8000_by_8000(tmp_path):
    """A 60 kB PNG that decodes to 8000 x 8000: the feature matching stays under 2 GB and a
    minute (a result, or the project's error naming the limit)."""
    p = tmp_path / "bomb.png"
    p.write_bytes(_png(8000, 8000))
    code = (
        "import motionforms\nfrom motionforms.errors import MotionformsError\n"
        f"try:\n    motionforms.analyze_images({str(p)!r}, {str(p)!r}, cases=False)\n"
        "    print('analysed')\nexcept MotionformsError as e:\n    print('refused:', e)\n"
    )
    rc, out, err, peak, seconds = _run_peak(code)
    assert rc == 0 and "Traceback" not in err, err[-2000:]
    assert peak < 2 * 2**30, f"peak {peak / 2**20:.0f} MiB"
    assert seconds < 60


# ----------------------------------------------------------------- regression: CLI output


def _cli(*argv, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "motionforms.cli", *map(str, argv)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=120,
    )


def _texture_png(path, shift=(0, 0)):
    import cv2

    rng = np.random.default_rng(1)
    img = cv2.GaussianBlur(rng.uniform(0, 255, (140, 180)).astype(np.uint8), (0, 0), 2)
    dy, dx = shift
    cv2.imwrite(str(path), img[dy : dy + 120, dx : dx + 160])
    return path


@pytest.mark.slow
@pytest.mark.parametrize("cut", [20, -20], ids=["header-only", "end-missing"])
def test_truncated_png_one_error_line(tmp_path, cut):
    """libpng's ("libpng error: Read Error") and OpenCV's ("[ERROR:0@...] ... readHeader")
    messages had come before the error line."""
    a = _texture_png(tmp_path / "a.png")
    data = _texture_png(tmp_path / "full.png", (5, 7)).read_bytes()
    b = tmp_path / "b.png"
    b.write_bytes(data[:cut])
    r = _cli("analyze", a, b)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.count("\n") == 1 and r.stderr.startswith("motionforms"), r.stderr
    assert "b.png" in r.stderr


@pytest.mark.slow
def test_truncated_jpeg_no_decoder_chatter(tmp_path):
    """libjpeg's "Premature end of JPEG file" had come on stderr with the error line, or
    alone on success."""
    import cv2

    a = _texture_png(tmp_path / "a.png")
    img = cv2.imread(str(_texture_png(tmp_path / "full.png", (5, 7))), cv2.IMREAD_GRAYSCALE)
    data = cv2.imencode(".jpg", img)[1].tobytes()
    for cut in (100, len(data) // 2):
        b = tmp_path / "b.jpg"
        b.write_bytes(data[:cut])
        r = _cli("analyze", a, b)
        assert r.returncode in (0, 2) and "Traceback" not in r.stderr
        assert "Premature end of JPEG file" not in r.stderr, r.stderr
        if r.returncode == 2:
            assert r.stderr.count("\n") == 1 and r.stderr.startswith("motionforms"), r.stderr


# ------------------------------------------------------------------- regression: video


def _clip(path, frames=3, size=(64, 48)):
    import cv2

    rng = np.random.default_rng(2)
    w, h = size
    base = cv2.GaussianBlur(rng.uniform(0, 255, (h + 20, w + 20)).astype(np.uint8), (0, 0), 2)
    vw = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10, size)
    for i in range(frames):
        vw.write(cv2.cvtColor(np.ascontiguousarray(base[i : i + h, i : i + w]), cv2.COLOR_GRAY2BGR))
    vw.release()
    return path


def test_avi_header_claiming_two_billion_frames_ends_quickly(tmp_path):
    """avih and strh claim 2^31-1 frames, 3 are there: the reading ends at the stream's end
    (the count had made the reader try to skip undecodable frames up to it)."""
    from motionforms.video import analyze_video

    b = bytearray(_clip(tmp_path / "v.avi").read_bytes())
    i = b.find(b"avih")
    b[i + 24 : i + 28] = struct.pack("<I", 2**31 - 1)
    j = b.find(b"strh")
    b[j + 40 : j + 44] = struct.pack("<I", 2**31 - 1)
    (tmp_path / "v.avi").write_bytes(bytes(b))
    t0 = time.perf_counter()
    with _only_project_errors():
        v = analyze_video(tmp_path / "v.avi", progress=False, cases=False)
        assert v.frames_read == 3
    assert time.perf_counter() - t0 < 10


@pytest.mark.parametrize(
    "kw, message",
    [
        ({"focal": 10**400}, "focal"),
        ({"focal": float("nan")}, "focal"),
        ({"principal_point": (1e9, 1e9)}, "principal|outside"),
        ({"principal_point": (10**400, 0)}, "principal|large"),
    ],
    ids=[
        "focal-beyond-a-float",
        "focal-nan",
        "principal-point-far-away",
        "principal-point-beyond-a-float",
    ],
)
def test_video_arguments_refused_before_any_work(tmp_path, kw, message):
    """An integer focal beyond a float had raised TypeError (np.isfinite), a principal point
    at 1e9 px ValueError (argmin of an empty sequence) in the rotation fit."""
    from motionforms.errors import VideoError
    from motionforms.video import analyze_video

    p = _clip(tmp_path / "v.avi", frames=6, size=(96, 72))
    with pytest.raises((VideoError, MotionformsError), match=f"(?i){message}"):
        analyze_video(p, progress=False, cases=False, max_frames=4, **kw)


# ------------------------------------------------------------------ regression: analysis


def _scene_matches():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 600, (60, 2))
    return x, x + rng.normal(0, 0.3, x.shape) + [3.0, 1.0]


@pytest.mark.parametrize(
    "kw",
    [
        {"seed": np.int64(3)},
        {"seed": np.uint32(5)},
        {"seed": np.uint64(2**64 - 1)},
        {"threshold_px": np.float32(3)},
        {"min_noise_px": np.float16(0.5)},
    ],
    ids=[
        "int64-seed",
        "uint32-seed",
        "uint64-max-seed",
        "float32-threshold",
        "float16-noise-floor",
    ],
)
def test_numpy_scalar_arguments_serialise(kw):
    """A numpy integer seed had reached to_dict() as np.int64: json.dumps failed (and the
    largest uint64 seed overflowed, a RuntimeWarning, where 1 was added to it); a float16
    noise floor had reached a numba kernel (NotImplementedError)."""
    x, y = _scene_matches()
    d = analyze(x, y, image_size=(640, 480), cases=False, **kw).to_dict()
    assert json.loads(json.dumps(d, allow_nan=False))


@pytest.mark.parametrize(
    "kw",
    [
        {"threshold_px": 1.7976931348623157e308},
        {"min_noise_px": 1.7976931348623157e308},
        {"threshold_px": 10**400},
        {"threshold_px": 1e-300},
    ],
    ids=[
        "threshold-at-float-max",
        "noise-floor-at-float-max",
        "threshold-beyond-a-float",
        "threshold-1e-300",
    ],
)
def test_thresholds_at_the_ends_of_the_floats(kw):
    """A threshold or noise floor at the largest float had raised OverflowError (math.exp:
    "Numerical result out of range") in the robust fits, an integer beyond a float
    OverflowError in the argument check, a 1e-300 px threshold divided by zero in the noise
    estimate (RuntimeWarning): each is refused or analysed."""
    x, y = _scene_matches()
    with _only_project_errors():
        _check_analysis(analyze(x, y, image_size=(640, 480), cases=False, **kw))


def test_longdouble_noise_floor():
    """np.longdouble min_noise_px had reached a numba kernel (TypingError: non-precise type
    pyobject)."""
    x, y = _scene_matches()
    with _only_project_errors():
        _check_analysis(
            analyze(x, y, image_size=(640, 480), min_noise_px=np.longdouble(2.0), cases=False)
        )


def test_integer_random_matches_in_a_tiny_image_warn_nothing():
    """Integer-valued random matches in a 17 x 16 image: the lens test's division model had
    divided by zero (distortion.py: RuntimeWarning, an error under the tests' settings)."""
    import warnings

    rng = np.random.default_rng(39)
    x1, x2 = (
        np.floor(rng.uniform(0, (17, 16), (34, 2))),
        np.floor(rng.uniform(0, (17, 16), (34, 2))),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        _check_analysis(analyze(x1, x2, image_size=(17, 16), seed=39, cases=False))


@pytest.mark.slow
def test_random_matches_at_every_image_size_are_rarely_ok():
    """Pure random matches over 16 to 4000 px a side and 8 to 2000 matches: none "ok" with a
    form in these 40 trials (the fuzz run measures the share over ~1500)."""
    oks = []
    sizes = [
        (16, 16),
        (24, 90),
        (40, 40),
        (64, 48),
        (200, 33),
        (320, 240),
        (1280, 720),
        (4000, 3000),
    ]
    for k, (w, h) in enumerate(sizes):
        for n in (8, 30, 150, 600, 2000):
            rng = np.random.default_rng(1000 + 7 * k + n)
            x1, x2 = rng.uniform(0, (w, h), (n, 2)), rng.uniform(0, (w, h), (n, 2))
            a = analyze(x1, x2, image_size=(w, h), seed=k, cases=False)
            if a.status == "ok" and a.selected is not None:
                oks.append(((w, h), n, a.selected.form))
    assert not oks, oks
