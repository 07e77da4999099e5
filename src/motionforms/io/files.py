"""Checks shared by the readers: a path that names a non-empty file."""

from __future__ import annotations

from pathlib import Path

__all__ = ["existing_file"]


def existing_file(path: str | Path, what: str, error: type[Exception]) -> Path:
    """``path`` as a Path, or ``error`` saying it is missing, a directory or empty."""
    path = Path(path)
    if not path.exists():
        raise error(f"no such {what}: {path}")
    if path.is_dir():
        raise error(f"{path} is a directory, not {'an' if what[0] in 'aeiou' else 'a'} {what}")
    if path.stat().st_size == 0:
        raise error(f"{path} is empty")
    return path
