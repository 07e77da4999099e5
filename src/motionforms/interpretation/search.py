"""The search over a form's parameterisations: which are screened, which fitted, when to stop."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import catalog
from ..derivation.semantics import Semantics
from ..options import DEFAULT, BacktrackOptions
from ..selection.criteria import parameter_penalty, prefer_simpler, stable
from .candidates import (
    common_candidates,
    ordered_after,
    ordered_head,
    parameter_count,
    reading_and_count,
)
from .fitting import CaseFit, fit_group
from .model import case_model
from .screening import linearised, screen

__all__ = ["Backtracking", "interpret"]


@dataclass
class Backtracking:
    """The parameterisations fitted (best first) and how many were screened."""

    fits: list[CaseFit]
    screened: int


def interpret(
    form: catalog.Form,
    M_hat: np.ndarray,
    x1: np.ndarray,
    x2: np.ndarray,
    inliers: np.ndarray,
    sigma: float,
    criterion: str,
    seed: int = 0,
    good_enough: float | None = None,
    accept=None,
    options: BacktrackOptions = DEFAULT.backtrack,
    weights: np.ndarray | None = None,
) -> Backtracking:
    """Fit the form's parameterisations to its inliers; best first.

    Without ``good_enough`` the simplest few are fitted. With it (a residual term, see
    :attr:`CaseFit.residual`, below which a case explains the data), the search goes on until
    one does: the simplest, then the form's common physical models
    (:func:`.candidates.common_key`), then further in simplest-first order (at most one
    parameter more than the form has degrees of freedom: more would leave directions the data
    cannot determine), ending with the parameter level of the first that explains. Each
    parameterisation is first fitted to the linearised data (:func:`.screening.screen`,
    cheap), and fitted to the matches only if it comes within ``options.screen_margin``
    parameter penalties of the form. ``accept(fit)``, if given, must hold too for a fit that
    explains the data to end the search (a plausibility test of its physical parameters).
    ``weights``: the inliers' weights in the fits to the matches (:func:`.fitting.fit_group`).
    """
    if int(np.count_nonzero(inliers)) < max(form.dof, 1):
        return Backtracking([], 0)  # a runner-up without inliers at the noise level: no case
    _, n_cases = reading_and_count(form.id, options.max_candidate_cases)
    a, b = x1[inliers], x2[inliers]
    rng = np.random.default_rng(seed)
    lin = linearised(form.kind, M_hat, a, b, sigma, options.gross)
    margin = options.screen_margin * parameter_penalty(criterion, len(x1))
    simplest = ordered_head(form.id, options.max_candidate_cases, options.simplest)
    if good_enough is None:
        phases = [simplest]
    else:
        further = (  # lazy: read only if the first phases find nothing
            kv
            for kv in ordered_after(form.id, options.max_candidate_cases, options.simplest)
            if parameter_count(kv[1][0]) <= form.dof + 1
        )
        common = common_candidates(form, M_hat, options.max_common)
        # a form of very many cases (the general F): its simplest cases are quarter turns and
        # axis-aligned motions; the common camera models first
        big = n_cases > options.max_candidate_cases
        phases = [common, simplest] if big else [simplest, common, further]
    fits: list[CaseFit] = []
    seen: set[Semantics] = set()
    screened = 0
    found = False
    for phase in phases:
        level = None
        for sem, cs in phase:
            k = parameter_count(cs[0])
            if level is not None and k > level:
                break
            if sem in seen:
                continue
            if screened >= options.max_screen or len(fits) >= options.max_fits:
                break
            seen.add(sem)
            screened += 1
            th, cost = screen(case_model(sem), lin, M_hat, rng, margin, options)
            if good_enough is not None and not cost - lin.form_cost <= margin:
                continue
            fits.append(fit_group(sem, cs, form, th, x1, x2, a, b, sigma, criterion, options,
                                  weights))  # fmt: skip
            if (
                good_enough is not None
                and fits[-1].residual <= good_enough
                and (accept is None or accept(fits[-1]))
            ):
                found = True
                level = k if level is None else level
        if found:
            break
    # ties within noise keep the simpler, then the order tried (simplest first)
    tried = {id(f): i for i, f in enumerate(fits)}
    ranked = sorted(fits, key=lambda f: (stable(f.criterion), len(f.symbols), f.label))
    ranked = prefer_simpler(ranked, lambda f: f.criterion, lambda f: (len(f.symbols), tried[id(f)]))
    return Backtracking(ranked, screened)
