"""Reading inputs: match files (and, later, images and videos)."""

from .matches import read_matches

__all__ = ["read_matches"]
