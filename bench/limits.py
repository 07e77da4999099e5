"""The costs behind :class:`motionforms.options.LimitOptions` (issue 13): peak memory and time
of one input as its size grows, each measured in a fresh process.

    python bench/limits.py [--quick] [--json PATH]

* ``analyze``: ``motionforms.analyze`` with its defaults (cases included) on N matches of a
  homography scene (1000 x 800 px, 0.5 px noise) and of a general F scene (points at depths
  2 to 6, 0.5 px noise), N = 10^3 to 10^6 (``--quick``: to 10^5);
* ``sift`` / ``orb``: OpenCV's ``detectAndCompute`` (8000 features, as ``match_features``) on
  a textured image of 1 to 8 MP (``--quick``: 1 and 2 MP);
* ``analyze_images``: two 8000 x 8000 PNGs (a shifted texture) analysed end to end, with the
  default ``feature_pixels`` (reduced to 4 MP for the detection).

Peak memory is the child's ``ru_maxrss`` (resident, the interpreter and numba included: about
200 MB before any input). The bound each row supports is in ``docs/benchmarks.md``.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHILD = r"""
import json, resource, sys, time
import numpy as np
what, size = sys.argv[1], float(sys.argv[2])
rng = np.random.default_rng(0)
t = time.perf_counter()
if what.startswith("analyze-"):
    import motionforms as mf
    n = int(size)
    W, Hh = 1000, 800
    if what == "analyze-H":
        x1 = rng.random((n, 2)) * [W, Hh]
        H = np.array([[1.01, 0.02, 5], [-0.01, 0.99, 3], [1e-5, 0, 1]])
        p = np.c_[x1, np.ones(n)] @ H.T
        x2 = p[:, :2] / p[:, 2:]
    else:
        X = np.c_[rng.uniform(-2, 2, (n, 2)), rng.uniform(2, 6, n)]
        K = np.array([[900, 0, W / 2], [0, 900, Hh / 2], [0, 0, 1.0]])
        a = 0.05
        R = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
        p1, p2 = (X @ K.T), ((X @ R.T + [0.3, 0.05, 0.1]) @ K.T)
        x1, x2 = p1[:, :2] / p1[:, 2:], p2[:, :2] / p2[:, 2:]
    x2 = x2 + rng.normal(0, 0.5, x2.shape)
    t = time.perf_counter()
    from motionforms.options import AnalyzeOptions, LimitOptions
    opts = AnalyzeOptions(limits=LimitOptions(max_matches=10**7))  # measured beyond the default
    a = mf.analyze(x1, x2, image_size=(W, Hh), seed=0, options=opts)
    out = {"status": a.status.value, "form": a.selected.form if a.selected else None}
elif what in ("sift", "orb"):
    import cv2
    side = int((size * 1e6 / 0.75) ** 0.5)
    img = cv2.GaussianBlur(rng.uniform(0, 255, (int(side * 0.75), side)), (0, 0), 2)
    img = cv2.normalize(img, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    det = cv2.SIFT_create(nfeatures=8000) if what == "sift" else cv2.ORB_create(nfeatures=8000)
    t = time.perf_counter()
    k, d = det.detectAndCompute(img, None)
    out = {"keypoints": len(k)}
else:
    import cv2
    import motionforms as mf
    small = cv2.GaussianBlur(rng.uniform(0, 255, (1000, 1000)), (0, 0), 1.5)
    small = cv2.normalize(small, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    big = cv2.resize(small, (8000, 8000), interpolation=cv2.INTER_CUBIC)
    cv2.imwrite(sys.argv[3] + "/a.png", big)
    shift = np.float32([[1, 0, 40], [0, 1, -25]])
    cv2.imwrite(sys.argv[3] + "/b.png", cv2.warpAffine(big, shift, (8000, 8000)))
    del big
    t = time.perf_counter()
    a = mf.analyze_images(sys.argv[3] + "/a.png", sys.argv[3] + "/b.png")
    out = {"status": a.status.value, "form": a.selected.form if a.selected else None}
out["seconds"] = round(time.perf_counter() - t, 2)
out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
print(json.dumps(out))
"""


def run(what: str, size: float) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        r = subprocess.run([sys.executable, "-c", CHILD, what, str(size), tmp],
                           capture_output=True, text=True, timeout=1800)  # fmt: skip
    if r.returncode:
        return {"error": r.stderr.strip().splitlines()[-1:]}
    return json.loads(r.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    counts = [1e3, 1e4, 1e5] + ([] if args.quick else [5e5, 1e6])
    pixels = [1, 2] if args.quick else [1, 2, 4, 6, 8]
    plan = [(f"analyze-{k}", n) for k in ("H", "F") for n in counts]
    plan += [(d, mp) for d in ("sift", "orb") for mp in pixels]
    if not args.quick:
        plan.append(("analyze_images", 64))
    rows = []
    t0 = time.perf_counter()
    for what, size in plan:
        r = run(what, size)
        rows.append({"what": what, "size": size, **r})
        unit = "matches" if what.startswith("analyze-") else "MP"
        print(f"{what:15s} {size:>10g} {unit:8s} {json.dumps(r)}", flush=True)
    out = {
        "command": " ".join(sys.argv),
        "machine": {"cpus": __import__("os").cpu_count(), "platform": platform.platform()},
        "seconds": round(time.perf_counter() - t0, 1),
        "rows": rows,
        "self_peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024,
    }
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
