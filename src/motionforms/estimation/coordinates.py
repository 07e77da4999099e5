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

__all__ = ["Coordinates"]


@dataclass(frozen=True)
class Coordinates:
    origin: tuple[float, float]
    scale: float
    focal_given: bool

    @classmethod
    def for_image(
        cls,
        image_size: tuple[float, float],
        focal: float | None = None,
        principal_point: tuple[float, float] | None = None,
    ) -> Coordinates:
        w, h = image_size
        c = principal_point if principal_point is not None else ((w - 1) / 2.0, (h - 1) / 2.0)
        s = float(focal) if focal is not None else (w + h) / 2.0
        return cls((float(c[0]), float(c[1])), s, focal is not None)

    @property
    def T(self) -> np.ndarray:
        """3x3 map from homogeneous pixels to internal coordinates."""
        s, (cx, cy) = self.scale, self.origin
        return np.array([[1 / s, 0, -cx / s], [0, 1 / s, -cy / s], [0, 0, 1.0]])

    def to_internal(self, x: np.ndarray) -> np.ndarray:
        return (np.asarray(x, float) - np.array(self.origin)) / self.scale

    def to_pixels(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x, float) * self.scale + np.array(self.origin)

    def homography_to_pixels(self, H: np.ndarray) -> np.ndarray:
        """x2 ~ H x1 internally -> x2_px ~ H_px x1_px."""
        T = self.T
        Hp = np.linalg.inv(T) @ H @ T
        return Hp / np.linalg.norm(Hp)

    def fundamental_to_pixels(self, F: np.ndarray) -> np.ndarray:
        """x2' F x1 = 0 internally -> x2_px' F_px x1_px = 0."""
        T = self.T
        Fp = T.T @ F @ T
        return Fp / np.linalg.norm(Fp)

    def to_dict(self) -> dict:
        return {"origin": list(self.origin), "scale": self.scale, "focal_given": self.focal_given}
