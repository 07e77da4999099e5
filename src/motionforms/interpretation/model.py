"""A case's compiled model: its matrix as a polynomial in its parameters.

The symbolic derivation gives each parameterisation's matrix ``M = P E Q`` (intrinsics and
displacement factors, :mod:`motionforms.derivation.engine`); expanded, each entry is a
polynomial in the case's symbols. The model keeps it as numbers, the monomials' exponents and
their coefficients (:class:`PolynomialMap`), which the compiled Levenberg-Marquardt
(:mod:`motionforms.estimation.lm`) evaluates with its analytic Jacobian: one compiled kernel
serves every case, with no code generated or compiled per case. The maps are cached on disk
(:mod:`.store`), so a process derives each one once.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..derivation.semantics import Semantics
from ..estimation import lm
from . import store

__all__ = ["CaseModel", "PolynomialMap", "case_model", "polynomial_map"]


@dataclass(frozen=True, eq=False)
class PolynomialMap:
    """``v(th) = coefficients @ prod(th ** exponents)``: polynomials in the parameters
    ``symbols``, one per row of ``coefficients``."""

    symbols: tuple[str, ...]
    exponents: np.ndarray  # (terms, k) int64
    coefficients: np.ndarray  # (outputs, terms) float64

    @property
    def k(self) -> int:
        return len(self.symbols)

    def values(self, th: np.ndarray) -> np.ndarray:
        """The outputs (m, outputs) at parameter vectors th (m, k) (or (outputs,) at one)."""
        th = np.asarray(th, float)
        one = th.ndim == 1
        th = np.atleast_2d(th)
        mono = np.prod(th[:, None, :] ** self.exponents[None], axis=2)  # (m, terms)
        # a stacked product: each row the same arithmetic as a single vector's (a batch of
        # central-difference steps then differs from the point by the steps alone)
        out = (mono[:, None, :] @ self.coefficients.T)[:, 0]
        return out[0] if one else out

    def jacobian(self, th: np.ndarray) -> np.ndarray:
        """d outputs / d th (outputs, k), analytic."""
        return lm.evaluate(self.exponents, self.coefficients, np.asarray(th, float))[1]


class CaseModel(PolynomialMap):
    """The 9 entries (row-major) of a case's matrix, up to a factor."""

    def matrices(self, th: np.ndarray) -> np.ndarray:
        """The entries (m, 9) at parameter vectors th (m, k) (or (9,) at one vector)."""
        return self.values(th)

    def matrix(self, th: np.ndarray) -> np.ndarray:
        """The 3x3 matrix at th."""
        return self.values(np.asarray(th, float).reshape(-1)).reshape(3, 3)


def polynomial_map(exprs, syms) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """(symbols, exponents, coefficients) of polynomial expressions (symengine or sympy) in the
    symbols ``syms``; raises ValueError for an expression that is not a polynomial in them."""
    import symengine as se

    pos = {se.Symbol(str(s)): i for i, s in enumerate(syms)}
    terms: dict[tuple[int, ...], int] = {}
    coef: list[tuple[int, int, float]] = []
    for q, e in enumerate(exprs):
        e = se.expand(se.sympify(e))
        if e == 0:
            continue
        for mono, c in e.as_coefficients_dict().items():
            ex = [0] * len(syms)
            if mono.is_Number:
                c = c * mono
            else:
                for s, p in mono.as_powers_dict().items():
                    if s.is_Number:
                        continue
                    if s not in pos or int(p) != p or int(p) < 0:
                        raise ValueError(f"{e} is not a polynomial in {list(syms)}")
                    ex[pos[s]] = int(p)
            coef.append((q, terms.setdefault(tuple(ex), len(terms)), float(c)))
    E = np.array(list(terms), dtype=np.int64).reshape(len(terms), len(syms))
    C = np.zeros((len(exprs), len(terms)))
    for q, j, c in coef:
        C[q, j] += c
    return tuple(str(s) for s in syms), E, C


def symbols_of(sem: Semantics) -> list:
    """The free symbols of the case matrix, sorted by name, from its (cached) factors."""
    from ..derivation.engine import symbolic_factors

    P, E, Q = symbolic_factors(sem, 0)
    syms = {s for m in (P, E, Q) for row in m for e in row for s in e.free_symbols}
    return sorted(syms, key=lambda s: str(s))


@lru_cache(maxsize=4096)
def case_model(sem: Semantics) -> CaseModel:
    """The compiled model of a parameterisation; cached in memory and on disk."""
    from ..derivation.engine import polynomial_entries

    def compute():
        return polynomial_map(polynomial_entries(sem), symbols_of(sem))

    return CaseModel(*store.cached(f"model:{sem!r}", compute))
