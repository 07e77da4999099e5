"""General motions from a scene generator independent of ``motionforms.synthetic``.

    python bench/independent.py [--trials 12] [--seed 11] [--focal 1150]

A 1280 x 720 camera of constant focal (principal point at the centre, (W - 1) / 2) moves by a
random rotation (2-20 degrees about a random axis) and a random unit translation times 2 in
front of points 8-30 units away; 500 matches of which 20 % are outliers, 0.5 px noise. Each
trial is analysed (no focal given) and the recovered rotation, translation direction and
focal are compared with the truth (X2 = R X1 + t). Prints one JSON line per trial and a
summary (a trial is right when the rotation is within 0.5 degrees and the direction within
0.05).
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from motionforms.analysis import analyze
from motionforms.rotations import rotation as _rodrigues


def rotation_vector(R: np.ndarray) -> np.ndarray:
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    angle = np.arctan2(np.linalg.norm(w) / 2, (np.trace(R) - 1) / 2)
    return angle * w / max(np.linalg.norm(w), 1e-12)


def _num(v) -> np.ndarray:
    """A reported value as floats, NaN where the data do not determine it (null)."""
    return np.array([np.nan if x is None else x for x in np.ravel([v]).tolist()], float).squeeze()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=12)
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--focal", type=float, default=1150.0)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    w, h, f = 1280, 720, args.focal
    K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1]])
    right = done = 0
    for trial in range(args.trials):
        axis = rng.normal(size=3)
        R = _rodrigues(axis / np.linalg.norm(axis), rng.uniform(2, 20))
        t = rng.normal(size=3)
        t /= np.linalg.norm(t)
        X = np.c_[rng.uniform(-8, 8, 5000), rng.uniform(-5, 5, 5000), rng.uniform(8, 30, 5000)]
        p1, p2 = X @ K.T, (X @ R.T + 2 * t) @ K.T
        front = (p1[:, 2] > 0) & (p2[:, 2] > 0)
        p1, p2 = p1[:, :2] / p1[:, 2:], p2[:, :2] / p2[:, 2:]
        ok = front & (p1 > 0).all(1) & (p1 < [w, h]).all(1) & (p2 > 0).all(1) & (p2 < [w, h]).all(1)
        p1, p2 = p1[ok][:500], p2[ok][:500]
        if len(p1) < 300:
            continue
        p1 = p1 + rng.normal(0, 0.5, p1.shape)
        p2 = p2 + rng.normal(0, 0.5, p2.shape)
        m = len(p1) // 5
        p2[:m] = np.c_[rng.uniform(0, w, m), rng.uniform(0, h, m)]
        d = analyze(p1, p2, image_size=(w, h), seed=trial).to_dict()
        p = d["parameters"]
        row = {"trial": trial, "form": d["selected"]["form"], "case": p.get("case"),
               "case_form": p.get("case_form")}  # fmt: skip
        done += 1
        if p.get("case") and "rotation_axis" in p:
            rv = np.radians(_num(p["rotation_angle_deg"]["value"])) * _num(
                p["rotation_axis"]["value"]
            )
            row["rotation_error_deg"] = round(
                float(np.degrees(np.linalg.norm(rv - rotation_vector(R)))), 3
            )
            row["direction_error"] = round(
                float(np.linalg.norm(_num(p["translation_direction"]["value"]) - t)), 4
            )
            row["focal_px"] = p["focal_px"]["value"] if "focal_px" in p else None
            right += row["rotation_error_deg"] < 0.5 and row["direction_error"] < 0.05
        print(json.dumps(row))
    print(json.dumps({"trials": done, "right": right, "settings": vars(args)}))


if __name__ == "__main__":
    main()
