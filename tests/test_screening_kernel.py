"""The screening's compiled refits (``lm.regated``) against the same steps written with numpy."""

from __future__ import annotations

import numpy as np
import pytest

from motionforms import analyze
from motionforms.estimation import lm
from motionforms.interpretation.screening import _reduced, unit
from motionforms.synthetic import scene


def test_reduced_rows_is_a_square_root_of_the_kept_rows():
    rng = np.random.default_rng(0)
    rows = rng.normal(size=(50, 2, 9))
    keep = rng.random(50) > 0.3
    L = np.empty((9, 9))
    lm._reduced_rows(rows, keep, L)
    for _ in range(5):
        m = rng.normal(size=9)
        want = np.sum((rows[keep] @ m) ** 2)
        assert np.sum((L @ m) ** 2) == pytest.approx(want, rel=1e-10)


def _numpy_regated(E, C, th, cost, drops, rows, gate, max_regated, target, iters):
    """The refits as the screening wrote them before they were compiled."""

    def unit_at(t):
        M, _ = lm.evaluate(E, C, t)
        m = unit(M)
        return m if m @ target >= 0 else -m

    fits = [th]
    for d in drops:
        fits.append(lm.fit_linear(E, C, th, _reduced(rows[~d]), np.zeros(9), target, iters)[0])
    best_th, best = th, cost
    for t0 in fits:
        drop = np.sum((rows @ unit_at(t0)) ** 2, axis=1) > gate
        if not drop.any() or drop.sum() > max_regated * len(drop):
            continue
        t2, c2 = lm.fit_linear(E, C, t0, _reduced(rows[~drop]), np.zeros(9), target, iters)
        c2 += gate * drop.sum()
        if c2 < best:
            best_th, best = t2, c2
    return best_th, best


def test_regated_is_the_numpy_refits(monkeypatch):
    """Every screening of a few analyses (a pan, a general motion; outliers, so that some
    matches are dropped and some screenings refit subsets): the compiled refits give the
    numpy steps' parameters and cost, to rounding."""
    calls = []
    compiled = lm.regated

    def spy(*args):
        calls.append(tuple(np.copy(a) if isinstance(a, np.ndarray) else a for a in args))
        return compiled(*args)

    monkeypatch.setattr(lm, "regated", spy)
    for label in ("p3g1f2b1B1c1T1t13R4u1Z3a2", "g1f2s1c2t4R4u12Z3a2"):
        sc = scene(label, np.random.default_rng(4), n=300, noise=0.5, outliers=0.3)
        analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=4)
    assert len(calls) >= 5
    refitted = 0
    for args in calls:
        th, cost = compiled(*args)
        th_ref, cost_ref = _numpy_regated(*args)
        assert cost == pytest.approx(cost_ref, rel=1e-7, abs=1e-9)
        np.testing.assert_allclose(th, th_ref, rtol=1e-5, atol=1e-8)
        refitted += cost < args[3]
    assert refitted >= 1  # some screening gained by dropping matches
