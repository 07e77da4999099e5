"""The command-line contract (issue: catalog stats / forms / form / case)."""

import json
import subprocess
import sys

import pytest

from motionforms.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_stats_json(capsys):
    code, out, _ = run(capsys, "catalog", "stats", "--json")
    s = json.loads(out)
    assert code == 0
    assert set(s["cases"]) >= {"intrinsic", "extrinsic", "total", "fundamental", "homographic"}
    assert set(s["cases"]["homographic"]) == {
        "orthographic",
        "para-perspective",
        "perspective",
        "total",
    }
    assert set(s["forms"]) == {"H", "F"}
    assert "incompatible" in s


def test_stats_text(capsys):
    code, out, _ = run(capsys, "catalog", "stats")
    assert code == 0 and "2539953" in out and "21330" in out


@pytest.mark.parametrize("kind", ["F", "H"])
def test_forms_json(capsys, kind):
    code, out, _ = run(capsys, "catalog", "forms", "--kind", kind, "--json")
    forms = json.loads(out)
    assert code == 0 and forms
    keys = {"id", "kind", "paper_id", "pattern", "parameters", "dof", "det_zero", "case_count"}
    for f in forms:
        assert keys <= set(f)
        assert f["kind"] == kind and len(f["pattern"]) == 9
        assert f["paper_id"] is None or isinstance(f["paper_id"], int)


def test_form(capsys):
    code, out, _ = run(capsys, "catalog", "form", "F59", "--json")
    f = json.loads(out)
    assert code == 0 and f["id"] == "F59" and f["pattern"][3] == "x4" and f["cases"]
    assert all({"cases", "description"} <= set(t) for t in f["cases"] + f["paper_cases"])
    assert "first-order rotation" in " ".join(t["description"] for t in f["paper_cases"])
    code, out, _ = run(capsys, "catalog", "form", "F59")
    assert code == 0 and "F59" in out and "-x6" in out
    code, out, _ = run(capsys, "catalog", "form", "H108", "--json")
    h = json.loads(out)
    assert h["description"].startswith("general homography") and "plane" in h["description"]
    assert h["description"].endswith(h["common"]) and "no translation" in h["common"]


def test_case_json(capsys):
    code, out, _ = run(
        capsys, "catalog", "case", "g1f1s1c1t1R1u24Z3a2", "p3g1f1b1B1c2T1t13R2u9Z3a2", "--json"
    )
    a, b = json.loads(out)
    assert code == 0
    assert (
        a["kind"] == "F"
        and a["form"] == "F1"
        and a["matrix"] == ["0", "0", "0", "0", "0", "-1", "0", "1", "0"]
    )
    assert b["kind"] == "H" and b["form"] == "H51" and len(b["pattern"]) == 9
    assert {"label", "kind", "form", "pattern", "matrix", "description"} <= set(a)


def test_case_paper(capsys):
    code, out, _ = run(capsys, "catalog", "case", "g1f2s1c1t1R2u19Z2a2", "--paper", "--json")
    assert code == 0 and json.loads(out)[0]["form"] == "F59"


@pytest.mark.parametrize(
    "argv, part",
    [
        (["catalog", "case", "g1f1s1c1t1R1u99Z3a2"], "u99"),
        (["catalog", "case", "g1f1Q1"], "'Q'"),
        (["catalog", "form", "F9999"], "F9999"),
    ],
)
def test_errors_are_one_line(capsys, argv, part):
    code, out, err = run(capsys, *argv)
    assert code == 2 and not out
    assert err.count("\n") == 1 and part in err and "Traceback" not in err


@pytest.mark.slow
def test_console_script_runs():
    r = subprocess.run(
        [sys.executable, "-m", "motionforms.cli", "catalog", "case", "nonsense!"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stderr.strip()


def _write_matches(tmp_path, x1, x2, name="m.csv"):
    p = tmp_path / name
    rows = ["x1,y1,x2,y2"] + [f"{a},{b},{c},{d}" for (a, b), (c, d) in zip(x1, x2)]
    p.write_text("\n".join(rows) + "\n")
    return p


def test_analyze_matches_csv_and_npy(capsys, tmp_path):
    import numpy as np

    from motionforms.synthetic import scene

    sc = scene("p3g1f1b1B1c1T1t13R4u9Z3a2", np.random.default_rng(0), n=200, noise=0.5)
    p = _write_matches(tmp_path, sc.x1, sc.x2)
    code, out, _ = run(
        capsys, "analyze", "--matches", str(p), "--image-size", "800", "600", "--json"
    )
    d = json.loads(out)
    assert code == 0 and d["status"] == "ok" and d["input"]["matches"] == 200
    q = tmp_path / "m.npy"
    np.save(q, np.c_[sc.x1, sc.x2])
    code, out2, _ = run(
        capsys, "analyze", "--matches", str(q), "--image-size", "800", "600", "--json"
    )
    assert code == 0 and json.loads(out2)["selected"]["form"] == d["selected"]["form"]
    code, text, _ = run(capsys, "analyze", "--matches", str(p), "--image-size", "800", "600")
    assert code == 0 and "selected" in text
    # the backtracked case and its parameters, as in the JSON
    angle = d["parameters"]["rotation_angle_deg"]
    assert f"case: {d['parameters']['case']}" in text
    assert f"rotation angle: {angle['value']:.6g} ± {angle['std']:.2g}°" in text


@pytest.mark.parametrize(
    "content, part",
    [
        ("", "empty"),
        ("x1,y1,x2,y2\n", "no matches"),
        ("a,b,c,d\n1,2,3,4\n", "header"),
        ("x1,y1,x2,y2\n1,2,3\n", "line 2"),
        ("x1,y1,x2,y2\n1,2,3,zz\n", "not a number"),
        ("x1,y1,x2,y2\n" + "1,2,3,4\n" * 3, "at least 4"),
        ("x1,y1,x2,y2\n" + "1,2,nan,4\n" * 10, "NaN"),
    ],
)
def test_analyze_bad_files(capsys, tmp_path, content, part):
    p = tmp_path / "bad.csv"
    p.write_text(content)
    code, out, err = run(capsys, "analyze", "--matches", str(p), "--image-size", "800", "600")
    assert code == 2 and not out and part in err and err.count("\n") == 1


def test_analyze_missing_file_and_arguments(capsys, tmp_path):
    code, _, err = run(
        capsys, "analyze", "--matches", str(tmp_path / "nope.csv"), "--image-size", "8", "6"
    )
    assert code == 2 and "no such matches file" in err
    code, _, err = run(capsys, "analyze", "--matches", str(tmp_path / "nope.csv"))
    assert code == 2 and "--image-size" in err
    bad = tmp_path / "bad.npy"
    import numpy as np

    np.save(bad, np.zeros((5, 3)))
    code, _, err = run(capsys, "analyze", "--matches", str(bad), "--image-size", "8", "6")
    assert code == 2 and "(N, 4)" in err


@pytest.mark.slow
def test_bundled_example_runs_the_pipeline(capsys, tmp_path):
    code, out, err = run(capsys, "analyze", "--example", "--report", str(tmp_path / "r"), "--json")
    d = json.loads(out)
    assert code == 0 and d["selected"]["form"] == "F1" and d["input"]["matches"] > 1000
    assert (tmp_path / "r" / "index.html").exists() and "report:" in err


class _FakeBuild:
    """Stands in for catalog.build.build (the derivation takes a minute): records the path."""

    def __init__(self):
        self.paths = []

    def __call__(self, path, **kw):
        from motionforms.catalog.build import CatalogData

        self.paths.append(path)
        return CatalogData({}, [], [], 0.0)


def test_catalog_build_needs_an_output(capsys, monkeypatch):
    from motionforms.catalog import build, store

    fake = _FakeBuild()
    monkeypatch.setattr(build, "build", fake)
    code, out, err = run(capsys, "catalog", "build")
    assert code == 2 and not out and not fake.paths
    assert err.count("\n") == 1 and "--output PATH" in err and "--in-package" in err
    code, _, err = run(capsys, "catalog", "build", "--output", "x.sqlite", "--in-package")
    assert code == 2 and "not both" in err and not fake.paths
    code, _, err = run(capsys, "catalog", "build", "--check", "--in-package")
    assert code == 2 and "--check writes nothing" in err
    monkeypatch.undo()
    with pytest.raises(ValueError, match="shipped_path"):
        build.build(None)  # the API refuses too, before deriving anything
    assert store.shipped_path().exists()


def test_catalog_build_output_and_in_package(capsys, monkeypatch, tmp_path):
    from motionforms.catalog import build, store

    fake = _FakeBuild()
    monkeypatch.setattr(build, "build", fake)
    code, out, err = run(capsys, "catalog", "build", "--output", str(tmp_path / "c.sqlite"))
    assert code == 0 and fake.paths == [str(tmp_path / "c.sqlite")] and "WARNING" not in err
    assert str(tmp_path / "c.sqlite") in out
    code, out, err = run(capsys, "catalog", "build", "--in-package")
    assert code == 0 and fake.paths[-1] == store.shipped_path()
    assert "WARNING: overwriting the catalog shipped in the package" in err
    assert str(store.shipped_path()) in err


@pytest.mark.parametrize(
    "argv, type_name, part",
    [
        (["catalog", "form", "F9999", "--json"], "UnknownFormError", "F9999"),
        (["catalog", "case", "g1f1Q1", "--json"], "LabelError", "'Q'"),
        (["catalog", "case", "g1f1s1c1t1R1u99Z3a2", "--json"], "LabelError", "u99"),
        (["analyze", "--matches", "nope.csv", "--json"], "CLIError", "--image-size"),
        (["analyze", "--matches", "nope.csv", "--image-size", "8", "6", "--json"],
         "MatchesFileError", "no such matches file"),
        (["catalog", "forms", "--kind", "Q", "--json"], "UsageError", "invalid choice"),
    ],
)  # fmt: skip
def test_json_errors(capsys, argv, type_name, part):
    """With --json an error is also a JSON object on stdout; stderr keeps its line."""
    code, out, err = run(capsys, *argv)
    assert code == 2
    e = json.loads(out)["error"]
    assert set(e) == {"type", "message"} and e["type"] == type_name and part in e["message"]
    assert e["message"] in err.splitlines()[-1] and err.splitlines()[-1].startswith("motionforms")
    assert "Traceback" not in err


def test_json_error_of_a_missing_catalog(capsys, monkeypatch, tmp_path):
    from motionforms import catalog

    previous = catalog._PATH
    catalog.use(tmp_path / "none.sqlite")
    try:
        code, out, err = run(capsys, "catalog", "stats", "--json")
    finally:
        catalog.use(previous)
    assert code == 1 and json.loads(out)["error"]["type"] == "CatalogMissingError"
    assert err.count("\n") == 1 and "catalog build --output" in err


def test_help_documents_exit_codes(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    out = capsys.readouterr().out
    assert e.value.code == 0 and "exit codes: 0 success" in out and '"error"' in out


# ------------------------------------------------------------------- errors (issue 13)


def test_internal_error_is_one_line_and_exit_code_3(capsys, monkeypatch):
    import motionforms.cli as cli

    def broken(args):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(cli, "_cmd_stats", broken)
    code, out, err = run(capsys, "catalog", "stats", "--json")
    assert code == 3
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "internal error: ZeroDivisionError: a bug" in lines[0]
    assert json.loads(out)["error"]["type"] == "InternalError"


def _truncated_png(tmp_path):
    import cv2
    import numpy as np

    img = (np.random.default_rng(0).random((120, 160)) * 255).astype(np.uint8)
    cv2.imwrite(str(tmp_path / "ok.png"), img)
    data = (tmp_path / "ok.png").read_bytes()
    (tmp_path / "cut.png").write_bytes(data[: len(data) // 2])
    return tmp_path / "cut.png", tmp_path / "ok.png"


@pytest.mark.slow
@pytest.mark.parametrize("verbose", [False, True])
def test_libpng_chatter_captured_one_error_line(tmp_path, verbose):
    """libpng writes 'libpng error: Read Error' to descriptor 2 from C: captured while the
    command runs, shown only with --verbose."""
    cut, ok = _truncated_png(tmp_path)
    argv = [sys.executable, "-m", "motionforms.cli"] + (["--verbose"] if verbose else [])
    r = subprocess.run(argv + ["analyze", str(cut), str(ok), "--json"],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert lines[0].startswith("motionforms: error: ") and "can decode" in lines[0]
    assert json.loads(r.stdout)["error"]["type"] == "ImageError"
    if verbose:
        assert any("libpng" in line for line in lines[1:])
    else:
        assert len(lines) == 1


def test_limits_on_the_command_line(tmp_path, capsys):
    (tmp_path / "m.csv").write_text(
        "x1,y1,x2,y2\n" + "".join(f"{i},{i},{i},{i}\n" for i in range(9))
    )
    code, out, err = run(capsys, "analyze", "--matches", str(tmp_path / "m.csv"),
                         "--image-size", "100", "100", "--max-matches", "8", "--json")  # fmt: skip
    assert code == 2 and "over the limit of 8" in err
    assert json.loads(out)["error"]["type"] == "LimitExceededError"
    code, _, err = run(capsys, "analyze", "--matches", str(tmp_path / "m.csv"),
                       "--image-size", "100", "100", "--max-matches", "0")  # fmt: skip
    assert code == 2 and "must be at least 1" in err


def test_catalog_build_to_an_unwritable_path_fails_before_deriving(tmp_path, capsys):
    import time

    (tmp_path / "a-file").write_text("x")
    t = time.perf_counter()
    code, _, err = run(
        capsys, "catalog", "build", "--output", str(tmp_path / "a-file" / "c.sqlite")
    )
    assert code == 2 and "cannot write the catalog to" in err
    assert time.perf_counter() - t < 5  # not after minutes of derivation


@pytest.mark.slow
def test_report_to_an_unwritable_directory_is_exit_2(tmp_path, capsys):
    (tmp_path / "a-file").write_text("x")
    code, out, err = run(capsys, "analyze", "--example", "--report",
                         str(tmp_path / "a-file" / "report"), "--json")  # fmt: skip
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert json.loads(out)["error"]["type"] in ("FileExistsError", "NotADirectoryError")


def test_an_h_chosen_over_significant_parallax_says_so(capsys, tmp_path):
    """A plane at depth 10 with a fifth of the points 3-6 units off it: GRIC prefers the
    plane's H (it charges the F its extra dimension on every match), while the parallax is far
    beyond chance. The H-or-F line says both."""
    import numpy as np

    sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent))
    from test_parallax import _views

    x1, x2 = _views(np.random.default_rng(0), 0.2)
    q = tmp_path / "m.npy"
    np.save(q, np.c_[500 * x1 + (640, 480), 500 * x2 + (640, 480)])
    code, out, _ = run(capsys, "analyze", "--matches", str(q), "--image-size", "1280", "960",
                       "--json")  # fmt: skip
    hf = json.loads(out)["h_vs_f"]
    assert code == 0 and hf["chosen"] == "H" and hf["parallax"]["significant"]
    code, text, _ = run(capsys, "analyze", "--matches", str(q), "--image-size", "1280", "960")
    assert "beyond chance: the scene may be 3-D" in text


def test_analyze_centre_std_on_the_command_line(tmp_path, capsys):
    """``--centre-std``: the share of the assumed principal point in each value's error, in
    the text and the JSON (``std_centre``); 0 takes the centre as exact; a negative share is a
    usage error (exit 2) that says which option."""
    import numpy as np

    from motionforms.synthetic import scene

    sc = scene("p3g1f2b1B1c1T1t13R4u1Z3a2", np.random.default_rng(0), n=300, noise=0.5)
    p = _write_matches(tmp_path, sc.x1, sc.x2)
    base = ("analyze", "--matches", str(p), "--image-size", "800", "600")
    code, text, _ = run(capsys, *base)
    assert code == 0 and "with the principal point's uncertainty" in text
    code, out, _ = run(capsys, *base, "--json", "--centre-std", "0")
    angle = json.loads(out)["parameters"]["rotation_angle_deg"]
    assert code == 0 and angle["value"] is not None and "std_centre" not in angle
    code, _, err = run(capsys, *base, "--centre-std", "-1")
    assert code == 2 and "centre_std" in err
