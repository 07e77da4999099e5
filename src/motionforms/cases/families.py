"""The atomic cases of the papers: Table 1 (projection, intrinsics) and Table 2 (displacement).

Each family is named by the letter the papers use; each atomic case by that letter and a number
(``g1``, ``u17``). The data below is the single source of truth for labels, descriptions and the
constraints the derivation substitutes.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "Atom",
    "Family",
    "FAMILIES",
    "FAMILY_ORDER",
    "family",
    "atom",
    "axis_spec",
    "translation_spec",
]


@dataclass(frozen=True)
class Atom:
    """One atomic case: a family letter, a number, its constraint and its meaning."""

    family: str
    number: int
    constraint: str
    meaning: str
    extension: bool = False  # not printed in the papers' tables (our documented reading)

    @property
    def label(self) -> str:
        return f"{self.family}{self.number}"


@dataclass(frozen=True)
class Family:
    letter: str
    name: str
    atoms: tuple[Atom, ...]

    def atom(self, number: int) -> Atom:
        for a in self.atoms:
            if a.number == number:
                return a
        raise KeyError(f"{self.letter}{number}")

    @property
    def numbers(self) -> tuple[int, ...]:
        return tuple(a.number for a in self.atoms)


def _fam(letter: str, name: str, rows: list[tuple]) -> Family:
    return Family(letter, name, tuple(Atom(letter, *row) for row in rows))


_AXES = ["x", "y", "z"]


def _u_rows() -> list[tuple]:
    """Table 2, rotation axis u: four blocks per normalised component (y, z, x order as printed)."""
    rows = []
    n = 1
    for k, sign in [(1, 1), (1, -1), (2, 1), (2, -1), (0, 1), (0, -1)]:
        i, j = [m for m in (0, 1, 2) if m != k]
        s = "" if sign > 0 else "-"
        a, b = _AXES[i], _AXES[j]
        rows.append((n, f"u{i} = u{j} = 0, u{k} = {s}1", f"axis along the {_AXES[k]}-axis"))
        rows.append((n + 1, f"u{i} = 0, u{k} = {s}1", f"axis orthogonal to the {a}-axis"))
        rows.append((n + 2, f"u{j} = 0, u{k} = {s}1", f"axis orthogonal to the {b}-axis"))
        rows.append((n + 3, f"u{k} = {s}1", "general axis"))
        n += 4
    return rows


def _t_rows() -> list[tuple]:
    rows = []
    n = 1
    for k in (0, 1, 2):
        i, j = [m for m in (0, 1, 2) if m != k]
        a, b = _AXES[i], _AXES[j]
        rows.append((n, f"t{i} = t{j} = 0, t{k} = 1", f"translation along the {_AXES[k]}-axis"))
        rows.append((n + 1, f"t{i} = 0, t{k} = 1", f"translation orthogonal to the {a}-axis"))
        rows.append((n + 2, f"t{j} = 0, t{k} = 1", f"translation orthogonal to the {b}-axis"))
        rows.append((n + 3, f"t{k} = 1", "general translation"))
        n += 4
    return rows


FAMILIES: dict[str, Family] = {
    f.letter: f
    for f in [
        _fam(
            "p",
            "projection",
            [
                (1, "lambda = 0, mu = 0", "orthographic projection"),
                (2, "lambda = 1, mu = 0", "para-perspective projection"),
                (3, "lambda = 1, mu = 1", "perspective projection"),
            ],
        ),
        _fam(
            "g",
            "skew gamma",
            [
                (1, "gamma = 0", "zero skew"),
                (2, "gamma = gamma0", "constant skew"),
                (3, "gamma = gamma(tau)", "free skew"),
            ],
        ),
        _fam(
            "f",
            "vertical scale alpha_v",
            [
                (1, "alpha_v = 1", "focal known"),
                (2, "alpha_v = f0", "constant focal"),
                (3, "alpha_v = alpha_v(tau)", "free focal"),
            ],
        ),
        _fam(
            "s",
            "aspect alpha_u / alpha_v",
            [
                (1, "alpha_u = alpha_v", "unit aspect"),
                (2, "alpha_u = alpha_u(tau)", "free alpha_u"),
                (3, "alpha_u = k alpha_v, k constant", "constant unknown aspect", True),
            ],
        ),
        _fam(
            "b",
            "para-perspective beta_v",
            [
                (1, "beta_v = 0", "beta_v null"),
                (2, "beta_v = beta0", "beta_v constant"),
                (3, "beta_v = beta_v(tau)", "beta_v free"),
            ],
        ),
        _fam(
            "B",
            "para-perspective beta_u",
            [
                (1, "beta_u = beta_v", "beta_u equal to beta_v"),
                (2, "beta_u = k beta_v, k constant", "beta_u / beta_v constant"),
                (3, "beta_u = beta_u(tau)", "beta_u free"),
            ],
        ),
        _fam(
            "c",
            "principal point",
            [
                (1, "u0 = v0 = 0", "principal point known"),
                (2, "u0 = u00, v0 = v00", "constant principal point"),
                (3, "u0 = u0(tau), v0 = v0(tau)", "free principal point"),
            ],
        ),
        _fam(
            "R",
            "rotation model",
            [
                (1, "R = I", "no rotation"),
                (2, "R = I + [r]x", "first-order rotation"),
                (3, "R = I + [r]x + [r]x^2 / 2", "second-order rotation"),
                (4, "R = I + ([r]x + [r]x^2 / 2) / (1 + r'r / 4)", "general rotation"),
            ],
        ),
        _fam("r", "rotation vector", [(1, "r = 2 tan(theta / 2) u / |u|", "rotation vector")]),
        _fam(
            "a",
            "rotation angle",
            [(1, "theta = pi / 2", "quarter turn"), (2, "theta free", "free angle")],
        ),
        _fam("u", "rotation axis", _u_rows()),
        _fam(
            "W",
            "axis and known direction",
            [
                (1, "r . r_ = 0", "axis orthogonal to a known direction"),
                (2, "r ^ r_ = 0", "axis parallel to a known direction"),
                (3, "", "no relation to a known direction"),
            ],
        ),
        _fam(
            "T",
            "translation model",
            [(1, "t = 0", "no translation"), (2, "t = [t0 t1 t2]", "translation")],
        ),
        _fam("t", "translation direction", _t_rows()),
        _fam(
            "D",
            "translation and known direction",
            [
                (1, "t . t_ = 0", "translation orthogonal to a known direction"),
                (2, "t ^ t_ = 0", "translation parallel to a known direction"),
                (3, "", "no relation to a known direction"),
            ],
        ),
        _fam(
            "Z",
            "translation and axis",
            [
                (1, "t . u = 0", "translation orthogonal to the rotation axis"),
                (2, "t ^ u = 0", "screw displacement (translation along the axis)"),
                (3, "", "no relation between translation and axis"),
            ],
        ),
    ]
}

#: Canonical family order, as in section 3.3 of the CVIU paper.
FAMILY_ORDER: tuple[str, ...] = tuple("pgfsbBcRrauWTtDZ")
assert set(FAMILY_ORDER) == set(FAMILIES)


def axis_spec(n: int) -> tuple[int, int, tuple[int, ...]]:
    """u-n as (normalised component, its sign, components fixed to 0), read off Table 2."""
    k, sign = [(1, 1), (1, -1), (2, 1), (2, -1), (0, 1), (0, -1)][(n - 1) // 4]
    i, j = [m for m in (0, 1, 2) if m != k]
    zeros = [(i, j), (i,), (j,), ()][(n - 1) % 4]
    return k, sign, zeros


def translation_spec(n: int) -> tuple[int, tuple[int, ...]]:
    """t-n as (component fixed to 1, components fixed to 0), read off Table 2."""
    k = (n - 1) // 4
    i, j = [m for m in (0, 1, 2) if m != k]
    zeros = [(i, j), (i,), (j,), ()][(n - 1) % 4]
    return k, zeros


def family(letter: str) -> Family:
    return FAMILIES[letter]


def atom(letter: str, number: int) -> Atom:
    return FAMILIES[letter].atom(number)
