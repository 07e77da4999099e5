"""H and F of a case, as exact expressions, written once for any field.

The same construction runs on symengine expressions (the symbolic derivation users see) and on
vectors of integers modulo a prime (exact evaluation at random points of the constraint variety,
used to find the form; see :mod:`motionforms.derivation.forms`). Constraints are solved by
substitution (section 3.2.4), so the remaining symbols are free and any point is on the variety.

Matrices are computed up to a non-zero factor (adjugates instead of inverses, denominators
cleared), which changes none of the zero / equal / opposite relations a form records:

* perspective H (t = 0): ``H = A2 R adj(A1)``;
* orthographic and para-perspective H: ``H = (A2 G)_{-3} adj((A1)_{-3})`` with the
  homogeneous displacement ``G = [[R, t], [0, 1]]`` and ``(.)_{-3}`` dropping the third column
  (sections 2.4-2.5);
* F (perspective): ``F = [A2 t]x A2 R A1^-1 ~ adj(A2)^T [t]x R adj(A1)``.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import sympy as sp

from ..cases.families import axis_spec, translation_spec
from .semantics import Displacement, Intrinsics, Semantics

__all__ = [
    "PRIME",
    "Incompatible",
    "ModularField",
    "SymbolicField",
    "build_matrix",
    "displacement_branches",
    "displacement_factor",
    "intrinsic_factors",
]

#: Prime modulus of the exact evaluation: below 2**30 so that sums of four products fit int64.
PRIME = 1073741789


class Incompatible(Exception):
    """The constraints of a case have no solution (e.g. t parallel to u with t0 = 1, u0 = 0)."""


# ------------------------------------------------------------------------------------ fields


class ModularField:
    """Exact arithmetic modulo :data:`PRIME`, vectorised over ``k`` random points."""

    def __init__(self, k: int = 4, seed: int = 20021) -> None:
        self.k = k
        self.seed = seed
        self._cache: dict[str, FpVec] = {}

    def sym(self, name: str) -> FpVec:
        v = self._cache.get(name)
        if v is None:
            # One deterministic stream per symbol name: the point does not depend on call order.
            h = int.from_bytes(name.encode(), "little") % (2**32)
            rng = np.random.default_rng([self.seed, h])
            v = FpVec(rng.integers(2, PRIME - 1, size=self.k, dtype=np.int64))
            self._cache[name] = v
        return v

    def const(self, n: int) -> FpVec:
        return FpVec(np.full(self.k, n % PRIME, dtype=np.int64))


class FpVec:
    __slots__ = ("v",)

    def __init__(self, v: np.ndarray) -> None:
        self.v = v

    @staticmethod
    def _coerce(x) -> np.ndarray:
        if isinstance(x, FpVec):
            return x.v
        return np.int64(int(x) % PRIME)

    def __add__(self, o):
        return FpVec((self.v + self._coerce(o)) % PRIME)

    __radd__ = __add__

    def __sub__(self, o):
        return FpVec((self.v - self._coerce(o)) % PRIME)

    def __rsub__(self, o):
        return FpVec((self._coerce(o) - self.v) % PRIME)

    def __mul__(self, o):
        return FpVec((self.v * self._coerce(o)) % PRIME)

    __rmul__ = __mul__

    def __neg__(self):
        return FpVec((-self.v) % PRIME)

    def inverse(self) -> FpVec:
        if np.any(self.v == 0):
            raise ZeroDivisionError("evaluation point on a pole")
        return FpVec(np.array([pow(int(x), PRIME - 2, PRIME) for x in self.v], dtype=np.int64))

    def __truediv__(self, o):
        o = o if isinstance(o, FpVec) else FpVec(np.full_like(self.v, int(o) % PRIME))
        return self * o.inverse()

    def __rtruediv__(self, o):
        return self.inverse() * o

    def __pow__(self, n: int):
        out = FpVec(np.ones_like(self.v))
        base = self if n >= 0 else self.inverse()
        for _ in range(abs(n)):
            out = out * base
        return out


class SymbolicField:
    """symengine expressions (sympy-compatible)."""

    def __init__(self) -> None:
        import symengine as se

        self.se = se

    def sym(self, name: str):
        return self.se.Symbol(name)

    def const(self, n: int):
        return self.se.Integer(n)


def _evaluate(expr: sp.Expr, field):
    """Evaluate a sympy expression (from the constraint solver) in ``field``."""
    if expr.is_Integer:
        return field.const(int(expr))
    if expr.is_Rational:
        return field.const(int(expr.p)) / field.const(int(expr.q))
    if expr.is_Symbol:
        return field.sym(expr.name)
    if expr.is_Add:
        out = field.const(0)
        for a in expr.args:
            out = out + _evaluate(a, field)
        return out
    if expr.is_Mul:
        out = field.const(1)
        for a in expr.args:
            out = out * _evaluate(a, field)
        return out
    if expr.is_Pow and expr.exp.is_Integer:
        base = _evaluate(expr.base, field)
        n = int(expr.exp)
        out = field.const(1)
        for _ in range(abs(n)):
            out = out * base
        return out if n >= 0 else field.const(1) / out
    raise TypeError(f"cannot evaluate {expr!r}")


# ------------------------------------------------------------------------ constraint solving

_AX = "xyz"


def _axis_vector(n: int) -> list[sp.Expr]:
    k, sign, zeros = axis_spec(n)
    return [
        sp.Integer(sign) if i == k else sp.Integer(0) if i in zeros else sp.Symbol("u" + _AX[i])
        for i in range(3)
    ]


def _translation_vector(n: int) -> list[sp.Expr]:
    k, zeros = translation_spec(n)
    return [
        sp.Integer(1) if i == k else sp.Integer(0) if i in zeros else sp.Symbol("t" + _AX[i])
        for i in range(3)
    ]


def _solve_one(eq: sp.Expr, prefer: list[sp.Symbol]) -> list[dict]:
    """Solutions of one polynomial equation by substitution; several when it factors."""
    eq = sp.expand(eq)
    if eq == 0:
        return [{}]
    if not eq.free_symbols:
        return []
    _, factors = sp.factor_list(eq)
    factors = [f for f, _ in factors if f.free_symbols]
    branches = []
    for fac in factors:
        candidates = [v for v in prefer if v in fac.free_symbols and sp.degree(fac, v) == 1]
        candidates += sorted(
            (v for v in fac.free_symbols if v not in candidates and sp.degree(fac, v) == 1),
            key=lambda s: s.name,
        )
        if not candidates:
            raise NotImplementedError(f"cannot solve {fac} = 0 by substitution")
        # Prefer a variable whose coefficient is a constant: the substitution stays polynomial.
        best = min(
            candidates,
            key=lambda v: (bool(sp.Poly(fac, v).coeffs()[0].free_symbols), candidates.index(v)),
        )
        coeff, rest = sp.Poly(fac, best).all_coeffs()
        branches.append({best: sp.cancel(-rest / coeff)})
    return branches


def _polynomial_vector(v: list[sp.Expr]) -> tuple[tuple[sp.Expr, ...], sp.Expr]:
    """(numerators, common denominator) of a vector of rational expressions."""
    v = [sp.cancel(x) for x in v]
    den = sp.Integer(1)
    for x in v:
        den = sp.lcm(den, sp.fraction(x)[1])
    return tuple(sp.expand(sp.cancel(x * den)) for x in v), sp.expand(den)


@cache
def displacement_branches(R: int, u: int, t: int, Z: str) -> tuple[tuple, ...]:
    """Axis and translation of a displacement after its relation Z is substituted.

    Returns one ``(u, t, t_den)`` per irreducible component (usually one): polynomial vectors,
    the axis up to scale (its scale is absorbed by the angle) and the translation ``t / t_den``.
    Raises :class:`Incompatible` when no solution has t != 0 (t has a component fixed to 1, u
    one fixed to +-1, so neither can vanish).
    """
    uv = _axis_vector(u) if R != 1 else [sp.Integer(0)] * 3
    tv = _translation_vector(t) if t else [sp.Integer(0)] * 3
    if Z == "none" or R == 1 or not t:
        sols = [{}]
    elif Z == "perpendicular":
        eq = sum(a * b for a, b in zip(uv, tv))
        prefer = [s for s in tv if s.is_Symbol] + [s for s in uv if s.is_Symbol]
        sols = _solve_one(eq, prefer)
        if not sols:
            raise Incompatible("t . u = 0 has no solution")
    else:
        # screw: t parallel to u, t = u / u_k with k the component of t fixed to 1.
        k, zeros = translation_spec(t)
        if uv[k] == 0:
            raise Incompatible(f"t{k} = 1 but the axis has u{k} = 0")
        sol = {}
        for i in zeros:
            if uv[i].is_Symbol:
                sol[uv[i]] = sp.Integer(0)
            elif uv[i] != 0:
                raise Incompatible(f"t{i} = 0 but the axis has u{i} = {uv[i]}")
        unum, _ = _polynomial_vector([x.subs(sol) for x in uv])
        return ((unum, unum, unum[k]),)
    out = []
    for sol in sols:
        unum, _ = _polynomial_vector([x.subs(sol) for x in uv])
        tnum, tden = _polynomial_vector([x.subs(sol) for x in tv])
        out.append((unum, tnum, tden))
    return tuple(out)


# ------------------------------------------------------------------------------- matrices


def _cross(v):
    """The matrix [v]x of the cross product."""
    z = v[0] * 0
    return [[z, -v[2], v[1]], [v[2], z, -v[0]], [-v[1], v[0], z]]


def _mat_mul(a, b):
    n, m, q = len(a), len(b), len(b[0])
    out = []
    for i in range(n):
        row = []
        for j in range(q):
            acc = a[i][0] * b[0][j]
            for k in range(1, m):
                acc = acc + a[i][k] * b[k][j]
            row.append(acc)
        out.append(row)
    return out


def _transpose(a):
    return [list(r) for r in zip(*a)]


def _adjugate3(m):
    (a, b, c), (d, e, f), (g, h, i) = m
    return [
        [e * i - f * h, c * h - b * i, b * f - c * e],
        [f * g - d * i, a * i - c * g, c * d - a * f],
        [d * h - e * g, b * g - a * h, a * e - b * d],
    ]


def _unit_axis(uv: tuple, field):
    """A rational parameterisation ``N / den`` of u / |u| that keeps the zero components of u.

    One free component: the unit circle ((1 - w^2), 2w) / (1 + w^2); two: stereographic
    coordinates of the sphere. The sign of the normalised component is not kept: both signs lie
    on the same irreducible variety, so the zero / equal / opposite relations are the same.
    """
    nz = [i for i, x in enumerate(uv) if x != 0]
    one, zero = field.const(1), field.const(0)
    out = [zero, zero, zero]
    if len(nz) == 1:
        out[nz[0]] = field.const(int(uv[nz[0]]))
        return out, one
    if len(nz) == 2:
        w = field.sym("w1")
        out[nz[0]] = one - w * w
        out[nz[1]] = w + w
        return out, one + w * w
    w1, w2 = field.sym("w1"), field.sym("w2")
    return [w1 + w1, w2 + w2, one - w1 * w1 - w2 * w2], one + w1 * w1 + w2 * w2


def _rotation(d: Displacement, uv, field, den=None):
    """(R, w): the rotation times the polynomial factor w, so that G = [[R, w t], [0, w]].

    ``den`` is the denominator of a unit axis ``uv / den`` (quarter turn).
    """
    one, zero = field.const(1), field.const(0)
    eye = [[one if i == j else zero for j in range(3)] for i in range(3)]

    def comb(a, b, c):  # a I + b [v]x + c [v]x^2 for the axis-like vector of the case
        return [[a * eye[i][j] + b * vx[i][j] + c * vx2[i][j] for j in range(3)] for i in range(3)]

    if d.R == 1:
        return eye, one
    vx = _cross(uv)
    vx2 = _mat_mul(vx, vx)
    if d.a == "quarter":
        # theta = pi/2, r = 2n with n = uv / den unit: R = I + [n]x + [n]x^2 (1 + r'r/4 = 2).
        return comb(den * den, den, one), den * den
    if d.a == "quarter-inexact":
        # The H table's quarter turn: r = 2u, but 1 + r'r/4 left as a free parameter e:
        # R = I + (2[u]x + 2[u]x^2) / e.
        e = field.sym("e")
        two = field.const(2)
        return comb(e, two, two), e
    th = field.sym("th")
    if d.R == 2:
        return comb(one, th, zero), one
    two = field.const(2)
    if d.R == 3:  # 2 (I + [r]x + [r]x^2 / 2)
        return comb(two, two * th, th * th), two
    # 4 (1 + r'r/4) R = (4 + r'r) I + 4 [r]x + 2 [r]x^2 with r = th u
    n2 = uv[0] * uv[0] + uv[1] * uv[1] + uv[2] * uv[2]
    four = field.const(4)
    w = four + th * th * n2
    return comb(w, four * th, two * th * th), w


def _intrinsic(intr: Intrinsics, frame: int, field):
    """The 3x4 projection matrix A of eq. 5 in one frame (frame 1 or 2)."""
    one, zero = field.const(1), field.const(0)

    def per_frame(level: int, constant: str, free: str, known):
        if level == 1:
            return known
        if level == 2:
            return field.sym(constant)
        return field.sym(f"{free}_{frame}")

    gamma = per_frame(intr.g, "g", "g", zero)
    av = per_frame(intr.f, "f", "f", one)
    if intr.s == "equal":
        au = av
    elif intr.s == "one":
        au = one
    elif intr.s == "ratio":
        au = field.sym("k") * av
    else:
        au = field.sym(f"fu_{frame}")
    u0 = per_frame(intr.c, "u0", "u0", zero)
    v0 = per_frame(intr.c, "v0", "v0", zero)
    if intr.p == 3:
        return [[au, gamma, u0, zero], [zero, av, v0, zero], [zero, zero, one, zero]]
    if intr.p == 1:
        bu = bv = zero
    else:
        bv = per_frame(intr.b, "bv", "bv", zero)
        if intr.B == 1:
            bu = bv
        elif intr.B == 2:
            bu = field.sym("kb") * bv
        else:
            bu = field.sym(f"bu_{frame}")
    return [[au, gamma, bu, u0], [zero, av, bv, v0], [zero, zero, zero, one]]


def intrinsic_factors(kind: str, intr: Intrinsics, field):
    """(P, Q) with the matrix ``M = P E Q`` (E from :func:`displacement_factor`)."""
    A1 = _intrinsic(intr, 1, field)
    A2 = _intrinsic(intr, 2, field)
    if kind == "F":
        return _transpose(_adjugate3([row[:3] for row in A2])), _adjugate3([row[:3] for row in A1])
    if intr.p == 3:
        return [row[:3] for row in A2], _adjugate3([row[:3] for row in A1])
    return A2, _adjugate3([[row[0], row[1], row[3]] for row in A1])


def displacement_factor(kind: str, p: int, d: Displacement, field, branch: int = 0):
    """E of ``M = P E Q``: [t]x R for F, R for perspective H, G without its third column else."""
    u_expr, t_expr, tden_expr = displacement_branches(d.R, d.u, d.t, d.Z)[branch]
    den = None
    if d.a == "quarter":
        uv, den = _unit_axis(u_expr, field)
        if d.t and d.Z == "screw":
            k, _ = translation_spec(d.t)
            tv, tden = uv, uv[k]
        else:
            tv, tden = [_evaluate(x, field) for x in t_expr], _evaluate(tden_expr, field)
    else:
        uv = [_evaluate(x, field) for x in u_expr]
        tv, tden = [_evaluate(x, field) for x in t_expr], _evaluate(tden_expr, field)
    R, w = _rotation(d, uv, field, den)
    if kind == "F":
        return _mat_mul(_cross(tv), R)
    if p == 3:
        return R
    zero = field.const(0)
    return [[tden * R[i][0], tden * R[i][1], w * tv[i]] for i in range(3)] + [
        [zero, zero, tden * w]
    ]


def build_matrix(sem: Semantics, field, branch: int = 0):
    """The 3x3 matrix (H or F) of ``sem`` in ``field``, up to a non-zero factor, row-major list."""
    P, Q = intrinsic_factors(sem.kind, sem.intrinsics, field)
    E = displacement_factor(sem.kind, sem.intrinsics.p, sem.displacement, field, branch)
    M = _mat_mul(_mat_mul(P, E), Q)
    return [M[i][j] for i in range(3) for j in range(3)]
