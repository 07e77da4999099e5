"""What a case label means for the derivation, under the printed tables or the papers' reading.

``printed`` follows Tables 1-2 as printed. ``paper`` follows what the papers' own tables turn
out to have used (verified against their example rows; docs/catalog-vs-paper.md):

* H table (CVIU Appendix A): s1 is alpha_u = 1 (not alpha_u = alpha_v), and the quarter turn a1
  is not exact: r = 2u but the Rodrigues denominator 1 + r'r/4 stays a free parameter.
* H table, also: u2 / u3, u6 / u7 and t6 / t7 are exchanged (axis orthogonal to x read as
  orthogonal to z and back; likewise the translation with t1 = 1).
* both tables: the Z label is shifted: Z1 is the screw (t parallel to u) and Z2 no relation;
  t orthogonal to u does not occur.

Two labels with the same :class:`Semantics` have the same matrix, so the derivation works on
semantics and the catalog maps labels onto them.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..cases.labels import Case

__all__ = ["Semantics", "Intrinsics", "Displacement", "READINGS", "semantics", "kind_of"]

READINGS = ("printed", "paper")


@dataclass(frozen=True, order=True)
class Intrinsics:
    """How the camera is modelled in both frames."""

    p: int  # 1 orthographic, 2 para-perspective, 3 perspective
    g: int  # skew: 1 null, 2 constant, 3 free
    f: int  # alpha_v: 1 known (=1), 2 constant, 3 free
    s: str  # alpha_u: "equal" (= alpha_v), "free", "ratio" (= k alpha_v), "one" (= 1)
    b: int  # beta_v (p2 only): 1 null, 2 constant, 3 free
    B: int  # beta_u (p2 only): 1 = beta_v, 2 = k beta_v, 3 free
    c: int  # principal point: 1 known (origin), 2 constant, 3 free


@dataclass(frozen=True, order=True)
class Displacement:
    """The rigid motion: rotation model, angle, axis family, translation family, relation."""

    R: int  # 1 none, 2 first order, 3 second order, 4 exact (Rodrigues)
    a: str  # "free", "quarter" (exact pi/2), "quarter-inexact" (the H table's)
    u: int  # axis family u1-u24 (irrelevant for R1)
    t: int  # translation family t1-t12, 0 for no translation
    Z: str  # "none", "perpendicular" (t . u = 0), "screw" (t ^ u = 0)


@dataclass(frozen=True, order=True)
class Semantics:
    kind: str  # "H" or "F"
    intrinsics: Intrinsics
    displacement: Displacement


def kind_of(case: Case) -> str | None:
    """H for the homographic sets of Appendix C, F for the fundamental ones, else None."""
    from ..cases.enumeration import F_CASES, H_CASES

    if case in H_CASES:
        return "H"
    if case in F_CASES:
        return "F"
    return None


_S_PRINTED = {1: "equal", 2: "free", 3: "ratio"}
_Z_PRINTED = {1: "perpendicular", 2: "screw", 3: "none"}
_Z_PAPER = {1: "screw", 2: "none", 3: "none"}
#: The H table's exchanged axis and translation labels (found by deriving its listed cases).
H_PAPER_AXIS = {2: 3, 3: 2, 6: 7, 7: 6}
H_PAPER_TRANSLATION = {6: 7, 7: 6}


def semantics(case: Case, kind: str, reading: str = "printed") -> Semantics:
    """The derivation's view of a complete case (see :func:`motionforms.cases.labels.complete`)."""
    if reading not in READINGS:
        raise ValueError(f"unknown reading {reading!r}; choose from {READINGS}")
    s = _S_PRINTED[case["s"]]
    a = "quarter" if case["a"] == 1 else "free"
    Z = _Z_PRINTED[case["Z"]]
    if reading == "paper" and kind == "H":
        case = case.replace(
            u=H_PAPER_AXIS.get(case["u"], case["u"]),
            t=H_PAPER_TRANSLATION.get(case["t"], case["t"]),
        )
        if case["s"] == 1:
            s = "one"
        if a == "quarter":
            a = "quarter-inexact"
    if reading == "paper":
        Z = _Z_PAPER[case["Z"]]
    p = case["p"]
    para = p == 2
    intr = Intrinsics(
        p=p,
        g=case["g"],
        f=case["f"],
        s=s,
        b=case["b"] if para else 1,
        B=case["B"] if para else 1,
        c=case["c"],
    )
    rotation = case["R"]
    disp = Displacement(
        R=rotation,
        a=a if rotation == 4 else "free",
        u=case["u"] if rotation != 1 else 0,
        t=case["t"] if case["T"] == 2 else 0,
        Z=Z if (rotation != 1 and case["T"] == 2) else "none",
    )
    return Semantics(kind, intr, disp)
