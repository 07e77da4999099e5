"""catalog.use(): switching catalog file clears every cache computed from the previous one."""

from functools import cache, lru_cache

import pytest

from motionforms import catalog
from motionforms.catalog import store


def _tiny_catalog(path):
    """A catalog file of one H form (H1, the general pattern) and one of its cases."""
    meta = {
        "cases": {"total": 1}, "forms": {"H": 1, "F": 0}, "forms_printed": {"H": 1, "F": 0},
        "incompatible": {"H": 0, "F": 0}, "reducible": {"H": 0, "F": 0},
    }  # fmt: skip
    case = catalog.cases_of("H108")[0]
    forms = [{
        "id": "H1", "kind": "H", "number": 1, "paper_id": None, "paper_ids": "",
        "pattern": " ".join(f"x{i}" for i in range(1, 10)), "parameters": 9, "dof": 8,
        "det_zero": 0, "case_count": 1, "paper_case_count": 1, "cases": case.label,
        "paper_cases": case.label,
    }]  # fmt: skip
    store.write(path, meta, forms, [(*case.values, "H", 1, None, 1, None)])
    return case


@pytest.fixture
def other_catalog(tmp_path):
    path = tmp_path / "tiny.sqlite"
    case = _tiny_catalog(path)
    previous = catalog._PATH  # the shipped catalog, or MOTIONFORMS_CATALOG (conftest.py)
    try:
        yield path, case, previous
    finally:
        catalog.use(previous)


def test_use_clears_the_catalog_caches(other_catalog):
    path, case, previous = other_catalog
    calls = []

    @catalog.register_cache
    @cache
    def ids():
        calls.append(1)
        return tuple(f.id for f in catalog.forms())

    try:
        shipped = ids()
        h108 = catalog.form("H108")
        assert catalog.form("H108") is h108  # cached
        assert ids() == shipped and len(calls) == 1
        catalog.use(path)
        assert ids() == ("H1",) and len(calls) == 2  # recomputed from the new file
        with pytest.raises(catalog.UnknownFormError):
            catalog.form("H108")  # not served from the cache of the shipped catalog
        assert catalog.form("H1").case_count == 1
        assert catalog.cases_of("H1") == [case]
        catalog.use(previous)
        assert ids() == shipped and len(calls) == 3
        assert catalog.form("H108") == h108 and catalog.form("H108") is not h108
    finally:
        catalog._CACHES.remove(ids)


def test_register_cache_needs_cache_clear():
    with pytest.raises(TypeError, match="cache_clear"):
        catalog.register_cache(lambda: None)
    f = lru_cache(lambda: 1)
    try:
        assert catalog.register_cache(f) is f and catalog.register_cache(f) is f
        assert catalog._CACHES.count(f) == 1
    finally:
        catalog._CACHES.remove(f)
