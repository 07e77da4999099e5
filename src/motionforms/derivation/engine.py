"""Derive many cases at once: exact modular evaluation (batched) and symbolic confirmation.

``M = P E Q`` factorises every matrix into an intrinsic part (P, Q: a few hundred distinct) and a
displacement part (E: a few thousand), so the exact evaluation of all ~240 000 case matrices is
a handful of batched integer products. The symbolic confirmation expands each matrix with
symengine, in worker processes.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from .forms import confirm, patterns_from_values
from .matrices import (
    PRIME,
    Incompatible,
    ModularField,
    SymbolicField,
    displacement_branches,
    displacement_factor,
    intrinsic_factors,
)
from .semantics import Semantics

__all__ = ["Derived", "derive", "symbolic_entries", "symbolic_factors", "polynomial_entries"]

K_POINTS = 4


@dataclass(frozen=True)
class Derived:
    """The outcome for one semantics: one pattern per irreducible branch, or incompatible."""

    patterns: tuple[tuple[int, ...], ...]  # empty when incompatible
    reason: str = ""  # why incompatible

    @property
    def compatible(self) -> bool:
        return bool(self.patterns)


def _as_array(mat) -> np.ndarray:
    return np.array([[x.v for x in row] for row in mat], dtype=np.int64)


def _modular(sems: Sequence[Semantics]) -> list[Derived]:
    field = ModularField(K_POINTS)
    intr_cache: dict = {}
    disp_cache: dict = {}
    out: list[Derived | None] = [None] * len(sems)
    jobs: dict[tuple, list[tuple[int, int, np.ndarray]]] = {}
    for idx, sem in enumerate(sems):
        d = sem.displacement
        try:
            branches = displacement_branches(d.R, d.u, d.t, d.Z)
        except Incompatible as exc:
            out[idx] = Derived((), str(exc))
            continue
        ikey = (sem.kind, sem.intrinsics)
        if ikey not in intr_cache:
            P, Q = intrinsic_factors(sem.kind, sem.intrinsics, field)
            intr_cache[ikey] = (_as_array(P), _as_array(Q))
        for b in range(len(branches)):
            dkey = (sem.kind, sem.intrinsics.p, d, b)
            if dkey not in disp_cache:
                disp_cache[dkey] = _as_array(
                    displacement_factor(sem.kind, sem.intrinsics.p, d, field, b)
                )
            jobs.setdefault(ikey, []).append((idx, b, disp_cache[dkey]))
    results: dict[int, list] = {}
    for ikey, items in jobs.items():
        P, Q = intr_cache[ikey]
        E = np.stack([e for _, _, e in items])  # (n, m, 3, k)
        PE = np.einsum("imk,nmjk->nijk", P, E) % PRIME
        M = np.einsum("nijk,jlk->nilk", PE, Q) % PRIME
        codes = patterns_from_values(M.reshape(len(items), 9, K_POINTS))
        for (idx, b, _), code in zip(items, codes):
            results.setdefault(idx, []).append((b, tuple(int(c) for c in code)))
    for idx, pats in results.items():
        pats.sort()
        out[idx] = Derived(tuple(p for _, p in pats))
    return out  # type: ignore[return-value]


# ------------------------------------------------------------------------------- symbolic

_SYM_CACHE: dict = {}


def symbolic_factors(sem: Semantics, branch: int = 0):
    """(P, E, Q) of ``M = P E Q`` as symengine matrices, cached per intrinsics / displacement."""
    field = SymbolicField()
    ikey = ("I", sem.kind, sem.intrinsics)
    if ikey not in _SYM_CACHE:
        _SYM_CACHE[ikey] = intrinsic_factors(sem.kind, sem.intrinsics, field)
    dkey = ("D", sem.kind, sem.intrinsics.p, sem.displacement, branch)
    if dkey not in _SYM_CACHE:
        E = displacement_factor(sem.kind, sem.intrinsics.p, sem.displacement, field, branch)
        _SYM_CACHE[dkey] = E
    (P, Q), E = _SYM_CACHE[ikey], _SYM_CACHE[dkey]
    return P, E, Q


def polynomial_entries(sem: Semantics, branch: int = 0) -> list:
    """The 9 entries of the case matrix as expanded symengine polynomials (up to a factor)."""
    import symengine as se

    P, E, Q = symbolic_factors(sem, branch)
    return list((se.DenseMatrix(P) * se.DenseMatrix(E) * se.DenseMatrix(Q)).expand())


def symbolic_entries(sem: Semantics, branch: int = 0) -> list:
    """Readable sympy entries: common polynomial factors divided out."""
    import sympy as sp

    entries = [sp.sympify(e) for e in polynomial_entries(sem, branch)]
    nonzero = [e for e in entries if e != 0]
    if nonzero:
        g = sp.gcd_list(nonzero)
        if g != 0 and g != 1:
            entries = [sp.expand(sp.cancel(e / g)) for e in entries]
    return entries


def _confirm_chunk(chunk: list[tuple[int, Semantics, tuple]]) -> list[tuple[int, bool]]:
    out = []
    for idx, sem, patterns in chunk:
        ok = all(confirm(polynomial_entries(sem, b), pat) for b, pat in enumerate(patterns))
        out.append((idx, ok))
    return out


def derive(
    sems: Sequence[Semantics],
    *,
    symbolic: bool = True,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[list[Derived], list[int]]:
    """Patterns of every semantics; returns them and the indices whose confirmation failed."""
    derived = _modular(sems)
    if not symbolic:
        return derived, []
    todo = [(i, s, d.patterns) for i, (s, d) in enumerate(zip(sems, derived)) if d.compatible]
    workers = workers or os.cpu_count() or 1
    size = max(1, min(2000, len(todo) // (workers * 8) + 1))
    # Order by displacement so each worker reuses its factor cache.
    todo.sort(key=lambda x: (x[1].kind, x[1].intrinsics.p, x[1].displacement, x[1].intrinsics))
    chunks = [todo[i : i + size] for i in range(0, len(todo), size)]
    failed: list[int] = []
    done = 0
    if workers == 1:
        results = map(_confirm_chunk, chunks)
        for res in results:
            failed += [i for i, ok in res if not ok]
            done += len(res)
            if progress:
                progress(done, len(todo))
    else:
        with ProcessPoolExecutor(workers) as pool:
            for res in pool.map(_confirm_chunk, chunks):
                failed += [i for i, ok in res if not ok]
                done += len(res)
                if progress:
                    progress(done, len(todo))
    return derived, sorted(failed)
