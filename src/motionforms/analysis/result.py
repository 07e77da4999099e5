"""The outcome of an analysis: :class:`Analysis`, its :class:`Status` and :class:`Reason`."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from .. import catalog
from ..estimation.coordinates import Coordinates, printable
from ..estimation.distortion import distort, undistort
from ..estimation.pipeline import Candidate

__all__ = ["Analysis", "Reason", "Status", "RANKING_SIZE"]

RANKING_SIZE = 10


class Status(StrEnum):
    """An analysis's outcome: a selected form, or data that determine none."""

    OK = "ok"
    DEGENERATE = "degenerate"


class Reason(StrEnum):
    """Why an analysis is degenerate (``Analysis.reason_code``; ``reason`` says it in words)."""

    TOO_FEW_MATCHES = "too_few_matches"
    ONE_POINT = "one_point"
    ON_A_LINE = "on_a_line"
    CHANCE = "no_better_than_chance"
    NO_MODEL = "no_model"


@dataclass
class Analysis:
    status: Status  # compares equal to "ok" / "degenerate"
    reason: str | None
    coordinates: Coordinates
    sigma: float  # noise level, internal units
    selected: Candidate | None
    ranking: list[Candidate]
    input: dict
    parameters: dict = field(default_factory=dict)
    h_vs_f: dict | None = None  # the choice between the best H and the best F
    x1: np.ndarray | None = None  # the matches, pixels
    x2: np.ndarray | None = None
    why: str | None = None  # why the selected form was selected
    distortion: dict | None = None  # the lens distortion test and, if adopted, its model
    reason_code: Reason | None = None  # why it is degenerate, as a code

    @property
    def form(self) -> catalog.Form | None:
        return catalog.form(self.selected.form) if self.selected else None

    def undistort_px(self, x: np.ndarray, view: int = 1) -> np.ndarray:
        """Pixel points of ``view`` (1 or 2) in the frame of :meth:`matrix_px`: undistorted by
        the adopted lens model (:attr:`distortion`), unchanged where none was adopted."""
        x = np.asarray(x, dtype=float)
        lam = (self.distortion or {}).get("lambda_per_px2")
        if not lam:
            return x
        c = np.array(self.coordinates.origin if view == 1 else self.coordinates.second_origin)
        return c + undistort(x - c, lam)

    def transfer_px(self, x: np.ndarray) -> np.ndarray:
        """First-view pixels mapped into the second view by the selected homography, through
        the adopted lens model where there is one (undistorted, mapped, distorted again)."""
        if self.selected is None or self.selected.kind != "H":
            raise ValueError("transfer_px needs a selected homography")
        p = np.c_[self.undistort_px(x, 1), np.ones(len(x))] @ self.matrix_px().T
        p = p[:, :2] / p[:, 2:]
        lam = (self.distortion or {}).get("lambda_per_px2")
        if not lam:
            return p
        c = np.array(self.coordinates.second_origin)
        return c + distort(p - c, lam)

    def matrix_px(self, cand: Candidate | None = None) -> np.ndarray:
        c = cand or self.selected
        if c.kind == "H":
            return self.coordinates.homography_to_pixels(c.M)
        return self.coordinates.fundamental_to_pixels(c.M)

    def _summary(self, c: Candidate) -> dict:
        inl = c.inliers(self.sigma)
        rms = None
        if inl.any():
            rms = float(np.sqrt(np.mean(c.residuals[inl]))) * self.coordinates.scale
        return {
            "form": c.form,
            "kind": c.kind,
            "dof": c.dof,
            "criterion": round(c.criterion, 4),
            "rms_px": None if rms is None else round(rms, 4),
            "inliers": int(inl.sum()),
        }

    def to_dict(self) -> dict:
        sel = None
        if self.selected is not None:
            c, f = self.selected, self.form
            sel = {
                **self._summary(c),
                "pattern": list(f.pattern),
                "matrix": printable(c.M),
                "matrix_px": printable(self.matrix_px()),
                "cases": _cases(f),
                "description": f.description,
            }
            if f.also:
                sel["also"] = f.also
            sel["criterion_name"] = self.input["criterion"]
            sel["why"] = self.why
        return _finite(
            {
                "status": str(self.status),
                "reason": self.reason,
                "reason_code": None if self.reason_code is None else str(self.reason_code),
                "selected": sel,
                "parameters": self.parameters,
                "ranking": [self._summary(c) for c in self.ranking[:RANKING_SIZE]],
                "h_vs_f": self.h_vs_f,
                "distortion": self.distortion,
                "noise_px": round(self.sigma * self.coordinates.scale, 4),
                "coordinates": self.coordinates.to_dict(),
                "input": self.input,
            }
        )


def _finite(obj):
    """JSON-safe: infinite or NaN numbers (undetermined standard errors) become None."""
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def _cases(f: catalog.Form) -> list[str]:
    text = f.cases or f.paper_cases
    return [t.strip() for t in text.split("⊕")] if text else []
