"""Checks shared by the readers: a path that names a non-empty, readable file."""

from __future__ import annotations

from pathlib import Path

__all__ = ["existing_file", "shown"]


def shown(path: str | Path, width: int = 100) -> str:
    """A path as a message shows it: a path of thousands of characters is cut in the middle."""
    s = str(path)
    if not s.isprintable():
        s = repr(s)[1:-1]
    return s if len(s) <= width else f"{s[: width // 2]}...{s[-width // 2 :]}"


def existing_file(path: str | Path, what: str, error: type[Exception]) -> Path:
    """``path`` as a Path, or ``error`` saying it is missing, a directory, empty or cannot be
    looked at (a name too long for the file system, a permission)."""
    if not isinstance(path, (str, Path)):
        raise error(f"the {what} must be a path (str or Path), got {type(path).__name__}")
    try:
        path = Path(path)
        if not path.exists():
            raise error(f"no such {what}: {shown(path)}")
        if path.is_dir():
            an = "an" if what[0] in "aeiou" else "a"
            raise error(f"{shown(path)} is a directory, not {an} {what}")
        if path.stat().st_size == 0:
            raise error(f"{shown(path)} is empty")
    except (OSError, ValueError) as exc:  # ENAMETOOLONG, EACCES, ELOOP; a NUL in the path
        if isinstance(exc, error):
            raise
        why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise error(f"cannot open the {what} {shown(path)}: {why}") from None
    return path
