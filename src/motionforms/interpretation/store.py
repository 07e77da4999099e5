"""On-disk cache of what the backtracking derives from the catalog and the symbolic
derivation: each form's candidate parameterisations in order, and each parameterisation's
compiled model (its polynomial's exponents and coefficients).

Deriving them costs tens of milliseconds to seconds per form the first time (reading 87 000
cases of the general F, expanding the symbolic products); numba caches its kernels on disk,
and this does the same for these: a later process reads them in about a millisecond. The file
is keyed by the catalog file in use (path, size, modification time) and by :data:`VERSION`
(raised whenever what is stored changes meaning), so a rebuilt catalog or a new derivation
never reads stale entries. It lives in ``$MOTIONFORMS_CACHE``, else
``$XDG_CACHE_HOME/motionforms``, else ``~/.cache/motionforms``; where none is writable, nothing
is stored and everything is derived in memory, as before. Values are pickles this module wrote.
Each catalog file and version has its own file (3 to 30 MB); of the others, the :data:`KEEP`
most recently used are kept and older ones removed, so that checkouts and upgrades do not fill
the disk.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import sqlite3
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path
from typing import Any

from .. import __version__, catalog
from ..catalog import store as catalog_store

__all__ = ["VERSION", "cache_dir", "cached"]

#: Raised when the stored values change meaning (their layout, or the derivation behind them).
VERSION = 2
#: Cache files of other catalogs or versions kept (the most recently used).
KEEP = 4


def cache_dir() -> Path:
    """Where the cache files live (see the module docstring)."""
    env = os.environ.get("MOTIONFORMS_CACHE")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "motionforms"


def _catalog_key() -> str:
    path = Path(catalog._PATH) if catalog._PATH else catalog_store.shipped_path()
    try:
        st = path.stat()
        ident = f"{path.resolve()}|{st.st_size}|{st.st_mtime_ns}"
    except OSError:
        ident = str(path)
    return hashlib.sha256(f"{ident}|{VERSION}|{__version__}".encode()).hexdigest()[:16]


@catalog.register_cache
@lru_cache(maxsize=1)
def _connection() -> sqlite3.Connection | None:
    try:
        d = cache_dir()
        d.mkdir(parents=True, exist_ok=True)
        path = d / f"backtracking-{_catalog_key()}.sqlite"
        _prune(d, path)
        con = sqlite3.connect(path, timeout=5.0, check_same_thread=False)
        # a cache: an entry lost with a crash is derived again, so no sync to disk at every
        # new entry (a rollback journal's commit took 1.2 ms, half of a first analysis's time)
        try:
            con.execute("PRAGMA journal_mode=WAL")
            con.execute("PRAGMA synchronous=NORMAL")
        except sqlite3.Error:  # where the log cannot be made, as it was (a rollback journal)
            pass
        con.execute("CREATE TABLE IF NOT EXISTS kv (key TEXT PRIMARY KEY, value BLOB)")
        con.commit()
        return con
    except (OSError, sqlite3.Error):
        return None


def _prune(d: Path, current: Path) -> None:
    """Remove the cache files of other catalogs or versions beyond the :data:`KEEP` most
    recently used (another process's file in use is only recomputed there, if ever needed)."""
    try:
        others = [p for p in d.glob("backtracking-*.sqlite") if p != current]
        others.sort(key=lambda p: p.stat().st_mtime, reverse=True)
        for p in others[KEEP:]:
            for f in (p, p.with_name(p.name + "-wal"), p.with_name(p.name + "-shm")):
                f.unlink(missing_ok=True)
    except OSError:
        pass


def cached(key: str, compute: Callable[[], Any]) -> Any:
    """The value stored under ``key``, or ``compute()`` stored there."""
    con = _connection()
    if con is not None:
        try:
            row = con.execute("SELECT value FROM kv WHERE key = ?", (key,)).fetchone()
            if row is not None:
                return pickle.loads(row[0])
        except (sqlite3.Error, pickle.UnpicklingError, EOFError, AttributeError, ImportError):
            pass
    value = compute()
    if con is not None:
        try:
            con.execute("INSERT OR REPLACE INTO kv VALUES (?, ?)", (key, pickle.dumps(value)))
            con.commit()
        except sqlite3.Error:
            pass
    return value
