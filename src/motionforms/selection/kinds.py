"""The choice between the best H and the best F of a pair of views."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .criteria import cross_kind_value

if TYPE_CHECKING:
    from ..estimation.pipeline import Candidate

__all__ = ["PLANAR_SHARE", "choose_kind"]

#: An F is degenerate (a plane's: any [e]x H fits it) when this share of its inliers is within
#: the 99 % gate of the best homography.
PLANAR_SHARE = 0.8


def choose_kind(
    ranking: list[Candidate], sigma: float, criterion: str
) -> tuple[list[Candidate], dict | None]:
    """The choice between the best H and the best F, with an outlier costing both the same
    (:func:`.criteria.cross_kind_value`); within a kind the ranking stands. An F
    whose inliers the best H explains (PLANAR_SHARE of them within its 99 % gate) is a plane's
    degenerate F, its epipole not determined by the matches: the H goes first (DEGENSAC's
    test, on the whole inlier set). Returns the ranking and the evidence."""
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
    if first is f and share >= PLANAR_SHARE:
        first, why = h, "planar"
    info = {"h": h.form, "f": f.form, "h_criterion": round(eh, 4), "f_criterion": round(ef, 4),
            "planar_share": round(share, 4), "chosen": first.kind, "why": why}  # fmt: skip
    return [first] + [c for c in ranking if c is not first], info
