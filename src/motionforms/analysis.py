"""``analyze``: point matches in, the particular case of motion and camera out."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import catalog
from .cases.describe import describe
from .cases.labels import parse_case
from .errors import InvalidInputError, TooFewMatchesError
from .estimation.coordinates import Coordinates
from .estimation.linear import bank
from .estimation.pipeline import (
    Candidate,
    FitResult,
    fit_forms,
    linear_best_moved,
    moved_general,
    polish,
)
from .selection.criteria import (
    CAP,
    CRITERIA,
    criterion_penalty,
    parameter_penalty,
    prefer_simpler,
)
from .selection.kinds import choose_kind

__all__ = ["Analysis", "analyze", "analyze_images", "MIN_MATCHES", "DEFAULT_CRITERION"]

#: No form can be estimated robustly from fewer matches (the general H needs 4).
MIN_MATCHES = 4
#: Below this many matches the selection is reported as degenerate (too little evidence).
RELIABLE_MATCHES = 12
DEFAULT_CRITERION = "gric"
#: MSAC threshold of the robust general fits (Sampson distance, pixels); the noise level is
#: then estimated from the inliers, so the threshold only needs to be above the noise.
DEFAULT_THRESHOLD_PX = 3.0
#: Floor of the noise level (pixels): feature detectors do not localise keypoints better than a
#: few tenths of a pixel, so differences between models below that are not evidence (a
#: rectified pair whose SIFT matches agree to 0.07 px would otherwise be read as slightly
#: rotated).
DEFAULT_MIN_NOISE_PX = 0.25
#: The floor for matches found by the image front end: SIFT / ORB keypoints localise to about a
#: pixel under viewpoint changes (and lens distortion is not modelled), so model differences
#: below 0.75 px are not evidence. With it the rectified Aloe pair selects F1 and the planar
#: graffiti pair a general H (with 0.25 px: F28 and F249, see docs/benchmarks.md).
FEATURE_MIN_NOISE_PX = 0.75
RANKING_SIZE = 10


@dataclass
class Analysis:
    status: str  # "ok" or "degenerate"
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

    @property
    def form(self) -> catalog.Form | None:
        return catalog.form(self.selected.form) if self.selected else None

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
                "matrix": (c.M / _sign_norm(c.M)).round(12).tolist(),
                "matrix_px": (self.matrix_px() / _sign_norm(self.matrix_px())).round(12).tolist(),
                "cases": _cases(f),
                "description": f.description,
            }
            sel["criterion_name"] = self.input["criterion"]
        return _finite(
            {
                "status": self.status,
                "reason": self.reason,
                "selected": sel,
                "parameters": self.parameters,
                "ranking": [self._summary(c) for c in self.ranking[:RANKING_SIZE]],
                "h_vs_f": self.h_vs_f,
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


def _case_matrix_px(an: Analysis, M: np.ndarray) -> list:
    """The best case's own matrix (its few physical parameters), in pixels."""
    Mp = (
        an.coordinates.homography_to_pixels(M)
        if an.selected.kind == "H"
        else (an.coordinates.fundamental_to_pixels(M))
    )
    return (Mp / _sign_norm(Mp)).round(12).tolist()


def _sign_norm(M: np.ndarray) -> float:
    """Norm with the sign of the largest entry, for a stable printed sign."""
    i = np.unravel_index(np.argmax(np.abs(M)), M.shape)
    return float(np.linalg.norm(M) * np.sign(M[i]))


def _cases(f: catalog.Form) -> list[str]:
    text = f.cases or f.paper_cases
    return [t.strip() for t in text.split("⊕")] if text else []


def _real_array(x, name: str) -> np.ndarray:
    """``x`` as a float array; real numbers only (not complex, text or booleans)."""
    a = np.asarray(x)
    if a.dtype.kind in "iuf":
        return a.astype(float)
    if a.dtype.kind == "O":  # e.g. nested lists of mixed types
        try:
            return np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            pass
    raise InvalidInputError(f"{name} must hold real numbers (pixels), got {a.dtype} values")


def _validate(x1, x2, image_size, focal, principal_point):
    x1 = _real_array(x1, "x1")
    x2 = _real_array(x2, "x2")
    if x1.ndim != 2 or x1.shape[1] != 2 or x2.shape != x1.shape:
        raise InvalidInputError(
            f"x1 and x2 must both have shape (N, 2); got {x1.shape} and {x2.shape}"
        )
    if not (np.isfinite(x1).all() and np.isfinite(x2).all()):
        bad = int((~np.isfinite(x1)).any(axis=1).sum() + (~np.isfinite(x2)).any(axis=1).sum())
        raise InvalidInputError(f"matches contain NaN or infinite values ({bad} rows); remove them")
    if len(x1) < MIN_MATCHES:
        raise TooFewMatchesError(
            f"got {len(x1)} matches; at least {MIN_MATCHES} are needed to estimate any form"
        )
    sizes = _per_view(image_size, "image_size", "(width, height)")
    for w, h in sizes:
        if not (np.isfinite([w, h]).all() and w > 0 and h > 0):
            raise InvalidInputError(f"image_size must be positive, got {image_size}")
    if focal is not None:
        try:
            ok = isinstance(focal, (int, float, np.number)) and np.isfinite(focal) and focal > 0
        except TypeError:
            ok = False
        if not ok:
            raise InvalidInputError(f"focal must be a positive number of pixels, got {focal!r}")
    for x, (w, h) in zip((x1, x2), sizes):
        outside = float(
            np.mean((x[:, 0] < -w) | (x[:, 0] > 2 * w) | (x[:, 1] < -h) | (x[:, 1] > 2 * h))
        )
        if outside > 0.5:
            raise InvalidInputError(
                f"{100 * outside:.0f} % of the matches lie more than an image size outside the "
                f"{w:g} x {h:g} image: check image_size, and that the matches are in pixels"
            )
    pps = (None, None)
    if principal_point is not None:
        pps = _per_view(principal_point, "principal_point", "(cx, cy)")
        if sizes[0] != sizes[1] and pps[0] == pps[1] and np.ndim(principal_point) == 1:
            raise InvalidInputError(
                "the images differ in size: give principal_point for each view, "
                "((cx1, cy1), (cx2, cy2))"
            )
    return x1, x2, sizes, pps


def _per_view(value, name: str, form: str) -> tuple[tuple[float, float], tuple[float, float]]:
    """(a, b) for both views, or ((a1, b1), (a2, b2)) for each: as two float pairs."""
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        v = np.zeros(0)
    if v.shape == (2,):
        v = np.stack([v, v])
    if v.shape != (2, 2) or not np.isfinite(v).all():
        raise InvalidInputError(
            f"{name} must be {form}, or one for each view ({form}, {form}); got {value!r}"
        )
    return (float(v[0, 0]), float(v[0, 1])), (float(v[1, 0]), float(v[1, 1]))


def _degeneracy(x1: np.ndarray, x2: np.ndarray, scale: float) -> str | None:
    n = len(x1)
    if n < RELIABLE_MATCHES:
        return f"too few matches ({n}) for a reliable selection (at least {RELIABLE_MATCHES})"
    for name, x in (("first", x1), ("second", x2)):
        c = x - x.mean(axis=0)
        s = np.linalg.svd(c, compute_uv=False) / np.sqrt(n)
        if s[0] < 1e-6 * scale:
            return f"all matches are at one point in the {name} image"
        if s[1] < 1e-3 * s[0]:
            return f"all matches lie on a line in the {name} image"
    return None


def analyze(
    x1,
    x2,
    *,
    image_size,
    focal: float | None = None,
    principal_point=None,
    seed: int = 0,
    criterion: str | None = None,
    scorer: str = "msac",
    threshold_px: float = DEFAULT_THRESHOLD_PX,
    min_noise_px: float = DEFAULT_MIN_NOISE_PX,
    cases: bool = True,
) -> Analysis:
    """Fit every form of the catalog to the matches ``x1 -> x2`` (pixels, shape (N, 2)) and
    select the best by an information criterion (``"gric"`` by default, or ``"g-aic"``).

    ``scorer="lmeds"`` uses the papers' least median of squares for the general fits (no
    threshold; up to 50 % outliers); ``"msac"`` (default) the truncated cost at
    ``threshold_px``; ``min_noise_px`` is a floor of the noise level. With ``cases=True`` the
    selected form is backtracked to its cases and the best case's parameters are estimated
    (``Analysis.parameters``). The same input and seed give the same output.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise InvalidInputError(f"seed must be an integer, got {seed!r}")
    criterion = criterion or DEFAULT_CRITERION
    if criterion not in CRITERIA:
        raise InvalidInputError(f"unknown criterion {criterion!r}; choose from {sorted(CRITERIA)}")
    x1, x2, sizes, pps = _validate(x1, x2, image_size, focal, principal_point)
    size = sizes[0]
    coords = Coordinates.for_image(size, focal, pps[0], sizes[1], pps[1])
    inp = {
        "matches": len(x1),
        "image_size": list(size),
        "focal": focal,
        "principal_point": None if pps[0] is None else list(pps[0]),
        "seed": seed,
        "criterion": criterion,
    }
    if sizes[1] != size:
        inp["image_size_2"] = list(sizes[1])
    if pps[1] is not None and pps[1] != pps[0]:
        inp["principal_point_2"] = list(pps[1])
    reason = _degeneracy(x1, x2, coords.scale)
    a, b = coords.to_internal(x1), coords.to_internal2(x2)
    if reason:
        return Analysis("degenerate", reason, coords, 0.0, None, [], inp, x1=x1, x2=x2)
    opts = dict(criterion=criterion, scorer=scorer, threshold=threshold_px / coords.scale,
                min_sigma=min_noise_px / coords.scale)  # fmt: skip
    res = fit_forms(a, b, np.random.default_rng(seed), **opts)
    if principal_point is None:
        res, coords, a, b = _centre_convention(res, x1, x2, a, b, coords, sizes, opts)
    # candidates within noise of the best go to the one with fewer dof
    ranking = prefer_simpler(res.candidates, lambda c: c.criterion, lambda c: (c.dof, c.criterion))
    ranking, h_vs_f = choose_kind(ranking, res.sigma, criterion)
    ranking[0] = polish(ranking[0], bank(ranking[0].kind).forms[ranking[0].form], a, b,
                        res.sigma, criterion)  # fmt: skip
    best = ranking[0]
    reason = _chance(a, b, best, res.sigma, seed, threshold_px / coords.scale)
    status = "degenerate" if reason else "ok"
    out = Analysis(
        status, reason, coords, res.sigma, None if reason else best, ranking, inp,
        h_vs_f=h_vs_f, x1=x1, x2=x2,
    )  # fmt: skip
    if cases and out.selected is not None:
        out.parameters = _parameters(out, a, b, seed)
    return out


#: The other image centre must win by this share of one parameter's penalty (ln 4n for GRIC): on
#: scenes made with it, a roll or a zoom wins by 7-14 (n = 600); on the identification
#: benchmark's scenes, made with the default centre, re-fitting alone gave up to 4.
CENTRE_MARGIN = 0.75


def _centre_convention(res: FitResult, x1, x2, a, b, coords: Coordinates, sizes, opts: dict):
    """The image centre, the default principal point, is ((W - 1) / 2, (H - 1) / 2) where pixel
    centres are integers (OpenCV's keypoints) and (W / 2, H / 2) where pixel corners are (many
    a synthetic generator); with accurate matches the half pixel decides whether a form with
    the principal point known fits. The other centre is tried cheaply (the forms of the best's
    kind re-fitted linearly, no sampling) and adopted if it explains the matches better by
    CENTRE_MARGIN of a parameter's penalty (re-fits alone move the criterion by a few units).
    Only where the best model is an H: an F's epipole is not located to half a pixel. ``a``,
    ``b``: the matches in ``coords``; returns the fit, its coordinates and matches in them."""
    if not res.candidates or res.candidates[0].kind != "H":
        return res, coords, a, b
    (w, h), (w2, h2) = sizes
    alt = Coordinates((w / 2.0, h / 2.0), coords.scale, coords.focal_given,
                      None if coords.origin2 is None else (w2 / 2.0, h2 / 2.0))  # fmt: skip
    shift = (np.array(alt.origin) - np.array(coords.origin)) / coords.scale
    shift2 = (np.array(alt.second_origin) - np.array(coords.second_origin)) / coords.scale
    a2, b2 = alt.to_internal(x1), alt.to_internal2(x2)
    moved = linear_best_moved(res, a2, b2, (shift, shift2), "H", opts["criterion"])
    margin = CENTRE_MARGIN * parameter_penalty(opts["criterion"], len(x1))
    if moved >= res.linear_best["H"] - margin:
        return res, coords, a, b
    moved_fits = moved_general(res.general, (shift, shift2))
    res2 = fit_forms(a2, b2, np.random.default_rng(0), general=moved_fits, **opts)
    if res2.candidates[0].criterion < res.candidates[0].criterion - margin:
        return res2, alt, a2, b2
    return res, coords, a, b


def analyze_images(
    image1, image2, *, features: str = "sift", min_noise_px: float = FEATURE_MIN_NOISE_PX, **kw
) -> Analysis:
    """Match features between two images (paths) and :func:`analyze` the matches; the image
    sizes come from the images (they may differ: each view's centre is its own default
    principal point), ``Analysis.input["matches"]`` counts the matches."""
    from .io import match_images

    x1, x2, sizes = match_images(image1, image2, method=features, both_sizes=True)
    if len(x1) < MIN_MATCHES:
        raise TooFewMatchesError(
            f"only {len(x1)} features matched between the images; at least {MIN_MATCHES} needed"
        )
    out = analyze(x1, x2, image_size=sizes, min_noise_px=min_noise_px, **kw)
    out.input["images"] = [str(image1), str(image2)]
    out.input["features"] = features
    return out


def _parameters(an: Analysis, a: np.ndarray, b: np.ndarray, seed: int) -> dict:
    """Backtrack to the selected form's cases; the best case's parameters with std errors."""
    from .interpretation import interpret, physical_parameters, raw_parameters
    from .interpretation.choice import implausible, no_evidence, reported_case

    c = an.selected
    # the inliers as the final estimate of the form sees them (99 % gate): a tighter gate
    # truncates the noise distribution and costs the few-parameter fits their accuracy
    inliers = c.final_inliers(an.sigma)
    # a case explains the data only if its residuals are about those of its form (within one
    # parameter's penalty): otherwise the cases tried do not fit (e.g. a general form's
    # simplest cases). Residual terms, not criteria: a case's symbols can include directions
    # the data do not determine (the common scale of two focal lengths of a zoom)
    n = len(a)
    one = parameter_penalty(an.input["criterion"], n)  # one parameter's penalty

    def explained_below(cand) -> float:
        return cand.criterion - criterion_penalty(an.input["criterion"], n, cand.kind,
                                                  cand.dof) + one  # fmt: skip

    good = explained_below(c)
    physical: dict[int, dict] = {}

    def phys(f) -> dict:
        if id(f) not in physical:
            physical[id(f)] = physical_parameters(f, an.coordinates, (a[inliers], b[inliers]))
        return physical[id(f)]

    sizes = an.input["image_size"], an.input.get("image_size_2")

    h_dof = bank("H").general.dof

    def why(f) -> str | None:
        return no_evidence(f, h_dof) or implausible(
            phys(f), *sizes, perspective=f.semantics.intrinsics.p == 3
        )

    def accept(f) -> bool:
        return why(f) is None

    crit = an.input["criterion"]
    # the general form, if the data cannot tell it from the selected one (within a
    # parameter's penalty), is backtracked too: a general motion that nearly satisfies a
    # pattern's constraint selects the pattern, whose cases are other motions
    forms = [(c, inliers)] + [
        (r, r.final_inliers(an.sigma)) for r in _indistinguishable(an, c, a, b, one)
    ]
    fits, screened, of_form, good_of = [], 0, {}, {}

    def backtrack(cand, inl, threshold):
        nonlocal screened
        form = catalog.form(cand.form)
        bt = interpret(form, cand.M, a, b, inl, an.sigma, crit, seed, threshold, accept=accept)
        fits.extend(bt.fits)
        screened += bt.screened
        of_form.update({id(f): cand.form for f in bt.fits})
        good_of.update({id(f): threshold for f in bt.fits})

    for cand, inl in forms:
        backtrack(cand, inl, good)
    if not any(f.residual <= good and accept(f) for f in fits):
        # none explains the matches: the next forms that the data hardly tell from the
        # selected one (within a parameter's penalty), each judged against its own residuals
        for r in _runners_up(an, c, a, b, one):
            forms.append((r, r.final_inliers(an.sigma)))
            backtrack(r, forms[-1][1], explained_below(r))
    # cases of all those forms ranked by the same criterion; ties keep the simpler, then the
    # order tried (the selected form first, each form's simplest first: perspective first)
    tried_at = {id(f): i for i, f in enumerate(fits)}
    fits.sort(key=lambda f: (f.criterion, len(f.symbols)))
    fits = prefer_simpler(fits, lambda f: f.criterion, lambda f: (len(f.symbols), tried_at[id(f)]))
    tried = [
        {
            "case": f.label,
            "form": of_form[id(f)],
            "parameters": len(f.symbols),
            "criterion": round(f.criterion, 4),
            "rms_px": round(f.rms * an.coordinates.scale, 4),
            "cases": f.count,
        }
        for f in fits
    ]
    fitting = [f for f in fits if f.residual <= good_of[id(f)]]  # best first, as ranked
    names = " and ".join(cand.form for cand, _ in forms)
    if not fitting:
        return {
            "case": None,
            "reason": f"none of the {screened} parameterisations of {names}'s cases tried "
            f"(the simplest, the common camera models, then simplest-first; {len(fits)} close "
            "enough to be fitted in full) explains the matches as well as the form; parameters "
            "not recovered",
            "cases_tried": tried,
        }
    plausible = [f for f in fitting if accept(f)]
    if not plausible:
        return {
            "case": None,
            "reason": f"the {len(fitting)} parameterisations of {names}'s cases that explain "
            f"the matches as well as the form have implausible parameters (the best: "
            f"{why(fitting[0])}); parameters not recovered",
            "cases_tried": tried,
        }
    best = reported_case(plausible)
    if not an.coordinates.focal_given:
        best = _estimated_focal(an, best, of_form, forms, a, b, good_of[id(best)], phys, accept,
                                seed)  # fmt: skip
    out = {
        "case": best.label,
        "case_form": of_form[id(best)],
        "case_description": describe(parse_case(best.label)),
        "cases_tried": tried,
        "raw": raw_parameters(best),
        "matrix_px": _case_matrix_px(an, best.M),
        **phys(best),
    }
    assumed = _assumed(an, best)
    if assumed:
        out["assumed"] = assumed
    return out


def _assumed(an: Analysis, fit) -> dict:
    """What the reported case takes as known that the user did not give: a focal of the
    internal scale ("focal known" without a focal) and the principal point at the image
    centre ("principal point known" without one). The reported values hold under these."""
    intr = fit.semantics.intrinsics
    out = {}
    if intr.p == 3 and intr.f == 1 and not an.coordinates.focal_given:
        out["focal_px"] = an.coordinates.scale
    if intr.c == 1 and an.input.get("principal_point") is None:
        out["principal_point_px"] = list(an.coordinates.origin)
    return out


def _estimated_focal(an, best, of_form, forms, a, b, good, phys, accept, seed):
    """Without a given focal, a perspective case with the focal known (f1) means a focal of
    the internal scale, (W + H) / 2 px: an assumption the user did not make. Its sibling with a
    constant unknown focal (f2) is fitted (in its own form where that is another one: a pan
    with the focal known is H23, with a constant focal H148), and reported instead where it
    explains the matches too and determines the focal (where it does not, the focal does not
    enter the matrix, as for a rotation about the optical axis, and the simpler case stands)."""
    import re

    from .interpretation import fit_case, form_of_kind
    from .interpretation.choice import undetermined

    sem = best.semantics.intrinsics
    if sem.p != 3 or sem.f != 1 or sem.s != "equal":
        return best
    label = re.sub(r"f1(?=s)", "f2", best.label)
    cand, inl = next((c, i) for c, i in forms if c.form == of_form[id(best)])
    sibling = fit_case(catalog.form(cand.form), label, cand.M, a, b, inl, an.sigma,
                       an.input["criterion"], seed)  # fmt: skip
    if sibling is None or sibling.residual > good or not accept(sibling):
        return best
    focal = phys(sibling).get("focal_px")
    if focal is None or undetermined(focal["std"]):
        return best
    of_form[id(sibling)] = form_of_kind(label, cand.kind)
    return sibling


#: The general form's cases are backtracked too for a selected form at most this many
#: parameters short of it (see _indistinguishable).
ALTERNATIVE_SHORT = 2


def _indistinguishable(an: Analysis, c: Candidate, a, b, margin: float) -> list[Candidate]:
    """The general form of the selected one's kind (the general H or F), polished like the
    selected one, if its criterion is within ``margin`` per missing parameter of it: a general
    motion that nearly satisfies a constraint or two of a pattern selects that pattern (a form
    one or two parameters short of the general one), whose cases are other motions."""
    general = bank(c.kind).general
    short = general.dof - c.dof  # parameters the selected form is short of the general one
    if not 1 <= short <= ALTERNATIVE_SHORT:
        return []
    near = [r for r in an.ranking[1:] if r.form == general.id
            and r.criterion <= c.criterion + short * margin][:1]  # fmt: skip
    return [polish(r, general, a, b, an.sigma, an.input["criterion"]) for r in near]


#: At most this many runners-up are backtracked when the selected form's cases do not
#: explain the matches (see _runners_up).
RUNNERS_UP = 2


def _runners_up(an: Analysis, c: Candidate, a, b, margin: float) -> list[Candidate]:
    """The next-ranked forms of the selected one's kind, with no more degrees of freedom and a
    criterion within ``margin`` of it, polished like it: a form one parameter richer can win
    by a fluctuation of the noise, and its cases be none of the scene's (a roll of 3.5
    degrees selecting a 3-dof form over the roll's 2-dof H24 by 1.2). Not for the general
    form, whose having no case is an answer (a plane seen from a general motion)."""
    if c.dof == bank(c.kind).general.dof:
        return []  # the general H or F without a case: a plane, or an uncalibrated motion
    near = [r for r in an.ranking[1:] if r.kind == c.kind and r.dof <= c.dof
            and r.criterion <= c.criterion + margin][:RUNNERS_UP]  # fmt: skip
    return [polish(r, catalog.form(r.form), a, b, an.sigma, an.input["criterion"]) for r in near]


#: The best model must have this many times more inliers than the same estimator finds in
#: randomly re-paired matches (plus a margin of CHANCE_MARGIN matches).
CHANCE_RATIO = 2.0
CHANCE_MARGIN = 5


def _chance(
    a: np.ndarray, b: np.ndarray, best: Candidate, sigma: float, seed: int, threshold: float
) -> str | None:
    """Is the selection better than chance? Compare with the matches shuffled (pairs broken):
    the general model of the same kind, fitted the same way to re-paired matches, explains some
    matches by chance; the selected model must explain clearly more."""
    from .estimation.robust import robust_general

    real = int(best.inliers(sigma).sum())
    if real >= 0.5 * len(a):
        # re-paired matches never reach a quarter of inliers (the test needs twice as many)
        return None
    rng = np.random.default_rng(seed + 1)
    m = min(len(a), 300)
    sub = rng.permutation(len(a))[:m]
    shuffled = robust_general(
        best.kind, a[sub], b[rng.permutation(len(b))[:m]], rng, threshold=threshold,
        max_hypotheses=64, min_hypotheses=64, local_optimisations=1,
    )  # fmt: skip
    null = int((shuffled.residuals < CAP * sigma**2).sum()) * len(a) / m
    if real < CHANCE_RATIO * null + CHANCE_MARGIN:
        return (
            f"no form explains the matches better than chance ({best.form}: {real} inliers; "
            f"randomly re-paired matches: {null:.0f})"
        )
    return None
