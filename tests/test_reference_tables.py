"""The transcribed paper tables obey the papers' own conventions."""

import pytest

from motionforms.catalog.paper import paper_forms
from motionforms.derivation.forms import parameter_count, sort_key


@pytest.mark.parametrize("kind, rows", [("F", 188), ("H", 108)])
def test_tables_complete_and_well_formed(kind, rows):
    table = paper_forms(kind)
    assert [r.id for r in table] == list(range(1, rows + 1))
    for r in table:
        assert r.pattern is not None, r.id  # parse_pattern checks the naming rule
        assert r.p == parameter_count(r.pattern), r.id
        assert r.cases


@pytest.mark.parametrize("kind", ["F", "H"])
def test_tables_follow_the_sort_order(kind):
    """The order read off the tables (by p, then -xk < 0 < xk < x_new) holds row after row;
    the one exception is the RAS misprint F141 (a copy of F140's pattern)."""
    table = [r for r in paper_forms(kind) if not (kind == "F" and r.id == 141)]
    keys = [sort_key(r.pattern) for r in table]
    bad = [table[i + 1].id for i in range(len(keys) - 1) if not keys[i] < keys[i + 1]]
    assert bad == []
