"""Accuracy benchmark: the selected particular form versus OpenCV's general H or F (USAC_MAGSAC).

    python bench/accuracy.py [--trials 10] [--noise 1.0] [--outliers 0.2] [--n 500]
                             [--option STAGE.FIELD=VALUE ...]
                             [--only "pan, constant focal" ...]

Each scenario is a particular case (``motionforms.synthetic``); both estimators get the same
noisy matches. Error against the noise-free truth, in pixels:

* H: rms over a 20 x 20 grid of the image of |H_est(x) - H_true(x)|;
* F: rms symmetric epipolar distance of 300 noise-free correspondences of the scene.

A trial where our selection is of the other kind (H for F data or the reverse) counts as a
failure of ours (error = inf). Prints one JSON object: per scenario, the median errors and
their ratio (OpenCV / ours; the goal is >= 1.5), for the selected form's matrix and for the
matrix of the best case it backtracks to (its few physical parameters).

``bound``: what any estimator of the scenario's own case could reach: the case's
parameterisation fitted by maximum likelihood (Sampson) to the true inliers, starting from
the truth. ``bound_ratio`` = OpenCV / bound is the largest gain the particular case allows
over a general model on these data (about sqrt(general dof / case dof) by least squares).
``case_over_bound``: the case's errors over the bound's (ratio of the medians, and of the rms),
each with a bootstrap 90 % interval over the trials: how far from the bound the case is, and
how surely (at 30 trials the ratio of medians moves by 20 % from run to run).
"""

from __future__ import annotations

import argparse
import json

import cv2
import numpy as np
from common import add_option_argument, options_from

from motionforms.analysis import analyze
from motionforms.cases.labels import complete, parse_case
from motionforms.derivation.semantics import semantics
from motionforms.estimation.coordinates import Coordinates
from motionforms.interpretation import case_model
from motionforms.interpretation.fitting import geometric_fit
from motionforms.interpretation.screening import linearised, screen
from motionforms.synthetic import scene

SCENARIOS = {
    "static camera": "p3g1f1b1B1c1T1t13R1u4Z3a2",
    "rotation about the optical axis": "p3g1f1b1B1c1T1t13R4u9Z3a2",
    "pan, constant focal": "p3g1f2b1B1c1T1t13R4u1Z3a2",
    "zoom only": "p3g1f3b1B1c1T1t13R1u4Z3a2",
    "rotation, constant intrinsics": "p3g1f2b1B1c2T1t13R4u4Z3a2",
    "rectified stereo": "g1f2s1c1t1R1u24Z3a2",
    "forward motion": "g1f2s1c1t9R1u24Z3a2",
    "x-translation, small pan, auto-focus": "g1f3s1c1t1R2u1Z3a2",
}


def h_error(H, T, size):
    w, h = size
    g = np.stack(np.meshgrid(np.linspace(0, w, 20), np.linspace(0, h, 20)), -1).reshape(-1, 2)
    X = np.c_[g, np.ones(len(g))]
    a = (H @ X.T).T
    b = (T @ X.T).T
    return float(np.sqrt(np.mean(np.sum((a[:, :2] / a[:, 2:] - b[:, :2] / b[:, 2:]) ** 2, 1))))


def f_error(F, x1, x2):
    X1, X2 = np.c_[x1, np.ones(len(x1))], np.c_[x2, np.ones(len(x2))]
    l2 = (F @ X1.T).T
    l1 = (F.T @ X2.T).T
    d2 = np.abs(np.sum(X2 * l2, 1)) / np.hypot(l2[:, 0], l2[:, 1])
    d1 = np.abs(np.sum(X1 * l1, 1)) / np.hypot(l1[:, 0], l1[:, 1])
    return float(np.sqrt(np.mean((d1**2 + d2**2) / 2)))


#: Errors below this (px) are rounding: a scenario whose case has no free parameter.
EXACT_PX = 1e-6


def to_bound(case_err, bound, seed: int = 0) -> dict | None:
    """How far the case is from the bound over the trials: the ratio of their median errors
    and of their rms errors, each with a bootstrap 90 % interval (the trials resampled, the
    case's and the bound's error of one trial together; seeded). The errors spread by 10x from
    trial to trial: at 30 trials the ratio of medians moves by 20 % from run to run, so it is
    given with its interval. A trial without a case counts as an infinite error (in the
    medians; the rms is over the trials with one); a ratio that is not finite (more than half
    of the trials without a case) is None. None for all where every bound is exact (below
    :data:`EXACT_PX`: a case without a free parameter). (A per-trial ratio's median is not
    used: it exceeds 1 for any estimator a little different from the bound's, even an equally
    accurate one.)"""
    c, b = np.asarray(case_err, float), np.asarray(bound, float)
    if not len(b) or np.all(b <= EXACT_PX):
        return None
    idx = np.random.default_rng(seed).integers(0, len(b), (2000, len(b)))
    ok = np.isfinite(c)

    def rms(x, m):
        return np.sqrt(np.sum(np.where(m, x, 0.0) ** 2, axis=-1))

    def finite(x):  # a ratio that is not a number (no trial with a case drawn): None
        return round(float(x), 3) if np.isfinite(x) else None

    def interval(r):  # the 5 and 95 % of the resampled ratios, taken, not interpolated
        r = r[~np.isnan(r)]
        if not len(r):
            return [None, None]
        return [finite(q) for q in np.percentile(r, [5, 95], method="inverted_cdf")]

    with np.errstate(all="ignore"):
        med = np.median(c[idx], axis=1) / np.median(b[idx], axis=1)
        boot_rms = rms(c[idx], ok[idx]) / rms(b[idx], ok[idx])
        return {"median_ratio": finite(np.median(c) / np.median(b)),
                "median_ratio_90": interval(med),
                "rms_ratio": finite(rms(c, ok) / rms(b, ok)),
                "rms_ratio_90": interval(boot_rms),
                "trials": len(b), "without_case": int((~ok).sum())}  # fmt: skip


def oracle(label, sc, noise, rng):
    """The scenario's case fitted to its true inliers from the truth (internal coordinates)."""
    c = Coordinates.for_image(sc.image_size, None, None)
    model = case_model(semantics(complete(parse_case(label)), sc.kind, "printed"))
    a, b = c.to_internal(sc.x1), c.to_internal(sc.x2)
    inl = ~sc.outlier
    T = c.T
    Mt = np.linalg.inv(T).T @ sc.M_px @ np.linalg.inv(T) if sc.kind == "F" else (
        T @ sc.M_px @ np.linalg.inv(T))  # fmt: skip
    sigma = noise / c.scale
    th, _ = screen(model, linearised(sc.kind, Mt, a[inl], b[inl], sigma), Mt, rng)
    _, M = geometric_fit(model, sc.kind, a[inl], b[inl], sigma, th)
    return c.homography_to_pixels(M) if sc.kind == "H" else c.fundamental_to_pixels(M)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--noise", type=float, default=1.0)
    ap.add_argument("--outliers", type=float, default=0.2)
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--only", nargs="+", choices=sorted(SCENARIOS), metavar="SCENARIO",
                    help="these scenarios only (names as in the output)")  # fmt: skip
    add_option_argument(ap)
    args = ap.parse_args()
    opts = options_from(args.option)
    cv2.setRNGSeed(0)
    report = {}
    for name, label in SCENARIOS.items():
        if args.only and name not in args.only:
            continue
        ours, cvs, forms, case_err, bound, case_all = [], [], [], [], [], []
        for k in range(args.trials):
            sc = scene(label, np.random.default_rng(k), n=args.n, noise=args.noise,
                       outliers=args.outliers)  # fmt: skip
            clean = scene(label, np.random.default_rng(k), n=300, noise=0.0)
            a = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=k, cases=True, options=opts)
            x1 = sc.x1.astype(np.float64)
            x2 = sc.x2.astype(np.float64)
            if sc.kind == "H":
                M, _ = cv2.findHomography(x1, x2, cv2.USAC_MAGSAC, 2.0, maxIters=10000,
                                          confidence=0.999)  # fmt: skip
                cvs.append(h_error(M, sc.M_px, sc.image_size))
            else:
                M, _ = cv2.findFundamentalMat(x1, x2, cv2.USAC_MAGSAC, 2.0, 0.999, 10000)
                cvs.append(f_error(M[:3], clean.x1, clean.x2))
            Mb = oracle(label, sc, args.noise, np.random.default_rng(k))
            bound.append(h_error(Mb, sc.M_px, sc.image_size) if sc.kind == "H"
                         else f_error(Mb, clean.x1, clean.x2))  # fmt: skip
            sel = a.selected
            forms.append(sel.form if sel else None)
            if sel is None or sel.kind != sc.kind:
                ours.append(np.inf)
            elif sc.kind == "H":
                ours.append(h_error(a.matrix_px(), sc.M_px, sc.image_size))
            else:
                ours.append(f_error(a.matrix_px(), clean.x1, clean.x2))
            Mc = a.parameters.get("matrix_px") if sel is not None and sel.kind == sc.kind else None
            if Mc is not None:
                Mc = np.array(Mc)
                case_err.append(h_error(Mc, sc.M_px, sc.image_size) if sc.kind == "H"
                                else f_error(Mc, clean.x1, clean.x2))  # fmt: skip
            case_all.append(case_err[-1] if Mc is not None else np.inf)  # none: bound not reached
        mo, mc = float(np.median(ours)), float(np.median(cvs))
        report[name] = {
            "label": label,
            "ours_px": round(mo, 4),
            "opencv_magsac_px": round(mc, 4),
            "ratio": round(mc / mo, 2) if mo > 0 else None,
            "ours_case_px": round(float(np.median(case_err)), 4) if case_err else None,
            "ratio_case": round(mc / float(np.median(case_err)), 2)
            if case_err and np.median(case_err) > 0
            else None,
            "bound_px": round(float(np.median(bound)), 4),
            "bound_ratio": round(mc / float(np.median(bound)), 2) if np.median(bound) > 0 else None,
            "case_over_bound": to_bound(case_all, bound),
            "selected": max(set(forms), key=forms.count),
        }
    print(json.dumps({"settings": vars(args), "scenarios": report}, indent=1))


if __name__ == "__main__":
    main()
