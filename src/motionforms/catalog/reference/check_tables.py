#!/usr/bin/env python3
"""Check the transcribed form tables of Lingrand (2002) against the pattern rules.

Standalone, standard library only.  Usage::

    python check_tables.py [DIR]

DIR defaults to the directory of this script and must contain
``paper_F_forms.csv`` (188 rows) and ``paper_H_forms.csv`` (108 rows).

Rules checked for every row (H rows marked ``readable=no`` are skipped):

* ids are exactly 1..N, each once, and N is 188 (F) or 108 (H);
* ``pattern`` has 9 tokens, each ``0``, ``xk`` or ``-xk`` with k in 1..9;
* a token at position j (1-based) refers to k <= j;
* k == j introduces a new parameter and must be positive;
* k < j must refer to a parameter already introduced;
* ``p`` equals the number of distinct parameters.

Warnings (reported, not counted as violations): duplicate patterns, rows out
of the table's sort order (by p, then entry by entry with -x < 0 < x), and
n fields that are neither blank nor a non-negative integer.

Exit status: 0 when there are no violations, 1 otherwise.
"""

import csv
import os
import re
import sys

TOKEN = re.compile(r"(-?)x([1-9])")
EXPECTED = {
    "paper_F_forms.csv": (188, ["id", "p", "pattern", "example", "n", "n_cviu", "note"]),
    "paper_H_forms.csv": (108, ["id", "p", "pattern", "cases", "n", "readable", "note"]),
}
READABLE = {"yes", "partial", "no"}


def pattern_errors(pattern, p):
    """Return a list of rule violations for one 9-token pattern."""
    tokens = pattern.split(" ")
    if len(tokens) != 9:
        return ["expected 9 tokens, got %d" % len(tokens)]
    errors = []
    introduced = set()
    for j, tok in enumerate(tokens, 1):
        if tok == "0":
            continue
        m = TOKEN.fullmatch(tok)
        if not m:
            errors.append("position %d: bad token %r" % (j, tok))
            continue
        neg, k = m.group(1) == "-", int(m.group(2))
        if k > j:
            errors.append("position %d: x%d refers forward" % (j, k))
        elif k == j:
            if neg:
                errors.append("position %d: new parameter x%d must be positive" % (j, k))
            introduced.add(k)
        elif k not in introduced:
            errors.append("position %d: x%d was never introduced" % (j, k))
    try:
        p_val = int(p)
    except ValueError:
        errors.append("p is not an integer: %r" % p)
    else:
        if p_val != len(introduced):
            errors.append("p=%d but %d distinct parameters" % (p_val, len(introduced)))
    return errors


def sort_key(pattern):
    key = []
    for tok in pattern.split(" "):
        if tok == "0":
            key.append((1, 0))
        else:
            key.append((0 if tok.startswith("-") else 2, int(tok.lstrip("-x"))))
    return key


def check_file(path, n_rows, header):
    violations, warnings = [], []
    name = os.path.basename(path)
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        got_header = next(reader, None)
        if got_header != header:
            violations.append("%s: header %r, expected %r" % (name, got_header, header))
            return violations, warnings
        rows = [dict(zip(header, r)) for r in reader]
    ids = []
    for r in rows:
        try:
            ids.append(int(r["id"]))
        except ValueError:
            violations.append("%s: bad id %r" % (name, r["id"]))
    if sorted(ids) != list(range(1, n_rows + 1)):
        missing = sorted(set(range(1, n_rows + 1)) - set(ids))
        extra = sorted(i for i in set(ids) if ids.count(i) > 1 or not 1 <= i <= n_rows)
        violations.append("%s: ids not exactly 1..%d (missing %s, duplicated/out of range %s)"
                          % (name, n_rows, missing, extra))
    checked = []
    for r in rows:
        rid = r["id"]
        if "readable" in r:
            if r["readable"] not in READABLE:
                violations.append("%s row %s: readable=%r not in %s" % (name, rid, r["readable"], sorted(READABLE)))
            if r["readable"] == "no":
                continue
        for e in pattern_errors(r["pattern"], r["p"]):
            violations.append("%s row %s: %s  [%s]" % (name, rid, e, r["pattern"]))
        if r["n"] and not r["n"].isdigit():
            warnings.append("%s row %s: n=%r is not an integer" % (name, rid, r["n"]))
        checked.append(r)
    seen = {}
    for r in checked:
        seen.setdefault(r["pattern"], []).append(r["id"])
    for pat, where in seen.items():
        if len(where) > 1:
            warnings.append("%s: rows %s share the pattern %s" % (name, ", ".join(where), pat))
    ordered = sorted(checked, key=lambda r: int(r["id"]))
    for a, b in zip(ordered, ordered[1:]):
        try:
            ka = (int(a["p"]), sort_key(a["pattern"]))
            kb = (int(b["p"]), sort_key(b["pattern"]))
        except ValueError:
            continue
        if ka >= kb:
            warnings.append("%s: rows %s and %s are not in table order" % (name, a["id"], b["id"]))
    return violations, warnings


def main(argv):
    base = argv[1] if len(argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    all_v, all_w = [], []
    for fname, (n_rows, header) in EXPECTED.items():
        v, w = check_file(os.path.join(base, fname), n_rows, header)
        all_v += v
        all_w += w
        print("%s: %d violation(s), %d warning(s)" % (fname, len(v), len(w)))
    for line in all_v:
        print("VIOLATION " + line)
    for line in all_w:
        print("warning   " + line)
    return 1 if all_v else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
