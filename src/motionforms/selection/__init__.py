"""Model selection: information criteria comparable across H and F forms, and the choice
between the best H and the best F."""

from .criteria import CHI2_99, CRITERIA, TIE, criterion_value, g_aic, gric, prefer_simpler
from .kinds import PARALLAX_Z, choose_kind, parallax

__all__ = [
    "CHI2_99",
    "CRITERIA",
    "PARALLAX_Z",
    "parallax",
    "TIE",
    "choose_kind",
    "criterion_value",
    "g_aic",
    "gric",
    "prefer_simpler",
]
