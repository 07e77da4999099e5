"""The papers' form tables, transcribed (``reference/paper_F_forms.csv``, ``paper_H_forms.csv``)."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import cache
from importlib import resources

from ..derivation.forms import parse_pattern

__all__ = ["PaperForm", "paper_forms"]


@dataclass(frozen=True)
class PaperForm:
    kind: str
    id: int
    p: int | None
    pattern: tuple[int, ...] | None  # None where the printed row cannot be read
    cases: str  # example case (F) or generating cases (H), as printed
    n: int | None
    readable: str  # "yes", "partial", "no"
    note: str


def _int(x: str) -> int | None:
    x = (x or "").strip()
    return int(x) if x.isdigit() else None


@cache
def paper_forms(kind: str) -> tuple[PaperForm, ...]:
    """Rows of the F table (RAS, 188 rows) or the H table (CVIU, 108 rows)."""
    name = {"F": "paper_F_forms.csv", "H": "paper_H_forms.csv"}[kind]
    text = resources.files("motionforms.catalog").joinpath("reference", name).read_text("utf-8")
    rows = []
    for r in csv.DictReader(text.splitlines()):
        readable = (r.get("readable") or "yes").strip() or "yes"
        pattern = None
        if r["pattern"].strip() and readable != "no":
            try:
                pattern = parse_pattern(r["pattern"])
            except ValueError:
                pattern, readable = None, "no"
        rows.append(
            PaperForm(
                kind=kind,
                id=int(r["id"]),
                p=_int(r["p"]),
                pattern=pattern,
                cases=(r.get("example") or r.get("cases") or "").strip(),
                n=_int(r["n"]),
                readable=readable,
                note=(r.get("note") or "").strip(),
            )
        )
    return tuple(rows)
