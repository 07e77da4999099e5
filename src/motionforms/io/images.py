"""Images in: reading, feature detection and matching (OpenCV).

An image's size is read from its header (Pillow) and refused over
:attr:`~motionforms.options.LimitOptions.max_pixels` before it is decoded; features are
detected on at most :attr:`~motionforms.options.LimitOptions.feature_pixels` (a larger image
is reduced for the detection, its keypoints mapped back to full resolution).
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np

from ..errors import ImageError, LimitExceededError
from ..options import LimitOptions
from .files import existing_file, shown

__all__ = ["ImageError", "read_image", "match_features", "match_descriptors", "match_images"]


def _cv2():
    try:
        import cv2
    except ImportError:  # pragma: no cover - opencv is a dependency
        raise ImageError(
            "OpenCV is needed for images: pip install opencv-python-headless"
        ) from None
    return cv2


#: The smallest side an image may have for features to be detected in it (SIFT's descriptor
#: spans 16 px at the finest scale; ORB's pyramid of a 1 px image fails inside OpenCV).
MIN_SIDE = 16


def header_pixels(path: str | Path) -> tuple[int, str] | None:
    """The image's pixels and its size in words, from the file's header without decoding it;
    None for a format Pillow does not know (OpenCV may still read it)."""
    from PIL import Image, UnidentifiedImageError

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Pillow's own decompression-bomb warning
        try:
            with Image.open(path) as im:
                w, h = im.size
                return w * h, f"{w} x {h} pixels"
        except Image.DecompressionBombError as exc:  # over twice Pillow's own limit
            m = re.search(r"\((\d+) pixels\)", str(exc))
            return (int(m.group(1)), f"{m.group(1)} pixels") if m else (1 << 62, "huge")
        except (UnidentifiedImageError, OSError, ValueError, SyntaxError):
            return None


def read_image(path: str | Path, *, max_pixels: int = LimitOptions.max_pixels) -> np.ndarray:
    """A grey-level image (uint8), or :class:`ImageError` saying why it cannot be read;
    :class:`LimitExceededError` for an image of more than ``max_pixels`` pixels (read from its
    header, before decoding)."""
    cv2 = _cv2()
    path = existing_file(path, "image", ImageError)
    size = header_pixels(path)
    if size is not None and size[0] > max_pixels:
        raise LimitExceededError(
            f"{shown(path)} is {size[1]}, over the limit of {max_pixels}: "
            "raise it with max_pixels=... (LimitOptions.max_pixels), or --max-pixels on the "
            "command line"
        )
    try:
        img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    except cv2.error as exc:  # over OpenCV's own pixel limit, for a format Pillow does not know
        raise ImageError(f"{shown(path)} cannot be decoded: {_cv2_message(exc)}") from None
    if img is None:
        raise ImageError(
            f"{shown(path)} is not an image OpenCV can decode (truncated or another format)"
        )
    if _truncated_jpeg(path):
        raise ImageError(
            f"{shown(path)} is a truncated JPEG: its end is missing (OpenCV would fill it grey)"
        )
    return img


def _truncated_jpeg(path: Path) -> bool:
    """A JPEG without its end-of-image marker (libjpeg decodes what it has and greys the
    rest); a file with data after the marker is asked of Pillow, which decodes it whole."""
    with open(path, "rb") as f:
        if f.read(2) != b"\xff\xd8":
            return False
        f.seek(max(0, path.stat().st_size - 2))
        if f.read(2) == b"\xff\xd9":
            return False
    from PIL import Image

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with Image.open(path) as im:
                im.load()
    except Exception:  # noqa: BLE001 - Pillow's truncation is an OSError, others vary
        return True
    return False


def _cv2_message(exc: Exception) -> str:
    """OpenCV's error without its source file and line: the ``(-215:...)`` part."""
    text = str(exc).strip()
    return text.split("error: ", 1)[-1] if "error: " in text else text


def _gray(img, name: str) -> np.ndarray:
    img = np.asarray(img)
    if img.ndim != 2 or img.dtype != np.uint8:
        raise ImageError(
            f"{name} must be a grey-level uint8 image (H, W), got {img.dtype} of shape {img.shape}"
        )
    if min(img.shape) < MIN_SIDE:
        raise ImageError(
            f"{name} is {img.shape[1]} x {img.shape[0]} pixels: too small to detect features in "
            f"(at least {MIN_SIDE} px a side)"
        )
    return img


def _detect(det, img: np.ndarray, feature_pixels: int):
    """Keypoints (positions at full resolution) and descriptors, detected on the image reduced
    to at most ``feature_pixels`` pixels."""
    cv2 = _cv2()
    h, w = img.shape
    small = img
    if w * h > feature_pixels:
        s = (feature_pixels / (w * h)) ** 0.5
        size = (max(MIN_SIDE, int(w * s)), max(MIN_SIDE, int(h * s)))
        small = cv2.resize(img, size, interpolation=cv2.INTER_AREA)
    try:
        k, d = det.detectAndCompute(small, None)
    except cv2.error as exc:
        raise ImageError(f"feature detection failed: {_cv2_message(exc)}") from None
    sx, sy = w / small.shape[1], h / small.shape[0]
    return [((x + 0.5) * sx - 0.5, (y + 0.5) * sy - 0.5) for x, y in (p.pt for p in k)], d


def match_features(
    img1: np.ndarray, img2: np.ndarray, *, method: str = "sift", ratio: float = 0.8,
    mutual: bool = True, max_features: int = 8000,
    feature_pixels: int = LimitOptions.feature_pixels,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Matched keypoints (x1, x2), each (N, 2) in pixels: SIFT (default) or ORB, Lowe's ratio
    test, and (by default) the mutual-best check. Images over ``feature_pixels`` pixels are
    reduced for the detection; the keypoints are returned at full resolution."""
    cv2 = _cv2()
    img1, img2 = _gray(img1, "the first image"), _gray(img2, "the second image")
    if method == "sift":
        det = cv2.SIFT_create(nfeatures=max_features)
    elif method == "orb":
        det = cv2.ORB_create(nfeatures=max_features)
    else:
        raise ImageError(f"unknown feature method {method!r}; choose 'sift' or 'orb'")
    p1, d1 = _detect(det, img1, feature_pixels)
    p2, d2 = _detect(det, img2, feature_pixels)
    return match_descriptors(p1, d1, p2, d2, method, ratio=ratio, mutual=mutual)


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


def match_images(path1, path2, *, both_sizes: bool = False,
                 limits: LimitOptions | None = None, **kw):  # fmt: skip
    """Read two images and match them; returns (x1, x2, (width, height)), or with
    ``both_sizes`` (x1, x2, ((w1, h1), (w2, h2))) for images that may differ in size (a
    camera turned a quarter turn gives a portrait image). ``limits``: the images' pixels, and
    the pixels features are detected on."""
    limits = limits or LimitOptions()
    a = read_image(path1, max_pixels=limits.max_pixels)
    b = read_image(path2, max_pixels=limits.max_pixels)
    if a.shape != b.shape and not both_sizes:
        raise ImageError(
            f"the images differ in size ({a.shape[1]}x{a.shape[0]} and {b.shape[1]}x{b.shape[0]}); "
            "give both sizes (both_sizes=True)"
        )
    x1, x2 = match_features(a, b, feature_pixels=limits.feature_pixels, **kw)
    size1, size2 = (a.shape[1], a.shape[0]), (b.shape[1], b.shape[0])
    return x1, x2, ((size1, size2) if both_sizes else size1)
