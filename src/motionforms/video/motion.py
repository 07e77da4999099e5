"""A video camera's motion between two frames, with standard errors.

A video camera keeps its principal point (at the image centre unless given), square pixels and
no skew; only its focal may change (zoom). Between two frames it obeys one of two particular
cases of the papers (perspective ``p3``, zero skew ``g1``, unit aspect ``s1``, known principal
point ``c1``):

* **rotation and zoom** (free focal ``f3``, general rotation ``R4``, no translation ``T1``): an
  H, ``x2 ~ K diag(s, s, 1) R K^-1 x1``, with 4 parameters, the camera's rotation vector
  ``rho`` and the focal ratio ``s``; with the focal ``f`` as a fifth parameter over a long
  baseline (Hartley's self-calibration of a rotating camera);
* **rotation and translation** (constant focal ``f2``, ``R4``, translation ``T2``): an F,
  ``E = [t]x R``, with the rotation vector and the direction of the camera's centre ``C``.

Conventions (OpenCV's camera frame: x right, y down, z forward). ``rho`` is the rotation of the
*camera* in the first frame's camera frame, so the points move by ``R = exp(-[rho]x)``:
``rho_y > 0`` turns the camera right (pan right: the content moves left), ``rho_x > 0`` turns it
up (tilt up), ``rho_z > 0`` turns it clockwise as seen from behind (roll clockwise). ``C`` is
where the camera's centre goes, in the first frame's camera frame: ``+z`` forward (dolly in),
``+x`` right (truck right), ``-y`` up (pedestal up).

Both fits are Gauss–Newton on the inliers, with central-difference Jacobians of a vectorised
residual (4 to 6 parameters: a few hundred microseconds); the robust start of the rotation fit
is LMedS over 2-point similarities, the papers' robust estimator.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..estimation.geometry import epipolar_residuals
from ..rotations import angle_axis

__all__ = ["RotationMotion", "TranslationMotion", "fit_rotation", "fit_translation", "rotvec"]

#: LMedS: the inlier gate in robust standard deviations (Rousseeuw and Leroy's 2.5).
GATE = 2.5


def _rodrigues(r: np.ndarray) -> np.ndarray:
    """Rotation matrices of rotation vectors ``r`` (..., 3), batched."""
    th = np.linalg.norm(r, axis=-1)[..., None, None]
    safe = np.where(th > 1e-12, th, 1.0)
    k = r / safe[..., 0]
    K = np.zeros(r.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -k[..., 2], k[..., 1], -k[..., 0]
    K[..., 1, 0], K[..., 2, 0], K[..., 2, 1] = k[..., 2], -k[..., 1], k[..., 0]
    small = th < 1e-12
    s = np.where(small, th, np.sin(th))
    c = np.where(small, th**2 / 2, 1 - np.cos(th))
    return np.eye(3) + s * K + c * (K @ K)


def rotvec(R: np.ndarray) -> np.ndarray:
    """The rotation vector of a rotation matrix (its angle in radians along its axis)."""
    angle, axis = angle_axis(R)
    return np.radians(angle) * axis


@dataclass(frozen=True)
class RotationMotion:
    """Rotation (camera's rotation vector ``rho``, radians) and focal ratio ``s`` between two
    frames, at the focal ``focal`` (estimated when ``focal_std`` is not None)."""

    rho: np.ndarray
    s: float
    focal: float
    cov: np.ndarray  # of (rho, log s[, log f])
    sigma: float  # residual standard deviation, px
    inliers: np.ndarray
    cost: float  # sum of squared residuals of the inliers, px^2
    focal_std: float | None = None

    @property
    def std(self) -> np.ndarray:
        return np.sqrt(np.maximum(np.diag(self.cov), 0.0))


@dataclass(frozen=True)
class TranslationMotion:
    """Rotation ``rho`` and the unit direction ``C`` of the camera's displacement."""

    rho: np.ndarray
    C: np.ndarray
    cov_rho: np.ndarray
    cov_C: np.ndarray
    sigma: float  # Sampson distance's standard deviation, px
    inliers: np.ndarray
    flow_px: float  # median image motion of the matches due to the translation alone, px


def _predict(p: np.ndarray, u1: np.ndarray, f: float | np.ndarray) -> np.ndarray:
    """Centred positions in the second frame for parameter sets ``p`` (P, 4 or 5)."""
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        # a step to a huge zoom or a point on the vanishing line: inf, which the fit rejects
        f = np.exp(p[:, 4]) if p.shape[1] > 4 else np.full(len(p), f)
        R = _rodrigues(-p[:, :3])  # (P, 3, 3)
        m = np.concatenate([u1[None] / f[:, None, None], np.ones((len(p), len(u1), 1))], axis=2)
        q = m @ np.swapaxes(R, 1, 2)  # (P, N, 3)
        scale = (np.exp(p[:, 3]) * f)[:, None, None]
        return scale * q[..., :2] / q[..., 2:3]


def _jacobian(residual, p: np.ndarray) -> np.ndarray:
    """Central differences of the vectorised ``residual`` at ``p``: one call for all."""
    h = 1e-6 * np.maximum(1.0, np.abs(p))
    P = np.repeat(p[None], 2 * len(p), axis=0)
    P[0::2] += np.diag(h)
    P[1::2] -= np.diag(h)
    R = residual(P)
    return ((R[0::2] - R[1::2]) / (2 * h[:, None])).T


def _gauss_newton(residual, p: np.ndarray, iterations: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Levenberg–Marquardt with central-difference Jacobians; returns the parameters and
    J^T J at them. (The compiled LM of :mod:`motionforms.estimation.lm` fits polynomial
    models; these are rotations, with 2 to 6 parameters.)"""
    lam = 1e-6
    r = residual(p[None])[0]
    cost = r @ r
    for _ in range(iterations):
        J = _jacobian(residual, p)
        A, g = J.T @ J, J.T @ r
        improved = False
        for _ in range(6):
            try:
                dp = np.linalg.solve(A + lam * np.diag(np.diag(A) + 1e-12), -g)
            except np.linalg.LinAlgError:
                break
            rn = residual((p + dp)[None])[0]
            if rn @ rn <= cost:
                p, r, cost, lam, improved = p + dp, rn, rn @ rn, lam / 10, True
                break
            lam *= 10
        if not improved or np.abs(dp).max() < 1e-10 * (1 + np.abs(p).max()):
            break
    J = _jacobian(residual, p)
    return p, J.T @ J


def _lmeds_similarity(z1: np.ndarray, z2: np.ndarray, samples: int, rng) -> tuple | None:
    """The similarity z2 = a z1 + b (complex) of least median of squares over 2-point
    samples, and its robust scale (Rousseeuw and Leroy); None if no sample spans a length."""
    n = len(z1)
    i = rng.integers(0, n, size=(samples, 2))
    d1 = z1[i[:, 1]] - z1[i[:, 0]]
    ok = np.abs(d1) > 1e-6 * (1 + np.abs(z1).max())
    if not ok.any():  # every sample's two points coincide
        return None
    i, d1 = i[ok], d1[ok]
    a = (z2[i[:, 1]] - z2[i[:, 0]]) / d1
    b = z2[i[:, 0]] - a * z1[i[:, 0]]
    res = np.abs(z2[None] - (a[:, None] * z1[None] + b[:, None])) ** 2
    med = np.median(res, axis=1)
    k = int(np.argmin(med))
    return a[k], b[k], 1.4826 * (1 + 5 / max(n - 2, 1)) * np.sqrt(med[k])


def fit_rotation(
    x1: np.ndarray,
    x2: np.ndarray,
    centre: np.ndarray,
    focal: float,
    *,
    estimate_focal: bool = False,
    start: RotationMotion | None = None,
    samples: int = 200,
    seed: int = 0,
    min_sigma: float = 0.0,
    prior: RotationMotion | None = None,
) -> RotationMotion | None:
    """The rotation-and-zoom case fitted to matches in pixels (``None`` with under 4).

    ``start`` gives the start and the inliers; ``prior`` (the previous pair's motion, at the
    same focal) is the start when it explains most matches (what LMedS assumes of its own
    answer), and the LMedS search is skipped."""
    if len(x1) < 4:
        return None
    u1, u2 = x1 - centre, x2 - centre
    if start is None and prior is not None and prior.focal == focal and not estimate_focal:
        p = np.concatenate([prior.rho, [np.log(prior.s)]])
        r = np.linalg.norm(_predict(p[None], u1, focal)[0] - u2, axis=1)
        inl = r <= GATE * max(prior.sigma, min_sigma, 1e-3)
        if inl.mean() > 0.5:
            start = replace(prior, inliers=inl)
    if start is None:
        z1, z2 = u1[:, 0] + 1j * u1[:, 1], u2[:, 0] + 1j * u2[:, 1]
        found = _lmeds_similarity(z1, z2, samples, np.random.default_rng(seed))
        if found is None:
            return None
        a, b, sig = found
        inl = np.abs(z2 - (a * z1 + b)) <= GATE * max(sig, min_sigma, 1e-3)
        # points move by -f rho_y in x and f rho_x in y; the content turns by -rho_z
        p0 = np.array([b.imag / focal, -b.real / focal, -np.angle(a), np.log(abs(a))])
    else:
        inl = start.inliers
        p0 = np.concatenate([start.rho, [np.log(start.s)]])
    if estimate_focal:
        p0 = np.concatenate([p0, [np.log(focal)]])
    p = p0
    for _ in range(2):  # refit, then gate again by the model's own residuals
        if inl.sum() < 4:
            return None
        a1, a2 = u1[inl], u2[inl]

        def residual(P, a1=a1, a2=a2):
            return (_predict(P, a1, focal) - a2[None]).reshape(len(P), -1)

        p, JtJ = _gauss_newton(residual, p)
        r = np.linalg.norm(_predict(p[None], u1, focal)[0] - u2, axis=1)
        inl = r <= GATE * max(1.4826 * np.median(r[inl]) / 1.1774, min_sigma, 1e-3)
    m = int(inl.sum())
    cost = float((r[inl] ** 2).sum())
    sigma = np.sqrt(cost / max(2 * m - len(p), 1))
    try:
        cov = sigma**2 * np.linalg.inv(JtJ)
    except np.linalg.LinAlgError:
        cov = np.full((len(p), len(p)), np.inf)
    f = float(np.exp(p[4])) if estimate_focal else focal
    fstd = float(f * np.sqrt(max(cov[4, 4], 0))) if estimate_focal else None
    return RotationMotion(p[:3].copy(), float(np.exp(p[3])), f, cov, float(sigma), inl, cost, fstd)


def _sampson(rho: np.ndarray, C: np.ndarray, m1: np.ndarray, m2: np.ndarray) -> np.ndarray:
    """Sampson distances (P, N) of normalised matches to E = [t]x R, t = -R C."""
    R = _rodrigues(-rho)  # (P, 3, 3)
    t = -np.einsum("pij,pj->pi", R, C)
    T = np.zeros_like(R)
    T[:, 0, 1], T[:, 0, 2], T[:, 1, 2] = -t[:, 2], t[:, 1], -t[:, 0]
    T[:, 1, 0], T[:, 2, 0], T[:, 2, 1] = t[:, 2], -t[:, 1], t[:, 0]
    return epipolar_residuals(T @ R, m1[:, :2], m2[:, :2])


def _tangent(C: np.ndarray) -> np.ndarray:
    a = np.eye(3)[int(np.argmin(np.abs(C)))]
    b1 = np.cross(C, a)
    b1 /= np.linalg.norm(b1)
    return np.stack([b1, np.cross(C, b1)], axis=1)  # (3, 2)


def fit_translation(
    x1: np.ndarray,
    x2: np.ndarray,
    centre: np.ndarray,
    focal: float,
    F: np.ndarray,
    *,
    rotation: bool = True,
) -> TranslationMotion | None:
    """The rotation-and-translation case fitted to inlier matches (pixels), started from the
    pair's fundamental matrix ``F`` (``x2' F x1 = 0``): of the four decompositions of the
    essential matrix, the one that puts most points in front of both cameras. Without
    ``rotation`` the case is a pure translation (the rotation held at 0)."""
    if len(x1) < 6:
        return None
    K = np.array([[focal, 0, centre[0]], [0, focal, centre[1]], [0, 0, 1.0]])
    E = K.T @ F @ K
    U, _, Vt = np.linalg.svd(E)
    U *= np.sign(np.linalg.det(U))
    Vt *= np.sign(np.linalg.det(Vt))
    W = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    m1 = np.column_stack([(x1 - centre) / focal, np.ones(len(x1))])
    m2 = np.column_stack([(x2 - centre) / focal, np.ones(len(x2))])
    best, front = None, -1
    for R in (U @ W @ Vt, U @ W.T @ Vt):
        for t in (U[:, 2], -U[:, 2]):
            # depths of the midpoint triangulation: z1 m1 R-rotated minus z2 m2 = -t
            a, b = m1 @ R.T, m2
            A = np.stack([a, -b], axis=2)  # (N, 3, 2)
            AtA = np.einsum("nki,nkj->nij", A, A)
            Atb = np.einsum("nki,k->ni", A, -t)
            det = AtA[:, 0, 0] * AtA[:, 1, 1] - AtA[:, 0, 1] ** 2
            ok = np.abs(det) > 1e-18
            z = np.zeros((len(A), 2))
            z[ok, 0] = (AtA[ok, 1, 1] * Atb[ok, 0] - AtA[ok, 0, 1] * Atb[ok, 1]) / det[ok]
            z[ok, 1] = (AtA[ok, 0, 0] * Atb[ok, 1] - AtA[ok, 0, 1] * Atb[ok, 0]) / det[ok]
            n = int(((z[:, 0] > 0) & (z[:, 1] > 0)).sum())
            if n > front:
                best, front = (R, t), n
    R, t = best
    rho = -rotvec(R) if rotation else np.zeros(3)
    C = -R.T @ t
    C /= np.linalg.norm(C)
    k = 3 if rotation else 0  # the rotation's parameters
    for _ in range(3):  # re-centre the tangent basis of the direction
        B = _tangent(C)

        def residual(P, C=C, B=B, rho=rho):
            d = C[None] + P[:, k:] @ B.T
            d /= np.linalg.norm(d, axis=1, keepdims=True)
            r = P[:, :3] if k else np.broadcast_to(rho, (len(P), 3))
            return focal * _sampson(r, d, m1, m2)

        p, JtJ = _gauss_newton(residual, np.concatenate([rho[:k], [0.0, 0.0]]))
        rho = p[:3] if k else rho
        C = C + B @ p[k:]
        C /= np.linalg.norm(C)
        if np.abs(p[k:]).max() < 1e-9:
            break
    r = residual(np.concatenate([rho[:k], [0.0, 0.0]])[None])[0]
    sigma = float(np.sqrt((r @ r) / max(len(r) - k - 2, 1)))
    try:
        cov = sigma**2 * np.linalg.inv(JtJ)
    except np.linalg.LinAlgError:
        cov = np.full((k + 2, k + 2), np.inf)
    if not k:
        cov = np.block([[np.zeros((3, 3)), np.zeros((3, 2))], [np.zeros((2, 3)), cov]])
    turned = _predict(np.concatenate([rho, [0.0]])[None], x1 - centre, focal)[0]
    flow = float(np.median(np.linalg.norm(x2 - centre - turned, axis=1)))
    return TranslationMotion(rho, C, cov[:3, :3], B @ cov[3:, 3:] @ B.T, sigma,
                             np.ones(len(x1), bool), flow)  # fmt: skip
