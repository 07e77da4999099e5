"""Pixel coordinates to the internal frame of the forms, and back.

Forms with a known principal point (c1) assume the origin at the principal point; forms with a
known focal (f1) assume units of the focal length. So internal coordinates are
``x = (x_px - c) / s`` with ``c`` the principal point (default: the image centre) and ``s`` the
focal when given, else a fixed normalising scale (half the image diagonal's projection,
``(W + H) / 2``). The transform is isotropic: an anisotropic one (Hartley's conditioning) would
change which entries of a form are equal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Coordinates", "printable"]


@dataclass(frozen=True)
class Coordinates:
    origin: tuple[float, float]
    scale: float
    focal_given: bool
    #: the second view's origin where its image differs in size (a camera turned a quarter
    #: turn gives a portrait image); None: the first view's
    origin2: tuple[float, float] | None = None

    @classmethod
    def for_image(
        cls,
        image_size: tuple[float, float],
        focal: float | None = None,
        principal_point: tuple[float, float] | None = None,
        image_size2: tuple[float, float] | None = None,
        principal_point2: tuple[float, float] | None = None,
    ) -> Coordinates:
        """Origins at the principal points (default: each image's centre), scale the focal if
        given, else (W + H) / 2 of the first image."""
        w, h = image_size
        c = principal_point if principal_point is not None else ((w - 1) / 2.0, (h - 1) / 2.0)
        s = float(focal) if focal is not None else (w + h) / 2.0
        c2 = principal_point2
        if c2 is None and image_size2 is not None and tuple(image_size2) != (w, h):
            c2 = ((image_size2[0] - 1) / 2.0, (image_size2[1] - 1) / 2.0)
        o2 = None if c2 is None else (float(c2[0]), float(c2[1]))
        if o2 is not None and o2 == (float(c[0]), float(c[1])):
            o2 = None
        return cls((float(c[0]), float(c[1])), s, focal is not None, o2)

    @property
    def second_origin(self) -> tuple[float, float]:
        return self.origin if self.origin2 is None else self.origin2

    def _T(self, origin) -> np.ndarray:
        s, (cx, cy) = self.scale, origin
        return np.array([[1 / s, 0, -cx / s], [0, 1 / s, -cy / s], [0, 0, 1.0]])

    @property
    def T(self) -> np.ndarray:
        """3x3 map from the first view's homogeneous pixels to internal coordinates."""
        return self._T(self.origin)

    @property
    def T2(self) -> np.ndarray:
        """The same for the second view."""
        return self._T(self.second_origin)

    def to_internal(self, x: np.ndarray) -> np.ndarray:
        """First view's pixels to internal coordinates."""
        return (np.asarray(x, float) - np.array(self.origin)) / self.scale

    def to_internal2(self, x: np.ndarray) -> np.ndarray:
        """Second view's pixels to internal coordinates."""
        return (np.asarray(x, float) - np.array(self.second_origin)) / self.scale

    def to_pixels(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x, float) * self.scale + np.array(self.origin)

    def homography_to_pixels(self, H: np.ndarray) -> np.ndarray:
        """x2 ~ H x1 internally -> x2_px ~ H_px x1_px."""
        Hp = np.linalg.inv(self.T2) @ H @ self.T
        return Hp / np.linalg.norm(Hp)

    def fundamental_to_pixels(self, F: np.ndarray) -> np.ndarray:
        """x2' F x1 = 0 internally -> x2_px' F_px x1_px = 0."""
        Fp = self.T2.T @ F @ self.T
        return Fp / np.linalg.norm(Fp)

    def to_dict(self) -> dict:
        """The analysis JSON's ``coordinates``: origin (and the second view's, where it
        differs) in pixels, scale in pixels per internal unit."""
        d = {"origin": list(self.origin), "scale": self.scale}
        if self.origin2 is not None:
            d["origin_2"] = list(self.origin2)
        return d


def printable(M: np.ndarray) -> list:
    """M divided by its norm with the sign of its largest entry (a stable printed sign),
    rounded to 12 decimals, as nested lists."""
    M = np.asarray(M, float)
    i = np.unravel_index(np.argmax(np.abs(M)), M.shape)
    return (M / (np.linalg.norm(M) * np.sign(M[i]))).round(12).tolist()
