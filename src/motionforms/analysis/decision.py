"""The decision of an analysis: the final estimates of the forms that can still win, the
choice between the best H and the best F, the image centre's convention, the chance test."""

from __future__ import annotations

import numpy as np

from ..estimation.coordinates import Coordinates
from ..estimation.linear import bank
from ..estimation.pipeline import (
    Candidate,
    FitResult,
    final_estimate,
    fit_forms,
    linear_best_moved,
    moved_general,
)
from ..kind import KINDS
from ..options import DEFAULT, RobustOptions, SelectionOptions
from ..selection.criteria import CAP, parameter_penalty, prefer_simpler
from ..selection.kinds import choose_kind
from .inputs import _frozen


def _decide(res: FitResult, a, b, criterion: str, opts: dict, sel: SelectionOptions):
    """Every candidate that can still win gets its final estimate; candidates within noise of
    the best go to the one with fewer dof; then the H-or-F test. Returns the ranking, the
    polished estimates and the H-or-F evidence."""
    ranking, final = _final_estimates(res.candidates, a, b, res.sigma, criterion, sel,
                                      opts["options"])  # fmt: skip
    ranking = prefer_simpler(ranking, lambda c: c.criterion, lambda c: (c.dof, c.criterion),
                             sel.tie)  # fmt: skip
    ranking, h_vs_f = choose_kind(ranking, res.sigma, criterion, res.general, opts["min_sigma"],
                                  sel)  # fmt: skip
    return ranking, final, h_vs_f


def _final_estimates(
    cands: list[Candidate],
    a,
    b,
    sigma: float,
    criterion: str,
    sel: SelectionOptions,
    robust: RobustOptions,
) -> tuple[list[Candidate], dict[str, Candidate]]:
    """The candidates that can still win polished (:func:`polish`: maximum likelihood on all
    their 99 % inliers, the accurate estimate), all ranked by the criterion. A polish that
    raises the criterion by more than one parameter's penalty (the resolution at which the
    criterion prefers one form to another) is not kept: the estimate it started from stands.
    Within it the polished estimate is kept: the criterion caps residuals at 4 sigma^2, which
    cuts off a seventh of an H's inliers, so its minimiser is fitted to the core of the inliers
    and is less accurate (a roll's form, 0.09 px from the truth polished against 0.14 px not).
    "Can still win": the best ``sel.final_per_kind`` of each kind, then, until none is left,
    every candidate whose estimate before polishing is within ``sel.tie`` plus the largest gain
    a polish has given of the best, so that no form wins by having been polished while a rival
    was not. Also returns each polished form's final estimate (by form id): the reference its
    cases are held to, fitted as they are (on the 99 % inliers)."""
    cands = sorted(cands, key=lambda c: c.criterion)
    polished: set[int] = set()
    final: dict[str, Candidate] = {}
    tolerance = parameter_penalty(criterion, len(a))
    gain = 0.0
    first = []
    for kind in ("H", "F"):
        first += [i for i, c in enumerate(cands) if c.kind == kind][: sel.final_per_kind]
    todo = first
    while todo and len(polished) < sel.max_polished:
        for i in todo[: sel.max_polished - len(polished)]:
            c = cands[i]
            kept, p = final_estimate(c, bank(c.kind).forms[c.form], a, b, sigma, criterion,
                                     tolerance, robust)  # fmt: skip
            gain = max(gain, c.criterion - p.criterion)
            cands[i] = final[c.form] = kept
            polished.add(i)
        best = min(c.criterion for c in cands)
        todo = [i for i, c in enumerate(cands)
                if i not in polished and c.criterion < best + gain + sel.tie]  # fmt: skip
    return sorted(cands, key=lambda c: c.criterion), final


def _why_selected(ranking: list[Candidate], h_vs_f: dict | None, tie: float) -> str:
    """Why ranking[0] is the selected form: the lowest criterion, or the rule that put it
    before one with a lower criterion."""
    sel = ranking[0]
    low = min(ranking, key=lambda c: c.criterion)
    if low is sel:
        return "lowest criterion"
    if h_vs_f and h_vs_f["why"] == "planar" and sel.kind == "H":
        return (f"the best F ({h_vs_f['f']}) is a plane's degenerate F: "
                f"{100 * h_vs_f['planar_share']:.0f} % of its inliers are the H's")  # fmt: skip
    if h_vs_f and h_vs_f["why"] == "no parallax" and sel.kind == "H":
        par = h_vs_f["parallax"]
        return (f"the best F ({h_vs_f['f']}) shows no parallax: {par['matches']} matches off "
                f"the H on its epipolar lines, {par['chance']:g} by chance (a plane's "
                "degenerate F)")  # fmt: skip
    return (f"within {tie:g} of the lowest criterion ({low.form}, {low.criterion:.4f}) with "
            f"fewer parameters ({sel.dof} against {low.dof})")  # fmt: skip


def _centre_convention(res: FitResult, x1, x2, a, b, coords: Coordinates, sizes, opts: dict,
                       sel: SelectionOptions):  # fmt: skip
    """The image centre, the default principal point, is ((W - 1) / 2, (H - 1) / 2) where pixel
    centres are integers (OpenCV's keypoints) and (W / 2, H / 2) where pixel corners are (many
    a synthetic generator); with accurate matches the half pixel decides whether a form with
    the principal point known fits. The other centre is tried cheaply (the forms of the best's
    kind re-fitted linearly, no sampling) and adopted if it explains the matches better by
    ``sel.centre_margin`` of a parameter's penalty (re-fits alone move the criterion by a few
    units). Only where the best model is an H: an F's epipole is not located to half a pixel. ``a``,
    ``b``: the matches in ``coords``; returns the fit, its coordinates and matches in them."""
    if not res.candidates or res.candidates[0].kind != "H":
        return res, coords, a, b
    (w, h), (w2, h2) = sizes
    alt = Coordinates((w / 2.0, h / 2.0), coords.scale, coords.focal_given,
                      None if coords.origin2 is None else (w2 / 2.0, h2 / 2.0))  # fmt: skip
    shift = (np.array(alt.origin) - np.array(coords.origin)) / coords.scale
    shift2 = (np.array(alt.second_origin) - np.array(coords.second_origin)) / coords.scale
    a2, b2 = _frozen(alt.to_internal(x1)), _frozen(alt.to_internal2(x2))
    moved = linear_best_moved(res, a2, b2, (shift, shift2), "H", opts["criterion"],
                              opts["options"].shortlist)  # fmt: skip
    margin = sel.centre_margin * parameter_penalty(opts["criterion"], len(x1))
    if moved >= res.linear_best["H"] - margin:
        return res, coords, a, b
    moved_fits = moved_general(res.general, (shift, shift2))
    res2 = fit_forms(a2, b2, np.random.default_rng(0), general=moved_fits, **opts)
    if res2.candidates[0].criterion < res.candidates[0].criterion - margin:
        return res2, alt, a2, b2
    return res, coords, a, b


def _chance(
    a: np.ndarray,
    b: np.ndarray,
    best: Candidate,
    sigma: float,
    seed: int,
    threshold: float,
    sel: SelectionOptions,
    robust: RobustOptions = DEFAULT.robust,
) -> str | None:
    """Is the selection better than chance? Compare with the matches shuffled (pairs broken):
    the general model of the same kind, fitted the same way to re-paired matches (the same
    sampling budget as the analysis's own general fit: with fewer samples the re-paired fit
    finds less than the analysis could, and random matches passed), explains some matches by
    chance; the selected model must explain clearly more."""
    from ..estimation.robust import robust_general

    real = int(best.inliers(sigma).sum())
    # the share of random matches that the gate takes by geometry alone: a disc about an H's
    # prediction, a band along an F's line, over the matches' extent; at least a band across
    # its shorter side, onto which a near-singular model collapses it (a 33 px wide strip)
    lo, hi = b.min(axis=0), b.max(axis=0)
    w, h = np.maximum(hi - lo, 1e-12)
    r = np.sqrt(CAP) * sigma
    p = np.pi * r**2 / (w * h) if best.kind == "H" else 2 * r * np.hypot(w, h) / (w * h)
    p = max(p, 2 * r / min(w, h))
    if p >= 0.5:  # the inliers' count cannot show structure: random matches fill the gate
        return (
            f"no form explains the matches better than chance ({best.form}: at the noise level "
            f"found, its gate alone takes {100 * min(p, 1):.0f} % of random matches)"
        )
    if real >= 0.5 * len(a) and 4 * p <= 0.25:
        # re-paired matches never reach a quarter of inliers (the test needs twice as many)
        # where the geometric share, with 4 times of headroom for a model's freedom (a
        # near-singular H's Sampson distance is small for many more), stays under it; in a
        # small image or at a large noise level it does not, and the re-pairing is tested
        return None
    rng = np.random.default_rng(seed + 1)
    m = min(len(a), 300)
    sub = rng.permutation(len(a))[:m]
    lo, hi = robust.hypotheses(best.kind)
    shuffled = robust_general(
        best.kind, a[sub], b[rng.permutation(len(b))[:m]], rng, threshold=threshold,
        max_hypotheses=hi, min_hypotheses=lo, local_optimisations=1,
    )  # fmt: skip
    found = int((shuffled.residuals < CAP * sigma**2).sum())
    null = found * len(a) / m
    # the matches a minimal sample passes through are explained whatever the data: the
    # evidence is what each model explains beyond them (of the 5 that the re-paired fit found
    # in 42 matches, 4 were its sample's; an extreme zoom's H with 11 inliers, 7 beyond them,
    # had not passed)
    free = KINDS[best.kind].minimal_sample
    beyond = max(found - free, 0) * len(a) / m
    if real - free < sel.chance_ratio * beyond + sel.chance_margin:
        return (
            f"no form explains the matches better than chance ({best.form}: {real} inliers; "
            f"randomly re-paired matches: {null:.0f})"
        )
    return None
