"""Matrix forms (section 4): the 0 / equal / opposite pattern of a 3x3 matrix.

A pattern is 9 signed codes, row-major: 0 for an entry identically zero, +k / -k for an entry
identical / opposite to the entry at position k (1-based), which is the first entry of its
parameter; a new parameter is named by its own position (``x6`` at position 6), as in the
papers' tables. Identities are decided exactly: with exact arithmetic modulo a prime at random
points (no false negatives; a false positive has probability below 1e-30) and confirmed
symbolically (:func:`confirm`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import sympy as sp

from .matrices import PRIME

__all__ = [
    "Pattern",
    "patterns_from_values",
    "pattern_tokens",
    "parse_pattern",
    "sort_key",
    "basis",
    "parameter_count",
    "det_is_zero",
    "confirm",
]

Pattern = tuple  # tuple[int, ...] of length 9


def patterns_from_values(values: np.ndarray) -> np.ndarray:
    """Patterns of many matrices at once: ``values`` (n, 9, k) mod PRIME -> (n, 9) codes."""
    v = np.asarray(values, dtype=np.int64) % PRIME
    n = v.shape[0]
    neg = (PRIME - v) % PRIME
    codes = np.zeros((n, 9), dtype=np.int64)
    zero = np.all(v == 0, axis=2)
    for i in range(9):
        code = np.where(zero[:, i], 0, i + 1)
        undecided = ~zero[:, i]
        for j in range(i):
            rep = codes[:, j] == j + 1  # entry j starts a parameter
            eq = undecided & rep & np.all(v[:, i] == v[:, j], axis=1)
            code = np.where(eq, j + 1, code)
            undecided &= ~eq
            op = undecided & rep & np.all(v[:, i] == neg[:, j], axis=1)
            code = np.where(op, -(j + 1), code)
            undecided &= ~op
        codes[:, i] = code
    return codes


def pattern_tokens(pattern: Sequence[int]) -> list[str]:
    """Codes to the papers' tokens: ``["0", "x2", "-x2", ...]``."""
    return ["0" if c == 0 else (f"x{c}" if c > 0 else f"-x{-c}") for c in pattern]


def parse_pattern(tokens: Sequence[str] | str) -> Pattern:
    """Tokens (or one space-separated string) to codes, checking the naming rule."""
    if isinstance(tokens, str):
        tokens = tokens.split()
    if len(tokens) != 9:
        raise ValueError(f"a pattern has 9 entries, got {len(tokens)}")
    out = []
    for pos, tok in enumerate(tokens, start=1):
        tok = tok.strip()
        if tok == "0":
            out.append(0)
            continue
        sign = -1 if tok.startswith("-") else 1
        name = tok.lstrip("-+")
        if not (name.startswith("x") and name[1:].isdigit()):
            raise ValueError(f"bad pattern entry {tok!r} at position {pos}")
        k = int(name[1:])
        if k > pos or (k == pos and sign < 0):
            raise ValueError(f"entry {tok!r} at position {pos} refers to a later parameter")
        out.append(sign * k)
    return tuple(out)


def parameter_count(pattern: Sequence[int]) -> int:
    return sum(1 for i, c in enumerate(pattern) if c == i + 1)


def sort_key(pattern: Sequence[int]) -> tuple:
    """The papers' table order: by number of parameters, then entry codes in row-major order.

    Read off the RAS F table (e.g. F13 [.. -x6 ..] before F14 [.. 0 ..] before F15 [.. x5 ..]):
    an entry sorts as its signed code, so -x_k < 0 < x_k (repeat) < x_j (new, j > k).
    """
    return (parameter_count(pattern), tuple(pattern))


def basis(pattern: Sequence[int]) -> np.ndarray:
    """The 9 x p matrix B of 0 / +-1 with vec(M) = B x (row-major vec, x the parameters)."""
    params = [i + 1 for i, c in enumerate(pattern) if c == i + 1]
    col = {k: j for j, k in enumerate(params)}
    B = np.zeros((9, len(params)), dtype=np.int8)
    for i, c in enumerate(pattern):
        if c:
            B[i, col[abs(c)]] = 1 if c > 0 else -1
    return B


def det_is_zero(pattern: Sequence[int]) -> bool:
    """Whether det vanishes identically on the pattern (its parameters taken as free)."""
    xs = sp.symbols("x1:10")
    m = sp.Matrix(
        3, 3, [0 if c == 0 else (xs[abs(c) - 1] if c > 0 else -xs[abs(c) - 1]) for c in pattern]
    )
    return sp.expand(m.det()) == 0


def confirm(entries: Sequence, pattern: Sequence[int]) -> bool:
    """Symbolic check that ``entries`` (9 expressions) satisfy every relation of ``pattern``.

    Zero entries expand to 0, repeated ones equal (or oppose) their parameter's first entry, and
    first entries are not zero. Uses symengine when the entries are symengine expressions.
    """
    try:
        import symengine as se

        expand = se.expand
    except ImportError:  # pragma: no cover - symengine is a dependency
        expand = sp.expand
    for i, c in enumerate(pattern):
        e = entries[i]
        if c == 0:
            target = e
        elif c == i + 1:
            if expand(e) == 0:
                return False
            continue
        else:
            j = abs(c) - 1
            target = e - entries[j] if c > 0 else e + entries[j]
        if expand(target) != 0:
            return False
    return True
