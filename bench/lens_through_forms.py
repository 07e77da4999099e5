"""Is a lens visible through the forms when the general models absorb it? (issue 10, item 5)

    python bench/lens_through_forms.py [--pairs 01 09 ...] [--seed 0] [--json FILE]

OpenCV's stereo rig (``../shared/realdata/opencv_samples/stereo_rig_chessboard``: 13 pairs, a
lens whose own calibration gives k1 of about -0.27, a division lambda of about -9.4e-7 per
px^2): for each pair, the SIFT matches of ``motionforms.io.match_images`` undistorted (both
views, about the image centre) by each lambda of a grid, and ``analyze(..., distortion=False)``
(its defaults otherwise, the features' 0.75 px noise floor) on them. Printed per lambda: the
lowest criterion of any form (with one parameter's penalty, ln 4n, added for lambda != 0),
relative to lambda = 0, the selected form, and the reported rotation's error against the
rig's ``stereoCalibrate`` reference (fixed intrinsics, as ``bench/stereo_rig.py``).

What it shows: the general H's and F's own division-model tests (``analysis.lens._lens``,
``_lens_f``) fit lambda locally on their inliers, and a general F absorbs the lens (pair 09:
lambda -0.069 +- 0.04 internal units, the calibration's being -0.29), while the matches
undistorted by the calibration's lens let a form of 2-3 parameters beat the general one by
up to 53. A search of lambda through every form's criterion is not built: see
``docs/benchmarks.md`` ("A lens seen through the forms").
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np
from common import code_version, jsonable
from stereo_rig import DATA, pair_names, pose_of, read_intrinsics, reference, rot_error

from motionforms.analysis import FEATURE_MIN_NOISE_PX, analyze
from motionforms.estimation.distortion import undistort
from motionforms.io import match_images
from motionforms.selection.criteria import parameter_penalty

GRID = (0.0, -3e-7, -6e-7, -9e-7, -1.2e-6)


def _cell(x: dict) -> str:
    err = x["rotation_error_deg"]
    err = "-" if err is None else f"{err:.2f}"
    return f"{x['criterion_vs_none']:+6.0f} {x['form'] or '-':5s} {err:>5s}".ljust(30)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pairs", nargs="*", default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", default=None)
    ap.add_argument("--focal", action="store_true",
                    help="give the calibration's focal and principal point (M1), as "
                    "bench/stereo_rig.py's focal mode")  # fmt: skip
    args = ap.parse_args()
    t0 = time.perf_counter()
    d = DATA / "opencv_samples" / "stereo_rig_chessboard"
    names = args.pairs or pair_names(d)
    K = read_intrinsics(d)
    ref = reference(d, pair_names(d), K)["R_ref"]
    given = {}
    if args.focal:
        M1 = K["M1"]
        given = {"focal": float(M1[0, 0]), "principal_point": (float(M1[0, 2]), float(M1[1, 2]))}
    rows = []
    print("pair  " + "  ".join(f"lambda {lam:+.1e} px^-2".ljust(30) for lam in GRID))
    for name in names:
        x1, x2, size = match_images(d / f"left{name}.jpg", d / f"right{name}.jpg")
        c = np.array(given.get("principal_point") or ((size[0] - 1) / 2, (size[1] - 1) / 2))
        cells, base = [], None
        for lam in GRID:
            u1, u2 = c + undistort(x1 - c, lam), c + undistort(x2 - c, lam)
            an = analyze(u1, u2, image_size=size, seed=args.seed,
                         min_noise_px=FEATURE_MIN_NOISE_PX, distortion=False, **given)  # fmt: skip
            best = min(cand.criterion for cand in an.ranking) if an.ranking else np.inf
            best += parameter_penalty("gric", len(x1)) if lam else 0.0
            base = best if base is None else base
            p = an.parameters or {}
            R, _ = pose_of(p)
            angle = (p.get("rotation_angle_deg") or {}).get("value")
            err = None if R is None else rot_error(R, ref)
            form = an.selected.form if an.selected is not None else None
            cells.append({
                "lambda_per_px2": lam,
                "criterion_vs_none": best - base,
                "form": form,
                "rotation_deg": angle,
                "rotation_error_deg": err,
            })  # fmt: skip
        rows.append({"pair": name, "cells": cells})
        print(f"{name:4s}  " + "  ".join(_cell(x) for x in cells))
    print(
        "\ncells: lowest criterion of any form (+ ln 4n for the lens) minus that without a lens, "
        "the selected form, the reported rotation's error (deg) against stereoCalibrate"
    )
    meta = {**code_version(), "machine": f"{platform.machine()}, {os.cpu_count()} cores",
            "seed": args.seed, "focal_given": args.focal,
            "wall_s": round(time.perf_counter() - t0, 1)}  # fmt: skip
    print(json.dumps(meta))
    if args.json:
        Path(args.json).write_text(json.dumps(jsonable({"meta": meta, "rows": rows}), indent=1))


if __name__ == "__main__":
    main()
