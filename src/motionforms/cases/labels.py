"""Compact case labels: parsing, formatting, sets of cases and their compression.

A *case* (molecular case) picks one atomic case per family: ``p3g1f1s1b1B1c1R2r1a2u9W3T1t1D3Z3``.
A *case set* is a union (``⊕``) of products; a product gives each family a set of numbers, written
``f[1;2]`` (1 and 2), ``u[10-12;14-16]``. This is the papers' notation (section 3.3, Appendix C).
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass

from ..errors import LabelError
from .families import FAMILIES, FAMILY_ORDER

__all__ = [
    "LabelError",
    "Case",
    "CaseSet",
    "parse_case",
    "parse_set",
    "format_case",
    "compress",
    "complete",
]

UNION_SEPARATORS = ("⊕", "+", "|")
_POSITION = {f: i for i, f in enumerate(FAMILY_ORDER)}
_NULL_TRANSLATION_VARIANT = 13  # the papers' tables print "T1t13" for a null translation


@dataclass(frozen=True, order=True)
class Case:
    """One molecular case: a number for each family present (``None`` where left out)."""

    values: tuple[int | None, ...]

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, int]) -> Case:
        unknown = set(mapping) - set(FAMILY_ORDER)
        if unknown:
            raise LabelError(f"unknown families {sorted(unknown)}")
        return cls(tuple(mapping.get(f) for f in FAMILY_ORDER))

    def __getitem__(self, letter: str) -> int | None:
        return self.values[_POSITION[letter]]

    def get(self, letter: str, default: int | None = None) -> int | None:
        v = self[letter]
        return default if v is None else v

    def as_dict(self) -> dict[str, int]:
        return {f: v for f, v in zip(FAMILY_ORDER, self.values) if v is not None}

    def replace(self, **changes: int | None) -> Case:
        d = dict(zip(FAMILY_ORDER, self.values))
        d.update(changes)
        return Case(tuple(d[f] for f in FAMILY_ORDER))

    @property
    def label(self) -> str:
        return format_case(self)

    def __str__(self) -> str:
        return self.label


Term = tuple  # tuple[frozenset[int] | None, ...] in FAMILY_ORDER


@dataclass(frozen=True)
class CaseSet:
    """A union of products of atomic cases, as the papers write them."""

    terms: tuple[Term, ...]

    def __iter__(self) -> Iterator[Case]:
        for term in self.terms:
            slots = [sorted(s) if s is not None else [None] for s in term]
            for combo in itertools.product(*slots):
                yield Case(tuple(combo))

    def __len__(self) -> int:
        total = 0
        for term in self.terms:
            n = 1
            for s in term:
                if s is not None:
                    n *= len(s)
            total += n
        return total

    def __contains__(self, case: object) -> bool:
        if not isinstance(case, Case):
            return False
        for term in self.terms:
            if all(
                (s is None and v is None) or (s is not None and v in s)
                for s, v in zip(term, case.values)
            ):
                return True
        return False

    def __or__(self, other: CaseSet) -> CaseSet:
        return CaseSet(self.terms + other.terms)

    def __mul__(self, other: CaseSet) -> CaseSet:
        """Product of two sets over disjoint families (e.g. intrinsic x extrinsic)."""
        terms = []
        for a in self.terms:
            for b in other.terms:
                merged = []
                for f, x, y in zip(FAMILY_ORDER, a, b):
                    if x is not None and y is not None:
                        raise LabelError(f"family {f!r} is on both sides of a product")
                    merged.append(x if x is not None else y)
                terms.append(tuple(merged))
        return CaseSet(tuple(terms))

    @property
    def label(self) -> str:
        return " ⊕ ".join(_format_term(t) for t in self.terms)

    def __str__(self) -> str:
        return self.label


# ----------------------------------------------------------------------------------- parsing

_TOKEN = re.compile(r"\s*([A-Za-z])\s*([0-9]+|\[[^\]]*\])")


def _cut(label: str, width: int = 80) -> str:
    """A label as an error message shows it: one of 100 000 characters is cut."""
    return label if len(label) <= width else label[:width] + "..."


def _atomic(digits: str, letter: str, label: str, top: int) -> int:
    """A family's number, refused before any expansion when no atomic case has it (a range
    of a billion numbers had been expanded first, a 4 300-digit one failed in ``int``)."""
    if len(digits) > len(str(top)) or int(digits) > top:
        raise LabelError(
            f"{letter}{digits[:12]}{'...' if len(digits) > 12 else ''} is not an atomic case in "
            f"{_cut(label)!r} ({letter} takes at most {top})"
        )
    return int(digits)


def _parse_numbers(text: str, letter: str, label: str, top: int) -> frozenset[int]:
    if not text.startswith("["):
        return frozenset([_atomic(text, letter, label, top)])
    body = text[1:-1].strip()
    if not body:
        raise LabelError(f"empty brackets after {letter!r} in {_cut(label)!r}")
    out: set[int] = set()
    for item in re.split(r"[;,]", body):
        item = item.strip()
        m = re.fullmatch(r"([0-9]+)\s*-\s*([0-9]+)", item)
        if m:
            lo, hi = (_atomic(g, letter, label, top) for g in m.groups())
            if lo > hi:
                raise LabelError(f"reversed range {letter}[{item}] in {_cut(label)!r}")
            out.update(range(lo, hi + 1))
        elif re.fullmatch(r"[0-9]+", item):
            out.add(_atomic(item, letter, label, top))
        else:
            raise LabelError(
                f"cannot read {letter}[{_cut(body, 40)}] in {_cut(label)!r}: bad item "
                f"{_cut(item, 40)!r}"
            )
    return frozenset(out)


def _parse_term(text: str, label: str) -> Term:
    values: dict[str, frozenset[int]] = {}
    pos = 0
    text = text.strip()
    if not text:
        raise LabelError(f"empty term in {_cut(label)!r}")
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            rest = text[pos:].strip()
            raise LabelError(f"cannot read {rest[:12]!r} in {_cut(label)!r}")
        letter, number = m.group(1), m.group(2)
        if letter not in FAMILIES:
            known = "".join(FAMILY_ORDER)
            raise LabelError(f"unknown family {letter!r} in {_cut(label)!r} (families: {known})")
        if letter in values:
            raise LabelError(f"family {letter!r} given twice in {_cut(label)!r}")
        allowed = set(FAMILIES[letter].numbers)
        if letter == "t":
            allowed.add(_NULL_TRANSLATION_VARIANT)
        nums = _parse_numbers(number, letter, label, max(allowed))
        bad = sorted(nums - allowed)
        if bad:
            lo, hi = min(FAMILIES[letter].numbers), max(FAMILIES[letter].numbers)
            raise LabelError(
                f"{letter}{bad[0]} is not an atomic case in {_cut(label)!r} "
                f"({letter} takes {lo}-{hi})"
            )
        values[letter] = nums
        pos = m.end()
    # "T1t13": the tables' way of writing a null translation; canonical is T1t1 (Appendix C).
    t = values.get("t")
    if t is not None and _NULL_TRANSLATION_VARIANT in t:
        if t != {_NULL_TRANSLATION_VARIANT}:
            raise LabelError(
                f"t13 (null translation) cannot be combined with others in {_cut(label)!r}"
            )
        if values.get("T", frozenset([1])) != {1}:
            raise LabelError(f"t13 means a null translation, but {_cut(label)!r} has T2")
        values["t"] = frozenset([1])
        values["T"] = frozenset([1])
    return tuple(values.get(f) for f in FAMILY_ORDER)


def parse_set(label: str) -> CaseSet:
    """Parse a (possibly bracketed, possibly ⊕-joined) label into a :class:`CaseSet`."""
    if not isinstance(label, str):
        raise LabelError(f"a case label is a str such as 'p3g1f1s1c1R2u9T1t13', not "
                         f"{type(label).__name__}")  # fmt: skip
    if not label.strip():
        raise LabelError("empty label")
    parts = re.split("|".join(re.escape(s) for s in UNION_SEPARATORS), label)
    return CaseSet(tuple(_parse_term(p, label) for p in parts))


def parse_case(label: str) -> Case:
    """Parse one molecular case; families may be left out (see :func:`complete`)."""
    cs = parse_set(label)
    if len(cs.terms) != 1 or len(cs) != 1:
        raise LabelError(f"{_cut(label)!r} names {len(cs)} cases, not one (use parse_set)")
    return next(iter(cs))


# -------------------------------------------------------------------------------- formatting

#: Family orders and omitted families of the papers' tables.
STYLES: dict[str, tuple[str, frozenset[str]]] = {
    "canonical": ("".join(FAMILY_ORDER), frozenset()),
    "H-table": ("pgfsbBcTtRuZa", frozenset("srWD")),
    "F-table": ("gfsctRuZa", frozenset("pbBrWTD")),
}


def _format_numbers(nums: frozenset[int]) -> str:
    xs = sorted(nums)
    if len(xs) == 1:
        return str(xs[0])
    runs: list[list[int]] = []
    for x in xs:
        if runs and x == runs[-1][-1] + 1:
            runs[-1].append(x)
        else:
            runs.append([x])
    items = []
    for r in runs:
        if len(r) >= 3:
            items.append(f"{r[0]}-{r[-1]}")
        else:
            items.extend(str(x) for x in r)
    return "[" + ";".join(items) + "]"


def _format_term(term: Term, style: str = "canonical") -> str:
    order, omit = STYLES[style]
    d = dict(zip(FAMILY_ORDER, term))
    out = []
    for f in order:
        if f in omit or d.get(f) is None:
            continue
        if style == "H-table" and f == "t" and d.get("T") == frozenset([1]):
            out.append("t13")
            continue
        out.append(f + _format_numbers(d[f]))
    return "".join(out)


def format_case(case: Case, style: str = "canonical") -> str:
    """Format a case; ``style`` is ``canonical`` (section 3.3 order) or a paper table's style."""
    if style not in STYLES:
        raise ValueError(f"unknown style {style!r}; choose from {sorted(STYLES)}")
    return _format_term(tuple(None if v is None else frozenset([v]) for v in case.values), style)


def compress(cases: Iterable[Case], style: str = "canonical") -> str:
    """Write a set of cases back as bracket labels joined by ``⊕`` (deterministic).

    Terms that differ in one family only are merged until nothing merges any more.
    """
    single: dict[int | None, frozenset[int] | None] = {None: None}
    terms: set[Term] = set()
    for c in cases:
        for v in c.values:
            if v not in single:
                single[v] = frozenset([v])
        terms.add(tuple(single[v] for v in c.values))
    changed = True
    while changed:
        changed = False
        for i in reversed(range(len(FAMILY_ORDER))):
            groups: dict[tuple, list[Term]] = {}
            for t in terms:
                groups.setdefault(t[:i] + t[i + 1 :], []).append(t)
            if len(groups) == len(terms):
                continue
            merged: set[Term] = set()
            for members in groups.values():
                t = members[0]
                if len(members) == 1 or t[i] is None:
                    merged.update(members)
                    continue
                nums = frozenset().union(*(m[i] for m in members))
                merged.add(t[:i] + (nums,) + t[i + 1 :])
            changed = changed or len(merged) < len(terms)
            terms = merged
    ordered = sorted(terms, key=lambda t: tuple(sorted(s) if s else [] for s in t))
    return " ⊕ ".join(_format_term(t, style) for t in ordered)


# ----------------------------------------------------------------------------- completion

REQUIRED = ("g", "f", "c", "R")


def complete(case: Case) -> Case:
    """Fill the families the papers' tables leave out, and reduce what a case makes irrelevant.

    Rules (stated in sections 3.4-3.5 and Appendix C): a missing ``p`` is perspective (p3);
    a missing ``T`` is T2 when a translation direction is given, else T1; ``s1``, ``r1``, ``a2``,
    ``Z3``, ``b1``, ``B1`` by default; ``W``/``D`` default to W2/D2 for para-perspective
    (its homography condition) and W3/D3 otherwise. With R1 the axis is irrelevant (Appendix C
    uses u1; the tables print u4 or u24); with T1 the direction is t1.
    """
    d = case.as_dict()
    missing = [f for f in REQUIRED if f not in d]
    if missing:
        raise LabelError(f"missing family {missing[0]!r} in {format_case(case)!r}")
    d.setdefault("p", 3)
    if "T" not in d:
        d["T"] = 2 if "t" in d else 1
    if d["T"] == 1:
        d["t"] = 1
    elif "t" not in d:
        raise LabelError(f"T2 needs a translation direction t1-t12 in {format_case(case)!r}")
    if d["R"] == 1:
        d["u"] = 1
    elif "u" not in d:
        raise LabelError(f"a rotation needs an axis u1-u24 in {format_case(case)!r}")
    d.setdefault("s", 1)
    d.setdefault("r", 1)
    d.setdefault("a", 2)
    d.setdefault("Z", 3)
    d.setdefault("b", 1)
    d.setdefault("B", 1)
    para = d["p"] == 2
    d.setdefault("W", 2 if para else 3)
    d.setdefault("D", 2 if para else 3)
    return Case.from_mapping(d)
