"""Radial lens distortion: the one-parameter division model in the general homography.

Real lenses bend lines. Between two views of a plane, or of a rotating camera, distorted
matches fit no homography exactly, and a fundamental matrix with its epipole near the centre
absorbs the radial part of the error: the H-or-F choice then says "3-D scene" for a zoom or a
pan. Fitzgibbon's division model (CVPR 2001), with the distortion centre at the principal point
(the internal origin) and the same lens in both views,

    x_u = x_d / (1 + lambda |x_d|^2)        (internal coordinates),

adds one parameter to the general H. It is fitted by Levenberg-Marquardt from the robust
general H on its inliers and kept only where the data ask for it, by the same criterion as every
form (one parameter more must pay its penalty): then the matches are undistorted and every
form is fitted to the undistorted matches. The division model and its parameter are reported
(``Analysis.distortion``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..options import LensOptions

__all__ = [
    "Distortion",
    "distort",
    "fit_homography_division",
    "transfer_residuals",
    "undistort",
]


@dataclass(frozen=True)
class Distortion:
    """A fitted division model: ``lam`` in internal units (``lam / scale**2`` per px^2)."""

    lam: float
    std: float
    scale: float  # px per internal unit

    @property
    def per_px2(self) -> float:
        return self.lam / self.scale**2

    def to_dict(self, corner_px: float) -> dict:
        """JSON: lambda per px^2 and what it does at ``corner_px`` from the centre."""
        r = corner_px / self.scale
        moved = corner_px * abs(1 / (1 + self.lam * r * r) - 1)
        return {
            "model": "division",
            "lambda_per_px2": self.per_px2,
            "lambda_per_px2_std": self.std / self.scale**2,
            "corner_shift_px": round(float(moved), 3),
        }


def undistort(x: np.ndarray, lam) -> np.ndarray:
    """Division-model undistortion of internal coordinates (origin at the distortion centre),
    points ``x`` (..., 2); ``lam`` a number or an array broadcasting against ``x[..., 0]``."""
    return x / (1.0 + lam * np.einsum("...i,...i->...", x, x))[..., None]


def distort(x: np.ndarray, lam) -> np.ndarray:
    """The inverse of :func:`undistort`: r_d / r_u = 2 / (1 + sqrt(1 - 4 lam r_u^2)); where
    the root is not real (no distorted point maps there) the point is sent far away."""
    d = 1.0 - 4.0 * lam * np.einsum("...i,...i->...", x, x)
    f = np.where(d > 0, 2.0 / (1.0 + np.sqrt(np.maximum(d, 0.0))), 1e6)
    return x * f[..., None]


def _transfer_many(hs: np.ndarray, lams: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Transfer errors a -> b in the distorted second image (a undistorted, mapped by H and
    distorted again) for m parameter sets at once: hs (m, 9), lams (m,) -> (m, 2n)."""
    H = hs.reshape(-1, 3, 3)
    lam = np.asarray(lams, dtype=float)[:, None]
    p = np.einsum("mnj,mij->mni", undistort(a[None], lam), H[:, :, :2]) + H[:, None, :, 2]
    return (distort(p[..., :2] / p[..., 2:3], lam) - b[None]).reshape(len(H), -1)


def _transfer(h: np.ndarray, a: np.ndarray, b: np.ndarray, lam: float) -> np.ndarray:
    """:func:`_transfer_many` for one parameter set: (2n,)."""
    return _transfer_many(h[None], np.array([lam]), a, b)[0]


def fit_homography_division(
    M: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    iters: int = 30,
    free_lambda: bool = True,
    max_lambda: float = LensOptions.max_lambda,
) -> tuple[np.ndarray, float, float]:
    """H and lambda minimising the transfer error of the undistorted matches ``a -> b``
    (internal coordinates, inliers only), from the homography ``M``; returns (H of unit norm,
    lambda, its standard error in units of the residuals' scale, i.e. to be multiplied by
    sigma). Levenberg-Marquardt on 9 parameters (8 with ``free_lambda=False``: the same fit
    of H alone, for a like-for-like comparison), numerical Jacobian (one fit per pair)."""
    H0 = M / M.flat[np.argmax(np.abs(M))]
    j = int(np.argmax(np.abs(H0)))
    free = [i for i in range(9) if i != j]

    def unpack(p):
        h = np.empty(9)
        h[j] = 1.0
        h[free] = p[:8]
        return h, float(np.clip(p[8], -max_lambda, max_lambda)) if free_lambda else 0.0

    def res(p):
        h, lam = unpack(p)
        return _transfer(h, a, b, lam)

    npar = 9 if free_lambda else 8

    def jacobian(p, r):  # forward differences, the perturbed parameter sets in one batch
        steps = 1e-6 * np.maximum(np.abs(p), 1e-3)
        P = p[None] + np.diag(steps)
        hs = np.ones((npar, 9))
        hs[:, free] = P[:, :8]
        lams = np.clip(P[:, 8], -max_lambda, max_lambda) if free_lambda else np.zeros(npar)
        return ((_transfer_many(hs, lams, a, b) - r[None]) / steps[:, None]).T

    p = np.append(H0.ravel()[free], 0.0)[:npar]
    r = res(p)
    cost, mu = float(r @ r), 1e-3
    J = None
    for _ in range(iters):
        J = jacobian(p, r)
        A, g = J.T @ J, J.T @ r
        while True:
            try:
                dp = np.linalg.solve(A + mu * np.diag(np.diag(A) + 1e-12), -g)
            except np.linalg.LinAlgError:
                dp = np.zeros(npar)
            q = p + dp
            rq = res(q)
            cq = float(rq @ rq)
            if cq < cost:
                p, r, mu = q, rq, mu / 3
                improved = cost - cq > 1e-6 * cost
                cost = cq
                break
            mu *= 4
            if mu > 1e8:
                improved = False
                break
        if not improved:
            break
    h, lam = unpack(p)
    std = np.inf
    if J is not None and free_lambda:
        try:
            std = float(np.sqrt(max(np.linalg.inv(J.T @ J)[8, 8], 0.0)))
        except np.linalg.LinAlgError:
            pass
    H = h.reshape(3, 3)
    return H / np.linalg.norm(H), lam, std


def transfer_residuals(H: np.ndarray, lam: float, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared transfer errors a -> b in the distorted second image, halved: with noise in both
    views (sigma each, and H about a similarity) a transfer error has twice the variance of the
    Sampson distance, so these compare with Sampson residuals at the same sigma."""
    t = _transfer(H.ravel() / np.linalg.norm(H), a, b, lam).reshape(-1, 2)
    return 0.5 * np.einsum("ij,ij->i", t, t)
