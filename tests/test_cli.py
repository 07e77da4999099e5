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
    code, out, _ = run(capsys, "catalog", "form", "F59")
    assert code == 0 and "F59" in out and "-x6" in out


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


def test_console_script_runs():
    r = subprocess.run(
        [sys.executable, "-m", "motionforms.cli", "catalog", "case", "nonsense!"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stderr.strip()
