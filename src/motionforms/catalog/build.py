"""Build (or check) the catalog: derive every case, extract forms, number them, store them."""

from __future__ import annotations

import sqlite3
import time
from collections import defaultdict
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from .. import __version__
from ..cases.enumeration import F_CASES, F_CASES_APPENDIX_C, H_CASES, counts
from ..cases.labels import Case, LabelError, complete, compress, parse_case
from ..derivation.engine import K_POINTS, derive
from ..derivation.forms import det_is_zero, parameter_count, pattern_tokens, sort_key
from ..derivation.matrices import PRIME
from ..derivation.semantics import READINGS, Semantics, semantics
from ..errors import CatalogFileError
from . import store
from .paper import paper_forms

__all__ = ["CatalogData", "derive_catalog", "build", "check"]


@dataclass
class CatalogData:
    meta: dict
    forms: list[dict]
    cases: list[tuple]
    seconds: float = 0.0
    failed: list[str] = field(default_factory=list)


def _case_sets() -> dict[str, list[Case]]:
    return {"H": list(H_CASES), "F": list(F_CASES)}


def _number_forms(
    kind: str, patterns: set[tuple], example_pattern: Callable[[str], tuple | None]
) -> dict[tuple, tuple[int, list[int]]]:
    """Pattern -> (form number, paper ids): the paper's number when the pattern is in its table.

    A row whose printed pattern repeats an earlier row's (RAS F140 and F141) is a misprint; its
    number goes to the form its example case generates (``example_pattern``), if that form has
    no number of its own. New forms are numbered after the table, in the table's order.
    """
    paper: dict[tuple, list[int]] = defaultdict(list)
    top = 0
    rows = paper_forms(kind)
    for row in rows:
        top = max(top, row.id)
        if row.pattern is not None:
            paper[row.pattern].append(row.id)
    out = {p: (ids[0], sorted(ids)) for p, ids in paper.items() if p in patterns}
    for row in rows:
        if row.pattern is not None and paper[row.pattern][0] != row.id:
            ex = example_pattern(row.cases)
            if ex is not None and ex in patterns and ex not in paper and ex not in out:
                out[ex] = (row.id, [row.id])
    new = sorted((p for p in patterns if p not in out), key=sort_key)
    for i, p in enumerate(new):
        out[p] = (top + 1 + i, [])
    return out


def derive_catalog(
    *,
    workers: int | None = None,
    symbolic: bool = True,
    progress: Callable[[int, int], None] | None = None,
    only: Sequence[tuple[str, Case]] | None = None,
) -> CatalogData:
    """Derive the catalog; with ``only``, just those (kind, case) pairs, which are not numbered:
    their rows then carry patterns instead of form ids."""
    t0 = time.perf_counter()
    if only is None:
        work = [(k, c) for k, cs in _case_sets().items() for c in cs]
    else:
        work = list(only)
    index: dict[Semantics, int] = {}
    sems: list[Semantics] = []
    refs: list[tuple[int, int]] = []
    for kind, case in work:
        ids = []
        for reading in READINGS:
            s = semantics(case, kind, reading)
            j = index.get(s)
            if j is None:
                j = index[s] = len(sems)
                sems.append(s)
            ids.append(j)
        refs.append(tuple(ids))
    derived, failed = derive(sems, symbolic=symbolic, workers=workers, progress=progress)

    patterns: dict[str, set] = {"H": set(), "F": set()}
    for (kind, _), ids in zip(work, refs):
        for j in ids:
            patterns[kind].update(derived[j].patterns)

    def example_pattern(kind: str, label: str) -> tuple | None:
        """The (first) pattern of a paper row's example case under the paper reading."""
        try:
            s = semantics(complete(parse_case(label)), kind, "paper")
        except LabelError:
            return None
        j = index.get(s)
        return derived[j].patterns[0] if j is not None and derived[j].compatible else None

    numbers = None
    if only is None:
        numbers = {
            k: _number_forms(k, patterns[k], lambda lab, k=k: example_pattern(k, lab))
            for k in patterns
        }

    def numbered(kind: str, j: int) -> list:
        """Form numbers of the (one or two) components; patterns when not numbered."""
        pats = list(derived[j].patterns)
        if numbers is None:
            out = [" ".join(pattern_tokens(p)) for p in pats]
        else:
            out = [numbers[kind][p][0] for p in pats]
        if len(out) > 2:
            raise RuntimeError(f"more than two components: {sems[j]}")
        return (out + [None, None])[:2]

    case_rows = []
    members: dict[tuple, list[Case]] = defaultdict(list)  # (kind, pattern, reading) -> cases
    for (kind, case), ids in zip(work, refs):
        for reading, j in zip(READINGS, ids):
            for p in derived[j].patterns:
                members[(kind, p, reading)].append(case)
        case_rows.append((*case.values, kind, *numbered(kind, ids[0]), *numbered(kind, ids[1])))

    forms = []
    if only is None:
        for kind in ("H", "F"):
            for p in sorted(patterns[kind], key=lambda q: numbers[kind][q][0]):
                number, paper_ids = numbers[kind][p]
                par = parameter_count(p)
                det0 = det_is_zero(p)
                dof = par - 1 - (1 if kind == "F" and not det0 else 0)
                printed = members.get((kind, p, "printed"), [])
                paper = members.get((kind, p, "paper"), [])
                forms.append(
                    {
                        "id": f"{kind}{number}",
                        "kind": kind,
                        "number": number,
                        "paper_id": paper_ids[0] if paper_ids else None,
                        "paper_ids": ",".join(map(str, paper_ids)) or None,
                        "pattern": " ".join(pattern_tokens(p)),
                        "parameters": par,
                        "dof": dof,
                        "det_zero": int(det0),
                        "case_count": len(printed),
                        "paper_case_count": len(paper),
                        "cases": compress(printed),
                        "paper_cases": compress(paper),
                    }
                )
    f_app = set(F_CASES_APPENDIX_C)
    tally: dict = {r: {"H": 0, "F": 0, "F_appendix_c": 0} for r in READINGS}
    red: dict = {r: {"H": 0, "F": 0} for r in READINGS}
    for (kind, case), ids in zip(work, refs):
        for reading, j in zip(READINGS, ids):
            if not derived[j].compatible:
                tally[reading][kind] += 1
                if kind == "F" and case in f_app:
                    tally[reading]["F_appendix_c"] += 1
            elif len(derived[j].patterns) > 1:
                red[reading][kind] += 1
    meta = {
        "cases": counts(),
        "forms": {k: sum(1 for f in forms if f["kind"] == k) for k in ("H", "F")},
        "forms_printed": {
            k: sum(1 for f in forms if f["kind"] == k and f["case_count"]) for k in ("H", "F")
        },
        "incompatible": {**tally["printed"], "paper_reading": tally["paper"]},
        "reducible": {**red["printed"], "paper_reading": red["paper"]},
        "derivation": {
            "prime": PRIME,
            "points": K_POINTS,
            "semantics": len(sems),
            "symbolic_confirmation": symbolic,
        },
        "version": __version__,
    }
    return CatalogData(
        meta, forms, case_rows, time.perf_counter() - t0, [sems[i].__repr__() for i in failed]
    )


def build(path: str | Path, **kw) -> CatalogData:
    """Derive everything and write the catalog to ``path`` (required: the catalog shipped in
    the package is overwritten only when ``path`` is :func:`store.shipped_path` itself)."""
    if path is None or str(path) == "":
        raise CatalogFileError(
            "build() needs the catalog file to write; pass store.shipped_path() explicitly to "
            "overwrite the catalog shipped in the package"
        )
    store.check_writable(path)  # before minutes of derivation, not after
    data = derive_catalog(**kw)
    if data.failed:
        raise RuntimeError(f"symbolic confirmation failed for {len(data.failed)} semantics")
    store.write(path, data.meta, data.forms, data.cases)
    return data


def _read(con: sqlite3.Connection) -> tuple[dict, list[dict], list[tuple]]:
    import json

    meta = {r["key"]: json.loads(r["value"]) for r in con.execute("SELECT * FROM meta")}
    forms = [dict(r) for r in con.execute("SELECT * FROM forms ORDER BY kind, number")]
    cases = [tuple(r) for r in con.execute("SELECT * FROM case_forms")]
    return meta, forms, cases


def check(path: str | Path | None = None, **kw) -> tuple[CatalogData, list[str]]:
    """Re-derive everything and compare with a stored catalog; returns the differences."""
    data = derive_catalog(**kw)
    problems = [f"symbolic confirmation failed: {s}" for s in data.failed[:10]]
    con = store.connect(path)
    try:
        meta, forms, cases = _read(con)
    finally:
        con.close()
    fresh_forms = sorted(data.forms, key=lambda f: (f["kind"], f["number"]))
    if [dict(f) for f in forms] != fresh_forms:
        stored = {f["id"]: f for f in forms}
        for f in fresh_forms:
            if stored.get(f["id"]) != f:
                problems.append(f"form {f['id']} differs")
        for fid in set(stored) - {f["id"] for f in fresh_forms}:
            problems.append(f"form {fid} is stored but not derived")
    fresh_cases = sorted(data.cases)
    cases = sorted(cases)
    if cases != fresh_cases:
        stored_c = {Case(c[:16]).label: c for c in cases}
        fresh_c = {Case(c[:16]).label: c for c in fresh_cases}
        diff = [k for k in fresh_c if stored_c.get(k) != fresh_c[k]]
        diff += [k for k in stored_c if k not in fresh_c]
        problems.append(f"{len(diff)} cases differ, e.g. {diff[:5]}")
    for key in ("cases", "forms", "incompatible", "reducible"):
        if meta.get(key) != data.meta.get(key):
            problems.append(f"meta {key} differs")
    return data, problems
