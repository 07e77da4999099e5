"""AdelaideRMF single-structure sets: is the selected kind the labelled one, and how well do
its inliers match the labels?

    python bench/adelaidermf.py [--data ../shared/realdata/adelaidermf/correspondences_csv]

For each sequence of one structure (``INDEX.csv``: model type H or F), the labelled matches
(label > 0) are the inliers of the truth; prints the selected form, the precision and recall
of its inliers (4 sigma gate) against the labels, and a JSON summary. Feature matches, so the
0.75 px noise floor of ``analyze_images`` is used.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np

from motionforms.analysis import FEATURE_MIN_NOISE_PX, analyze

DEFAULT = Path(__file__).resolve().parents[2] / "shared/realdata/adelaidermf/correspondences_csv"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", type=Path, default=DEFAULT)
    args = ap.parse_args()
    rows = []
    for r in csv.DictReader(open(args.data / "INDEX.csv")):
        if r["n_structures"] != "1":
            continue
        m = np.loadtxt(args.data / f"{r['sequence']}.csv", delimiter=",", skiprows=1)
        h, w = map(int, r["img1_shape"].split("x")[:2])
        an = analyze(m[:, :2], m[:, 2:4], image_size=(w, h), cases=False,
                     min_noise_px=FEATURE_MIN_NOISE_PX)  # fmt: skip
        label = m[:, 5] > 0
        row = {"sequence": r["sequence"], "truth": r["model_type"],
               "outliers": round(1 - float(label.mean()), 2), "status": an.status}  # fmt: skip
        if an.selected is not None:
            inl = an.selected.inliers(an.sigma)
            tp = int((inl & label).sum())
            row.update(selected=an.selected.form, kind_ok=an.selected.kind == r["model_type"],
                       precision=round(tp / max(int(inl.sum()), 1), 2),
                       recall=round(tp / int(label.sum()), 2))  # fmt: skip
        else:
            row.update(selected=None, kind_ok=False, reason=an.reason)
        rows.append(row)
        print(json.dumps(row), flush=True)
    ok = sum(r["kind_ok"] for r in rows)
    print(json.dumps({"sequences": len(rows), "kind_ok": ok}))


if __name__ == "__main__":
    main()
