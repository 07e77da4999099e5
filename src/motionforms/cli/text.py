"""Text output of the commands: tables, values with standard errors, matrices, JSON."""

from __future__ import annotations

import json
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


def _value_text(v, std, unit: str) -> str:
    def one(x, s):
        if s is None or x is None:
            return "not determined by the data"
        return f"{x:.6g} ± {s:.2g}{unit}"

    if isinstance(v, list):
        vals = ", ".join("not determined" if x is None else f"{x:.4g}" for x in v)
        stds = None if std is None or any(s is None for s in std) else max(std)
        return f"({vals})" + ("" if stds is None else f" ± {stds:.2g}") + unit
    return one(v, std)


def _parameters_text(p: dict) -> str:
    """The backtracked case and its physical parameters, one per line."""
    if not p:
        return ""
    if p.get("case") is None:
        return f"case: none recovered ({p.get('reason', '')})"
    lines = [f"case: {p['case']}: {p.get('case_description', '')}"]
    shown = set()
    for key, name, unit in _PHYSICAL:
        if isinstance(p.get(key), dict):
            lines.append(f"  {name}: {_value_text(p[key]['value'], p[key]['std'], unit)}")
            shown.add(key)
    for key, v in p.items():  # any other physical parameter (e.g. skew)
        if key not in shown and isinstance(v, dict) and "value" in v and key != "raw":
            lines.append(f"  {key}: {_value_text(v['value'], v['std'], '')}")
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
