"""Are the reported standard errors honest? z-scores of the recovered parameters.

    python bench/uncertainty.py [--trials 25] [--outliers 0.2] [--noise 0.5] [--n 500]

For a few motions of a 1280 x 720 camera (its own scene generator: points 8-30 units deep,
principal point at the centre, no focal given), each trial is analysed and every recovered
parameter compared with the truth: z = (estimate - truth) / reported std. Honest standard
errors give z of mean about 0 and rms about 1 (over 25 trials the rms of a true N(0, 1) lies
within 0.75-1.25 at about 90 %). Prints one JSON line per scenario: the trials whose reported
case has the parameter, the mean and rms of z, and how many |z| > 3.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from motionforms.analysis import analyze
from motionforms.rotations import rotation as _rodrigues

W, H = 1280, 720

#: name: (focal px, rotation axis, angle deg, translation or None, second focal or None)
SCENARIOS = {
    "pan": (1500.0, (0, 1, 0), 5.0, None, None),
    "tilt": (800.0, (1, 0, 0), 3.0, None, None),
    "zoom and roll": (1000.0, (0, 0, 1), 4.0, None, 1200.0),
    "general rotation": (1200.0, (0.4, 1, 0.3), 6.0, None, None),
    "general motion": (1100.0, (0.3, 1, 0.2), 8.0, (0.8, 0.1, 0.3), None),
}


def matches(rng, f, axis, deg, t, f2, n, noise, outliers, centre=(0.0, 0.0)):
    cx, cy = (W - 1) / 2 + centre[0], (H - 1) / 2 + centre[1]
    K1 = np.array([[f, 0, cx], [0, f, cy], [0, 0, 1]])
    K2 = K1.copy()
    if f2 is not None:
        K2[0, 0] = K2[1, 1] = f2
    R = _rodrigues(np.array(axis, float) / np.linalg.norm(axis), deg)
    X = np.c_[rng.uniform(-8, 8, 8 * n), rng.uniform(-5, 5, 8 * n), rng.uniform(8, 30, 8 * n)]
    p1, p2 = X @ K1.T, (X @ R.T + (np.zeros(3) if t is None else np.array(t))) @ K2.T
    p1, p2 = p1[:, :2] / p1[:, 2:], p2[:, :2] / p2[:, 2:]
    ok = (p1 > 0).all(1) & (p1 < [W, H]).all(1) & (p2 > 0).all(1) & (p2 < [W, H]).all(1)
    p1, p2 = p1[ok][:n], p2[ok][:n]
    p1 = p1 + rng.normal(0, noise, p1.shape)
    p2 = p2 + rng.normal(0, noise, p2.shape)
    m = int(outliers * len(p1))
    p2[:m] = np.c_[rng.uniform(0, W, m), rng.uniform(0, H, m)]
    return p1, p2


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=25)
    ap.add_argument("--outliers", type=float, default=0.2)
    ap.add_argument("--noise", type=float, default=0.5)
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument(
        "--centre",
        type=float,
        default=0.0,
        help="the camera's principal point off the image centre by N(0, this share "
        "of the image size) per axis and trial, the same in both views",
    )
    args = ap.parse_args()
    for name, (f, axis, deg, t, f2) in SCENARIOS.items():
        truth = {"rotation_angle_deg": deg}
        if f2 is None:
            truth["focal_px"] = f
        else:
            truth["focal_ratio"] = f2 / f
        z: dict[str, list[float]] = {k: [] for k in truth}
        zc: dict[str, list[float]] = {k: [] for k in truth}
        for trial in range(args.trials):
            rng = np.random.default_rng(1000 + trial)
            off = (0.0, 0.0)
            if args.centre > 0:
                off = tuple(np.random.default_rng(5000 + trial).normal(0, args.centre, 2) * [W, H])
            x1, x2 = matches(rng, f, axis, deg, t, f2, args.n, args.noise, args.outliers, off)
            p = analyze(x1, x2, image_size=(W, H), seed=trial).to_dict()["parameters"]
            for k, v in truth.items():
                if k in p and p[k]["value"] is not None and (p[k]["std"] or 0) > 0:
                    value = abs(p[k]["value"]) if k == "rotation_angle_deg" else p[k]["value"]
                    z[k].append((value - v) / p[k]["std"])
                    both = np.hypot(p[k]["std"], p[k].get("std_centre", 0.0))
                    zc[k].append((value - v) / both)
        for k, zs in z.items():
            a, c = np.array(zs), np.array(zc[k])
            print(json.dumps({
                "scenario": name, "parameter": k, "trials": args.trials, "recovered": len(a),
                "mean_z": round(float(a.mean()), 2) if len(a) else None,
                "rms_z": round(float(np.sqrt(np.mean(a**2))), 2) if len(a) else None,
                "beyond_3": int((np.abs(a) > 3).sum()),
                # with the principal point's share (std_centre) in the standard error
                "rms_z_centre": round(float(np.sqrt(np.mean(c**2))), 2) if len(c) else None,
                "beyond_3_centre": int((np.abs(c) > 3).sum()),
            }))  # fmt: skip


if __name__ == "__main__":
    main()
