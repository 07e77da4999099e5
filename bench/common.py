"""Helpers shared by the benchmark scripts: which code ran, and JSON for numpy results."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np

__all__ = ["SCENES", "add_option_argument", "code_version", "jsonable", "options_from"]

#: The scene types of issue 11's goal (labels as in bench/accuracy.py).
SCENES = {
    "general F": "g1f2s1c2t4R4u12Z3a2",
    "rotation about the optical axis": "p3g1f1b1B1c1T1t13R4u9Z3a2",
    "pan": "p3g1f2b1B1c1T1t13R4u1Z3a2",
    "zoom": "p3g1f3b1B1c1T1t13R1u4Z3a2",
    "rectified stereo": "g1f2s1c1t1R1u24Z3a2",
    "forward motion": "g1f2s1c1t9R1u24Z3a2",
}


def code_version() -> dict:
    """Which motionforms ran: its directory, the commit and whether its sources differ from it
    (a copy outside a git repository, e.g. ``git archive`` of a commit on PYTHONPATH, has no
    commit: its directory says which)."""
    import motionforms

    pkg = Path(motionforms.__file__).resolve().parent

    def git(*a):
        return subprocess.run(
            ["git", *a], capture_output=True, text=True, cwd=pkg, check=True
        ).stdout.strip()

    try:
        commit, dirty = git("rev-parse", "--short", "HEAD"), bool(git("status", "--porcelain", "."))
    except Exception:
        commit, dirty = None, None
    return {"motionforms": str(pkg), "commit": commit, "sources_modified": dirty}


def jsonable(o):
    """``o`` with numpy values as Python ones and infinities / NaN as strings ("inf", "nan":
    standard JSON has none)."""
    if isinstance(o, dict):
        return {k: jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [jsonable(v) for v in o]
    if isinstance(o, np.ndarray):
        return jsonable(o.tolist())
    if isinstance(o, np.generic):
        return jsonable(o.item())
    if isinstance(o, float) and not math.isfinite(o):
        return str(o)
    return o


def add_option_argument(ap) -> None:
    """``--option STAGE.FIELD=VALUE`` (repeatable): a field of ``motionforms.options``'
    dataclasses, e.g. ``--option backtrack.max_screen=48 --option selection.tie=2``; a sweep
    is a shell loop over values, no monkeypatching."""
    ap.add_argument("--option", action="append", default=[], metavar="STAGE.FIELD=VALUE",
                    help="an AnalyzeOptions field (repeatable)")  # fmt: skip


def options_from(assignments: list[str]):
    """The AnalyzeOptions with the ``--option`` assignments applied (values read as Python
    literals: numbers, tuples), checked."""
    import ast
    from dataclasses import fields, replace

    from motionforms.options import AnalyzeOptions

    opts = AnalyzeOptions()
    for a in assignments:
        key, _, value = a.partition("=")
        stage, _, name = key.strip().partition(".")
        part = getattr(opts, stage, None)
        if part is None or name not in {f.name for f in fields(part)}:
            raise SystemExit(f"--option {a!r}: no field {key!r} in AnalyzeOptions")
        try:
            v = ast.literal_eval(value.strip())
        except (ValueError, SyntaxError):
            raise SystemExit(f"--option {a!r}: {value!r} is not a number or a tuple") from None
        opts = replace(opts, **{stage: replace(part, **{name: v})})
    return opts.check()
