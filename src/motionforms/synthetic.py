"""Synthetic two-view scenes driven by case labels (perspective cases).

``scene("p3g1f1b1B1c2T1t13R2u9Z3a2", rng)`` draws cameras with the case's intrinsics (in both
frames) and a displacement with the case's constraints, projects points and returns pixel
matches with noise and outliers, and the truth. Units follow :mod:`motionforms.estimation
.coordinates`: "focal known" (f1) means a focal equal to the internal scale (the ``focal`` given
to ``analyze``, else ``(W + H) / 2``), "principal point known" (c1) the image centre (or the
given principal point).

Rotations are true rotations (angle and axis from the case); first- and second-order cases use
small angles so that their model holds within the noise, unless ``exact_model=True`` uses the
case's own R (I + [r]x, ...) so that the data satisfy the form exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .cases.families import axis_spec, translation_spec
from .cases.labels import Case, complete, parse_case
from .errors import InvalidInputError
from .options import whole_number

__all__ = ["Scene", "scene"]


@dataclass
class Scene:
    label: str
    kind: str  # "H" or "F"
    x1: np.ndarray
    x2: np.ndarray
    outlier: np.ndarray  # bool mask of the outliers
    image_size: tuple[int, int]
    K1: np.ndarray
    K2: np.ndarray
    R: np.ndarray
    t: np.ndarray
    truth: dict = field(default_factory=dict)
    M_px: np.ndarray | None = None  # noise-free H (x2 ~ H x1) or F (x2' F x1 = 0), pixels


def _cross(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def _rotation(axis: np.ndarray, theta: float) -> np.ndarray:
    n = axis / np.linalg.norm(axis)
    k = _cross(n)
    return np.eye(3) + np.sin(theta) * k + (1 - np.cos(theta)) * k @ k


def _model_rotation(order: int, axis: np.ndarray, theta: float) -> np.ndarray:
    r = theta * axis / np.linalg.norm(axis)
    rx = _cross(r)
    if order == 2:
        return np.eye(3) + rx
    if order == 3:
        return np.eye(3) + rx + rx @ rx / 2
    return _rotation(axis, theta)


def _free(rng, lo=0.2, hi=1.0):
    return rng.choice([-1, 1]) * rng.uniform(lo, hi)


def _axis(case: Case, rng) -> np.ndarray:
    k, sign, zeros = axis_spec(case["u"])
    u = np.zeros(3)
    for i in range(3):
        u[i] = sign if i == k else 0.0 if i in zeros else _free(rng)
    return u


def _translation(case: Case, rng) -> np.ndarray:
    k, zeros = translation_spec(case["t"])
    t = np.zeros(3)
    for i in range(3):
        t[i] = 1.0 if i == k else 0.0 if i in zeros else _free(rng)
    return t


def _intrinsics(case: Case, rng, scale: float, centre: np.ndarray):
    def level(lv, known, spread):
        if lv == 1:
            return [known, known]
        if lv == 2:
            v = known + spread * rng.uniform(-1, 1)
            return [v, v]
        return list(known + spread * rng.uniform(-1, 1, 2))

    av = level(case["f"], scale, 0.4 * scale)
    s = case["s"]
    if s == 1:
        au = av
    elif s == 2:
        au = [a * rng.uniform(0.8, 1.25) for a in av]
    else:
        k = rng.uniform(0.8, 1.25)
        au = [k * a for a in av]
    g = level(case["g"], 0.0, 0.05 * scale)
    cx = level(case["c"], centre[0], 0.1 * scale)
    cy = level(case["c"], centre[1], 0.1 * scale)
    return [np.array([[au[i], g[i], cx[i]], [0, av[i], cy[i]], [0, 0, 1.0]]) for i in (0, 1)]


def scene(
    label: str,
    rng: np.random.Generator,
    *,
    n: int = 500,
    noise: float = 0.5,
    outliers: float = 0.0,
    image_size: tuple[int, int] = (800, 600),
    focal: float | None = None,
    principal_point: tuple[float, float] | None = None,
    exact_model: bool = False,
    angle: float | None = None,
) -> Scene:
    """A scene of case ``label`` (perspective, H or F); see the module docstring."""
    if not isinstance(rng, np.random.Generator):
        raise InvalidInputError(
            f"rng must be a numpy Generator (np.random.default_rng(seed)), got {type(rng).__name__}"
        )
    if whole_number(n) is None or n < 8:
        raise InvalidInputError(f"n must be an integer of at least 8 matches, got {n!r}")
    for name, v, top in (("noise", noise, np.inf), ("outliers", outliers, 1.0)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.number)) or not 0 <= v <= top:
            raise InvalidInputError(f"{name} must be a number in [0, {top:g}], got {v!r}")
    case = complete(parse_case(label))
    if case["p"] != 3:
        raise InvalidInputError("the generator draws perspective cases (p3) only")
    kind = "H" if case["T"] == 1 else "F"
    w, h = image_size
    scale = float(focal) if focal is not None else (w + h) / 2.0
    centre = np.array(
        principal_point if principal_point is not None else ((w - 1) / 2, (h - 1) / 2)
    )
    K1, K2 = _intrinsics(case, rng, scale, centre)
    R = np.eye(3)
    u = np.zeros(3)
    theta = 0.0
    if case["R"] != 1:
        u = _axis(case, rng)
        if case["a"] == 1:
            theta = np.pi / 2
        elif angle is not None:
            theta = angle
        else:
            theta = {2: 0.01, 3: 0.03, 4: 0.2}[case["R"]] * rng.uniform(1, 2) * rng.choice([-1, 1])
        R = _model_rotation(case["R"], u, theta) if exact_model else _rotation(u, theta)
    t = np.zeros(3)
    if kind == "F":
        t = _translation(case, rng)
        if case["R"] != 1 and case["Z"] == 1:  # t orthogonal to the axis
            free = [i for i in range(3) if translation_spec(case["t"])[0] != i
                    and i not in translation_spec(case["t"])[1]]  # fmt: skip
            if free:
                i = free[-1]
                rest = t @ u - t[i] * u[i]
                if abs(u[i]) > 1e-9:
                    t[i] = -rest / u[i]
        if case["R"] != 1 and case["Z"] == 2:  # screw: t along the axis
            k, _ = translation_spec(case["t"])
            t = u / u[k]
        t = t / np.linalg.norm(t)
    # points in front of both cameras, projecting inside both images
    x1s, x2s = [], []
    depth = 5.0
    tries = 0
    while sum(len(a) for a in x1s) < n and tries < 50:
        tries += 1
        m = 4 * n
        pix = np.c_[rng.uniform(0, w, m), rng.uniform(0, h, m), np.ones(m)]
        Z = rng.uniform(0.7 * depth, 1.5 * depth, m)
        X = (np.linalg.inv(K1) @ pix.T).T * Z[:, None]
        X2 = (R @ X.T).T + 0.15 * depth * t
        ok = X2[:, 2] > 0.1
        p2 = (K2 @ X2.T).T
        p2 = p2[:, :2] / p2[:, 2:]
        ok &= (p2[:, 0] >= 0) & (p2[:, 0] < w) & (p2[:, 1] >= 0) & (p2[:, 1] < h)
        x1s.append(pix[ok, :2])
        x2s.append(p2[ok])
    x1 = np.concatenate(x1s)[:n]
    x2 = np.concatenate(x2s)[:n]
    if len(x1) < n:
        raise ValueError(f"could not place {n} points of {label} in both images")
    x1 = x1 + rng.normal(0, noise, x1.shape)
    x2 = x2 + rng.normal(0, noise, x2.shape)
    out = rng.random(n) < outliers
    x2[out] = np.c_[rng.uniform(0, w, out.sum()), rng.uniform(0, h, out.sum())]
    if kind == "H":
        M = K2 @ R @ np.linalg.inv(K1)
    else:
        M = _cross(K2 @ t) @ K2 @ R @ np.linalg.inv(K1)
    M = M / np.linalg.norm(M)
    truth = {
        "angle_deg": float(np.degrees(theta)),
        "axis": (u / np.linalg.norm(u)).tolist() if np.any(u) else None,
        "translation": t.tolist(),
        "focal": [float(K1[1, 1]), float(K2[1, 1])],
    }
    return Scene(case.label, kind, x1, x2, out, (w, h), K1, K2, R, t, truth, M)
