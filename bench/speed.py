"""Speed benchmark: every form fitted and selected, versus the tools people use.

    python bench/speed.py [--sizes 200 500 1000 2000 5000] [--repeat 5]

Same process, same matches (a general-motion scene, 20 % outliers, 0.5 px noise):

* ours: ``motionforms.analyze(..., cases=False)`` (all H and F forms, selection), and with the
  backtracking to cases (``cases=True``);
* ``pycolmap.estimate_two_view_geometry`` (H, F, E and the decision between them);
* OpenCV ``findHomography`` + ``findFundamentalMat`` with ``USAC_MAGSAC``.

Prints the median time of each and the ratios ours / peer (below 1: faster).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import cv2
import numpy as np
import pycolmap

from motionforms.analysis import analyze
from motionforms.synthetic import scene


def timed(fn, repeat):
    fn()
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[200, 500, 1000, 2000, 5000])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--label", default="g1f2s1c2t4R4u12Z3a2")
    args = ap.parse_args()
    out = []
    for n in args.sizes:
        sc = scene(args.label, np.random.default_rng(n), n=n, noise=0.5, outliers=0.2)
        x1 = np.ascontiguousarray(sc.x1, dtype=np.float64)
        x2 = np.ascontiguousarray(sc.x2, dtype=np.float64)
        w, h = sc.image_size
        cam = pycolmap.Camera(model="SIMPLE_PINHOLE", width=w, height=h,
                              params=[(w + h) / 2, w / 2, h / 2])  # fmt: skip
        idx = np.c_[np.arange(n), np.arange(n)].astype(np.uint32)

        def colmap(cam=cam, x1=x1, x2=x2, idx=idx):
            pycolmap.estimate_two_view_geometry(cam, x1, cam, x2, idx)

        def opencv(x1=x1, x2=x2):
            cv2.findHomography(x1, x2, cv2.USAC_MAGSAC, 1.0)
            cv2.findFundamentalMat(x1, x2, cv2.USAC_MAGSAC, 1.0, 0.99)

        def ours(x1=x1, x2=x2, size=(w, h), cases=False):
            analyze(x1, x2, image_size=size, cases=cases)

        t_ours = timed(ours, args.repeat)
        t_cases = timed(lambda: ours(cases=True), 2)
        t_colmap = timed(colmap, args.repeat)
        t_cv = timed(opencv, args.repeat)
        out.append(
            {
                "n": n,
                "ours_ms": round(1e3 * t_ours, 1),
                "ours_with_cases_ms": round(1e3 * t_cases, 1),
                "pycolmap_ms": round(1e3 * t_colmap, 1),
                "opencv_magsac_h_f_ms": round(1e3 * t_cv, 1),
                "ratio_vs_pycolmap": round(t_ours / t_colmap, 2),
                "ratio_vs_opencv": round(t_ours / t_cv, 2),
            }
        )
        print(json.dumps(out[-1]), flush=True)
    print(json.dumps({"machine": f"{platform.machine()}, {os.cpu_count()} cores",
                      "pycolmap": pycolmap.__version__, "opencv": cv2.__version__}))  # fmt: skip


if __name__ == "__main__":
    main()
