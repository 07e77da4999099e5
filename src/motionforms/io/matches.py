"""Match files: CSV with header ``x1,y1,x2,y2`` (extra columns ignored) or ``.npy`` (N, 4).

Both are checked before they are loaded: the ``.npy`` header's shape and type (a header may
claim 10^12 rows; an ``.npz`` archive may be named ``.npy``), the CSV row by row as it is read,
so that a file over :attr:`~motionforms.options.LimitOptions.max_matches` stops at the limit.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import LimitExceededError, MatchesFileError
from ..options import LimitOptions
from .files import existing_file, shown

__all__ = ["read_matches"]

COLUMNS = ("x1", "y1", "x2", "y2")
#: A CSV line is read up to this many characters (a row of four numbers takes under 100; a
#: file without line breaks is not read whole into memory).
MAX_LINE = 1 << 20


def read_matches(
    path: str | Path, *, max_matches: int = LimitOptions.max_matches
) -> tuple[np.ndarray, np.ndarray]:
    """(x1, x2), each (N, 2) in pixels; raises :class:`MatchesFileError` with the reason, or
    :class:`LimitExceededError` for a file of more than ``max_matches`` matches."""
    path = existing_file(path, "matches file", MatchesFileError)
    read = _read_npy if path.suffix.lower() == ".npy" else _read_csv
    a = read(path, max_matches)
    return a[:, :2], a[:, 2:]


def _too_many(path: Path, n: int | str, limit: int) -> LimitExceededError:
    return LimitExceededError(
        f"{shown(path)} holds {n} matches, over the limit of {limit}: raise it with "
        "read_matches(..., max_matches=...), or --max-matches on the command line"
    )


def _read_npy(path: Path, max_matches: int) -> np.ndarray:
    name = shown(path)
    try:
        with open(path, "rb") as f:
            magic = f.read(6)
            if magic.startswith(b"PK"):
                raise MatchesFileError(
                    f"{name} is an .npz archive (a zip of arrays), not an .npy array: save the "
                    "(N, 4) array itself with numpy.save"
                )
            if magic != b"\x93NUMPY":
                raise MatchesFileError(f"{name} is not an .npy file (no NumPy header)")
            f.seek(0)
            version = np.lib.format.read_magic(f)
            read_header = {(1, 0): np.lib.format.read_array_header_1_0,
                           (2, 0): np.lib.format.read_array_header_2_0}.get(version)  # fmt: skip
            if read_header is None:
                raise MatchesFileError(f"{name}: .npy format version {version} is not supported")
            shape, fortran, dtype = read_header(f)
            offset = f.tell()
    except MatchesFileError:
        raise
    except Exception as exc:  # noqa: BLE001 - NumPy's header parser raises ValueError,
        # SyntaxError, tokenize.TokenError (a header of "{"), ... by version
        raise MatchesFileError(
            f"{name} has an unreadable .npy header ({type(exc).__name__})"
        ) from None
    if len(shape) != 2 or shape[1] != 4:
        raise MatchesFileError(f"{name} holds an array of shape {shape}; expected (N, 4)")
    if dtype.kind not in "iuf" or dtype.hasobject:
        what = {"c": "complex", "b": "boolean", "O": "Python object"}.get(dtype.kind, str(dtype))
        raise MatchesFileError(f"{name} holds {what} values; expected real numbers (pixels)")
    if shape[0] > max_matches:
        raise _too_many(path, shape[0], max_matches)
    if path.stat().st_size - offset < shape[0] * 4 * dtype.itemsize:
        raise MatchesFileError(f"{name} is truncated: its header claims {shape[0]} rows")
    try:
        a = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise MatchesFileError(f"{name} is not a readable .npy array: {exc}") from None
    return np.asarray(a, dtype=float).reshape(-1, 4)


def _read_csv(path: Path, max_matches: int) -> np.ndarray:
    name = shown(path)
    data: list[list[float]] = []
    lineno = 0
    try:
        with open(path, encoding="utf-8", newline="") as f:
            reader = csv.reader(_lines(f, name))
            header = None
            for row in reader:
                lineno = reader.line_num
                if header is None:
                    header = _header(row, name)
                    idx = [header.index(c) for c in COLUMNS]
                    continue
                if len(row) != len(header):
                    raise MatchesFileError(
                        f"{name}, line {lineno}: {len(row)} fields, the header has {len(header)}"
                    )
                try:
                    data.append([float(row[i]) for i in idx])
                except ValueError:
                    raise MatchesFileError(
                        f"{name}, line {lineno}: a value is not a number"
                    ) from None
                if len(data) > max_matches:
                    raise _too_many(path, f"more than {max_matches}", max_matches)
    except UnicodeDecodeError:
        raise MatchesFileError(f"{name} is not a text CSV file (not UTF-8)") from None
    except csv.Error as exc:  # a field over csv.field_size_limit(), a NUL byte
        raise MatchesFileError(f"{name}, line {lineno + 1}: not a CSV row ({exc})") from None
    if header is None:
        raise MatchesFileError(f"{name} is empty")
    if not data:
        raise MatchesFileError(f"{name} has a header but no matches")
    return np.array(data)


def _lines(f, name: str):
    """The file's non-blank lines, each refused beyond :data:`MAX_LINE` characters."""
    n = 0
    while line := f.readline(MAX_LINE + 1):
        n += 1
        if len(line) > MAX_LINE:
            raise MatchesFileError(f"{name}, line {n}: over {MAX_LINE} characters; not a CSV row")
        if line.strip():
            yield line


def _header(row: list[str], name: str) -> list[str]:
    header = [h.strip().lower() for h in row]
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise MatchesFileError(
            f"{name}: the header must name the columns x1,y1,x2,y2 (missing {','.join(missing)})"
        )
    return header
