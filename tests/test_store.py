"""The on-disk cache of the backtracking's derived data: read back instead of recomputed, keyed
by the catalog in use, and optional (an unwritable place means no cache, not an error)."""

from __future__ import annotations

import numpy as np
import pytest

from motionforms import catalog
from motionforms.interpretation import model, store
from motionforms.interpretation.candidates import ordered


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MOTIONFORMS_CACHE", str(tmp_path / "cache"))
    store._connection.cache_clear()
    model.case_model.cache_clear()
    yield tmp_path / "cache"
    store._connection.cache_clear()
    model.case_model.cache_clear()


def test_values_are_read_back_not_recomputed(fresh_cache, monkeypatch):
    sem = ordered("H24")[0][0]
    first = model.case_model(sem)
    assert list(fresh_cache.glob("backtracking-*.sqlite"))
    model.case_model.cache_clear()  # as a new process: only the disk has it

    def fail(*a, **k):
        raise AssertionError("recomputed")

    monkeypatch.setattr(model, "polynomial_map", fail)
    again = model.case_model(sem)
    assert again.symbols == first.symbols
    assert np.array_equal(again.exponents, first.exponents)
    assert np.array_equal(again.coefficients, first.coefficients)


def test_the_file_is_keyed_by_the_catalog(fresh_cache, tmp_path):
    import shutil

    from motionforms.catalog import store as catalog_store

    store.cached("probe", lambda: 1)
    copy = tmp_path / "copy.sqlite"
    shutil.copy(catalog_store.shipped_path(), copy)
    try:
        catalog.use(copy)  # clears the connection: another key, another file
        assert store.cached("probe", lambda: 2) == 2
    finally:
        catalog.use(None)
    assert store.cached("probe", lambda: 3) == 1
    assert len(list(fresh_cache.glob("backtracking-*.sqlite"))) == 2


def test_an_unwritable_place_means_no_cache(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("MOTIONFORMS_CACHE", str(blocker / "cache"))
    store._connection.cache_clear()
    try:
        assert store.cached("x", lambda: 41) == 41
        assert store.cached("x", lambda: 42) == 42  # nothing stored, nothing raised
    finally:
        store._connection.cache_clear()


def test_files_of_other_catalogs_are_pruned_to_the_most_recent(fresh_cache):
    import os

    fresh_cache.mkdir(parents=True)
    old = []
    for i in range(store.KEEP + 3):
        p = fresh_cache / f"backtracking-old{i}.sqlite"
        p.write_bytes(b"")
        os.utime(p, (1000 + i, 1000 + i))  # old0 the least recently used
        old.append(p)
    (fresh_cache / "unrelated.txt").write_text("kept")
    assert store._connection() is not None
    left = sorted(p.name for p in fresh_cache.glob("backtracking-old*.sqlite"))
    assert left == sorted(p.name for p in old[-store.KEEP :])
    assert (fresh_cache / "unrelated.txt").exists()
    assert len(list(fresh_cache.glob("backtracking-*.sqlite"))) == store.KEEP + 1  # + current
