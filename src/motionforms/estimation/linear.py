"""Linear least-squares fits of every form at once, from one Gram matrix.

A form is the linear subspace vec(M) = B x of its basis B (9 x p, 0 / +-1). Minimising the
algebraic cost x' B' G B x subject to |vec(M)| = 1 is the smallest eigenvector of
D^-1/2 B' G B D^-1/2 with D = B'B (diagonal: how many entries share each parameter); forms
with the same p are solved as one batched eigenproblem.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import catalog

__all__ = ["FormBank", "bank"]


@dataclass
class _Group:
    ids: list[str]
    B: np.ndarray  # (n, 9, p)
    dinv: np.ndarray  # (n, p): 1 / sqrt(diag(B'B))


class FormBank:
    """Every form of one kind (H or F) of the catalog, grouped by number of parameters."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self.forms = {f.id: f for f in catalog.forms(kind)}
        groups: dict[int, list] = {}
        for f in self.forms.values():
            groups.setdefault(f.parameters, []).append(f)
        self.groups = []
        for _, fs in sorted(groups.items()):
            B = np.stack([f.basis.astype(float) for f in fs])
            d = np.einsum("nip,nip->np", B, B)
            self.groups.append(_Group([f.id for f in fs], B, 1.0 / np.sqrt(d)))

    def fit(
        self, G: np.ndarray, ids: set[str] | None = None
    ) -> dict[str, tuple[np.ndarray, float]]:
        """form id -> (3x3 unit-norm matrix, algebraic cost) for all forms (or ``ids``)."""
        out = {}
        for g in self.groups:
            sel = (
                np.arange(len(g.ids))
                if ids is None
                else [i for i, f in enumerate(g.ids) if f in ids]
            )
            if len(sel) == 0:
                continue
            B = g.B[sel]
            dinv = g.dinv[sel]
            Bn = B * dinv[:, None, :]  # columns scaled to unit norm
            C = np.einsum("nip,ij,njq->npq", Bn, G, Bn)
            w, V = np.linalg.eigh(C)
            y = V[:, :, 0]
            m = np.einsum("nip,np->ni", Bn, y)
            for k, i in enumerate(sel):
                out[g.ids[i]] = (m[k].reshape(3, 3), float(max(w[k, 0], 0.0)))
        return out


@lru_cache(maxsize=2)
def bank(kind: str) -> FormBank:
    return FormBank(kind)
