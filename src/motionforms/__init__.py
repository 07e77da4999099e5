"""motionforms: recover camera motion and camera parameters from uncalibrated monocular video
by the particular forms of homography and fundamental matrices (D. Lingrand, 2002).

>>> import motionforms
>>> result = motionforms.analyze(x1, x2, image_size=(800, 600))    # doctest: +SKIP
>>> result.selected.form, result.to_dict()["parameters"]            # doctest: +SKIP
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

from . import cases, catalog  # noqa: E402
from .errors import (  # noqa: E402
    InvalidInputError,
    MatchesFileError,
    MotionformsError,
    TooFewMatchesError,
)

# The estimator pulls in numba and the compiled kernels; load it on first use so that
# ``import motionforms`` (and the catalog alone) stays fast.
_LAZY = {
    "analyze": ("analysis", "analyze"),
    "analyze_images": ("analysis", "analyze_images"),
    "estimate_lens": ("analysis", "estimate_lens"),
    "SharedLens": ("analysis", "SharedLens"),
    "Analysis": ("analysis", "Analysis"),
    "Status": ("analysis", "Status"),
    "Reason": ("analysis", "Reason"),
    "AnalyzeOptions": ("options", "AnalyzeOptions"),
    "analyze_video": ("video", "analyze_video"),
    "synthetic": ("synthetic", None),
}

__all__ = [
    "__version__",
    "analyze",
    "analyze_images",
    "analyze_video",
    "estimate_lens",
    "Analysis",
    "AnalyzeOptions",
    "Reason",
    "SharedLens",
    "Status",
    "cases",
    "catalog",
    "synthetic",
    "MotionformsError",
    "InvalidInputError",
    "TooFewMatchesError",
    "MatchesFileError",
]


def __getattr__(name: str):
    if name not in _LAZY:
        raise AttributeError(f"module 'motionforms' has no attribute {name!r}")
    module, attr = _LAZY[name]
    mod = importlib.import_module(f".{module}", __name__)
    value = mod if attr is None else getattr(mod, attr)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
