"""Reading inputs: match files (and, later, images and videos)."""

from .images import ImageError, match_features, match_images, read_image
from .matches import read_matches

__all__ = ["ImageError", "match_features", "match_images", "read_image", "read_matches"]
