"""Linear least-squares fits of every form at once, from one Gram matrix.

A form is the linear subspace vec(M) = B x of its basis B (9 x p, 0 / +-1). Minimising the
algebraic cost x' B' G B x subject to |vec(M)| = 1 is the smallest eigenvector of
D^-1/2 B' G B D^-1/2 with D = B'B (diagonal: how many entries share each parameter). Every
entry of a form belongs to at most one parameter, so a bank of forms is stored as index
arrays (entry -> parameter, sign, scale) and fitted in one compiled loop
(:func:`.kernels.fit_subspaces`).
"""

from __future__ import annotations

from functools import cached_property, lru_cache

import numpy as np

from .. import catalog
from . import kernels

__all__ = ["FormBank", "bank"]

#: With ``exact=False``, a form is solved exactly unless its algebraic cost is provably above
#: this factor times the general model's: its Sampson residuals on the general model's
#: inliers are then about ten times theirs, far more than any parameter penalty saves.
EXACT_FACTOR = 10.0


class FormBank:
    """Every form of one kind (H or F) of the catalog, as arrays for the batched fit."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self.forms = {f.id: f for f in catalog.forms(kind)}
        self.ids = list(self.forms)
        self._row = {i: k for k, i in enumerate(self.ids)}
        S = len(self.ids)
        self.param = np.full((S, 9), -1, dtype=np.int64)
        self.sign = np.zeros((S, 9))
        self.dinv = np.zeros((S, 9))
        self.nparams = np.zeros(S, dtype=np.int64)
        for k, f in enumerate(self.forms.values()):
            B = f.basis.astype(float)
            if np.any((B != 0).sum(axis=1) > 1):
                raise ValueError(f"form {f.id}: an entry depends on several parameters")
            count = (B != 0).sum(axis=0)
            for i in np.flatnonzero(np.any(B != 0, axis=1)):
                j = int(np.flatnonzero(B[i])[0])
                self.param[k, i] = j
                self.sign[k, i] = B[i, j]
                self.dinv[k, i] = 1.0 / np.sqrt(count[j])
            self.nparams[k] = B.shape[1]

    @cached_property
    def dofs(self) -> np.ndarray:
        """Each form's degrees of freedom, in the bank's order."""
        return np.array([f.dof for f in self.forms.values()], dtype=np.int64)

    @cached_property
    def general(self):
        """The form of most degrees of freedom: the general H (8) or F (7)."""
        return max(self.forms.values(), key=lambda f: f.dof)

    def _fit(self, rows, G: np.ndarray, start: np.ndarray | None, exact: bool = True):
        """``exact=False``: forms whose algebraic cost is provably above EXACT_FACTOR times the
        general model's may keep an approximate minimiser (:func:`.kernels.fit_subspaces`)."""
        G = np.ascontiguousarray(G, dtype=np.float64)
        start = np.ones(9) if start is None else np.ascontiguousarray(start, float).reshape(9)
        below = np.inf if exact else EXACT_FACTOR * max(float(np.linalg.eigvalsh(G)[0]), 0.0)
        return kernels.fit_subspaces(
            G, self.param[rows], self.sign[rows], self.dinv[rows], self.nparams[rows], start,
            below,
        )  # fmt: skip

    def fit_all(self, G: np.ndarray, start: np.ndarray | None = None, exact: bool = True):
        """Every form's linear fit: (ids, (n, 3, 3) unit-norm matrices, algebraic costs), in
        the bank's order; ``start``, a 3x3 model close to the data (the general fit), speeds
        up the inverse iteration; ``exact=False`` lets forms that provably fit far worse than
        the general model keep an approximate minimiser."""
        M, cost = self._fit(slice(None), G, start, exact)
        return self.ids, M.reshape(-1, 3, 3), cost

    def fit_one(self, form_id: str, G: np.ndarray, start: np.ndarray | None = None):
        """The 3x3 unit-norm linear fit of one form (see :meth:`fit_all`)."""
        M, _ = self._fit([self._row[form_id]], G, start)
        return M[0].reshape(3, 3)


@catalog.register_cache
@lru_cache(maxsize=2)
def bank(kind: str) -> FormBank:
    return FormBank(kind)
