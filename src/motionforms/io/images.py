"""Images in: reading, feature detection and matching (OpenCV)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import MotionformsError
from .files import existing_file

__all__ = ["ImageError", "read_image", "match_features", "match_descriptors", "match_images"]


class ImageError(MotionformsError):
    """An image that cannot be read, or images that cannot be matched."""


def _cv2():
    try:
        import cv2
    except ImportError:  # pragma: no cover - opencv is a dependency
        raise ImageError(
            "OpenCV is needed for images: pip install opencv-python-headless"
        ) from None
    return cv2


def read_image(path: str | Path) -> np.ndarray:
    """A grey-level image (uint8), or :class:`ImageError` saying why it cannot be read."""
    cv2 = _cv2()
    path = existing_file(path, "image", ImageError)
    img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise ImageError(f"{path} is not an image OpenCV can decode (truncated or another format)")
    return img


def match_features(
    img1: np.ndarray, img2: np.ndarray, *, method: str = "sift", ratio: float = 0.8,
    mutual: bool = True, max_features: int = 8000,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Matched keypoints (x1, x2), each (N, 2) in pixels: SIFT (default) or ORB, Lowe's ratio
    test, and (by default) the mutual-best check."""
    cv2 = _cv2()
    if method == "sift":
        det = cv2.SIFT_create(nfeatures=max_features)
    elif method == "orb":
        det = cv2.ORB_create(nfeatures=max_features)
    else:
        raise ImageError(f"unknown feature method {method!r}; choose 'sift' or 'orb'")
    k1, d1 = det.detectAndCompute(img1, None)
    k2, d2 = det.detectAndCompute(img2, None)
    return match_descriptors(
        [k.pt for k in k1], d1, [k.pt for k in k2], d2, method, ratio=ratio, mutual=mutual
    )


def match_descriptors(pts1, d1, pts2, d2, method: str = "sift", *, ratio: float = 0.8,
                      mutual: bool = True) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Match two sets of keypoints (positions and descriptors) by Lowe's ratio test and the
    mutual-best check."""
    cv2 = _cv2()
    if d1 is None or d2 is None or len(pts1) < 2 or len(pts2) < 2:
        return np.zeros((0, 2)), np.zeros((0, 2))
    bf = cv2.BFMatcher(cv2.NORM_L2 if method == "sift" else cv2.NORM_HAMMING)
    good = {}
    for pair in bf.knnMatch(d1, d2, k=2):
        if len(pair) == 2 and pair[0].distance < ratio * pair[1].distance:
            good[pair[0].queryIdx] = pair[0].trainIdx
    if mutual:
        back = {m.queryIdx: m.trainIdx for m in bf.match(d2, d1)}
        good = {q: t for q, t in good.items() if back.get(t) == q}
    idx = sorted(good.items())
    x1 = np.array([pts1[q] for q, _ in idx], dtype=float).reshape(-1, 2)
    x2 = np.array([pts2[t] for _, t in idx], dtype=float).reshape(-1, 2)
    return x1, x2


def match_images(path1, path2, *, both_sizes: bool = False, **kw):
    """Read two images and match them; returns (x1, x2, (width, height)), or with
    ``both_sizes`` (x1, x2, ((w1, h1), (w2, h2))) for images that may differ in size (a
    camera turned a quarter turn gives a portrait image)."""
    a, b = read_image(path1), read_image(path2)
    if a.shape != b.shape and not both_sizes:
        raise ImageError(
            f"the images differ in size ({a.shape[1]}x{a.shape[0]} and {b.shape[1]}x{b.shape[0]}); "
            "give both sizes (both_sizes=True)"
        )
    x1, x2 = match_features(a, b, **kw)
    size1, size2 = (a.shape[1], a.shape[0]), (b.shape[1], b.shape[0])
    return x1, x2, ((size1, size2) if both_sizes else size1)
