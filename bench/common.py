"""Helpers shared by the benchmark scripts: which code ran, and JSON for numpy results."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np

__all__ = ["code_version", "jsonable"]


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
