"""Speed benchmark: every form fitted and selected, versus the tools people use.

    python bench/speed.py [--sizes 200 500 1000 2000 5000] [--repeat 5]
    python bench/speed.py --scenes [--sizes 1000] [--repeat 7]

``--scenes``: the full analysis with its defaults (``analyze(x1, x2, image_size=...)``: every
form, the selection, the lens test and the backtracking to cases and parameters) on each scene
type of ``SCENES``, interleaved with pycolmap's ``estimate_two_view_geometry`` on the same
matches, and with OpenCV's findHomography + findFundamentalMat (USAC_MAGSAC) (medians; the
ratios ours / peer, below 1: faster), after a warm-up call of each.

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
from common import SCENES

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


def matches_and_camera(label: str, n: int):
    """A scene's matches (contiguous float64, as the peers take them), its image size, and
    pycolmap's SIMPLE_PINHOLE camera with its match indices."""
    sc = scene(label, np.random.default_rng(n), n=n, noise=0.5, outliers=0.2)
    x1 = np.ascontiguousarray(sc.x1, dtype=np.float64)
    x2 = np.ascontiguousarray(sc.x2, dtype=np.float64)
    w, h = sc.image_size
    cam = pycolmap.Camera(model="SIMPLE_PINHOLE", width=w, height=h,
                          params=[(w + h) / 2, w / 2, h / 2])  # fmt: skip
    idx = np.c_[np.arange(n), np.arange(n)].astype(np.uint32)
    return x1, x2, (w, h), cam, idx


def scenes(sizes, repeat) -> None:
    """The full default analysis against pycolmap, interleaved, on every scene type."""
    for n in sizes:
        for name, label in SCENES.items():
            x1, x2, (w, h), cam, idx = matches_and_camera(label, n)
            a = analyze(x1, x2, image_size=(w, h))
            pycolmap.estimate_two_view_geometry(cam, x1, cam, x2, idx)
            ours, colmap, cv = [], [], []
            for _ in range(repeat):
                t0 = time.perf_counter()
                pycolmap.estimate_two_view_geometry(cam, x1, cam, x2, idx)
                t1 = time.perf_counter()
                a = analyze(x1, x2, image_size=(w, h))
                t2 = time.perf_counter()
                cv2.findHomography(x1, x2, cv2.USAC_MAGSAC, 1.0)
                cv2.findFundamentalMat(x1, x2, cv2.USAC_MAGSAC, 1.0, 0.99)
                t3 = time.perf_counter()
                colmap.append(t1 - t0)
                ours.append(t2 - t1)
                cv.append(t3 - t2)
            print(json.dumps({
                "scene": name, "n": n, "analysis_ms": round(1e3 * float(np.median(ours)), 1),
                "pycolmap_ms": round(1e3 * float(np.median(colmap)), 1),
                "ratio_vs_pycolmap": round(float(np.median(ours) / np.median(colmap)), 2),
                "opencv_h_f_ms": round(1e3 * float(np.median(cv)), 1),
                "ratio_vs_opencv": round(float(np.median(ours) / np.median(cv)), 2),
                "selected": a.selected.form if a.selected else None,
                "case": a.parameters.get("case"),
            }), flush=True)  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[200, 500, 1000, 2000, 5000])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--label", default="g1f2s1c2t4R4u12Z3a2")
    ap.add_argument("--scenes", action="store_true", help="the full analysis on every scene type")
    args = ap.parse_args()
    if args.scenes:
        scenes(args.sizes, args.repeat)
        return
    out = []
    for n in args.sizes:
        x1, x2, (w, h), cam, idx = matches_and_camera(args.label, n)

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
