"""Compiled (numba) kernels of the hot loops, one module per concern:

* :mod:`.residuals`: Sampson distances of many models, capped sums, Gram matrices;
* :mod:`.subspaces`: linear fits of many forms from one Gram matrix;
* :mod:`.minimal`: the minimal solvers, :func:`homography_4pt` and :func:`fundamental_7pt`;
* :mod:`.sampling`: the robust sampling loop (MSAC / LMedS, adaptive stopping);
* :mod:`.linalg`: the small Cholesky solve of the Levenberg-Marquardt loops (the loop itself,
  for forms and cases alike, is :mod:`motionforms.estimation.lm`).

A profile of the pure-numpy estimator (``bench/speed.py``, 1000 matches) spent its time in numpy
call overhead on small arrays, not in arithmetic: these kernels do the same computations in
single loops. :mod:`..geometry` keeps the numpy versions, which the tests check these against.
Matrices are passed flat, row-major (``M.reshape(-1, 9)``); ``kind`` is 0 for H, 1 for F.
"""

from __future__ import annotations

from . import cache  # noqa: F401 (first: drops caches a source change left stale)
from .common import FAST, KIND
from .minimal import _minimal, _real_cubic_roots, fundamental_7pt, homography_4pt
from .residuals import (
    SINGULAR_H,
    _epipolar,
    capped_sums,
    gram9,
    sampson_many,
    weighted_gram,
)
from .sampling import _median, draw_samples, sample_loop
from .subspaces import fit_subspaces

__all__ = [
    "FAST",
    "SINGULAR_H",
    "KIND",
    "capped_sums",
    "compiled",
    "draw_samples",
    "fit_subspaces",
    "fundamental_7pt",
    "gram9",
    "homography_4pt",
    "sample_loop",
    "sampson_many",
    "weighted_gram",
    # used by the tests and by estimation.lm
    "_epipolar",
    "_median",
    "_minimal",
    "_real_cubic_roots",
]


def compiled() -> bool:
    """Whether the kernels are in numba's on-disk cache (else the first call compiles them,
    once, in about 30 s). Reads numba's cache index files; True when it cannot tell."""
    import os

    from .. import distortion, lm

    kernels = (
        sampson_many, capped_sums, weighted_gram, fit_subspaces, sample_loop,
        lm._fit_linear, lm._fit_sampson, lm._screen_fit, lm._regated, distortion._lm_division,
    )  # fmt: skip
    try:
        return all(os.path.exists(fn._cache._cache_file._index_path) for fn in kernels)
    except AttributeError:  # another numba version
        return True
