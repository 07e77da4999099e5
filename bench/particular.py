"""Particular-motion benchmark with an independent scene generator.

Usage::

    python bench/particular.py [--trials 12] [--seed 0] [--only NAME[,NAME...]]

Builds synthetic two-frame point matches for a list of particular camera motions
(static camera, pure rotations, zoom, zoom with rotation, pure translations, planar
motion, general motion, planar scene), runs ``motionforms.analyze`` on each and checks
the selected model kind and the recovered physical parameters against the truth.

The scene generator is written here from first principles and shares no code with
``motionforms.synthetic``: points are drawn in a 3-D box in front of camera 1 (depths
5-40 units), moved by ``X2 = R @ X1 + t`` and projected with
``K = [[f, 0, cx], [0, f, cy], [0, 0, 1]]`` (principal point at the image centre,
``((w - 1) / 2, (h - 1) / 2)``); only points visible in both images are kept. Gaussian
noise is added to both images and a fraction of the second-image points is replaced by
uniform outliers.

Each trial cycles through three focal settings: ``default`` (true focal = (w + h) / 2,
not given to the library, so its "focal known" cases are right), ``unknown`` (a random
focal in 0.6 w .. 3 w, not given) and ``given`` (a random focal, passed as ``focal=``;
for zoom scenarios that is the first-image focal).

Prints one JSON line per trial, then a summary table (right / total per scenario).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from motionforms import analyze

SIZES = [(640, 480), (1280, 720), (1920, 1080), (720, 1280)]
FOCAL_MODES = ["default", "unknown", "given"]

ROT_TOL_DEG = 0.5  # or 5 % of the true angle, whichever is larger
DIR_TOL = 0.05  # norm of the difference of unit translation vectors
FOCAL_TOL = 0.05  # relative focal / focal-ratio error
ZERO_ROT_DEG = 0.5  # a "no rotation" scenario may report at most this angle
VAGUE_DIR_STD = 0.5  # a translation direction with a larger std counts as not reported
VAGUE_REL_STD = 0.5  # a focal with a larger relative std counts as undetermined
# scenarios whose data determine the (first) focal length well enough to require it; planar
# motion determines it too, but only through second-order terms, so it is checked if reported
FOCAL_DETERMINABLE = ("pan", "tilt", "rotation", "zoom_pan", "general")

# scenario -> (group, expected kind)
SCENARIOS = {
    "static": ("1 static", "H"),
    "pan": ("2 rotation", "H"),
    "tilt": ("2 rotation", "H"),
    "roll": ("2 rotation", "H"),
    "rotation": ("2 rotation", "H"),
    "zoom": ("3 zoom", "H"),
    "zoom_roll": ("4 zoom+rotation", "H"),
    "zoom_pan": ("4 zoom+rotation", "H"),
    "lateral": ("5 translation", "F"),
    "vertical": ("5 translation", "F"),
    "forward": ("5 translation", "F"),
    "translation": ("5 translation", "F"),
    "planar_motion": ("6 planar motion", "F"),
    "general": ("7 general", "F"),
    "planar_scene": ("8 planar scene", "H"),
}


# --------------------------------------------------------------------------- geometry


def rodrigues(rotvec) -> np.ndarray:
    """Rotation matrix of a rotation vector (radians)."""
    r = np.asarray(rotvec, dtype=float)
    angle = float(np.linalg.norm(r))
    if angle < 1e-15:
        return np.eye(3)
    k = r / angle
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * kx + (1.0 - math.cos(angle)) * (kx @ kx)


def rotation_angle_deg(r: np.ndarray) -> float:
    c = (np.trace(r) - 1.0) / 2.0
    return math.degrees(math.acos(min(1.0, max(-1.0, c))))


def intrinsics(f: float, w: int, h: int) -> np.ndarray:
    return np.array([[f, 0.0, (w - 1) / 2.0], [0.0, f, (h - 1) / 2.0], [0.0, 0.0, 1.0]])


def project(k: np.ndarray, x: np.ndarray) -> np.ndarray:
    p = x @ k.T
    return p[:, :2] / p[:, 2:3]


def inside(p: np.ndarray, w: int, h: int) -> np.ndarray:
    return (p[:, 0] >= 0) & (p[:, 0] <= w - 1) & (p[:, 1] >= 0) & (p[:, 1] <= h - 1)


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def random_unit(rng: np.random.Generator) -> np.ndarray:
    return unit(rng.normal(size=3))


def box_points(rng, n, f, w, h) -> np.ndarray:
    """Uniform points in a box whose cross-section fills image 1 at mid depth."""
    zmin, zmax = 5.0, 40.0
    zmid = 0.5 * (zmin + zmax)
    ax = 1.1 * zmid * (w / 2.0) / f
    ay = 1.1 * zmid * (h / 2.0) / f
    return np.c_[rng.uniform(-ax, ax, n), rng.uniform(-ay, ay, n), rng.uniform(zmin, zmax, n)]


def plane_points(rng, n, f, w, h, normal, depth) -> np.ndarray:
    """Points of the plane ``normal . X = normal . (0, 0, depth)`` seen in image 1."""
    k_inv = np.linalg.inv(intrinsics(f, w, h))
    pix = np.c_[rng.uniform(0, w - 1, n), rng.uniform(0, h - 1, n), np.ones(n)]
    rays = pix @ k_inv.T
    s = (normal[2] * depth) / (rays @ normal)
    return rays * s[:, None]


def make_scene(rng, cfg) -> tuple[np.ndarray, np.ndarray]:
    """Noisy matches (x1, x2) for a configuration; raises if too few points are visible."""
    w, h = cfg["size"]
    k1 = intrinsics(cfg["f1"], w, h)
    k2 = intrinsics(cfg["f2"], w, h)
    r = rodrigues(np.radians(cfg["rotvec_deg"]))
    t = np.asarray(cfg["t"], dtype=float)
    n = cfg["n"]
    chunks1, chunks2, have = [], [], 0
    for _ in range(200):
        if cfg["plane"] is not None:
            x1w = plane_points(rng, 4 * n, cfg["f1"], w, h, *cfg["plane"])
        else:
            x1w = box_points(rng, 4 * n, cfg["f1"], w, h)
        x2w = x1w @ r.T + t
        ok = (x1w[:, 2] > 0.1) & (x2w[:, 2] > 0.1)
        x1w, x2w = x1w[ok], x2w[ok]
        p1, p2 = project(k1, x1w), project(k2, x2w)
        vis = inside(p1, w, h) & inside(p2, w, h)
        chunks1.append(p1[vis])
        chunks2.append(p2[vis])
        have += int(vis.sum())
        if have >= n:
            break
    if have < n:
        raise RuntimeError(f"only {have} of {n} points visible")
    x1 = np.concatenate(chunks1)[:n]
    x2 = np.concatenate(chunks2)[:n]
    x1 = x1 + rng.normal(0.0, cfg["noise_px"], x1.shape)
    x2 = x2 + rng.normal(0.0, cfg["noise_px"], x2.shape)
    n_out = int(round(cfg["outliers"] * n))
    if n_out:
        idx = rng.choice(n, n_out, replace=False)
        x2[idx] = np.c_[rng.uniform(0, w - 1, n_out), rng.uniform(0, h - 1, n_out)]
    return x1, x2


# --------------------------------------------------------------------------- scenarios


def make_config(rng, scenario: str, trial: int, group_index: int) -> dict:
    w, h = SIZES[(trial + group_index) % len(SIZES)]
    mode = FOCAL_MODES[trial % len(FOCAL_MODES)]
    f1 = (w + h) / 2.0 if mode == "default" else float(rng.uniform(0.6 * w, 3.0 * w))
    cfg = {
        "scenario": scenario,
        "size": (w, h),
        "focal_mode": mode,
        "f1": f1,
        "f2": f1,
        "rotvec_deg": [0.0, 0.0, 0.0],
        "t": [0.0, 0.0, 0.0],
        "plane": None,
        "n": int(rng.integers(200, 1001)),
        "noise_px": float(rng.uniform(0.3, 1.0)),
        "outliers": float(rng.choice([0.0, 0.1, 0.2, 0.3])),
    }

    # keep rotations within half the field of view so that the two images overlap
    fov_x = math.degrees(2.0 * math.atan(w / (2.0 * f1)))
    fov_y = math.degrees(2.0 * math.atan(h / (2.0 * f1)))
    cap = {"x": 0.5 * fov_y, "y": 0.5 * fov_x, "any": 0.5 * min(fov_x, fov_y), "z": 90.0}

    def signed(lo, hi, axis="z"):
        hi = min(hi, cap[axis])
        return float(rng.uniform(min(lo, hi), hi) * rng.choice([-1.0, 1.0]))

    def any_rotation(lo, hi):
        return list(random_unit(rng) * abs(signed(lo, hi, "any")))

    axes = {"pan": 1, "tilt": 0, "roll": 2}
    if scenario in axes:
        rv = [0.0, 0.0, 0.0]
        rv[axes[scenario]] = signed(1.0, 20.0, "xyz"[axes[scenario]])
        cfg["rotvec_deg"] = rv
    elif scenario == "rotation":
        cfg["rotvec_deg"] = any_rotation(1.0, 15.0)
    elif scenario in ("zoom", "zoom_roll", "zoom_pan"):
        k = float(np.exp(rng.uniform(np.log(0.5), np.log(2.0))))
        cfg["f2"] = cfg["f1"] * k
        if scenario == "zoom_roll":
            cfg["rotvec_deg"] = [0.0, 0.0, signed(2.0, 20.0)]
        elif scenario == "zoom_pan":
            cfg["rotvec_deg"] = [0.0, signed(2.0, 15.0, "y") / max(1.0, k), 0.0]
    elif scenario in ("lateral", "vertical", "forward", "translation"):
        mag = float(rng.uniform(1.0, 3.0))
        if scenario == "translation":
            direction = random_unit(rng)
        else:
            direction = np.zeros(3)
            direction[{"lateral": 0, "vertical": 1, "forward": 2}[scenario]] = rng.choice(
                [-1.0, 1.0]
            )
        cfg["t"] = list(mag * direction)
    elif scenario == "planar_motion":
        cfg["rotvec_deg"] = [0.0, signed(2.0, 15.0, "y"), 0.0]
        phi = rng.uniform(0.0, 2.0 * np.pi)
        cfg["t"] = list(rng.uniform(1.0, 3.0) * np.array([math.sin(phi), 0.0, math.cos(phi)]))
    elif scenario == "general":
        cfg["rotvec_deg"] = any_rotation(2.0, 20.0)
        cfg["t"] = list(rng.uniform(1.0, 3.0) * random_unit(rng))
    elif scenario == "planar_scene":
        tilt = math.radians(20.0)
        azimuth = rng.uniform(0.0, 2.0 * np.pi)
        normal = np.array(
            [math.sin(tilt) * math.cos(azimuth), math.sin(tilt) * math.sin(azimuth), math.cos(tilt)]
        )
        cfg["plane"] = (normal, 10.0)
        cfg["rotvec_deg"] = any_rotation(2.0, 15.0)
        cfg["t"] = list(rng.uniform(0.5, 2.0) * random_unit(rng))
    elif scenario != "static":
        raise ValueError(scenario)
    return cfg


# --------------------------------------------------------------------------- evaluation


def value(params: dict, key: str):
    entry = params.get(key)
    if not isinstance(entry, dict) or entry.get("value") is None:
        return None
    return entry["value"]


def std(params: dict, key: str):
    entry = params.get(key)
    return entry.get("std") if isinstance(entry, dict) else None


def finite_norm(x) -> float:
    if x is None:
        return math.inf
    a = np.asarray(x, dtype=float)
    return float(np.linalg.norm(a)) if np.all(np.isfinite(a)) else math.inf


def determined(params: dict, key: str) -> bool:
    """Reported with a usable std (a null or relatively huge std means undetermined)."""
    v, s = value(params, key), std(params, key)
    if v is None or s is None:
        return False
    return finite_norm(s) < VAGUE_REL_STD * max(finite_norm(v), 1e-12)


def evaluate(cfg: dict, d: dict) -> dict:
    """Errors of the reported parameters against the truth, and the two verdicts.

    ``recovered``: status ok, a case, and every parameter the scenario needs is present.
    ``right``: the expected kind, recovered, and every checked parameter within tolerance
    (a reported parameter that contradicts the truth also makes the trial wrong).
    """
    scenario = cfg["scenario"]
    p = d.get("parameters") or {}
    w, h = cfg["size"]
    true_rv = np.radians(cfg["rotvec_deg"])
    true_angle = math.degrees(float(np.linalg.norm(true_rv)))
    true_r = rodrigues(true_rv)
    t_true = np.asarray(cfg["t"], dtype=float)
    zoom = cfg["f2"] / cfg["f1"]
    e: dict = {}
    notes = []

    angle, axis = value(p, "rotation_angle_deg"), value(p, "rotation_axis")
    if angle is not None and axis is not None:
        rv_est = np.radians(float(angle)) * np.asarray(axis, dtype=float)
        r_est = rodrigues(rv_est)
        e["rot_angle_deg"] = float(angle)
        e["rot_err_deg"] = rotation_angle_deg(r_est.T @ true_r)
        e["rot_err_inv_deg"] = rotation_angle_deg(r_est @ true_r)  # transposed convention
        if true_angle > 0 and np.linalg.norm(rv_est) > 0:
            c = float(unit(rv_est) @ unit(true_rv))
            e["axis_err_deg"] = math.degrees(math.acos(max(-1.0, min(1.0, c))))
    elif angle is not None or axis is not None:
        notes.append("rotation angle without axis or vice versa")

    direction = value(p, "translation_direction")
    if direction is not None:
        dvec = unit(direction)
        e["dir_std"] = finite_norm(std(p, "translation_direction"))
        if np.linalg.norm(t_true) > 0:
            e["dir_err"] = float(np.linalg.norm(dvec - unit(t_true)))
            e["dir_err_flip"] = float(np.linalg.norm(dvec + unit(t_true)))

    # focal actually used: reported, else given, else the library's default (w + h) / 2
    given = cfg["f1"] if cfg["focal_mode"] == "given" else None
    for key in ("focal_px", "focal_1_px", "focal_2_px", "focal_ratio"):
        if value(p, key) is not None and std(p, key) is None:
            notes.append(f"{key} reported with null std")
    if value(p, "focal_px") is not None:
        f1_used = f2_used = float(value(p, "focal_px"))
        e["focal_source"] = "reported"
        focal_ok = determined(p, "focal_px")
    elif value(p, "focal_1_px") is not None:
        f1_used = float(value(p, "focal_1_px"))
        f2_used = float(value(p, "focal_2_px") or math.nan)
        e["focal_source"] = "reported_1_2"
        focal_ok = determined(p, "focal_1_px")
    else:
        f1_used = f2_used = given if given is not None else (w + h) / 2.0
        e["focal_source"] = "given" if given is not None else "default"
        focal_ok = True
    e["focal_determined"] = focal_ok
    if e["focal_source"].startswith("reported"):
        key = "focal_px" if e["focal_source"] == "reported" else "focal_1_px"
        s = std(p, key)
        e["focal_std_px"] = float(s) if s is not None else None
        if s:
            e["focal_z"] = (f1_used - cfg["f1"]) / float(s)
    e["focal_rel_err"] = abs(f1_used - cfg["f1"]) / cfg["f1"]
    e["focal_2_rel_err"] = abs(f2_used - cfg["f2"]) / cfg["f2"]
    ratio = value(p, "focal_ratio")
    if ratio is None and value(p, "focal_1_px") and value(p, "focal_2_px"):
        ratio = float(value(p, "focal_2_px")) / float(value(p, "focal_1_px"))
    if ratio is not None:
        e["focal_ratio"] = float(ratio)
        e["ratio_err"] = abs(float(ratio) - zoom) / zoom
    if given is not None and value(p, "focal_px") is not None:
        if abs(float(value(p, "focal_px")) - given) > 1e-6 * given:
            notes.append("focal_px differs from the focal given")

    # ---------------------------------------------------------------- verdicts
    wrong, missing = [], []
    expected_kind = SCENARIOS[scenario][1]
    if d.get("status") != "ok":
        missing.append(f"status={d.get('status')}")
    kind = (d.get("selected") or {}).get("kind")
    if kind != expected_kind:
        wrong.append(f"kind={kind} (want {expected_kind})")
    if not p.get("case"):
        missing.append("no case")

    rot_tol = max(ROT_TOL_DEG, 0.05 * true_angle)
    rotating = true_angle > 0
    translating = np.linalg.norm(t_true) > 0
    plane = cfg["plane"] is not None  # a plane's H does not need to give R or t
    if rotating:
        if "rot_err_deg" not in e:
            (notes if plane else missing).append("rotation missing")
        elif e["rot_err_deg"] > rot_tol:
            wrong.append(f"rotation err {e['rot_err_deg']:.2f} deg")
    elif "rot_angle_deg" in e and abs(e["rot_angle_deg"]) > ZERO_ROT_DEG:
        wrong.append(f"spurious rotation {e['rot_angle_deg']:.2f} deg")

    if translating:
        if "dir_err" not in e:
            (notes if plane else missing).append("translation missing")
        elif e["dir_err"] > DIR_TOL and (e["dir_std"] < VAGUE_DIR_STD or not plane):
            flip = " (sign flipped)" if e["dir_err_flip"] <= DIR_TOL else ""
            wrong.append(f"direction err {e['dir_err']:.3f}{flip}")
    elif "dir_std" in e and e["dir_std"] < VAGUE_DIR_STD:
        wrong.append("spurious translation")

    if zoom != 1.0:
        if "ratio_err" not in e:
            missing.append("focal ratio missing")
        elif e["ratio_err"] > FOCAL_TOL:
            wrong.append(f"ratio err {e['ratio_err']:.3f}")
    elif "ratio_err" in e and e["ratio_err"] > FOCAL_TOL:
        wrong.append(f"spurious zoom {e['focal_ratio']:.3f}")

    # focal: needed where the data determine it, checked wherever it is determined
    focal_needed = scenario in FOCAL_DETERMINABLE
    if (
        focal_needed
        and cfg["focal_mode"] == "unknown"
        and not e["focal_source"].startswith("reported")
    ):
        missing.append("focal missing (default (w+h)/2 used)")
    reported = e["focal_source"].startswith("reported") and focal_ok
    if (focal_needed or reported) and e["focal_rel_err"] > FOCAL_TOL:
        wrong.append(f"focal err {e['focal_rel_err']:.3f} ({e['focal_source']})")
    if zoom != 1.0 and reported and e["focal_2_rel_err"] > FOCAL_TOL:
        wrong.append(f"focal 2 err {e['focal_2_rel_err']:.3f} ({e['focal_source']})")

    e["recovered"] = not missing
    e["right"] = not wrong and (not missing or (plane and d.get("status") == "ok"))
    e["problems"] = wrong + missing
    e["notes"] = notes
    return e


def determinable(cfg: dict) -> bool:
    """False where the truth cannot be recovered from the data even in principle.

    A pure translation in a generic direction needs the focal length (t ~ K^-1 e), which
    a pure translation does not reveal; lateral, vertical and forward ones do not.
    """
    return not (cfg["scenario"] == "translation" and cfg["focal_mode"] == "unknown")


# --------------------------------------------------------------------------- driver


def run_trial(rng, cfg: dict, seed: int) -> dict:
    """Analyse one scene; raises RuntimeError (before analysing) if it is unusable."""
    x1, x2 = make_scene(rng, cfg)
    w, h = cfg["size"]
    focal = cfg["f1"] if cfg["focal_mode"] == "given" else None
    t0 = time.perf_counter()
    try:
        d = analyze(x1, x2, image_size=(w, h), focal=focal, seed=seed).to_dict()
        error = None
    except Exception as exc:  # noqa: BLE001 - a benchmark records every failure
        d, error = {}, f"{type(exc).__name__}: {exc}"
    elapsed = time.perf_counter() - t0
    sel = d.get("selected") or {}
    p = d.get("parameters") or {}
    record = {
        "scenario": cfg["scenario"],
        "size": list(cfg["size"]),
        "focal_mode": cfg["focal_mode"],
        "f1": round(cfg["f1"], 1),
        "f2": round(cfg["f2"], 1),
        "rotvec_deg": [round(float(v), 3) for v in cfg["rotvec_deg"]],
        "t_dir": [round(float(v), 3) for v in unit(cfg["t"])] if any(cfg["t"]) else None,
        "n": cfg["n"],
        "noise_px": round(cfg["noise_px"], 2),
        "outliers": cfg["outliers"],
        "status": d.get("status"),
        "form": sel.get("form"),
        "kind": sel.get("kind"),
        "case": p.get("case"),
        "case_description": p.get("case_description"),
        "time_s": round(elapsed, 2),
    }
    if error is not None:
        record.update(
            right=False, recovered=False, problems=[error], determinable=determinable(cfg)
        )
        return record
    errs = evaluate(cfg, d)
    record.update({k: round(v, 4) if isinstance(v, float) else v for k, v in errs.items()})
    record["determinable"] = determinable(cfg)
    return record


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=12, help="trials per scenario (default 12)")
    ap.add_argument("--seed", type=int, default=0, help="base random seed (default 0)")
    ap.add_argument("--only", default="", help="comma-separated scenario names")
    args = ap.parse_args(argv)

    names = [s for s in args.only.split(",") if s] or list(SCENARIOS)
    unknown = set(names) - set(SCENARIOS)
    if unknown:
        ap.error(f"unknown scenarios: {sorted(unknown)}")
    records = []
    for gi, name in enumerate(names):
        for trial in range(args.trials):
            seed = args.seed * 100003 + 1009 * gi + trial
            rng = np.random.default_rng([args.seed, list(SCENARIOS).index(name), trial])
            for _ in range(10):  # redraw the few motions that leave too little overlap
                cfg = make_config(rng, name, trial, gi)
                try:
                    rec = run_trial(rng, cfg, seed)
                    break
                except RuntimeError:
                    continue
            else:
                raise RuntimeError(f"{name} trial {trial}: no usable scene in 10 draws")
            rec["trial"] = trial
            records.append(rec)
            print(json.dumps(rec), flush=True)

    print()
    head = f"{'scenario':<15} {'group':<17} {'right':>7} {'recov.':>7} {'undet.':>6} {'mean s':>7}"
    print(head)
    for name in names + ["total"]:
        recs = [r for r in records if name in ("total", r["scenario"])]
        det = [r for r in recs if r["determinable"]]
        right = sum(r["right"] for r in det)
        recov = sum(r["recovered"] for r in det)
        group = SCENARIOS[name][0] if name in SCENARIOS else ""
        print(
            f"{name:<15} {group:<17} {right:>3}/{len(det):<3} {recov:>3}/{len(det):<3}"
            f" {len(recs) - len(det):>6} {np.mean([r['time_s'] for r in recs]):>7.2f}"
        )
    print("(right / recovered counted over determinable trials; undet. = not determinable)")


if __name__ == "__main__":
    main()
