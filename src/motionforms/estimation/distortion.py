"""Radial lens distortion: the one-parameter division model in the general homography and in
the general fundamental matrix.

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

A 3-D scene seen through the same lens gives the radial fundamental matrix (Fitzgibbon's
9-point problem; PoseLib's radial F): ``x2u' F x1u = 0`` on the undistorted points. It is fitted
the same way from the robust general F (:func:`fit_fundamental_division`), its residuals the
Sampson distances in the distorted images (the epipolar constraint's gradient taken through the
undistortion), so that it is compared with the general F at the same noise level.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..options import LensOptions
from .kernels.linalg import _cholesky
from .kernels.residuals import _epipolar
from .lm import _damped_step

__all__ = [
    "Distortion",
    "distort",
    "epipolar_division_residuals",
    "fit_fundamental_division",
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
    with np.errstate(divide="ignore", invalid="ignore"):  # the circle 1 + lam r^2 = 0: inf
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
    with np.errstate(divide="ignore", invalid="ignore"):  # a point mapped to infinity: inf
        p = np.einsum("mnj,mij->mni", undistort(a[None], lam), H[:, :, :2]) + H[:, None, :, 2]
        return (distort(p[..., :2] / p[..., 2:3], lam) - b[None]).reshape(len(H), -1)


def _transfer(h: np.ndarray, a: np.ndarray, b: np.ndarray, lam: float) -> np.ndarray:
    """:func:`_transfer_many` for one parameter set: (2n,)."""
    return _transfer_many(h[None], np.array([lam]), a, b)[0]


@njit(error_model="numpy", cache=True)
def _division_residuals(h, lam, a, b, r):
    """:func:`_transfer` of one parameter set into r (2n,); returns the cost r'r."""
    cost = 0.0
    for i in range(a.shape[0]):
        x, y = a[i, 0], a[i, 1]
        s = 1.0 + lam * (x * x + y * y)
        ux, uy = x / s, y / s
        p0 = h[0] * ux + h[1] * uy + h[2]
        p1 = h[3] * ux + h[4] * uy + h[5]
        p2 = h[6] * ux + h[7] * uy + h[8]
        qx, qy = p0 / p2, p1 / p2
        d = 1.0 - 4.0 * lam * (qx * qx + qy * qy)
        f = 2.0 / (1.0 + np.sqrt(d)) if d > 0 else 1e6
        r[2 * i] = f * qx - b[i, 0]
        r[2 * i + 1] = f * qy - b[i, 1]
        cost += r[2 * i] * r[2 * i] + r[2 * i + 1] * r[2 * i + 1]
    return cost


@njit(error_model="numpy", cache=True)
def _division_jacobian(h, lam, a, JT):
    """The analytic Jacobian of :func:`_division_residuals`, transposed, into JT (10, 2n): rows
    0-8 over the entries of h, row 9 over lambda. With u = x / (1 + lam |x|^2), q = H(u) and
    f(lam, |q|^2) the distortion factor, the root of lam |q|^2 f^2 - f + 1 = 0, df = f^2
    (|q|^2 dlam + lam d|q|^2) / sqrt(1 - 4 lam |q|^2); where the root is not real f is the
    constant 1e6 (no derivative)."""
    for i in range(a.shape[0]):
        x, y = a[i, 0], a[i, 1]
        r2 = x * x + y * y
        s = 1.0 + lam * r2
        ux, uy = x / s, y / s
        p0 = h[0] * ux + h[1] * uy + h[2]
        p1 = h[3] * ux + h[4] * uy + h[5]
        p2 = h[6] * ux + h[7] * uy + h[8]
        w = 1.0 / p2
        qx, qy = p0 * w, p1 * w
        ru2 = qx * qx + qy * qy
        d = 1.0 - 4.0 * lam * ru2
        if d > 0:
            sd = np.sqrt(d)
            f = 2.0 / (1.0 + sd)
            c = f * f / sd  # df = c (|q|^2 dlam + lam d|q|^2)
        else:
            f, c = 1e6, 0.0
        # the residual (f qx - b0, f qy - b1) moves by f dq + q df, df = 2 c lam (q . dq) for H;
        # per unit of dq = (dx, dy): x row (f + k qx^2, k qx qy), y row (k qx qy, f + k qy^2)
        k = 2.0 * c * lam
        kxx, kxy, kyy = f + k * qx * qx, k * qx * qy, f + k * qy * qy
        i0, i1 = 2 * i, 2 * i + 1
        # dqx / dh0..2 = (ux, uy, 1) w, dqy / dh3..5 = the same, dq / dh6..8 = -q (ux, uy, 1) w
        vx, vy, v1 = ux * w, uy * w, w
        JT[0, i0], JT[1, i0], JT[2, i0] = kxx * vx, kxx * vy, kxx * v1
        JT[0, i1], JT[1, i1], JT[2, i1] = kxy * vx, kxy * vy, kxy * v1
        JT[3, i0], JT[4, i0], JT[5, i0] = kxy * vx, kxy * vy, kxy * v1
        JT[3, i1], JT[4, i1], JT[5, i1] = kyy * vx, kyy * vy, kyy * v1
        ex = -(kxx * qx + kxy * qy)
        ey = -(kxy * qx + kyy * qy)
        JT[6, i0], JT[7, i0], JT[8, i0] = ex * vx, ex * vy, ex * v1
        JT[6, i1], JT[7, i1], JT[8, i1] = ey * vx, ey * vy, ey * v1
        # lambda: du / dlam = -u |x|^2 / s, then through H, and the direct term c |q|^2
        t = -r2 / s
        dux, duy = ux * t, uy * t
        e2 = h[6] * dux + h[7] * duy
        dx = (h[0] * dux + h[1] * duy - qx * e2) * w
        dy = (h[3] * dux + h[4] * duy - qy * e2) * w
        cr = c * ru2
        JT[9, i0] = kxx * dx + kxy * dy + qx * cr
        JT[9, i1] = kxy * dx + kyy * dy + qy * cr


@njit(error_model="numpy", cache=True)
def _lm_division(m, a, b, iters, free_lambda, max_lambda):
    """Levenberg-Marquardt of :func:`fit_homography_division` in one call, from the
    homography m (9,) scaled to its largest entry h0[j] = 1 (fixed). Returns (h of unit norm,
    lambda, the standard error of lambda in units of the residuals' scale, the final cost)."""
    h0 = m / m[np.argmax(np.abs(m))]
    j = np.argmax(np.abs(h0))
    n = a.shape[0]
    npar = 9 if free_lambda else 8
    free = np.empty(8, np.int64)  # the free entries of h
    k = 0
    for i in range(9):
        if i != j:
            free[k] = i
            k += 1
    col = np.empty(npar, np.int64)  # the parameters' rows of the Jacobian (lambda: 9)
    col[:8] = free
    if free_lambda:
        col[8] = 9
    p = np.zeros(npar)
    for k in range(8):
        p[k] = h0[free[k]]
    h = h0.copy()
    h[j] = 1.0
    hq = h.copy()
    r = np.empty(2 * n)
    rq = np.empty(2 * n)
    JT = np.empty((10, 2 * n))
    A = np.empty((npar, npar))
    L = np.empty((npar, npar))
    g = np.empty(npar)
    dp = np.empty(npar)
    q = np.empty(npar)
    lam = 0.0
    cost = _division_residuals(h, lam, a, b, r)
    mu = 1e-3
    have_j = False
    for _ in range(iters):
        _division_jacobian(h, lam, a, JT)
        have_j = True
        G = JT @ JT.T  # over all 9 entries of h and lambda
        gr = JT @ r
        for u in range(npar):
            g[u] = gr[col[u]]
            for v in range(npar):
                A[u, v] = G[col[u], col[v]]
        if free_lambda and not -max_lambda <= p[8] < max_lambda:  # lambda clipped
            g[8] = 0.0
            for u in range(npar):
                A[u, 8] = A[8, u] = 0.0
        improved = False
        while True:
            _damped_step(A, g, mu, dp)
            for u in range(npar):
                q[u] = p[u] + dp[u]
            for k in range(8):
                hq[free[k]] = q[k]
            lq = min(max(q[8], -max_lambda), max_lambda) if free_lambda else 0.0
            cq = _division_residuals(hq, lq, a, b, rq)
            if cq < cost:
                p[:] = q
                h[:] = hq
                lam = lq
                r, rq = rq, r
                mu /= 3
                improved = cost - cq > 1e-6 * cost
                cost = cq
                break
            mu *= 4
            if mu > 1e8:
                break
        if not improved:
            break
    std = np.inf
    if have_j and free_lambda and _cholesky(A, L, False):
        # (A^-1)[8, 8] = 1 / L[8, 8]^2 for the last row of the Cholesky factor
        std = 1.0 / L[8, 8]
    return h / np.sqrt((h * h).sum()), lam, std, cost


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
    sigma; inf with ``free_lambda=False`` or where J'J is singular). Levenberg-Marquardt on 9
    parameters (H with its largest entry of ``M`` fixed to 1, and lambda clipped to
    [-max_lambda, max_lambda]; 8 with ``free_lambda=False``: the same fit of H alone, for a
    like-for-like comparison), analytic Jacobian, at most ``iters`` iterations; compiled
    (:func:`_lm_division`, one call per fit)."""
    h, lam, std, _ = _lm_division(
        np.ascontiguousarray(M, dtype=np.float64).reshape(9),
        np.ascontiguousarray(a, dtype=np.float64),
        np.ascontiguousarray(b, dtype=np.float64),
        int(iters),
        bool(free_lambda),
        float(max_lambda),
    )
    return h.reshape(3, 3), lam, std


def _fit_homography_division_numpy(
    M: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    iters: int = 30,
    free_lambda: bool = True,
    max_lambda: float = LensOptions.max_lambda,
) -> tuple[np.ndarray, float, float]:
    """The pure-numpy reference of :func:`fit_homography_division` (a Python-level loop, a
    forward-difference Jacobian of :func:`_transfer_many`): the same fit, kept for the tests
    of the compiled kernel."""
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


@njit(error_model="numpy", cache=True)
def _epipolar_division(f, lam, a, b, r):
    """Signed Sampson distances of ``x2u' F x1u = 0`` (F = f (9,), row-major) in the distorted
    images, into r (n,); returns the cost r'r. With u = x / s, s = 1 + lam |x|^2, the gradient
    of the constraint in a distorted point is J' l[:2], J = I / s - 2 lam x x' / s^2."""
    cost = 0.0
    for i in range(a.shape[0]):
        x, y, u, v = a[i, 0], a[i, 1], b[i, 0], b[i, 1]
        s1 = 1.0 + lam * (x * x + y * y)
        s2 = 1.0 + lam * (u * u + v * v)
        x1, y1, x2, y2 = x / s1, y / s1, u / s2, v / s2
        # l2 = F x1u (the line in view 2), l1 = F' x2u (in view 1): their first two entries
        l20, l21, l10, l11, num, _ = _epipolar(f, x1, y1, x2, y2)
        d1 = 2.0 * lam * (x * l10 + y * l11) / (s1 * s1)
        g1x, g1y = l10 / s1 - d1 * x, l11 / s1 - d1 * y
        d2 = 2.0 * lam * (u * l20 + v * l21) / (s2 * s2)
        g2x, g2y = l20 / s2 - d2 * u, l21 / s2 - d2 * v
        den = g1x * g1x + g1y * g1y + g2x * g2x + g2y * g2y
        r[i] = num / np.sqrt(max(den, 1e-300))
        cost += r[i] * r[i]
    return cost


@njit(error_model="numpy", cache=True)
def _rank2(p, cols, fixed, f):
    """F of rank 2 from its parameters p: the entries of two columns (cols[0], cols[1]; the
    entry ``fixed`` of those six is 1) and the third column cols[2] = p[5] c0 + p[6] c1."""
    k = 0
    for t in range(6):
        c, row = cols[t // 3], t % 3
        if t == fixed:
            f[3 * row + c] = 1.0
        else:
            f[3 * row + c] = p[k]
            k += 1
    for row in range(3):
        f[3 * row + cols[2]] = p[5] * f[3 * row + cols[0]] + p[6] * f[3 * row + cols[1]]


@njit(error_model="numpy", cache=True)
def _lm_f_division(m, a, b, iters, free_lambda, max_lambda):
    """Levenberg-Marquardt of :func:`fit_fundamental_division` in one call, from m (9,): F of
    rank 2 on 7 parameters (:func:`_rank2`; the dependent column is the one m's null vector
    weighs most) and lambda (clipped to +-max_lambda), forward-difference Jacobian. Returns (f
    of unit norm, lambda, the standard error of lambda in units of the residuals' scale, the
    final cost)."""
    M = m.reshape(3, 3)
    U, S, Vt = np.linalg.svd(M)
    v = Vt[2]  # F v = 0 once F is of rank 2
    j = np.argmax(np.abs(v))
    cols = np.empty(3, np.int64)
    cols[0], cols[1], cols[2] = (j + 1) % 3, (j + 2) % 3, j
    M2 = (U * np.array([S[0], S[1], 0.0])) @ Vt
    six = np.empty(6)
    for t in range(6):
        six[t] = M2[t % 3, cols[t // 3]]
    fixed = np.argmax(np.abs(six))
    n = a.shape[0]
    npar = 8 if free_lambda else 7
    p = np.zeros(npar)
    k = 0
    for t in range(6):
        if t != fixed:
            p[k] = six[t] / six[fixed]
            k += 1
    p[5], p[6] = -v[cols[0]] / v[j], -v[cols[1]] / v[j]
    f = np.empty(9)
    fq = np.empty(9)
    _rank2(p, cols, fixed, f)
    r = np.empty(n)
    rq = np.empty(n)
    rd = np.empty(n)
    JT = np.empty((npar, n))
    L = np.empty((npar, npar))
    dp = np.empty(npar)
    q = np.empty(npar)
    lam = 0.0
    cost = _epipolar_division(f, lam, a, b, r)
    mu = 1e-3
    A = np.zeros((npar, npar))
    il = npar - 1  # lambda's index where it is free
    have_j = False
    for _ in range(iters):
        for u in range(npar):  # forward differences, one parameter at a time
            step = 1e-7 * max(abs(p[u]), 1e-2)
            q[:] = p
            q[u] += step
            _rank2(q, cols, fixed, fq)
            lq = q[il] if free_lambda else 0.0
            _epipolar_division(fq, lq, a, b, rd)
            for i in range(n):
                JT[u, i] = (rd[i] - r[i]) / step
        have_j = True
        A = JT @ JT.T
        g = JT @ r
        if free_lambda and not -max_lambda < p[il] < max_lambda:  # lambda at its bound
            g[il] = 0.0
            for u in range(npar):
                A[u, il] = A[il, u] = 0.0
            A[il, il] = 1.0
        improved = False
        while True:
            _damped_step(A, g, mu, dp)
            for u in range(npar):
                q[u] = p[u] + dp[u]
            if free_lambda:
                q[il] = min(max(q[il], -max_lambda), max_lambda)
            _rank2(q, cols, fixed, fq)
            lq = q[il] if free_lambda else 0.0
            cq = _epipolar_division(fq, lq, a, b, rq)
            if cq < cost:
                p[:] = q
                f[:] = fq
                lam = lq
                r, rq = rq, r
                mu /= 3
                improved = cost - cq > 1e-6 * cost
                cost = cq
                break
            mu *= 4
            if mu > 1e8:
                break
        if not improved:
            break
    std = np.inf
    if have_j and free_lambda and _cholesky(A, L, False):
        std = 1.0 / L[il, il]
    return f / np.sqrt((f * f).sum()), lam, std, cost


def fit_fundamental_division(
    M: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    iters: int = 30,
    free_lambda: bool = True,
    max_lambda: float = LensOptions.max_lambda,
) -> tuple[np.ndarray, float, float]:
    """F and lambda minimising the Sampson distances, in the distorted images, of the
    undistorted matches ``a -> b`` to ``x2u' F x1u = 0`` (internal coordinates, inliers only),
    from the fundamental matrix ``M``; returns (F of unit norm, lambda, its standard error in
    units of the residuals' scale). As :func:`fit_homography_division`: F of rank 2 on 7
    parameters and lambda (with ``free_lambda=False`` the same fit of F alone, the like-for-like
    reference), compiled (:func:`_lm_f_division`)."""
    f, lam, std, _ = _lm_f_division(
        np.ascontiguousarray(M, dtype=np.float64).reshape(9),
        np.ascontiguousarray(a, dtype=np.float64),
        np.ascontiguousarray(b, dtype=np.float64),
        int(iters),
        bool(free_lambda),
        float(max_lambda),
    )
    return f.reshape(3, 3), lam, std


def epipolar_division_residuals(F: np.ndarray, lam: float, a: np.ndarray, b: np.ndarray):
    """Squared Sampson distances (the F's residuals) of the matches under F and the division
    model lambda, in the distorted images (:func:`fit_fundamental_division`)."""
    r = np.empty(len(a))
    _epipolar_division(
        np.ascontiguousarray(F, dtype=np.float64).reshape(9) / np.linalg.norm(F),
        float(lam),
        np.ascontiguousarray(a, dtype=np.float64),
        np.ascontiguousarray(b, dtype=np.float64),
        r,
    )
    return r * r
