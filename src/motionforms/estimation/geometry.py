"""Residuals and linear systems of H and F, vectorised over points and over hypotheses.

:func:`sampson` and :func:`gram` run the compiled kernels of :mod:`.kernels`; the numpy
versions (:func:`sampson_h`, :func:`sampson_f`, :func:`design_h`, :func:`design_f`) are the
reference they are tested against.
"""

from __future__ import annotations

import weakref

import numpy as np

from . import kernels

__all__ = [
    "packed",
    "homogeneous",
    "sampson_h",
    "sampson_f",
    "sampson",
    "capped_sums",
    "design_h",
    "design_f",
    "sampson_weights",
    "sampson_residuals",
    "gram",
    "weighted_gram",
    "gram_numpy",
]


def homogeneous(x: np.ndarray) -> np.ndarray:
    return np.concatenate([x, np.ones((len(x), 1))], axis=1)


def _epipolar_terms(F: np.ndarray, x1: np.ndarray, x2: np.ndarray):
    """For (S, 3, 3) F: x2' F x1 and the squared norm of its gradient in the points, (S, N)."""
    X1, X2 = homogeneous(x1).T, homogeneous(x2).T  # (3, N)
    a = F @ X1  # (S, 3, N): F x1
    b = np.swapaxes(F, 1, 2) @ X2  # F' x2
    num = (X2 * a).sum(axis=1)
    den = a[:, 0] ** 2 + a[:, 1] ** 2 + b[:, 0] ** 2 + b[:, 1] ** 2
    return num, np.maximum(den, 1e-300)


def _homography_terms(H: np.ndarray, x1: np.ndarray, x2: np.ndarray):
    """For (S, 3, 3) H: the algebraic error e = (e1, e2) of x2 ~ H x1 and the entries a11,
    a12, a22 of J J' (J = d e / d (x, y, u, v)), each (S, N)."""
    p = H @ homogeneous(x1).T  # (S, 3, N)
    u, v = x2[:, 0], x2[:, 1]
    c = p[:, 2]
    e1 = u * c - p[:, 0]
    e2 = v * c - p[:, 1]
    h = H[:, :, :, None]  # (S, 3, 3, 1)
    j11 = u * h[:, 2, 0] - h[:, 0, 0]
    j12 = u * h[:, 2, 1] - h[:, 0, 1]
    j21 = v * h[:, 2, 0] - h[:, 1, 0]
    j22 = v * h[:, 2, 1] - h[:, 1, 1]
    c2 = c**2
    return e1, e2, j11**2 + j12**2 + c2, j11 * j21 + j12 * j22, j21**2 + j22**2 + c2


def sampson_f(F: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Squared Sampson distances, F of shape (3, 3) or (S, 3, 3) -> (N,) or (S, N)."""
    F = np.asarray(F)
    single = F.ndim == 2
    num, den = _epipolar_terms(F[None] if single else F, x1, x2)
    e2 = num**2 / den
    return e2[0] if single else e2


def epipolar_residuals(F: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Signed Sampson distances (x2' F x1) / |grad| of F of shape (3, 3) or (S, 3, 3) ->
    (N,) or (S, N), in the points' units (internal coordinates or pixels alike)."""
    F = np.asarray(F)
    single = F.ndim == 2
    num, den = _epipolar_terms(F[None] if single else F, x1, x2)
    r = num / np.sqrt(den)
    return r[0] if single else r


def sampson_h(H: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Squared Sampson distances of x2 ~ H x1 (first-order distance in the joint 4-D space)."""
    H = np.asarray(H)
    single = H.ndim == 2
    Hs = H[None] if single else H
    e1, e2, a11, a12, a22 = _homography_terms(Hs, x1, x2)
    det = np.maximum(a11 * a22 - a12**2, 1e-300)
    r = (a22 * e1**2 - 2 * a12 * e1 * e2 + a11 * e2**2) / det
    n = np.sqrt(np.sum(Hs**2, axis=(1, 2)))
    singular = np.abs(np.linalg.det(Hs)) <= kernels.SINGULAR_H * n**3  # onto a line or point
    r = np.where(singular[:, None], np.inf, r)
    return r[0] if single else r


def sampson_residuals(kind: str, M: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Signed, smooth residuals whose squares sum to the Sampson distances of one model: for F
    (x2' F x1) / |grad| per match; for H the whitened 2-vector L^-1 e of the algebraic error e
    (L L' = J J'), two per match. For least squares: sqrt(Sampson) has a kink at zero that
    spoils derivatives."""
    if kind == "F":
        return epipolar_residuals(M, x1, x2)
    M = np.asarray(M)[None]
    e1, e2, a11, a12, a22 = (t[0] for t in _homography_terms(M, x1, x2))
    l11 = np.sqrt(np.maximum(a11, 1e-300))
    l21 = a12 / l11
    l22 = np.sqrt(np.maximum(a22 - l21**2, 1e-300))
    w1 = e1 / l11
    return np.concatenate([w1, (e2 - l21 * w1) / l22])


def sampson_weights(kind: str, M: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Per-match weights that turn algebraic residuals into Sampson ones at the estimate M."""
    M = np.asarray(M)[None]
    if kind == "F":
        den = _epipolar_terms(M, x1, x2)[1][0]
    else:
        _, _, a11, _, a22 = _homography_terms(M, x1, x2)
        den = ((a11 + a22) / 2)[0]
    return 1.0 / np.maximum(den, 1e-12 * max(float(np.max(den)), 1e-300))


def per_frozen_pair(cache: dict, x1, x2, compute):
    """``compute(x1, x2)``, kept in ``cache`` (its 8 latest pairs) where both arrays are
    read-only: an analysis freezes its matches, and the same pair is used hundreds of times
    per analysis. Keyed by identity, checked by weak references (an id can be reused)."""
    frozen = (isinstance(x1, np.ndarray) and isinstance(x2, np.ndarray)
              and not x1.flags.writeable and not x2.flags.writeable)  # fmt: skip
    if frozen:
        hit = cache.get((id(x1), id(x2)))
        if hit is not None and hit[0]() is x1 and hit[1]() is x2:
            return hit[2]
    value = compute(x1, x2)
    if frozen:
        if len(cache) >= 8:
            cache.pop(next(iter(cache)))
        cache[(id(x1), id(x2))] = (weakref.ref(x1), weakref.ref(x2), value)
    return value


_PACKED: dict = {}


def _pack(x1, x2) -> np.ndarray:
    P = np.empty((4, len(x1)))
    P[:2] = np.asarray(x1, dtype=np.float64).T
    P[2:] = np.asarray(x2, dtype=np.float64).T
    return P


def packed(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """The matches as the kernels take them: (4, N), rows x1, y1, x2, y2; packed once for
    read-only arrays (:func:`per_frozen_pair`)."""
    return per_frozen_pair(_PACKED, x1, x2, _pack)


def _flat(M: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(M, dtype=np.float64).reshape(-1, 9))


def sampson(kind: str, M: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Squared Sampson distances to H or F: M (3, 3) -> (N,), (S, 3, 3) -> (S, N)."""
    e2 = kernels.sampson_many(kernels.KIND[kind], _flat(M), packed(x1, x2))
    return e2[0] if np.ndim(M) == 2 else e2


def capped_sums(kind: str, M: np.ndarray, x1: np.ndarray, x2: np.ndarray, cap: float):
    """(S, 3, 3) models -> (S,) sums of min(squared Sampson distance, cap) over the matches."""
    return kernels.capped_sums(kernels.KIND[kind], _flat(M), packed(x1, x2), float(cap))


def design_h(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """(2N, 9) DLT rows of x2 ~ H x1 for row-major vec(H)."""
    n = len(x1)
    X = homogeneous(x1)
    A = np.zeros((2 * n, 9))
    A[0::2, 0:3] = X
    A[0::2, 6:9] = -x2[:, :1] * X
    A[1::2, 3:6] = X
    A[1::2, 6:9] = -x2[:, 1:2] * X
    return A


def design_f(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """(N, 9) rows of x2' F x1 = 0 for row-major vec(F)."""
    X1, X2 = homogeneous(x1), homogeneous(x2)
    return (X2[:, :, None] * X1[:, None, :]).reshape(len(x1), 9)


def gram(kind: str, x1: np.ndarray, x2: np.ndarray, w: np.ndarray | None = None) -> np.ndarray:
    """The 9x9 Gram matrix A' W A of the linear system (one per pair and weighting)."""
    w = np.empty(0) if w is None else np.ascontiguousarray(w, dtype=np.float64)
    return kernels.gram9(kernels.KIND[kind], packed(x1, x2), w)


def weighted_gram(kind: str, M: np.ndarray, x1, x2, gate: float = np.inf):
    """Sampson-weighted Gram matrix (:func:`sampson_weights`) of the matches within ``gate``
    (a squared Sampson distance) of M, and how many they are."""
    G, count = kernels.weighted_gram(kernels.KIND[kind], _flat(M)[0], packed(x1, x2), gate)
    return G, int(count)


def gram_numpy(kind: str, x1: np.ndarray, x2: np.ndarray, w: np.ndarray | None = None):
    """:func:`gram` from the design matrices (the reference)."""
    A = design_h(x1, x2) if kind == "H" else design_f(x1, x2)
    if w is not None:
        A = A * (np.repeat(w, 2) if kind == "H" else w)[:, None] ** 0.5
    return A.T @ A
