"""The shipped catalog: one SQLite file (``data/catalog.sqlite``) users can query directly.

Tables:

* ``forms(id, kind, number, paper_id, paper_ids, pattern, parameters, dof, det_zero,
  case_count, paper_case_count, cases, paper_cases)`` — ``pattern`` is 9 space-separated tokens
  row-major; ``cases`` / ``paper_cases`` the compressed labels under each reading.
* ``case_forms(<one integer column per family>, kind, form, form_b, paper_form, paper_form_b)``
  — one row per homographic or fundamental case of Appendix C (F also for s2, s3); ``form`` is
  the form number under Tables 1-2 as printed (NULL when the case is incompatible), ``form_b``
  the second one when the constraint variety is reducible; ``paper_*`` the same under the papers'
  reading. The view ``cases(label, kind, <families>, form, status, paper_form, paper_status)``
  shows them with labels and form ids (``SELECT * FROM cases WHERE label = '...'`` works but
  scans the table: for lookups filter ``case_forms`` by its family columns, its primary key,
  or use :func:`motionforms.catalog.case`).
* ``meta(key, value)`` — counts and build parameters as JSON.
"""

from __future__ import annotations

import json
import sqlite3
from importlib import resources
from pathlib import Path

from ..cases.families import FAMILY_ORDER
from ..errors import CatalogFileError, CatalogMissingError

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

_LABEL_SQL = " || ".join(f"'{f}' || {c}" for f, c in FAMILY_COLUMNS.items())


def _form_sql(a: str, b: str) -> str:
    return (
        f"CASE WHEN {a} IS NULL THEN NULL ELSE kind || {a} || COALESCE(',' || kind || {b}, '') END"
    )


def _status_sql(a: str, b: str) -> str:
    return (
        f"CASE WHEN {a} IS NULL THEN 'incompatible' WHEN {b} IS NOT NULL THEN 'reducible' "
        "ELSE 'ok' END"
    )


SCHEMA = f"""
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE forms (
    id TEXT PRIMARY KEY, kind TEXT NOT NULL, number INTEGER NOT NULL,
    paper_id INTEGER, paper_ids TEXT, pattern TEXT NOT NULL,
    parameters INTEGER NOT NULL, dof INTEGER NOT NULL, det_zero INTEGER NOT NULL,
    case_count INTEGER NOT NULL, paper_case_count INTEGER NOT NULL,
    cases TEXT NOT NULL, paper_cases TEXT NOT NULL
);
CREATE TABLE case_forms (
    {", ".join(f"{c} INTEGER NOT NULL" for c in FAMILY_COLUMNS.values())},
    kind TEXT NOT NULL,
    form INTEGER, form_b INTEGER, paper_form INTEGER, paper_form_b INTEGER,
    PRIMARY KEY ({", ".join(FAMILY_COLUMNS.values())})
) WITHOUT ROWID;
CREATE VIEW cases AS SELECT
    {_LABEL_SQL} AS label, kind,
    {", ".join(FAMILY_COLUMNS.values())},
    {_form_sql("form", "form_b")} AS form, {_status_sql("form", "form_b")} AS status,
    {_form_sql("paper_form", "paper_form_b")} AS paper_form,
    {_status_sql("paper_form", "paper_form_b")} AS paper_status
FROM case_forms;
"""


def shipped_path() -> Path:
    return Path(str(resources.files("motionforms.catalog").joinpath("data", "catalog.sqlite")))


def connect(path: str | Path | None = None) -> sqlite3.Connection:
    """Open the catalog read-only (the shipped one by default)."""
    path = Path(path) if path else shipped_path()
    if not path.exists():
        raise CatalogMissingError(
            f"no catalog at {path}; build it with `motionforms catalog build --output {path}`"
        )
    try:
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        con.execute("SELECT count(*) FROM meta").fetchone()
    except sqlite3.Error as exc:  # not a database, a directory, another database
        raise CatalogFileError(
            f"{path} is not a motionforms catalog ({exc}); build one with "
            f"`motionforms catalog build --output PATH`, or use the shipped one (catalog.use(None))"
        ) from None
    con.row_factory = sqlite3.Row
    return con


def check_writable(path: str | Path) -> None:
    """:class:`CatalogFileError` unless a catalog can be written at ``path`` (its folder made
    if need be, a file created and removed there)."""
    path = Path(path)
    probe = path.with_suffix(".tmp")
    try:
        if path.is_dir():
            raise IsADirectoryError(21, "Is a directory", str(path))
        path.parent.mkdir(parents=True, exist_ok=True)
        probe.open("wb").close()
        probe.unlink()
    except OSError as exc:
        raise CatalogFileError(
            f"cannot write the catalog to {path}: {exc.strerror or exc}"
        ) from None


def write(path: str | Path, meta: dict, forms: list[dict], cases: list[tuple]) -> None:
    """Write a new catalog file atomically."""
    path = Path(path)
    check_writable(path)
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
        n = len(FAMILY_COLUMNS) + 5
        con.executemany(f"INSERT INTO case_forms VALUES ({', '.join('?' * n)})", cases)
        con.commit()
        con.execute("VACUUM")
    finally:
        con.close()
    tmp.replace(path)
