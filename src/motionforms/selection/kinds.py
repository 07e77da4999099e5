"""The choice between the best H and the best F of a pair of views."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..estimation.robust import best_of_each
from ..options import DEFAULT, SelectionOptions
from .criteria import CHI2_99, cross_kind_value, parameter_penalty

if TYPE_CHECKING:
    from ..estimation.pipeline import Candidate
    from ..estimation.robust import RobustFit

__all__ = [
    "Parallax",
    "choose_kind",
    "parallax",
    "plane_noise",
]

#: The epipole's two degrees of freedom: an F = [e]x H can always be made to pass exactly
#: through two matches that the H does not explain (e at the meeting point of their lines).
EPIPOLE_DOF = 2


@dataclass(frozen=True)
class Parallax:
    """Matches off the best H but on the best F's epipolar lines, against chance."""

    matches: int  # explained by the F (99 % gate), not by the H (99 % gate), each at its sigma
    chance: float  # expected count of such matches if the scene is a plane (or a rotation)
    z: float  # (matches - EPIPOLE_DOF - chance) / its standard deviation
    threshold: float = DEFAULT.selection.parallax_z  # z above which it is significant

    @property
    def significant(self) -> bool:
        return self.z > self.threshold


def plane_noise(h: RobustFit, f: RobustFit, min_sigma: float = 0.0,
                options: SelectionOptions = DEFAULT.selection) -> float:  # fmt: skip
    """The noise level of the matches if the scene is a plane (or a rotation): the general H's
    own, at most ``options.noise_ratio`` times the general F's."""
    sf = max(f.sigma, min_sigma)
    return float(min(max(h.sigma, min_sigma), options.noise_ratio * sf))


def parallax(h: RobustFit, f: RobustFit, min_sigma: float = 0.0,
             options: SelectionOptions = DEFAULT.selection) -> Parallax:  # fmt: skip
    """Plane-and-parallax test of the general F (after DEGENSAC, Chum et al. 2005): is there a
    3-D scene behind it, or is it a plane's (or a rotating camera's) degenerate F, [e]x H for
    an epipole that the matches do not determine?

    Each model at its own noise level (the heavy tails of real matches widen an H's more than
    an F's, which absorbs error along its epipolar lines). A match the H does not explain is
    displaced from the H's prediction by rho; the H's prediction lies on the match's epipolar
    line when F = [e]x H, so under the plane hypothesis the match falls within the F's band
    (half-width w) with the probability that a displacement of length rho in a random direction
    has a component across the line below w: (2 / pi) arcsin(w / rho). Their sum is the count
    chance explains (tail matches of the H, just outside its gate, are likely to be in the band;
    far outliers are not); the matches the F explains beyond it, less the two any epipole can
    take, are parallax. Of matches sharing a point (at most one of them right), only the one
    closest to the H is counted: its rivals are not independent evidence."""
    sh, sf = plane_noise(h, f, min_sigma, options), max(f.sigma, min_sigma)
    off = h.residuals >= CHI2_99["H"] * sh**2
    if h.groups is not None:  # of matches sharing a point, the one closest to the H
        off &= best_of_each(h.residuals, h.groups)
    on_lines = f.residuals < CHI2_99["F"] * sf**2
    w = np.sqrt(CHI2_99["F"]) * sf
    rho = np.sqrt(h.residuals[off])
    p = (2 / np.pi) * np.arcsin(np.minimum(1.0, w / np.maximum(rho, 1e-300)))
    chance, var = float(p.sum()), float((p * (1 - p)).sum())
    k = int((off & on_lines).sum())
    # a standard deviation of at least half a match: with no match off the H, no z at all
    z = (k - EPIPOLE_DOF - chance) / np.sqrt(max(var, 0.25))
    return Parallax(k, chance, float(z), options.parallax_z)


def choose_kind(
    ranking: list[Candidate],
    sigma: float,
    criterion: str,
    general: dict[str, RobustFit] | None = None,
    min_sigma: float = 0.0,
    options: SelectionOptions = DEFAULT.selection,
) -> tuple[list[Candidate], dict | None]:
    """The choice between the best H and the best F, with an outlier costing both the same
    (:func:`.criteria.cross_kind_value`); within a kind the ranking stands. An F that wins by
    the criterion must also show parallax (:func:`parallax`, on the general fits): without it,
    it is a plane's degenerate F, whose epipole the matches do not determine, and the H goes
    first. An F with most of its inliers (``options.planar_share``) within the H's gate is a
    plane's unless it beats the H by more than a parameter's penalty (the corridor's forward
    motion: F by 157 with 89 % of its inliers on the H's plane). Returns the ranking and the
    evidence."""
    hs = [c for c in ranking if c.kind == "H"]
    fs = [c for c in ranking if c.kind == "F"]
    if not hs or not fs:
        return ranking, None
    h, f = hs[0], fs[0]
    eh = float(cross_kind_value(criterion, h.residuals, sigma, "H", h.dof))
    ef = float(cross_kind_value(criterion, f.residuals, sigma, "F", f.dof))
    f_in, h_in = f.final_inliers(sigma), h.final_inliers(sigma)
    share = float((f_in & h_in).sum() / max(int(f_in.sum()), 1))
    first, why = (f, "criterion") if ef < eh else (h, "criterion")
    par = None
    if general is not None and "H" in general and "F" in general:
        par = parallax(general["H"], general["F"], min_sigma, options)
        if first is f and not par.significant:
            first, why = h, "no parallax"
    if (
        first is f
        and share >= options.planar_share
        and eh - ef <= parameter_penalty(criterion, len(h.residuals))
    ):  # an F that explains clearly more (a parameter's penalty) is not overridden
        first, why = h, "planar"
    info = {"h": h.form, "f": f.form, "h_criterion": round(eh, 4), "f_criterion": round(ef, 4),
            "planar_share": round(share, 4), "chosen": first.kind, "why": why}  # fmt: skip
    if par is not None:
        info["parallax"] = {"matches": par.matches, "chance": round(par.chance, 2),
                            "z": round(par.z, 2), "significant": par.significant}  # fmt: skip
    return [first] + [c for c in ranking if c is not first], info
