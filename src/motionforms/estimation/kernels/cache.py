"""numba's on-disk caches of the kernels, kept in step with their sources.

numba keys a kernel's cache on its own file only: a kernel that calls (inlines) a function of
another file keeps the old code when only that file changes, silently. On import, one digest of
every compiled source is compared with the one the caches were built from; when it differs,
their caches are dropped, and numba compiles them again, once.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = ["drop_stale"]

HERE = Path(__file__).parent
#: Every file with a cached numba function.
SOURCES = (*sorted(HERE.glob("*.py")), HERE.parent / "lm.py", HERE.parent / "distortion.py")
STAMP = HERE / "__pycache__" / "kernel-sources.sha256"


def drop_stale() -> bool:
    """Drop the kernels' caches if their sources changed since they were built; whether they
    were dropped. A read-only install (numba's own cache directory) is left as it is."""
    try:
        digest = hashlib.sha256(b"".join(p.read_bytes() for p in SOURCES)).hexdigest()
        if STAMP.is_file() and STAMP.read_text() == digest:
            return False
        for d in {p.parent / "__pycache__" for p in SOURCES}:
            for f in d.glob("*.nb[ic]"):
                f.unlink()
        STAMP.parent.mkdir(exist_ok=True)
        STAMP.write_text(digest)
        return True
    except OSError:
        return False


drop_stale()
