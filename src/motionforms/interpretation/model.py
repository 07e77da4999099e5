"""A case's compiled model: its matrix as a polynomial in its parameters.

The symbolic derivation gives each parameterisation's matrix ``M = P E Q`` (intrinsics and
displacement factors, :mod:`motionforms.derivation.engine`); expanded, each entry is a
polynomial in the case's symbols. The model keeps it as numbers, the monomials' exponents and
their coefficients, which the compiled Levenberg-Marquardt (:mod:`motionforms.estimation.lm`)
evaluates with its analytic Jacobian: one compiled kernel serves every case, with no code
generated or compiled per case.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..derivation.semantics import Semantics
from ..estimation import lm

__all__ = ["CaseModel", "case_model"]


@dataclass(frozen=True, eq=False)
class CaseModel:
    """``M(th) = coefficients @ prod(th ** exponents)``: the 9 entries (row-major) of a case's
    matrix, up to a factor, as a polynomial in the parameters ``symbols``."""

    symbols: tuple[str, ...]
    exponents: np.ndarray  # (terms, k) int64
    coefficients: np.ndarray  # (9, terms) float64

    @property
    def k(self) -> int:
        return len(self.symbols)

    def matrices(self, th: np.ndarray) -> np.ndarray:
        """The entries (m, 9) at parameter vectors th (m, k) (or (9,) at one vector)."""
        th = np.asarray(th, float)
        one = th.ndim == 1
        th = np.atleast_2d(th)
        mono = np.prod(th[:, None, :] ** self.exponents[None], axis=2)  # (m, terms)
        out = mono @ self.coefficients.T
        return out[0] if one else out

    def matrix(self, th: np.ndarray) -> np.ndarray:
        """The 3x3 matrix at th."""
        return self.matrices(np.asarray(th, float).reshape(-1)).reshape(3, 3)

    def jacobian(self, th: np.ndarray) -> np.ndarray:
        """d entries / d th (9, k), analytic."""
        return lm.evaluate(self.exponents, self.coefficients, np.asarray(th, float))[1]


def symbols_of(sem: Semantics) -> list:
    """The free symbols of the case matrix, sorted by name, from its (cached) factors."""
    from ..derivation.engine import symbolic_factors

    P, E, Q = symbolic_factors(sem, 0)
    syms = {s for m in (P, E, Q) for row in m for e in row for s in e.free_symbols}
    return sorted(syms, key=lambda s: str(s))


@lru_cache(maxsize=4096)
def case_model(sem: Semantics) -> CaseModel:
    """The compiled model of a parameterisation; cached."""
    from ..derivation.engine import polynomial_entries

    syms = symbols_of(sem)
    pos = {s: i for i, s in enumerate(syms)}
    terms: dict[tuple[int, ...], int] = {}
    coef: list[tuple[int, int, float]] = []
    for q, e in enumerate(polynomial_entries(sem)):
        if e == 0:
            continue
        for mono, c in e.as_coefficients_dict().items():
            ex = [0] * len(syms)
            if mono.is_Number:
                c = c * mono
            else:
                for s, p in mono.as_powers_dict().items():
                    if not s.is_Number:
                        ex[pos[s]] = int(p)
            coef.append((q, terms.setdefault(tuple(ex), len(terms)), float(c)))
    E = np.array(list(terms), dtype=np.int64).reshape(len(terms), len(syms))
    C = np.zeros((9, len(terms)))
    for q, j, c in coef:
        C[q, j] += c
    return CaseModel(tuple(str(s) for s in syms), E, C)
