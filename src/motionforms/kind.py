"""The two kinds of two-view relation, H and F, described once.

Every per-kind number of the estimator (the minimal sample, the codimension of the model's
variety in the 4-D space of a match, the chi-square quantiles of its squared Sampson distance,
the code the compiled kernels take) is a field of :class:`Kind`; the modules' per-kind tables
(``CHI2_99``, ``CHI2_MEDIAN``, ``CODIM``, ``MIN_SAMPLE``, ``MANIFOLD_DIM``, ``kernels.KIND``)
are read off :data:`KINDS`, so a number is written in one place.
"""

from __future__ import annotations

from dataclasses import dataclass

from scipy.special import chdtri

__all__ = ["KINDS", "Kind", "kind"]


@dataclass(frozen=True)
class Kind:
    """A kind of two-view relation."""

    name: str  # "H" or "F"
    code: int  # as the compiled kernels take it
    minimal_sample: int  # matches of a minimal sample (the 4-point H, the 7-point F)
    #: Codimension of the model's variety in the joint image space: the residual's dimension
    #: (a match on an H has 2 constraints, on an F 1), the degrees of freedom of its squared
    #: Sampson distance over sigma^2 (chi-square).
    codimension: int
    chi2_99: float  # 99 % quantile of that chi-square: the inliers of a final estimate
    chi2_median: float  # its median (LMedS's scale)
    general_dof: int  # degrees of freedom of the general model (8 for H, 7 for F: det F = 0)
    description: str

    def chi2_quantile(self, q: float) -> float:
        """The q quantile of the squared Sampson distance over sigma^2 (chi-square of
        ``codimension`` degrees of freedom): the gate that keeps a share q of the inliers. At
        0.99, :attr:`chi2_99` itself (rounded as the final estimates' gate is)."""
        if q == 0.99:
            return self.chi2_99
        return float(chdtri(self.codimension, 1.0 - q))

    @property
    def manifold_dim(self) -> int:
        """Dimension of the variety in the 4-D space of a match (GRIC's d)."""
        return 4 - self.codimension


H = Kind("H", 0, 4, 2, 9.21, 1.386294, 8, "homography: x2 ~ H x1")
F = Kind("F", 1, 7, 1, 6.63, 0.454936, 7, "fundamental matrix: x2' F x1 = 0")
#: Both kinds by name.
KINDS: dict[str, Kind] = {"H": H, "F": F}


def kind(name: str) -> Kind:
    """The kind named ``name`` ("H" or "F")."""
    try:
        return KINDS[name]
    except KeyError:
        raise ValueError(f"unknown kind {name!r}: 'H' or 'F'") from None
