"""Plain-language descriptions of cases and of what a set of cases has in common."""

from __future__ import annotations

from .families import FAMILY_ORDER, axis_spec, translation_spec
from .labels import Case, CaseSet

__all__ = ["describe", "describe_common"]

_AXIS_NAME = ["x-axis", "y-axis", "optical axis (z)"]


def _axis(n: int) -> str:
    k, _, zeros = axis_spec(n)
    if len(zeros) == 2:
        return f"about the {_AXIS_NAME[k]}"
    if len(zeros) == 1:
        return f"about an axis orthogonal to the {_AXIS_NAME[zeros[0]]}"
    return "about a general axis"


def _common_axis(us: set[int]) -> str:
    """What several axis families share: along one axis, or orthogonal to one."""
    specs = [axis_spec(n) for n in us]
    if not specs:
        return ""
    along = {k for k, _, z in specs if len(z) == 2}
    if len(along) == 1 and all(len(z) == 2 for _, _, z in specs):
        return f"about the {_AXIS_NAME[next(iter(along))]}"
    # the component every axis has zero (along-axis families have two)
    common = set.intersection(*({*z} for _, _, z in specs))
    if common:
        return f"about an axis orthogonal to the {_AXIS_NAME[min(common)]}"
    return ""


def _translation(n: int) -> str:
    k, zeros = translation_spec(n)
    if len(zeros) == 2:
        return f"translation along the {_AXIS_NAME[k]}"
    if len(zeros) == 1:
        return f"translation orthogonal to the {_AXIS_NAME[zeros[0]]}"
    return "general translation"


def _one(values: dict, letter: str):
    """The family's value when it is the same in every case, else None."""
    s = values.get(letter)
    return next(iter(s)) if s is not None and len(s) == 1 else None


def _phrases(values: dict[str, set[int]], reading: str, kind: str | None) -> list[str]:
    one = lambda f: _one(values, f)  # noqa: E731
    out = []
    p = one("p")
    if p:
        out.append(["orthographic", "para-perspective", "perspective"][p - 1] + " projection")
    if one("g"):
        out.append(["zero skew", "constant skew", "free skew"][one("g") - 1])
    s = one("s")
    if s:
        if reading == "paper" and kind == "H" and s == 1:
            out.append("alpha_u = 1")
        else:
            out.append(["unit aspect", "free alpha_u", "constant unknown aspect"][s - 1])
    if one("f"):
        out.append(["focal known", "constant focal", "free focal"][one("f") - 1])
    if p == 2:
        if one("b"):
            out.append(["beta_v null", "beta_v constant", "beta_v free"][one("b") - 1])
        if one("B"):
            out.append(["beta_u = beta_v", "beta_u / beta_v constant", "beta_u free"][one("B") - 1])
    if one("c"):
        out.append(
            ["principal point known", "constant principal point", "free principal point"][
                one("c") - 1
            ]
        )
    R, a, u = one("R"), one("a"), one("u")
    rotating = values.get("R") is not None and 1 not in values["R"]
    if R == 1:
        out.append("no rotation")
    elif rotating:
        if a == 1:
            order = "quarter-turn rotation"
            if reading == "paper" and kind == "H":
                order += " (inexact)"
        elif R in (2, 3, 4):
            order = ["first-order rotation", "second-order rotation", "rotation"][R - 2]
        else:
            order = "rotation"
        out.append(f"{order} {_axis(u) if u else _common_axis(values.get('u', set()))}".rstrip())
        W = one("W")
        if W == 2 and p == 2:
            out.append("axis along the gaze direction")
        elif W in (1, 2):
            out.append(f"axis {['orthogonal to', 'along'][W - 1]} a known direction")
    T, t = one("T"), one("t")
    if T == 1:
        out.append("no translation")
    elif T == 2:
        out.append(_translation(t) if t else "translation")
        D = one("D")
        if D in (1, 2) and p != 2:
            out.append(f"translation {['orthogonal to', 'along'][D - 1]} a known direction")
        z = one("Z")
        if z and reading == "paper":
            z = {1: 2, 2: 3, 3: 3}[z]
        if rotating and z == 1:
            out.append("translation orthogonal to the rotation axis")
        elif rotating and z == 2:
            out.append("screw motion (translation along the axis)")
    return out


def describe(case: Case, reading: str = "printed", kind: str | None = None) -> str:
    """e.g. ``perspective projection; zero skew; unit aspect; focal known; ...; no translation``.

    ``reading="paper"`` describes the H table's meaning of s1 (alpha_u = 1) and of the
    quarter turn, and the F table's shifted Z labels (see :mod:`motionforms.derivation.semantics`).
    """
    if reading == "paper" and kind == "H":
        from ..derivation.semantics import H_PAPER_AXIS, H_PAPER_TRANSLATION

        case = case.replace(
            u=H_PAPER_AXIS.get(case["u"], case["u"]),
            t=H_PAPER_TRANSLATION.get(case["t"], case["t"]),
        )
    values = {f: {v} for f, v in case.as_dict().items()}
    return "; ".join(_phrases(values, reading, kind))


def describe_common(cases: CaseSet, reading: str = "printed", kind: str | None = None) -> str:
    """What every case of a set has in common, in words (families that vary are left out).

    ``reading="paper"`` reads the H table's exchanged axis and translation labels as
    :func:`describe` does (u2 is then an axis orthogonal to the z-axis, not to the x-axis)."""
    mapping: dict[str, dict[int, int]] = {}
    if reading == "paper" and kind == "H":
        from ..derivation.semantics import H_PAPER_AXIS, H_PAPER_TRANSLATION

        mapping = {"u": H_PAPER_AXIS, "t": H_PAPER_TRANSLATION}
    values: dict[str, set[int]] = {}
    for term in cases.terms:
        for f, s in zip(FAMILY_ORDER, term):
            if s is not None:
                m = mapping.get(f, {})
                values.setdefault(f, set()).update(m.get(v, v) for v in s)
    return "; ".join(_phrases(values, reading, kind))
