"""The shipped catalog: one SQLite file (``data/catalog.sqlite``) users can query directly.

Tables:

* ``forms(id, kind, number, paper_id, paper_ids, pattern, parameters, dof, det_zero,
  case_count, paper_case_count, cases, paper_cases)`` — ``pattern`` is 9 space-separated tokens
  row-major; ``cases`` / ``paper_cases`` the compressed labels under each reading.
* ``cases(label, kind, <one column per family>, form, status, paper_form, paper_status, note)`` —
  one row per homographic or fundamental case of Appendix C (F also for s2, s3); ``form`` is a
  form id (comma-separated when the constraint variety is reducible), NULL when incompatible.
* ``meta(key, value)`` — counts and build parameters as JSON.
"""

from __future__ import annotations

import json
import sqlite3
from importlib import resources
from pathlib import Path

from ..cases.families import FAMILY_ORDER

__all__ = ["FAMILY_COLUMNS", "SCHEMA", "shipped_path", "connect", "write"]

#: SQL identifiers are case-insensitive (b/B, r/R, t/T clash), so families get names.
FAMILY_COLUMNS = {
    "p": "projection",
    "g": "skew",
    "f": "focal",
    "s": "aspect",
    "b": "beta_v",
    "B": "beta_u",
    "c": "principal_point",
    "R": "rotation",
    "r": "rotation_vector",
    "a": "angle",
    "u": "axis",
    "W": "axis_known",
    "T": "translation",
    "t": "direction",
    "D": "direction_known",
    "Z": "axis_translation",
}
assert list(FAMILY_COLUMNS) == list(FAMILY_ORDER)

SCHEMA = f"""
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE forms (
    id TEXT PRIMARY KEY, kind TEXT NOT NULL, number INTEGER NOT NULL,
    paper_id INTEGER, paper_ids TEXT, pattern TEXT NOT NULL,
    parameters INTEGER NOT NULL, dof INTEGER NOT NULL, det_zero INTEGER NOT NULL,
    case_count INTEGER NOT NULL, paper_case_count INTEGER NOT NULL,
    cases TEXT NOT NULL, paper_cases TEXT NOT NULL
);
CREATE TABLE cases (
    label TEXT PRIMARY KEY, kind TEXT NOT NULL,
    {", ".join(f"{c} INTEGER NOT NULL" for c in FAMILY_COLUMNS.values())},
    form TEXT, status TEXT NOT NULL, paper_form TEXT, paper_status TEXT NOT NULL, note TEXT
) WITHOUT ROWID;
"""


def shipped_path() -> Path:
    return Path(str(resources.files("motionforms.catalog").joinpath("data", "catalog.sqlite")))


def connect(path: str | Path | None = None) -> sqlite3.Connection:
    """Open the catalog read-only (the shipped one by default)."""
    path = Path(path) if path else shipped_path()
    if not path.exists():
        raise FileNotFoundError(f"no catalog at {path}; build it with `motionforms catalog build`")
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    con.row_factory = sqlite3.Row
    return con


def write(path: str | Path, meta: dict, forms: list[dict], cases: list[tuple]) -> None:
    """Write a new catalog file atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    if tmp.exists():
        tmp.unlink()
    con = sqlite3.connect(tmp)
    try:
        con.executescript(SCHEMA)
        con.executemany(
            "INSERT INTO meta VALUES (?, ?)",
            [(k, json.dumps(v, sort_keys=True)) for k, v in meta.items()],
        )
        cols = [
            "id", "kind", "number", "paper_id", "paper_ids", "pattern", "parameters", "dof",
            "det_zero", "case_count", "paper_case_count", "cases", "paper_cases",
        ]  # fmt: skip
        con.executemany(
            f"INSERT INTO forms ({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))})",
            [tuple(f[c] for c in cols) for f in forms],
        )
        n = 2 + len(FAMILY_COLUMNS) + 5
        con.executemany(f"INSERT INTO cases VALUES ({', '.join('?' * n)})", cases)
        con.commit()
        con.execute("VACUUM")
    finally:
        con.close()
    tmp.replace(path)
