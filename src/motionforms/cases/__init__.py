"""Cases: the papers' notation (Tables 1-2), labels, case sets and the Appendix C enumeration."""

from .describe import describe
from .enumeration import (
    ALL_CASES,
    EXTRINSIC,
    F_CASES,
    F_CASES_APPENDIX_C,
    H_CASES,
    INTRINSIC,
    counts,
)
from .families import FAMILIES, FAMILY_ORDER, atom, family
from .labels import (
    Case,
    CaseSet,
    LabelError,
    complete,
    compress,
    format_case,
    parse_case,
    parse_set,
)

__all__ = [
    "ALL_CASES",
    "EXTRINSIC",
    "F_CASES",
    "F_CASES_APPENDIX_C",
    "FAMILIES",
    "FAMILY_ORDER",
    "H_CASES",
    "INTRINSIC",
    "Case",
    "CaseSet",
    "LabelError",
    "atom",
    "complete",
    "compress",
    "counts",
    "describe",
    "family",
    "format_case",
    "parse_case",
    "parse_set",
]
