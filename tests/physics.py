"""Independent numeric models of the papers' cameras and motions (numpy, floats), for tests.

Nothing here uses motionforms' derivation: cameras and displacements are drawn at random from
a case's meaning (Tables 1-2) and H or F computed from the textbook formulas.
"""

import numpy as np

AXES = np.eye(3)


def rotation(order: int, axis, theta: float, quarter: bool = False) -> np.ndarray:
    axis = np.asarray(axis, float)
    if quarter:
        n = axis / np.linalg.norm(axis)
        r = 2 * np.tan(np.pi / 4) * n
    else:
        r = theta * axis
    rx = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    eye = np.eye(3)
    if order == 1:
        return eye
    if order == 2:
        return eye + rx
    if order == 3:
        return eye + rx + rx @ rx / 2
    return eye + (rx + rx @ rx / 2) / (1 + r @ r / 4)


def camera(rng, g: int, f: int, s: int, c: int):
    """Two perspective calibration matrices following g, f, s (printed reading), c."""

    def level(lv, known):
        const = rng.uniform(0.5, 2)
        return (
            [known, known]
            if lv == 1
            else [const, const]
            if lv == 2
            else list(rng.uniform(0.5, 2, 2))
        )

    gam = level(g, 0.0)
    av = level(f, 1.0)
    if s == 1:
        au = av
    elif s == 2:
        au = list(rng.uniform(0.5, 2, 2))
    else:
        k = rng.uniform(0.5, 2)
        au = [k * a for a in av]
    u0, v0 = level(c, 0.0), level(c, 0.0)
    return [np.array([[au[i], gam[i], u0[i]], [0, av[i], v0[i]], [0, 0, 1.0]]) for i in (0, 1)]


def cross(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def fundamental(A1, A2, R, t):
    return cross(A2 @ t) @ A2 @ R @ np.linalg.inv(A1)


def homography(A1, A2, R):
    return A2 @ R @ np.linalg.inv(A1)


def numeric_pattern(m: np.ndarray, tol: float = 1e-9) -> list[int]:
    """The 0 / equal / opposite pattern of a float matrix (test-only tolerance)."""
    v = m.ravel() / np.abs(m).max()
    out = []
    for i, x in enumerate(v):
        if abs(x) < tol:
            out.append(0)
            continue
        code = i + 1
        for j in range(i):
            if out[j] == j + 1:
                if abs(x - v[j]) < tol:
                    code = j + 1
                    break
                if abs(x + v[j]) < tol:
                    code = -(j + 1)
                    break
        out.append(code)
    return out


def general_motion(rng, n: int = 500, noise: float = 0.5, outliers: float = 0.2, centre=None,
                   size=(1280, 720)):  # fmt: skip
    """n noisy matches (x1, x2) of a camera of focal 1100 px turning by 8 degrees about
    (0.3, 1, 0.2) and moving along (0.8, 0.1, 0.3) through a box of points 8-30 units deep
    (bench/uncertainty.py's general motion), its principal point at ``centre`` px (default the
    image centre), the same in both views; the first ``outliers`` share of the second view's
    points replaced by uniform ones. The rotation is motionforms.rotations' (Rodrigues)."""
    from motionforms.rotations import rotation as rodrigues

    w, h = size
    cx, cy = ((w - 1) / 2, (h - 1) / 2) if centre is None else centre
    K = np.array([[1100.0, 0, cx], [0, 1100.0, cy], [0, 0, 1]])
    axis = np.array([0.3, 1.0, 0.2])
    R = rodrigues(axis / np.linalg.norm(axis), 8.0)
    X = np.c_[rng.uniform(-8, 8, 8 * n), rng.uniform(-5, 5, 8 * n), rng.uniform(8, 30, 8 * n)]
    p1, p2 = X @ K.T, (X @ R.T + np.array([0.8, 0.1, 0.3])) @ K.T
    p1, p2 = p1[:, :2] / p1[:, 2:], p2[:, :2] / p2[:, 2:]
    ok = (p1 > 0).all(1) & (p1 < [w, h]).all(1) & (p2 > 0).all(1) & (p2 < [w, h]).all(1)
    p1, p2 = p1[ok][:n] + rng.normal(0, noise, (n, 2)), p2[ok][:n] + rng.normal(0, noise, (n, 2))
    m = int(outliers * n)
    p2[:m] = np.c_[rng.uniform(0, w, m), rng.uniform(0, h, m)]
    return p1, p2
