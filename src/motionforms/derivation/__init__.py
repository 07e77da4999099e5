"""Symbolic derivation of H and F for each case, and extraction of their matrix forms."""

from .engine import Derived, derive, polynomial_entries, symbolic_entries
from .forms import basis, det_is_zero, parameter_count, parse_pattern, pattern_tokens, sort_key
from .matrices import Incompatible, build_matrix, displacement_branches
from .semantics import READINGS, Semantics, kind_of, semantics

__all__ = [
    "READINGS",
    "Derived",
    "Incompatible",
    "Semantics",
    "basis",
    "build_matrix",
    "derive",
    "det_is_zero",
    "displacement_branches",
    "kind_of",
    "parameter_count",
    "parse_pattern",
    "pattern_tokens",
    "polynomial_entries",
    "semantics",
    "sort_key",
    "symbolic_entries",
]
