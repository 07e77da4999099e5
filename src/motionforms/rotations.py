"""Rotations: the cross-product matrix, Rodrigues' formula and the angle-axis of a rotation.

Angles in degrees at this surface (what reports print), radians only where named so.
"""

from __future__ import annotations

import numpy as np

__all__ = ["angle_axis", "cross_matrix", "half_turn", "rotation", "rotation_vector"]


def cross_matrix(v) -> np.ndarray:
    """[v]x, the matrix of the cross product v x ."""
    v = np.asarray(v, float)
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rotation(axis, angle_deg: float) -> np.ndarray:
    """The rotation by ``angle_deg`` about ``axis`` (any length; right-handed), by Rodrigues'
    formula."""
    axis = np.asarray(axis, float)
    k = cross_matrix(axis / np.linalg.norm(axis))
    t = np.radians(angle_deg)
    return np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * k @ k


def rotation_vector(r) -> np.ndarray:
    """The rotation of the rotation vector ``r`` (its norm the angle in radians)."""
    r = np.asarray(r, float)
    angle = float(np.linalg.norm(r))
    if angle < 1e-15:
        return np.eye(3)
    return rotation(r, np.degrees(angle))


def angle_axis(R) -> tuple[float, np.ndarray]:
    """Angle in [0, 180] degrees and unit axis of a rotation matrix (near 0 or 180 degrees,
    where the antisymmetric part vanishes, the axis is the eigenvector of eigenvalue 1)."""
    R = np.asarray(R, float)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    c = np.clip((np.trace(R) - 1) / 2, -1.0, 1.0)
    ang = np.arctan2(np.linalg.norm(w) / 2, c)
    if np.linalg.norm(w) > 1e-6:
        return float(np.degrees(ang)), w / np.linalg.norm(w)
    vals, vecs = np.linalg.eigh((R + R.T) / 2)
    return float(np.degrees(ang)), vecs[:, np.argmax(vals)]


def half_turn(t) -> np.ndarray:
    """The rotation by half a turn about the direction t."""
    t = np.asarray(t, float)
    return 2 * np.outer(t, t) / (t @ t) - np.eye(3)
