"""Text output of the commands: tables, values with standard errors, matrices, JSON."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Sequence


def _print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2, ensure_ascii=False)
    sys.stdout.write("\n")


def _table(rows: list[list[str]], header: list[str]) -> str:
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
    line = lambda r: "  ".join(str(x).ljust(w) for x, w in zip(r, widths)).rstrip()  # noqa: E731
    return "\n".join([line(header), line(["-" * w for w in widths])] + [line(r) for r in rows])


#: The physical parameters in the order and the units printed.
_PHYSICAL = [
    ("rotation_angle_deg", "rotation angle", "°"),
    ("rotation_axis", "rotation axis", ""),
    ("translation_direction", "translation direction", ""),
    ("focal_px", "focal", " px"),
    ("focal_1_px", "focal, first view", " px"),
    ("focal_2_px", "focal, second view", " px"),
    ("focal_ratio", "focal ratio (second / first)", ""),
    ("principal_point_px", "principal point", " px"),
    ("principal_point_1_px", "principal point, first view", " px"),
    ("principal_point_2_px", "principal point, second view", " px"),
]


def _two(x: float) -> str:
    """x to two significant digits, without an exponent where it is not tiny or huge."""
    return f"{float(f'{x:.2g}'):g}"


def _value_text(v, std, unit: str, std_centre=None) -> str:
    """A value with its standard error, and the error with the assumed principal point's
    share (``std_centre``) where there is one."""

    def largest(s):
        if isinstance(s, list):
            return None if any(x is None for x in s) else max(s)
        return s

    vector = isinstance(v, list)
    if (all(x is None for x in v) if vector else v is None) or largest(std) is None:
        if std_centre is not None:
            return "not determined (the principal point's uncertainty leaves it open)"
        if not vector:
            return "not determined by the data"
    if vector:
        vals = ", ".join("not determined" if x is None else f"{x:.4g}" for x in v)
        s = largest(std)
        text = f"({vals})" + ("" if s is None else f" ± {_two(s)}") + unit
    else:
        s = std
        text = f"{v:.6g} ± {_two(s)}{unit}"
    c = largest(std_centre)
    if c and s is not None:  # a value the case fixes has no share of it
        text += f" (± {_two(math.hypot(s, c))} with the principal point's uncertainty)"
    return text


def _parameters_text(p: dict) -> str:
    """The backtracked case and its physical parameters, one per line."""
    if not p:
        return ""
    if p.get("case") is None:
        return f"case: none recovered ({p.get('reason', '')})"
    lines = [f"case: {p['case']}: {p.get('case_description', '')}"]
    for alt in p.get("equally_explained_by", []):
        lines.append(f"  the matches cannot tell it from {alt['case']} ({alt['differs']}; "
                     f"criterion {alt['criterion_gap']:+.2f})")  # fmt: skip
    shown = set()
    for key, name, unit in _PHYSICAL:
        if isinstance(p.get(key), dict):
            q = p[key]
            text = _value_text(q["value"], q["std"], unit, q.get("std_centre"))
            lines.append(f"  {name}: {text}")
            shown.add(key)
    for key, v in p.items():  # any other physical parameter (e.g. skew)
        if key not in shown and isinstance(v, dict) and "value" in v and key != "raw":
            lines.append(f"  {key}: {_value_text(v['value'], v['std'], '', v.get('std_centre'))}")
    assumed = p.get("assumed", {})
    if "focal_px" in assumed:
        lines.append(f"  assumed, not given: focal {assumed['focal_px']:.6g} px")
    if "principal_point_px" in assumed:
        cx, cy = assumed["principal_point_px"]
        lines.append(f"  assumed, not given: principal point ({cx:.6g}, {cy:.6g}) px")
    return "\n".join(lines)


def _matrix_text(entries: Sequence[str]) -> str:
    rows = [entries[i * 3 : i * 3 + 3] for i in range(3)]
    w = max(len(e) for e in entries)
    return "\n".join("  [ " + "  ".join(e.rjust(w) for e in r) + " ]" for r in rows)


# ------------------------------------------------------------------------------- catalog
