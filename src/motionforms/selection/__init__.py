"""Model selection: information criteria comparable across H and F forms."""

from .criteria import CRITERIA, criterion_value, g_aic, gric

__all__ = ["CRITERIA", "criterion_value", "g_aic", "gric"]
