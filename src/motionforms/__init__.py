"""motionforms: recover camera motion and camera parameters from uncalibrated monocular video
by the particular forms of homography and fundamental matrices (D. Lingrand, 2002)."""

__version__ = "0.1.0"

from . import cases, catalog  # noqa: E402

__all__ = ["catalog", "cases", "__version__"]
