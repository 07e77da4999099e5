"""Identification benchmark: how often the selected form is the true one.

    python bench/identification.py [--per-form 2] [--noise 0.5] [--outliers 0.2] [--n 500]
                                   [--criterion gric|g-aic] [--scorer msac|lmeds]
                                   [--option STAGE.FIELD=VALUE ...]

For every form with perspective cases (the generator draws p3 scenes), ``--per-form`` cases are
drawn at random and one scene each is generated (``motionforms.synthetic``), then analysed.
A trial counts as identified when the selected form is the true one, or when the data cannot
tell them apart: the selected form, fitted to the noise-free matches of the same scene, explains
them to better than ``--tell`` px rms (default 0.1 px: below that the criterion difference of
n = 400 inliers at 0.5 px noise is smaller than the penalty of one parameter, ln(4n) ~ 7.4).
Prints a JSON summary and the most frequent confusions.
"""

from __future__ import annotations

import argparse
import collections
import json
import time

import numpy as np
from common import add_option_argument, options_from

from motionforms import catalog
from motionforms.analysis import analyze
from motionforms.cases import Case
from motionforms.estimation.coordinates import Coordinates
from motionforms.estimation.geometry import gram, sampson
from motionforms.estimation.linear import bank
from motionforms.synthetic import scene

SPECIAL = {  # the situations peers get wrong
    "static camera": "p3g1f1b1B1c1T1t13R1u4Z3a2",
    "rotation about the optical axis": "p3g1f1b1B1c1T1t13R4u9Z3a2",
    "pure pan": "p3g1f2b1B1c1T1t13R4u1Z3a2",
    "zoom only": "p3g1f3b1B1c1T1t13R1u4Z3a2",
    "rectified stereo": "g1f2s1c1t1R1u24Z3a2",
    "forward motion": "g1f2s1c1t9R1u24Z3a2",
}


def perspective_cases(form) -> list[Case]:
    return catalog.cases_of(form.id, projection=3)


def pick(cases: list[Case], k: int, rng) -> list[Case]:
    """Up to k random cases whose constraint variety is irreducible (one form each)."""
    out = []
    for i in rng.permutation(len(cases)):
        if len(catalog.case(cases[i].label).forms) == 1:
            out.append(cases[i])
            if len(out) == k:
                break
    return out


def tell_apart_rms(form_id: str, kind: str, clean, coords: Coordinates) -> float:
    """rms (px) of the form's best fit to the noise-free matches."""
    a, b = coords.to_internal(clean.x1), coords.to_internal(clean.x2)
    M = bank(kind).fit_one(form_id, gram(kind, a, b))
    return float(np.sqrt(np.mean(sampson(kind, M, a, b)))) * coords.scale


def trial(label, seed, args):
    rng = np.random.default_rng(seed)
    sc = scene(label, rng, n=args.n, noise=args.noise, outliers=args.outliers)
    clean = scene(label, np.random.default_rng(seed), n=args.n, noise=0.0, outliers=0.0)
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=seed, cases=False,
                criterion=args.criterion, scorer=args.scorer,
                options=options_from(args.option))  # fmt: skip
    truth = catalog.case(label).form
    sel = a.selected.form if a.selected else None
    if sel == truth:
        return truth, sel, "exact"
    if sel is not None and catalog.form(sel).kind == sc.kind:
        if tell_apart_rms(sel, sc.kind, clean, a.coordinates) < args.tell:
            return truth, sel, "indistinguishable"
    return truth, sel, "wrong"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--per-form", type=int, default=2)
    ap.add_argument("--noise", type=float, default=0.5)
    ap.add_argument("--outliers", type=float, default=0.2)
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--tell", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--criterion", default="gric", choices=["gric", "g-aic"])
    ap.add_argument("--scorer", default="msac", choices=["msac", "lmeds"])
    ap.add_argument("--limit", type=int, default=0, help="at most this many forms (0: all)")
    add_option_argument(ap)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    jobs = []
    forms = [f for f in catalog.forms() if f.case_count]
    if args.limit:
        forms = forms[: args.limit]
    for f in forms:
        cs = perspective_cases(f)
        if not cs:
            continue
        for c in pick(cs, args.per_form, rng):
            jobs.append((f.id, c.label))
    t0 = time.perf_counter()
    outcome = collections.Counter()
    confusions = collections.Counter()
    failed_scenes = 0
    per_form = collections.defaultdict(list)
    for i, (_, label) in enumerate(jobs):
        try:
            truth, sel, how = trial(label, args.seed + i, args)
        except ValueError:  # a scene that cannot be placed in both images
            failed_scenes += 1
            continue
        outcome[how] += 1
        per_form[truth].append(how != "wrong")
        if how == "wrong":
            confusions[(truth, sel)] += 1
    special = {}
    for name, label in SPECIAL.items():
        res = [trial(label, 1000 + k, args)[2] for k in range(5)]
        special[name] = {"label": label, "identified": sum(r != "wrong" for r in res), "of": 5}
    total = sum(outcome.values())
    print(
        json.dumps(
            {
                "trials": total,
                "forms": len(per_form),
                "exact": outcome["exact"],
                "indistinguishable": outcome["indistinguishable"],
                "wrong": outcome["wrong"],
                "identified_share": round(
                    (outcome["exact"] + outcome["indistinguishable"]) / total, 4
                ),
                "exact_share": round(outcome["exact"] / total, 4),
                "scenes_not_placed": failed_scenes,
                "special": special,
                "seconds": round(time.perf_counter() - t0, 1),
                "settings": vars(args),
            },
            indent=1,
        )
    )
    print("most frequent confusions (truth -> selected: count):")
    for (t, s), k in confusions.most_common(15):
        print(f"  {t} {' '.join(catalog.form(t).pattern)} -> {s}: {k}")


if __name__ == "__main__":
    main()
