"""Match files: CSV with header ``x1,y1,x2,y2`` (extra columns ignored) or ``.npy`` (N, 4)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import MatchesFileError
from .files import existing_file

__all__ = ["read_matches"]

COLUMNS = ("x1", "y1", "x2", "y2")


def read_matches(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(x1, x2), each (N, 2) in pixels; raises :class:`MatchesFileError` with the reason."""
    path = existing_file(path, "matches file", MatchesFileError)
    if path.suffix.lower() == ".npy":
        try:
            a = np.load(path, allow_pickle=False)
        except (ValueError, OSError) as exc:
            raise MatchesFileError(f"{path} is not a readable .npy array: {exc}") from None
        if a.ndim != 2 or a.shape[1] != 4:
            raise MatchesFileError(f"{path} holds an array of shape {a.shape}; expected (N, 4)")
        if not np.issubdtype(a.dtype, np.number):
            raise MatchesFileError(f"{path} holds {a.dtype} values, not numbers")
        a = a.astype(float)
        return a[:, :2], a[:, 2:]
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise MatchesFileError(f"{path} is not a text CSV file") from None
    rows = list(csv.reader(line for line in text.splitlines() if line.strip()))
    if not rows:
        raise MatchesFileError(f"{path} is empty")
    header = [h.strip().lower() for h in rows[0]]
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise MatchesFileError(
            f"{path}: the header must name the columns x1,y1,x2,y2 (missing {','.join(missing)})"
        )
    idx = [header.index(c) for c in COLUMNS]
    data = []
    for lineno, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise MatchesFileError(
                f"{path}, line {lineno}: {len(row)} fields, the header has {len(header)}"
            )
        try:
            data.append([float(row[i]) for i in idx])
        except ValueError:
            raise MatchesFileError(f"{path}, line {lineno}: a value is not a number") from None
    if not data:
        raise MatchesFileError(f"{path} has a header but no matches")
    a = np.array(data)
    return a[:, :2], a[:, 2:]
