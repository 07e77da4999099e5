"""Plain-language descriptions of cases."""

from __future__ import annotations

from .families import axis_spec, translation_spec
from .labels import Case

__all__ = ["describe"]

_AXIS_NAME = ["x-axis", "y-axis", "optical axis (z)"]


def _axis(n: int) -> str:
    k, _, zeros = axis_spec(n)
    if len(zeros) == 2:
        return f"about the {_AXIS_NAME[k]}"
    if len(zeros) == 1:
        return f"about an axis orthogonal to the {_AXIS_NAME[zeros[0]]}"
    return "about a general axis"


def _translation(n: int) -> str:
    k, zeros = translation_spec(n)
    if len(zeros) == 2:
        return f"translation along the {_AXIS_NAME[k]}"
    if len(zeros) == 1:
        return f"translation orthogonal to the {_AXIS_NAME[zeros[0]]}"
    return "general translation"


def describe(case: Case, reading: str = "printed", kind: str | None = None) -> str:
    """e.g. ``perspective; zero skew; unit aspect; focal known; ...; no translation``.

    ``reading="paper"`` describes the H table's meaning of s1 (alpha_u = 1) and of the
    quarter turn, and the F table's shifted Z labels (see :mod:`motionforms.derivation.semantics`).
    """
    g = case.as_dict()
    p = g.get("p", 3)
    parts = [["orthographic", "para-perspective", "perspective"][p - 1] + " projection"]
    parts.append(["zero skew", "constant skew", "free skew"][g["g"] - 1])
    s = g.get("s", 1)
    if reading == "paper" and kind == "H" and s == 1:
        parts.append("alpha_u = 1")
    else:
        parts.append(["unit aspect", "free alpha_u", "constant unknown aspect"][s - 1])
    parts.append(["focal known", "constant focal", "free focal"][g["f"] - 1])
    if p == 2:
        parts.append(["beta_v null", "beta_v constant", "beta_v free"][g.get("b", 1) - 1])
        parts.append(
            ["beta_u = beta_v", "beta_u / beta_v constant", "beta_u free"][g.get("B", 1) - 1]
        )
    parts.append(
        ["principal point known", "constant principal point", "free principal point"][g["c"] - 1]
    )
    R = g["R"]
    if R == 1:
        parts.append("no rotation")
    else:
        order = ["first-order rotation", "second-order rotation", "rotation"][R - 2]
        if g.get("a", 2) == 1:
            order = "quarter-turn rotation" + (
                " (inexact)" if reading == "paper" and kind == "H" else ""
            )
        parts.append(f"{order} {_axis(g['u'])}")
        if p == 2 and g.get("W") == 2:
            parts.append("axis along the gaze direction")
        elif g.get("W") in (1, 2):
            parts.append(
                ["axis orthogonal to a known direction", "axis along a known direction"][g["W"] - 1]
            )
    if g.get("T", 1) == 1:
        parts.append("no translation")
    else:
        parts.append(_translation(g["t"]))
        if g.get("D") in (1, 2) and p != 2:
            parts.append(
                [
                    "translation orthogonal to a known direction",
                    "translation along a known direction",
                ][g["D"] - 1]
            )
        z = g.get("Z", 3)
        if reading == "paper" and kind == "F":
            z = {1: 2, 2: 3, 3: 3}[z]
        if R != 1 and z == 1:
            parts.append("translation orthogonal to the rotation axis")
        elif R != 1 and z == 2:
            parts.append("screw motion (translation along the axis)")
    return "; ".join(parts)
