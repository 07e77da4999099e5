"""Backtracking benchmark: from the selected form to a case, on scenes of known case.

    python bench/backtracking.py [--per-form 1] [--noise 0.5] [--outliers 0.2] [--n 500]
                                 [--seed 0] [--limit 0] [--repeat 1]
                                 [--option STAGE.FIELD=VALUE ...]

For every form with perspective cases, ``--per-form`` cases are drawn (as in
``identification.py``) and one scene each is generated and analysed with ``cases=True``. Over the
trials whose selected form is the true one, it reports how often a case is recovered (a case
that explains the matches as well as the form, see docs/estimation.md), how often that case is
the scene's own label, and how far the recovered case's matrix is from the noise-free truth
compared with the form's own estimate (the gain of the few physical parameters; H: rms over a
grid of the image, F: rms epipolar distance of noise-free matches). Also the time per analysis
(backtracking included) and the slowest forms: with ``--repeat R``, each trial's time is the
least of R runs (the same output each time), which takes most of a shared machine's noise out
of the percentiles.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from accuracy import f_error, h_error
from common import add_option_argument, options_from
from identification import perspective_cases, pick

from motionforms import catalog
from motionforms.analysis import analyze
from motionforms.synthetic import scene


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--per-form", type=int, default=1)
    ap.add_argument("--noise", type=float, default=0.5)
    ap.add_argument("--outliers", type=float, default=0.2)
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--limit", type=int, default=0, help="at most this many forms (0: all)")
    ap.add_argument("--repeat", type=int, default=1, help="each trial's time: the least of R runs")
    add_option_argument(ap)
    args = ap.parse_args()
    opts = options_from(args.option)
    rng = np.random.default_rng(args.seed)
    forms = [f for f in catalog.forms() if f.case_count]
    if args.limit:
        forms = forms[: args.limit]
    jobs = [(f.id, c.label) for f in forms for c in pick(perspective_cases(f), args.per_form, rng)]
    rows, times = [], []
    for i, (fid, label) in enumerate(jobs):
        try:
            sc = scene(label, np.random.default_rng(args.seed + i), n=args.n, noise=args.noise,
                       outliers=args.outliers)  # fmt: skip
            clean = scene(label, np.random.default_rng(args.seed + i), n=300, noise=0.0)
        except ValueError:  # a scene that cannot be placed in both images
            continue
        best = np.inf
        for _ in range(max(args.repeat, 1)):
            t = time.perf_counter()
            a = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=args.seed + i, cases=True,
                        options=opts)  # fmt: skip
            best = min(best, time.perf_counter() - t)
        times.append((best, fid))
        if a.selected is None or a.selected.form != fid:
            continue
        p = a.parameters
        row = {"form": fid, "recovered": p.get("case") is not None, "same_label": False}
        if row["recovered"]:
            row["same_label"] = catalog.case(p["case"]).label == catalog.case(label).label
            row["own_form"] = p.get("case_form", fid) == fid
            Mc = np.array(p["matrix_px"])
            if sc.kind == "H":
                ef, ec = h_error(a.matrix_px(), sc.M_px, sc.image_size), h_error(
                    Mc, sc.M_px, sc.image_size)  # fmt: skip
            else:
                ef, ec = f_error(a.matrix_px(), clean.x1, clean.x2), f_error(Mc, clean.x1, clean.x2)
            row["case_over_form_error"] = ec / ef if ef > 0 else 1.0
        rows.append(row)
    rec = [r for r in rows if r["recovered"]]
    ratios = np.array([r["case_over_form_error"] for r in rec])
    secs = np.array([t for t, _ in times])
    print(
        json.dumps(
            {
                "trials": len(times),
                "right_form": len(rows),
                "case_recovered": len(rec),
                "recovered_share": round(len(rec) / max(len(rows), 1), 4),
                "same_label": sum(r["same_label"] for r in rec),
                "case_error_over_form_error": {
                    "median": round(float(np.median(ratios)), 3) if len(ratios) else None,
                    "share_below_1.05": round(float(np.mean(ratios < 1.05)), 4)
                    if len(ratios)
                    else None,
                    # a case of another form: the constant-focal sibling of a focal-known
                    # case (the focal estimated, one parameter more), or a runner-up's
                    "of_another_form": sum(not r["own_form"] for r in rec),
                    "share_below_1.05_own_form": round(
                        float(
                            np.mean(
                                [r["case_over_form_error"] < 1.05 for r in rec if r["own_form"]]
                            )
                        ),
                        4,
                    ),
                },
                "seconds_per_analysis": {
                    "median": round(float(np.median(secs)), 3),
                    "p95": round(float(np.percentile(secs, 95)), 3),
                    "max": round(float(secs.max()), 3),
                },
                "slowest": [f"{fid} {t:.2f} s" for t, fid in sorted(times, reverse=True)[:5]],
                "not_recovered": sorted({r["form"] for r in rows if not r["recovered"]}),
                "settings": vars(args),
            },
            indent=1,
        )
    )


if __name__ == "__main__":
    main()
