"""A one-line progress bar on stderr, shared by the long commands."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

__all__ = ["progress_bar"]


def progress_bar(label: str) -> Callable[[int, int], None]:
    """A one-line progress bar on stderr (only drawn on a terminal)."""
    start = time.perf_counter()
    tty = sys.stderr.isatty()

    def update(done: int, total: int) -> None:
        if not tty:
            return
        frac = done / total if total else 1.0
        bar = "#" * int(30 * frac)
        el = time.perf_counter() - start
        sys.stderr.write(f"\r{label} [{bar:<30}] {done}/{total} {el:5.1f}s")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return update
