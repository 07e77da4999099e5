"""The plane-and-parallax test of the H-or-F choice (issue 10, item 3)."""

import numpy as np

from motionforms.estimation.robust import plane_and_parallax, robust_general
from motionforms.selection.kinds import parallax


def _views(rng, off_plane: float, n=400, tails=True):
    """A camera translating and turning in front of a plane Z = 10 (internal units, focal 1);
    a share ``off_plane`` of the points is 3 to 6 units in front of or behind it; noise with
    heavy tails (Student t, 3 degrees of freedom), 2 % gross outliers."""
    X = np.c_[rng.uniform(-4, 4, n), rng.uniform(-3, 3, n), np.full(n, 10.0)]
    k = int(off_plane * n)
    X[:k, 2] += rng.choice([-1, 1], k) * rng.uniform(3, 6, k)
    c, s = np.cos(0.05), np.sin(0.05)
    R = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    t = np.array([1.0, 0.2, 0.3])
    x1 = X[:, :2] / X[:, 2:]
    Y = X @ R.T + t
    x2 = Y[:, :2] / Y[:, 2:]
    e = rng.standard_t(3, (2, n, 2)) if tails else rng.normal(size=(2, n, 2))
    x1, x2 = x1 + 0.0008 * e[0], x2 + 0.0008 * e[1]
    m = n // 50
    x2[-m:] = rng.uniform(-0.5, 0.5, (m, 2))
    return x1, x2


def _fits(x1, x2):
    """The general fits as the pipeline makes them: sampled, then the F recovered from the
    plane's H where that explains more (plane and parallax)."""
    rng = np.random.default_rng(0)
    g = {k: robust_general(k, x1, x2, rng, threshold=0.004, max_hypotheses=4096) for k in "HF"}
    return g["H"], plane_and_parallax(g["H"], g["F"], x1, x2, rng, 0.004)


def test_a_plane_with_heavy_tailed_noise_shows_no_parallax():
    """The F of a plane fits its heavy-tailed matches better than the H (it absorbs error along
    its lines), but the matches it explains beyond the H are what chance puts there."""
    h, f = _fits(*_views(np.random.default_rng(1), 0.0))
    p = parallax(h, f)
    assert not p.significant, p


def test_points_off_the_plane_are_parallax():
    """10 % of the points off the plane: the F recovered from the plane's H explains them
    (the sampled one, from the plane's samples, had explained 7 of 40), and they are far more
    on its lines than chance explains."""
    x1, x2 = _views(np.random.default_rng(2), 0.1)
    h, f = _fits(x1, x2)
    assert f.inliers[:40].sum() >= 36
    p = parallax(h, f)
    assert p.significant and p.matches > 2 * p.chance + 20, p
