"""Compare the catalog with the papers' form tables; writes docs/catalog-vs-paper.md's data.

    python bench/catalog_vs_paper.py [--markdown docs/catalog-vs-paper.data.md]

Prints a JSON summary; with --markdown also writes the tables (reproduced rows, misses, new
forms, how each table's own generating cases fall under each reading of the labels).
"""

from __future__ import annotations

import argparse
import collections
import json

from motionforms import catalog
from motionforms.cases import LabelError, complete, counts, parse_set
from motionforms.catalog.paper import paper_forms
from motionforms.derivation import derive, pattern_tokens, semantics

PAPER_COUNTS = {
    "intrinsic": 117,
    "extrinsic": 21709,
    "total": 2539953,
    "fundamental": 72252,
    "homographic": {
        "orthographic": 351,
        "para-perspective": 18360,
        "perspective": 2619,
        "total": 21330,
    },
}


def tokens(p):
    return " ".join(pattern_tokens(p)) if p else "-"


def row_cases(text: str) -> list | None:
    """The cases a table row prints (None when its text does not parse)."""
    try:
        return [complete(c) for c in parse_set(text.replace("+", "⊕"))]
    except (LabelError, ValueError, KeyError):
        return None


def derived_patterns(kind, cases, reading):
    sems = [semantics(c, kind, reading) for c in cases]
    ds, _ = derive(sems, symbolic=False)
    return [d.patterns for d in ds]


def compare(kind: str) -> dict:
    by_number = {f.number: f for f in catalog.forms(kind)}
    by_pattern = {f.codes: f for f in catalog.forms(kind)}
    rows = paper_forms(kind)
    out = {"rows": len(rows), "reproduced": [], "missing": [], "unreadable": [], "renumbered": []}
    seen = {}
    for r in rows:
        if r.pattern is None:
            out["unreadable"].append(r.id)
            continue
        if r.pattern in seen:
            f = by_number.get(r.id)
            out["renumbered"].append(
                {"id": r.id, "duplicate_of": seen[r.pattern], "form": f.id if f else None,
                 "pattern": " ".join(f.pattern) if f else None}
            )  # fmt: skip
            continue
        seen[r.pattern] = r.id
        f = by_number.get(r.id)
        if f is not None and f.codes == r.pattern:
            out["reproduced"].append(r.id)
        else:
            out["missing"].append({"id": r.id, "pattern": tokens(r.pattern), "cases": r.cases})
    # the rows' own cases under both readings
    reading_stats = collections.Counter()
    per_row = []
    for r in rows:
        cs = row_cases(r.cases)
        if cs is None or r.pattern is None:
            reading_stats["rows not parsed"] += 1
            continue
        kinds_ok = [c for c in cs if (kind == "H") == (c["T"] == 1 or c["p"] != 3)]
        res = {}
        for reading in ("printed", "paper"):
            pats = derived_patterns(kind, kinds_ok, reading)
            res[reading] = sum(1 for p in pats if r.pattern in p)
        n = len(kinds_ok)
        reading_stats["rows"] += 1
        reading_stats["cases"] += n
        for reading in ("printed", "paper"):
            reading_stats[f"cases matching ({reading})"] += res[reading]
            if n and res[reading] == n:
                reading_stats[f"rows with all cases matching ({reading})"] += 1
        per_row.append({"id": r.id, "cases": n, **res})
    out["reading"] = dict(reading_stats)
    out["per_row"] = per_row
    # forms the papers lack
    paper_patterns = {r.pattern for r in rows if r.pattern is not None}
    new = [f for f in catalog.forms(kind) if f.codes not in paper_patterns and f.paper_id is None]
    out["new"] = [
        {"id": f.id, "pattern": " ".join(f.pattern), "dof": f.dof, "cases": f.case_count,
         "paper_cases": f.paper_case_count, "example": (f.cases or f.paper_cases).split(" ⊕ ")[0]}
        for f in new
    ]  # fmt: skip
    out["forms"] = len(by_pattern)
    return out


def markdown(res: dict) -> str:
    lines = []
    for kind, r in res["tables"].items():
        lines.append(f"### {kind} table: reproduced rows\n")
        lines.append(", ".join(f"{kind}{i}" for i in r["reproduced"]) + "\n")
        lines.append(f"### {kind} table: rows not reproduced\n")
        lines.append("| row | printed pattern | printed cases |\n|---|---|---|")
        for m in r["missing"]:
            lines.append(f"| {kind}{m['id']} | `{m['pattern']}` | `{m['cases'][:90]}` |")
        if r["unreadable"]:
            lines.append(f"\nUnreadable rows: {', '.join(f'{kind}{i}' for i in r['unreadable'])}\n")
        lines.append(f"\n### {kind} table: the rows' own cases under each reading\n")
        lines.append(
            "| row | cases | matching as printed | matching, papers' reading |\n|---|---|---|---|"
        )
        for p in r["per_row"]:
            if p["printed"] != p["cases"] or p["paper"] != p["cases"]:
                lines.append(f"| {kind}{p['id']} | {p['cases']} | {p['printed']} | {p['paper']} |")
        lines.append(f"\n### {kind} forms the papers lack ({len(r['new'])})\n")
        lines.append("| form | pattern | dof | cases (printed) | cases (papers' reading) | e.g. |")
        lines.append("|---|---|---|---|---|---|")
        for f in r["new"]:
            lines.append(
                f"| {f['id']} | `{f['pattern']}` | {f['dof']} | {f['cases']} | {f['paper_cases']} "
                f"| `{f['example'][:60]}` |"
            )
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--markdown", help="write the detailed tables to this file")
    args = ap.parse_args()
    ours = counts()
    res = {
        "counts": {
            k: {"paper": v, "ours": ours[k], "equal": v == ours[k]} for k, v in PAPER_COUNTS.items()
        },
        "tables": {k: compare(k) for k in ("F", "H")},
    }
    summary = {
        "counts_equal": all(v["equal"] for v in res["counts"].values()),
        **{
            kind: {
                "rows": t["rows"],
                "reproduced": len(t["reproduced"]),
                "missing": [m["id"] for m in t["missing"]],
                "unreadable": len(t["unreadable"]),
                "renumbered": t["renumbered"],
                "new_forms": len(t["new"]),
                "catalog_forms": t["forms"],
                "reading": t["reading"],
            }
            for kind, t in res["tables"].items()
        },
    }
    print(json.dumps(summary, indent=1))
    if args.markdown:
        with open(args.markdown, "w") as fh:
            fh.write(markdown(res))


if __name__ == "__main__":
    main()
