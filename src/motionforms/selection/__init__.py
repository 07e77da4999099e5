"""Model selection: information criteria comparable across H and F forms."""

from .criteria import CRITERIA, TIE, criterion_value, g_aic, gric, prefer_simpler

__all__ = ["CRITERIA", "TIE", "criterion_value", "g_aic", "gric", "prefer_simpler"]
