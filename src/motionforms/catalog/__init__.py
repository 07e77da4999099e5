"""The case catalog: every form of H and F with the cases that generate it.

>>> from motionforms import catalog
>>> f = catalog.form("F59")
>>> f.pattern
('0', '0', '0', 'x4', 'x5', 'x6', '0', '-x6', 'x9')
>>> catalog.case("g1f2s1c1t1R2u19Z2a2", paper=True).form
'F59'

The catalog is shipped as SQLite (:func:`motionforms.catalog.store.shipped_path`); it is built
by ``motionforms catalog build --output PATH`` (``--in-package`` overwrites the shipped one) and
verified by ``motionforms catalog build --check``.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property, lru_cache
from pathlib import Path

import numpy as np

from ..cases.describe import describe
from ..cases.enumeration import ALL_CASES
from ..cases.labels import Case, LabelError, _cut, complete, parse_case
from ..derivation.forms import basis as _basis
from ..derivation.forms import parse_pattern
from ..errors import CaseNotInCatalogError, InvalidInputError, UnknownFormError
from . import store

__all__ = [
    "Form",
    "CaseInfo",
    "UnknownFormError",
    "CaseNotInCatalogError",
    "LabelError",
    "forms",
    "form",
    "case",
    "cases_of",
    "stats",
    "use",
    "register_cache",
]


_PATH: Path | None = None
_CON: sqlite3.Connection | None = None


#: The caches of values computed from the catalog (each with ``cache_clear``): :func:`use`
#: clears them all, so that nothing computed from the previous catalog file survives.
_CACHES: list = []


def register_cache(fn: Callable) -> Callable:
    """Register a cache of values computed from the catalog, to be cleared by :func:`use`;
    returns ``fn``. Use it as a decorator above ``functools.lru_cache`` / ``cache``::

        @catalog.register_cache
        @lru_cache(maxsize=32)
        def _candidates(form_id): ...
    """
    if not callable(getattr(fn, "cache_clear", None)):
        raise TypeError(f"{fn!r} has no cache_clear(): register an lru_cache'd function")
    if fn not in _CACHES:
        _CACHES.append(fn)
    return fn


def use(path: str | Path | None) -> None:
    """Point the API at another catalog file (None: the shipped one); every registered cache
    (:func:`register_cache`) is cleared."""
    global _PATH, _CON
    if _CON is not None:
        _CON.close()
    _PATH, _CON = (Path(path) if path else None), None
    for fn in _CACHES:
        fn.cache_clear()


def _con() -> sqlite3.Connection:
    global _CON
    if _CON is None:
        _CON = store.connect(_PATH)
    return _CON


@dataclass(frozen=True)
class Form:
    """A matrix form: a 3x3 pattern of 0, parameters and equal / opposite parameters."""

    id: str
    kind: str
    number: int
    paper_id: int | None
    paper_ids: tuple[int, ...]
    pattern: tuple[str, ...]
    parameters: int
    dof: int
    det_zero: bool
    case_count: int
    paper_case_count: int
    cases: str
    paper_cases: str

    @cached_property
    def codes(self) -> tuple[int, ...]:
        """Signed codes (0, +-k with k the 1-based position of the parameter's first entry)."""
        return parse_pattern(self.pattern)

    @cached_property
    def basis(self) -> np.ndarray:
        """9 x p matrix of 0 / +-1 with vec(M) = basis @ x (row-major vec)."""
        return _basis(self.codes)

    def matrix(self, x) -> np.ndarray:
        """The 3x3 matrix of the form for parameter values ``x`` (length ``parameters``)."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.parameters,):
            raise ValueError(f"{self.id} has {self.parameters} parameters, got shape {x.shape}")
        return (self.basis @ x).reshape(3, 3)

    def descriptions(self, paper: bool = False) -> list[dict]:
        """Each compressed term of the form's cases with what its cases have in common."""
        from ..cases.describe import describe_common
        from ..cases.labels import parse_set

        text = self.paper_cases if paper else self.cases
        reading = "paper" if paper else "printed"
        return [
            {"cases": t, "description": describe_common(parse_set(t), reading, self.kind)}
            for t in (text.split(" ⊕ ") if text else [])
        ]

    @property
    def general(self) -> bool:
        """The general form of its kind: nine independent entries (H108, F251)."""
        return self.pattern == tuple(f"x{i}" for i in range(1, 10))

    @property
    def common(self) -> str:
        """What all the form's cases (as printed, else under the papers' reading) share:
        ``; ``-separated claims, each true of every case."""
        from ..cases.describe import describe_common
        from ..cases.labels import parse_set

        if self.cases:
            return describe_common(parse_set(self.cases), "printed", self.kind)
        return describe_common(parse_set(self.paper_cases), "paper", self.kind)

    @property
    def description(self) -> str:
        """The form in words: what all its cases share (:attr:`common`), after what the general
        form of its kind is.

        The cases are the catalog's: camera models and motions for which the matrix relates
        the views whatever the scene (a camera turning about its centre, affine cameras, and
        for F any motion with a translation). A plane seen from two views is no case: it gives
        a homography under any motion, the general H108 in general, so H108's description
        says so (a plane under a particular motion can also give a particular form of H, which
        the catalog does not list)."""
        if not self.general:
            return self.common
        what = {
            "H": "general homography (also a plane seen from two views under any motion)",
            "F": "general fundamental matrix",
        }[self.kind]
        return f"{what}; its cases: {self.common}"

    @property
    def also(self) -> str | None:
        """What else gives this pattern that is no case of the catalog, or None: for a particular
        form of H, a plane seen from two views under a motion that gives the pattern (a plane
        gives a homography under any motion, and every pattern of H under some), so that a
        selected H form is not read as the rotation its cases are where the scene is a plane
        (a recovered case says which of its cases explains the matches, not that no plane
        does)."""
        if self.kind != "H" or self.general:
            return None
        return ("a plane seen from two views, under a motion that gives this pattern (no case "
                "of the catalog: a plane gives a homography under any motion)")  # fmt: skip

    @property
    def paper_only(self) -> bool:
        """Generated only under the papers' reading of the labels, not as Tables 1-2 print them."""
        return self.case_count == 0

    def to_dict(self) -> dict:
        return {
            "id": self.id,
            "kind": self.kind,
            "paper_id": self.paper_id,
            "pattern": list(self.pattern),
            "parameters": self.parameters,
            "dof": self.dof,
            "det_zero": self.det_zero,
            "case_count": self.case_count,
            "paper_case_count": self.paper_case_count,
        }


def _form_from_row(r: sqlite3.Row) -> Form:
    ids = tuple(int(x) for x in r["paper_ids"].split(",")) if r["paper_ids"] else ()
    return Form(
        id=r["id"],
        kind=r["kind"],
        number=r["number"],
        paper_id=r["paper_id"],
        paper_ids=ids,
        pattern=tuple(r["pattern"].split()),
        parameters=r["parameters"],
        dof=r["dof"],
        det_zero=bool(r["det_zero"]),
        case_count=r["case_count"],
        paper_case_count=r["paper_case_count"],
        cases=r["cases"],
        paper_cases=r["paper_cases"],
    )


def forms(kind: str | None = None) -> list[Form]:
    """All forms (of one kind, "H" or "F"), in the papers' order."""
    if kind is not None and not (isinstance(kind, str) and kind in ("H", "F")):
        raise InvalidInputError(f"kind must be 'H' or 'F', not {kind!r}")
    q = "SELECT * FROM forms" + (" WHERE kind = ?" if kind else "") + " ORDER BY kind DESC, number"
    return [_form_from_row(r) for r in _con().execute(q, (kind,) if kind else ())]


def form(form_id: str) -> Form:
    """One form by id, e.g. ``"F59"`` or ``"H51"`` (cached: the same object for the same id,
    until :func:`use` switches catalog)."""
    if not isinstance(form_id, str):
        raise UnknownFormError(
            f"a form id is a str such as 'F59' or 'H51', not {type(form_id).__name__}"
        )
    return _form(form_id)


@register_cache
@lru_cache(maxsize=1024)
def _form(form_id: str) -> Form:
    fid = form_id.strip().upper()
    r = _con().execute("SELECT * FROM forms WHERE id = ?", (fid,)).fetchone()
    if r is None:
        n = {k: c for k, c in _con().execute("SELECT kind, count(*) FROM forms GROUP BY kind")}
        raise UnknownFormError(
            f"unknown form id {_cut(form_id, 40)!r}: ids are H1-H{_max('H')} and F1-F{_max('F')} "
            f"({n.get('H', 0)} H and {n.get('F', 0)} F forms; some numbers of the papers' tables "
            "are not derived)"
        )
    return _form_from_row(r)


def _max(kind: str) -> int:
    return _con().execute("SELECT max(number) FROM forms WHERE kind = ?", (kind,)).fetchone()[0]


@dataclass(frozen=True)
class CaseInfo:
    """One case as the catalog knows it, under one reading of its label."""

    label: str
    kind: str | None
    reading: str
    forms: tuple[str, ...]
    status: str
    description: str
    note: str | None
    case: Case

    @property
    def form(self) -> str | None:
        return self.forms[0] if self.forms else None

    @cached_property
    def matrix(self) -> list[str]:
        """The 9 entries (row-major) of H or F, symbolic, up to a common factor."""
        from ..derivation.engine import symbolic_entries
        from ..derivation.semantics import semantics

        if self.kind is None or self.status == "incompatible":
            return []
        sem = semantics(self.case, self.kind, self.reading)
        return [str(e) for e in symbolic_entries(sem)]

    @property
    def pattern(self) -> list[str] | None:
        return list(form(self.form).pattern) if self.form else None

    def to_dict(self) -> dict:
        return {
            "label": self.label,
            "kind": self.kind,
            "reading": self.reading,
            "form": self.form,
            "forms": list(self.forms),
            "status": self.status,
            "pattern": self.pattern,
            "matrix": self.matrix,
            "description": self.description,
            "note": self.note,
        }


_RULES = [
    (lambda d: d["a"] == 1 and d["R"] != 4, "a quarter turn (a1) is considered only with R4"),
    (
        lambda d: d["a"] == 1 and d["T"] == 2 and d["Z"] != 2,
        "a quarter turn (a1) with a translation is considered only for a screw (Z2)",
    ),
    (lambda d: d["R"] == 1 and d["Z"] != 3, "without rotation there is no axis relation (Z3)"),
    (lambda d: d["T"] == 1 and d["Z"] != 3, "without translation there is no axis relation (Z3)"),
    (lambda d: d["T"] == 1 and d["D"] != 3, "without translation there is no direction relation"),
    (
        lambda d: d["p"] != 3 and d["g"] != 1,
        "skew is neglected (g1) for orthographic and para-perspective projection",
    ),
    (
        lambda d: d["p"] != 2 and (d["b"] != 1 or d["B"] != 1),
        "beta_u, beta_v vanish (b1B1) except for para-perspective projection",
    ),
    (
        lambda d: d["s"] != 1 and not (d["p"] == 3 and d["T"] == 2),
        "alpha_u / alpha_v is assumed constant (s1); s2, s3 are derived for F only",
    ),
]


def case(label: str, *, paper: bool = False) -> CaseInfo:
    """Look up a case by label; ``paper=True`` reads the label as the papers' tables meant it.

    Labels may leave out families as the papers' tables do (``g1f1s1c1t1R1u24Z3a2``,
    ``p3g1f1b1B1c1T1t13R2u9Z3a2``); see :func:`motionforms.cases.labels.complete`.
    """
    c = complete(parse_case(label))
    reading = "paper" if paper else "printed"
    where = " AND ".join(f"{col} = ?" for col in store.FAMILY_COLUMNS.values())
    row = _con().execute(f"SELECT * FROM case_forms WHERE {where}", c.values).fetchone()
    if row is None:
        d = c.as_dict()
        if c in ALL_CASES:
            return CaseInfo(
                c.label, None, reading, (), "not-homographic-or-fundamental",
                describe(c), "an enumerated case (Appendix C) that is neither among the "
                "homographic nor the fundamental sets", c,
            )  # fmt: skip
        reasons = [msg for rule, msg in _RULES if rule(d)]
        why = reasons[0] if reasons else "not among the 2 539 953 cases of Appendix C"
        raise CaseNotInCatalogError(f"{label!r} ({c.label}) is not an enumerated case: {why}")
    kind = row["kind"]
    a, b = ("paper_form", "paper_form_b") if paper else ("form", "form_b")
    fids = tuple(f"{kind}{row[k]}" for k in (a, b) if row[k] is not None)
    status = "incompatible" if not fids else "reducible" if len(fids) > 1 else "ok"
    note = _incompatibility(c, kind, reading) if not fids else None
    return CaseInfo(c.label, kind, reading, fids, status, describe(c, reading, kind), note, c)


def _incompatibility(c: Case, kind: str, reading: str) -> str:
    from ..derivation.matrices import Incompatible, displacement_branches
    from ..derivation.semantics import semantics

    d = semantics(c, kind, reading).displacement
    try:
        displacement_branches(d.R, d.u, d.t, d.Z)
    except Incompatible as exc:
        return str(exc)
    return "incompatible"


def cases_of(form_id: str, *, paper: bool = False, projection: int | None = None) -> list[Case]:
    """The cases whose matrix has this form (under the printed or the papers' reading),
    optionally of one projection (1 orthographic, 2 para-perspective, 3 perspective)."""
    f = form(form_id)
    a, b = ("paper_form", "paper_form_b") if paper else ("form", "form_b")
    cols = ", ".join(store.FAMILY_COLUMNS.values())
    q = f"SELECT {cols} FROM case_forms WHERE kind = ? AND ({a} = ? OR {b} = ?)"
    args: tuple = (f.kind, f.number, f.number)
    known = isinstance(projection, int) and not isinstance(projection, bool)
    if projection is not None and not (known and projection in (1, 2, 3)):
        raise InvalidInputError(
            f"projection must be 1 (orthographic), 2 (para-perspective) or 3 (perspective), "
            f"not {projection!r}"
        )
    if projection is not None:
        q += " AND projection = ?"
        args += (projection,)
    return [Case(tuple(r)) for r in _con().execute(q, args)]


def stats() -> dict:
    """Counts of cases (Appendix C), forms and incompatible cases, as stored in the catalog."""
    meta = {r["key"]: json.loads(r["value"]) for r in _con().execute("SELECT * FROM meta")}
    return {k: meta[k] for k in ("cases", "forms", "forms_printed", "incompatible", "reducible")}
