"""The shipped catalog: its counts, its forms against the papers' tables, and a rebuild sample."""

import random

import numpy as np
import pytest

from motionforms import catalog
from motionforms.cases import F_CASES, H_CASES, Case
from motionforms.catalog.build import derive_catalog
from motionforms.catalog.paper import paper_forms


def test_stats_counts():
    s = catalog.stats()
    assert s["cases"]["total"] == 2539953
    assert s["cases"]["homographic"]["total"] == 21330
    assert s["cases"]["fundamental"] == 72252
    assert s["forms"]["H"] == len(catalog.forms("H"))
    assert s["forms"]["F"] == len(catalog.forms("F"))
    assert s["incompatible"]["F"] > 0


def test_f_table_patterns_reproduced():
    """At least 186 of the 187 distinct patterns of the RAS F table keep their number."""
    by_id = {f.number: f for f in catalog.forms("F")}
    rows = paper_forms("F")
    distinct = {r.pattern: r.id for r in reversed(rows)}
    assert len(distinct) == 187
    hit = [pid for pat, pid in distinct.items() if pid in by_id and by_id[pid].codes == pat]
    assert len(hit) >= 186


@pytest.mark.slow
def test_f_table_examples_map_to_their_row():
    """With the papers' reading, each row's example case lands on that row's form (>= 186/188)."""
    ok = 0
    for r in paper_forms("F"):
        info = catalog.case(r.cases, paper=True)
        want = (
            catalog.form(f"F{r.id}") if any(f.number == r.id for f in catalog.forms("F")) else None
        )
        if want is not None and info.form and catalog.form(info.form).codes == want.codes:
            ok += 1
    assert ok >= 186


def test_h_table_readable_rows_reproduced():
    by_id = {f.number: f for f in catalog.forms("H")}
    readable = [r for r in paper_forms("H") if r.pattern is not None and r.readable == "yes"]
    missing = [r.id for r in readable if r.id not in by_id or by_id[r.id].codes != r.pattern]
    assert len(missing) <= 2, missing


def test_general_forms_present():
    h = [f for f in catalog.forms("H") if f.pattern == tuple(f"x{i}" for i in range(1, 10))]
    assert len(h) == 1 and h[0].dof == 8
    gen_f = [f for f in catalog.forms("F") if f.pattern == tuple(f"x{i}" for i in range(1, 10))]
    assert len(gen_f) == 1 and gen_f[0].dof == 7 and not gen_f[0].det_zero


def test_form_api():
    f = catalog.form("F59")
    assert f.pattern == ("0", "0", "0", "x4", "x5", "x6", "0", "-x6", "x9")
    assert f.parameters == 4 and f.det_zero and f.dof == 3
    x = np.array([1.0, 2.0, 3.0, 4.0])
    m = f.matrix(x)
    assert np.array_equal(m, [[0, 0, 0], [1, 2, 3], [0, -3, 4]])
    assert f.basis.shape == (9, 4)
    h = catalog.form("h51")
    assert h.pattern == ("x1", "x2", "x3", "-x2", "x1", "x6", "0", "0", "x1") and h.dof == 3
    with pytest.raises(catalog.UnknownFormError, match="unknown form id 'F999'"):
        catalog.form("F999")


def test_case_api():
    info = catalog.case("g1f1s1c1t1R1u24Z3a2")
    assert info.kind == "F" and info.form == "F1"
    assert info.matrix == ["0", "0", "0", "0", "0", "-1", "0", "1", "0"]
    assert "translation along the x-axis" in info.description
    assert catalog.case("g1f2s1c1t1R2u19Z2a2", paper=True).form == "F59"
    inc = catalog.case("g1f1s1c1t1R2u9Z2a2")
    assert inc.status == "incompatible" and inc.form is None and "u0 = 0" in inc.note
    with pytest.raises(catalog.CaseNotInCatalogError, match="quarter turn"):
        catalog.case("g1f1s1c1t1R2u9Z2a1")
    with pytest.raises(catalog.LabelError):
        catalog.case("g1f1s1c1t1R2u99")


def test_every_case_has_a_form_or_a_reason():
    con = catalog._con()
    bad = con.execute(
        "SELECT count(*) FROM cases WHERE (form IS NULL) != (status = 'incompatible')"
    ).fetchone()[0]
    assert bad == 0
    n = con.execute("SELECT count(*) FROM cases").fetchone()[0]
    assert n == len(H_CASES) + len(F_CASES)


@pytest.mark.slow
def test_shipped_catalog_equals_rebuild_of_a_sample():
    rng = random.Random(3)
    sample = [("H", c) for c in rng.sample(list(H_CASES), 150)]
    sample += [("F", c) for c in rng.sample(list(F_CASES), 350)]
    data = derive_catalog(only=sample, workers=1)
    assert len(data.cases) == len(sample)
    for row in data.cases:
        label, kind = Case(row[:16]).label, row[16]
        fresh = {False: row[17:19], True: row[19:21]}
        for paper in (False, True):
            stored = catalog.case(label, paper=paper)
            assert stored.kind == kind
            want = [p for p in fresh[paper] if p is not None]
            assert [" ".join(catalog.form(f).pattern) for f in stored.forms] == want, label
