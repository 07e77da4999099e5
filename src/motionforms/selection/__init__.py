"""Model selection: information criteria comparable across H and F forms, and the choice
between the best H and the best F."""

from .criteria import CHI2_99, CRITERIA, TIE, criterion_value, g_aic, gric, prefer_simpler
from .kinds import choose_kind, parallax

__all__ = [
    "CHI2_99",
    "CRITERIA",
    "parallax",
    "TIE",
    "choose_kind",
    "criterion_value",
    "g_aic",
    "gric",
    "prefer_simpler",
]
