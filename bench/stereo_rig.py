"""A real, fixed stereo rig (issue 10): the pose of each pair against a chessboard calibration.

    python bench/stereo_rig.py [--mode default|focal|both] [--shared-lens] [--undistorted]
                               [--json FILE] [--seed 0] [--seeds 1] [--data DIR]

``--seeds N``: ours again with the seeds ``seed + 1 .. seed + N - 1`` (the tables and the peers
are the first seed's), a summary line each and the totals: a pair's pose can change with the
random samples, and one seed's count is not the rig's.

Data: ``../shared/realdata/opencv_samples/stereo_rig_chessboard`` (13 pairs leftNN / rightNN of
one rig, 640 x 480, ``intrinsics.yml`` with M1 D1 M2 D2; the lenses are distorted).

* Reference: the 9 x 6 inner chessboard corners of every pair (``findChessboardCorners`` +
  ``cornerSubPix``, 11 x 11 window), then ``cv2.stereoCalibrate`` with the intrinsics of
  intrinsics.yml fixed (``CALIB_FIX_INTRINSIC``): R_ref, T_ref, with ``X_right = R X_left + T``.
  For a range: the same with ``CALIB_USE_INTRINSIC_GUESS`` (intrinsics refined), and with each
  camera calibrated on its own 13 views first (``calibrateCamera``) and then fixed.
* Ours, per pair: ``analyze_images(left, right, seed=...)`` (mode ``default``: no focal) and
  with ``focal=`` M1's fx and ``principal_point=`` M1's (cx, cy) (mode ``focal``). The README's
  convention is ``X2 = R X1 + t`` (as ``cv2.recoverPose``), the same as stereoCalibrate's with
  view 1 = left. R is built from the reported angle and axis (``rotation_angle_deg``,
  ``rotation_axis``; a case with no rotation, R1, gives R = I); its error is the angle of
  ``R_rec R_ref'``; the translation direction's error is the angle between it and
  ``T_ref / |T_ref|`` (signed: 180 degrees is the opposite direction).
* Peer: ``cv2.findEssentialMat`` (RANSAC, 0.999, 1 px) + ``cv2.recoverPose`` on the same SIFT
  matches (``motionforms.io.match_images(left, right, method="sift", both_sizes=True)``),
  undistorted with ``cv2.undistortPoints`` and the known K and distortion: what a calibrated
  pipeline gets; once with intrinsics.yml, once with the cameras' own calibration.
* ``--shared-lens``: mode ``shared``, one lens for the rig: ``estimate_lens`` on the 13
  pairs' SIFT matches together (the same seed), then ``analyze(x1, x2, lens=that lens)`` on
  each pair (no focal, the feature noise floor, as ``analyze_images``).
* ``--undistorted`` (a diagnostic): ours again on the matches undistorted with the cameras' own
  calibration (in pixels of its K1 / K2), with the focal and both principal points given, to
  separate the lens distortion from the rest.

Every error is given against two references: ``ref`` (intrinsics.yml fixed, as asked) and
``own`` (each camera calibrated on its 13 views, then fixed). intrinsics.yml fits this rig's
left camera poorly: its D1 has k1 = +0.30 (the own calibration and left_intrinsics.yml: -0.27),
its board corners reproject at about 2 px (own calibration: 0.41 px), and the stereo rms is
1.8 px against 0.45 px with the own calibration or with the intrinsics refined.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import time
from pathlib import Path

import cv2
import numpy as np
from common import code_version, jsonable

from motionforms.analysis import FEATURE_MIN_NOISE_PX, analyze, analyze_images, estimate_lens
from motionforms.io import match_images

DATA = Path(__file__).resolve().parents[2] / "shared" / "realdata"
RIG = Path("opencv_samples") / "stereo_rig_chessboard"
BOARD = (9, 6)
SQUARE_M = 0.025


# --------------------------------------------------------------------------------------------
# geometry


def rotation(axis, deg: float) -> np.ndarray:
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    rv = np.radians(deg) * a
    return cv2.Rodrigues(rv.reshape(3, 1))[0]


def angle_of(R: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1.0, 1.0))))


def axis_of(R: np.ndarray) -> np.ndarray:
    rv = cv2.Rodrigues(np.asarray(R, float))[0].ravel()
    n = np.linalg.norm(rv)
    return rv / n if n > 0 else np.zeros(3)


def rot_error(R, R_ref) -> float:
    return angle_of(np.asarray(R) @ np.asarray(R_ref).T)


def dir_error(t, t_ref) -> float:
    t, t_ref = np.ravel(t), np.ravel(t_ref)
    c = float(t @ t_ref / (np.linalg.norm(t) * np.linalg.norm(t_ref)))
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


# --------------------------------------------------------------------------------------------
# data and the reference


def read_intrinsics(d: Path) -> dict:
    fs = cv2.FileStorage(str(d / "intrinsics.yml"), cv2.FILE_STORAGE_READ)
    out = {k: fs.getNode(k).mat() for k in ("M1", "D1", "M2", "D2")}
    fs.release()
    return out


def pair_names(d: Path) -> list[str]:
    lefts = sorted(p.name for p in d.glob("left[0-9]*.jpg"))
    return [n[len("left") : -len(".jpg")] for n in lefts if (d / f"right{n[4:]}").exists()]


def corners(path: Path):
    g = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    ok, c = cv2.findChessboardCorners(
        g, BOARD, flags=cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    )
    if not ok:
        return None, g.shape[::-1]
    crit = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.01)
    c = cv2.cornerSubPix(g, c, (11, 11), (-1, -1), crit)
    return c.reshape(-1, 1, 2).astype(np.float32), g.shape[::-1]


def reference(d: Path, names: list[str], K: dict) -> dict:
    obj = np.zeros((BOARD[0] * BOARD[1], 3), np.float32)
    obj[:, :2] = np.mgrid[0 : BOARD[0], 0 : BOARD[1]].T.reshape(-1, 2) * SQUARE_M
    ip1, ip2, used = [], [], []
    size = None
    for n in names:
        c1, size = corners(d / f"left{n}.jpg")
        c2, _ = corners(d / f"right{n}.jpg")
        if c1 is not None and c2 is not None:
            ip1.append(c1)
            ip2.append(c2)
            used.append(n)
    objs = [obj] * len(used)
    crit = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 100, 1e-6)
    out = {"pairs_with_corners": used, "image_size": list(size), "variants": {}}

    def stereo(name, M1, D1, M2, D2, flags):
        rms, m1, d1, m2, d2, R, T, _, _ = cv2.stereoCalibrate(
            objs,
            ip1,
            ip2,
            M1.copy(),
            D1.copy(),
            M2.copy(),
            D2.copy(),
            size,
            criteria=crit,
            flags=flags,
        )
        out["variants"][name] = {
            "rms_px": float(rms),
            "R": R,
            "T": T.ravel(),
            "angle_deg": angle_of(R),
            "axis": axis_of(R),
            "T_dir": T.ravel() / np.linalg.norm(T),
            "baseline_m": float(np.linalg.norm(T)),
            "M1": m1,
            "D1": d1.ravel(),
            "M2": m2,
            "D2": d2.ravel(),
        }

    stereo("fix_intrinsic", K["M1"], K["D1"], K["M2"], K["D2"], cv2.CALIB_FIX_INTRINSIC)
    stereo("use_intrinsic_guess", K["M1"], K["D1"], K["M2"], K["D2"], cv2.CALIB_USE_INTRINSIC_GUESS)
    own = []
    for ips in (ip1, ip2):
        rms, M, D, _, _ = cv2.calibrateCamera(objs, ips, size, None, None)
        own += [M, D]
    stereo("own_calibration_fixed", *own, cv2.CALIB_FIX_INTRINSIC)
    ref = out["variants"]["fix_intrinsic"]
    for v in out["variants"].values():
        v["rot_vs_ref_deg"] = rot_error(v["R"], ref["R"])
        v["T_dir_vs_ref_deg"] = dir_error(v["T"], ref["T"])
    out["R_ref"], out["T_ref"] = ref["R"], ref["T"]
    return out


# --------------------------------------------------------------------------------------------
# ours and the peer


def _value(p: dict, key: str):
    v = p.get(key)
    return v.get("value") if isinstance(v, dict) else None


def pose_of(params: dict):
    """(R or None, t or None) of a reported case; R = I for a case with no rotation (R1)."""
    case = params.get("case")
    if case is None:
        return None, None
    ang, ax = _value(params, "rotation_angle_deg"), _value(params, "rotation_axis")
    R = None
    if ang is not None and ax is not None and None not in ax and np.linalg.norm(ax) > 0:
        R = rotation(ax, ang)
    elif ang is not None and ang == 0:
        R = np.eye(3)
    elif "rotation_angle_deg" not in params and re.search(r"R1(?!\d)", case):
        R = np.eye(3)
    t = _value(params, "translation_direction")
    if t is not None and (None in t or np.linalg.norm(t) == 0):
        t = None
    return R, (None if t is None else np.asarray(t, float))


def row_of(an, mode: str, name: str, ref: dict, t: float) -> dict:
    own = ref["variants"]["own_calibration_fixed"]
    d = an.to_dict()
    sel = d["selected"]
    p = d["parameters"] or {}
    R, tr = pose_of(p)
    ang = _value(p, "rotation_angle_deg")
    ax = _value(p, "rotation_axis")
    return {
        "pair": name,
        "mode": mode,
        "status": d["status"],
        "matches": an.input["matches"],
        "kind": sel["kind"] if sel else None,
        "form": sel["form"] if sel else None,
        "dof": sel["dof"] if sel else None,
        "noise_px": d["noise_px"],
        "h_vs_f": d["h_vs_f"],
        "case": p.get("case"),
        "case_reason": p.get("reason"),
        "rotation_angle_deg": ang,
        "rotation_angle_std": (p.get("rotation_angle_deg") or {}).get("std"),
        "rotation_axis": ax,
        "translation_direction": None if tr is None else tr.tolist(),
        "focal_px": _value(p, "focal_px"),
        "assumed": p.get("assumed"),
        "rot_err_deg": None if R is None else rot_error(R, ref["R_ref"]),
        "t_err_deg": None if tr is None else dir_error(tr, ref["T_ref"]),
        "rot_err_own_deg": None if R is None else rot_error(R, own["R"]),
        "t_err_own_deg": None if tr is None else dir_error(tr, own["T"]),
        "pose": R is not None and tr is not None,
        "time_s": round(t, 3),
    }


def peer_essential(x1, x2, K: dict, seed: int) -> dict:
    n1 = cv2.undistortPoints(x1.reshape(-1, 1, 2), K["M1"], K["D1"]).reshape(-1, 2)
    n2 = cv2.undistortPoints(x2.reshape(-1, 1, 2), K["M2"], K["D2"]).reshape(-1, 2)
    cv2.setRNGSeed(seed)
    E, mask = cv2.findEssentialMat(n1, n2, np.eye(3), cv2.RANSAC, 0.999, 1.0 / K["M1"][0, 0])
    if E is None or E.shape != (3, 3):
        return {"inliers": 0, "R": None, "t": None}
    n_in, R, t, _ = cv2.recoverPose(E, n1, n2, np.eye(3), mask=mask)
    return {"inliers": int(mask.sum()), "in_front": int(n_in), "R": R, "t": t.ravel()}


def own_intrinsics(ref: dict) -> dict:
    v = ref["variants"]["own_calibration_fixed"]
    return {k: v[k] for k in ("M1", "D1", "M2", "D2")}


def undistorted_px(x1, x2, K: dict):
    u1 = cv2.undistortPoints(x1.reshape(-1, 1, 2), K["M1"], K["D1"], P=K["M1"]).reshape(-1, 2)
    u2 = cv2.undistortPoints(x2.reshape(-1, 1, 2), K["M2"], K["D2"], P=K["M2"]).reshape(-1, 2)
    return u1, u2


# --------------------------------------------------------------------------------------------
# printing


def _f(x, nd=2) -> str:
    return "-" if x is None else f"{x:.{nd}f}"


def _v(v, nd=3) -> str:
    if v is None:
        return "-"
    return "(" + ", ".join("-" if x is None else f"{x:+.{nd}f}" for x in v) + ")"


def print_rows(rows: list[dict], title: str) -> None:
    print(f"\n== {title} ==")
    hdr = (
        f"{'pair':<4} {'n':>4} {'kind':<4} {'form':<5} {'dof':>3} {'noise':>5} {'angle':>7} "
        f"{'axis':<24} {'t dir':<24} {'rot err':>7} {'t err':>6} {'r own':>6} {'t own':>6}  case"
    )
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        flags = []
        if r["rotation_angle_deg"] is not None and abs(r["rotation_angle_deg"]) > 45:
            flags.append("QUARTER TURN?")
        elif r["rotation_angle_deg"] is not None and abs(r["rotation_angle_deg"]) > 5:
            flags.append("angle > 5")
        case = r["case"] or ("no case: " + (r["case_reason"] or "")[:60])
        print(
            f"{r['pair']:<4} {r['matches']:>4} {r['kind'] or '-':<4} {r['form'] or '-':<5} "
            f"{r['dof'] if r['dof'] is not None else '-':>3} {_f(r['noise_px']):>5} "
            f"{_f(r['rotation_angle_deg']):>7} {_v(r['rotation_axis']):<24} "
            f"{_v(r['translation_direction']):<24} {_f(r['rot_err_deg']):>7} "
            f"{_f(r['t_err_deg'], 1):>6} {_f(r['rot_err_own_deg']):>6} "
            f"{_f(r['t_err_own_deg'], 1):>6}  {case} {' '.join(flags)}"
        )


def summary(rows: list[dict]) -> dict:
    n = len(rows)
    rot = [r["rot_err_deg"] for r in rows if r["rot_err_deg"] is not None]
    te = [r["t_err_deg"] for r in rows if r["t_err_deg"] is not None]
    rot_own = [r["rot_err_own_deg"] for r in rows if r["rot_err_own_deg"] is not None]
    te_own = [r["t_err_own_deg"] for r in rows if r["t_err_own_deg"] is not None]
    angles = [
        (r["pair"], r["rotation_angle_deg"]) for r in rows if r["rotation_angle_deg"] is not None
    ]
    return {
        "pairs": n,
        "F_chosen": sum(r["kind"] == "F" for r in rows),
        "forms": sorted({r["form"] for r in rows if r["form"]}),
        "case_reported": sum(r["case"] is not None for r in rows),
        "rotation_reported": len(rot),
        "pose_reported": sum(r["pose"] for r in rows),
        "rot_err_le_2deg": sum(e <= 2 for e in rot),
        "rot_err_median_deg": float(np.median(rot)) if rot else None,
        "t_err_deg": [round(e, 1) for e in te],
        "t_err_median_deg": float(np.median(te)) if te else None,
        "t_err_le_10deg": sum(e <= 10 for e in te),
        "rot_err_own_le_2deg": sum(e <= 2 for e in rot_own),
        "rot_err_own_median_deg": float(np.median(rot_own)) if rot_own else None,
        "t_err_own_deg": [round(e, 1) for e in te_own],
        "quarter_turns": [p for p, a in angles if abs(a) > 45],
        "angle_gt_5deg": [f"{p}:{a:.1f}" for p, a in angles if abs(a) > 5],
    }


def print_summary(s: dict, title: str) -> None:
    print(
        f"-- {title}: F chosen {s['F_chosen']}/{s['pairs']} (forms {', '.join(s['forms'])}); "
        f"case {s['case_reported']}/{s['pairs']}; rotation reported {s['rotation_reported']}, "
        f"pose (R and t) {s['pose_reported']}; rotation error <= 2 deg: {s['rot_err_le_2deg']}"
        f" (median {_f(s['rot_err_median_deg'])}); t-direction errors {s['t_err_deg']} "
        f"(<= 10 deg: {s['t_err_le_10deg']}); vs own: rotation error <= 2 deg "
        f"{s['rot_err_own_le_2deg']} (median {_f(s['rot_err_own_median_deg'])}), t-direction "
        f"errors {s['t_err_own_deg']}; quarter turns {s['quarter_turns']}; "
        f"angles > 5 deg {s['angle_gt_5deg']}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mode", choices=["default", "focal", "both"], default="both")
    ap.add_argument(
        "--undistorted",
        action="store_true",
        help="also ours on the undistorted matches, focal and principal points given",
    )
    ap.add_argument(
        "--shared-lens",
        action="store_true",
        help="also mode 'shared': one lens estimated from all pairs, each pair analysed with it",
    )
    ap.add_argument("--json", help="write the reference, every row and the summaries here")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--seeds", type=int, default=1, help="ours with this many seeds from --seed")
    ap.add_argument("--data", type=Path, default=DATA)
    args = ap.parse_args()
    t_start = time.perf_counter()
    d = args.data / RIG
    K = read_intrinsics(d)
    names = pair_names(d)
    ref = reference(d, names, K)
    print(
        f"reference: chessboard corners {BOARD} in {len(ref['pairs_with_corners'])}/{len(names)}"
        f" pairs; X_right = R X_left + T"
    )
    for vname, v in ref["variants"].items():
        print(
            f"  {vname:<22} rms {v['rms_px']:.3f} px  angle {v['angle_deg']:.3f} deg  axis "
            f"{_v(v['axis'])}  T dir {_v(v['T_dir'])}  |T| {v['baseline_m']:.4f} m  vs ref: "
            f"R {v['rot_vs_ref_deg']:.3f} deg, T {v['T_dir_vs_ref_deg']:.2f} deg  "
            f"(fx {v['M1'][0, 0]:.1f} / {v['M2'][0, 0]:.1f}, k1 {v['D1'][0]:+.3f} / "
            f"{v['D2'][0]:+.3f})"
        )
    fx, cx, cy = K["M1"][0, 0], K["M1"][0, 2], K["M1"][1, 2]
    modes = ["default", "focal"] if args.mode == "both" else [args.mode]
    rows: dict[str, list[dict]] = {m: [] for m in modes}
    if args.undistorted:
        rows["undistorted"] = []
    own_K = own_intrinsics(ref)
    own_ref = ref["variants"]["own_calibration_fixed"]
    shared = {}

    def shared_rows(seed: int) -> list[dict]:
        """Mode ``shared`` at ``seed``: one lens for the rig, then each pair with it."""
        ms = [match_images(d / f"left{n}.jpg", d / f"right{n}.jpg", method="sift",
                           both_sizes=True) for n in names]  # fmt: skip
        t0 = time.perf_counter()
        lens = estimate_lens([(m[0], m[1]) for m in ms], image_size=ms[0][2], seed=seed,
                             min_noise_px=FEATURE_MIN_NOISE_PX)  # fmt: skip
        shared[seed] = {**lens.to_dict(), "time_s": round(time.perf_counter() - t0, 2)}
        print(
            f"shared lens, seed {seed}: lambda {lens.lambda_per_px2:.3e} +- "
            f"{lens.lambda_per_px2_std:.1e} per px^2, adopted {lens.adopted} "
            f"({shared[seed]['time_s']} s)"
        )
        out = []
        for n, (x1, x2, sizes) in zip(names, ms):
            t0 = time.perf_counter()
            an = analyze(x1, x2, image_size=sizes, lens=lens, min_noise_px=FEATURE_MIN_NOISE_PX,
                         seed=seed)  # fmt: skip
            out.append(row_of(an, "shared", n, ref, time.perf_counter() - t0))
        return out

    if args.shared_lens:
        rows["shared"] = shared_rows(args.seed)
    peers = {"yml": [], "own": []}
    for n in names:
        left, right = d / f"left{n}.jpg", d / f"right{n}.jpg"
        for m in modes:
            kw = {} if m == "default" else {"focal": fx, "principal_point": (cx, cy)}
            t0 = time.perf_counter()
            an = analyze_images(left, right, seed=args.seed, **kw)
            rows[m].append(row_of(an, m, n, ref, time.perf_counter() - t0))
        x1, x2, sizes = match_images(left, right, method="sift", both_sizes=True)
        for which, KK in (("yml", K), ("own", own_K)):
            pe = peer_essential(x1, x2, KK, args.seed)
            R, t = pe["R"], pe["t"]
            peers[which].append(
                {
                    "pair": n,
                    "matches": len(x1),
                    "inliers": pe["inliers"],
                    "angle_deg": None if R is None else angle_of(R),
                    "t": None if t is None else t.tolist(),
                    "rot_err_deg": None if R is None else rot_error(R, ref["R_ref"]),
                    "t_err_deg": None if t is None else dir_error(t, ref["T_ref"]),
                    "rot_err_own_deg": None if R is None else rot_error(R, own_ref["R"]),
                    "t_err_own_deg": None if t is None else dir_error(t, own_ref["T"]),
                }
            )
        if args.undistorted:
            u1, u2 = undistorted_px(x1, x2, own_K)
            pps = tuple((own_K[k][0, 2], own_K[k][1, 2]) for k in ("M1", "M2"))
            t0 = time.perf_counter()
            an = analyze(
                u1,
                u2,
                image_size=sizes,
                focal=own_K["M1"][0, 0],
                principal_point=pps,
                min_noise_px=FEATURE_MIN_NOISE_PX,
                seed=args.seed,
            )
            rows["undistorted"].append(row_of(an, "undistorted", n, ref, time.perf_counter() - t0))
    titles = {
        "default": "ours, analyze_images defaults (no focal)",
        "focal": f"ours, focal {fx:.1f} px, principal point ({cx:.1f}, {cy:.1f}) (M1)",
        "shared": "ours, one lens for the rig (estimate_lens on all pairs), no focal",
        "undistorted": "ours on matches undistorted with the own calibration, its focal "
        f"{own_K['M1'][0, 0]:.1f} px and both principal points given (diagnostic)",
    }
    print(
        "\nrot err / t err: against ref (intrinsics.yml fixed); r own / t own: against the own"
        " calibration's R, T"
    )
    for m, rs in rows.items():
        print_rows(rs, titles[m])
    for which, peer in peers.items():
        print(
            "\n== peer: findEssentialMat (RANSAC 0.999, 1 px) + recoverPose, undistorted with "
            f"{'intrinsics.yml' if which == 'yml' else 'the own calibration'} =="
        )
        print(
            f"{'pair':<4} {'n':>4} {'inl':>4} {'angle':>6} {'rot err':>7} {'t err':>6} "
            f"{'r own':>6} {'t own':>6}  t"
        )
        for p in peer:
            print(
                f"{p['pair']:<4} {p['matches']:>4} {p['inliers']:>4} {_f(p['angle_deg']):>6} "
                f"{_f(p['rot_err_deg']):>7} {_f(p['t_err_deg'], 1):>6} "
                f"{_f(p['rot_err_own_deg']):>6} {_f(p['t_err_own_deg'], 1):>6}  "
                f"{_v(p['t'])}"
            )
    print("\n== summary ==")
    sums = {}
    for m, rs in rows.items():
        sums[m] = summary(rs)
        print_summary(sums[m], m)
    for which, peer in peers.items():
        out = {"pairs": len(peer)}
        for suffix in ("", "_own"):
            pr = [p[f"rot_err{suffix}_deg"] for p in peer if p[f"rot_err{suffix}_deg"] is not None]
            pt = [p[f"t_err{suffix}_deg"] for p in peer if p[f"t_err{suffix}_deg"] is not None]
            out[f"rot_err{suffix}_le_2deg"] = sum(e <= 2 for e in pr)
            out[f"rot_err{suffix}_median_deg"] = float(np.median(pr)) if pr else None
            out[f"t_err{suffix}_median_deg"] = float(np.median(pt)) if pt else None
            out[f"t_err{suffix}_le_10deg"] = sum(e <= 10 for e in pt)
        sums[f"peer_essential_{which}"] = s = out
        print(
            f"-- peer (E + recoverPose, undistorted with {which}): rotation error <= 2 deg "
            f"{s['rot_err_le_2deg']}/{s['pairs']} (median {_f(s['rot_err_median_deg'])}), "
            f"t-direction error median {_f(s['t_err_median_deg'], 1)} deg (<= 10 deg: "
            f"{s['t_err_le_10deg']}); vs own: rotation <= 2 deg {s['rot_err_own_le_2deg']} "
            f"(median {_f(s['rot_err_own_median_deg'])}), t median "
            f"{_f(s['t_err_own_median_deg'], 1)} (<= 10 deg: {s['t_err_own_le_10deg']})"
        )
    sums["seeds"] = across = {}
    for m in modes + (["shared"] if args.shared_lens else []):
        per = [sums[m]]
        for k in range(1, max(args.seeds, 1)):
            kw = {} if m == "default" else {"focal": fx, "principal_point": (cx, cy)}
            rs = shared_rows(args.seed + k) if m == "shared" else [
                row_of(analyze_images(d / f"left{n}.jpg", d / f"right{n}.jpg",
                                      seed=args.seed + k, **kw), m, n, ref, 0.0)
                for n in names
            ]  # fmt: skip
            per.append(summary(rs))
            print_summary(per[-1], f"{m}, seed {args.seed + k}")
        if len(per) > 1:
            across[m] = {
                "seeds": [args.seed + k for k in range(len(per))],
                "rot_err_own_le_2deg": [s_["rot_err_own_le_2deg"] for s_ in per],
                "quarter_turns": [s_["quarter_turns"] for s_ in per],
                "angle_gt_5deg": [s_["angle_gt_5deg"] for s_ in per],
            }
            a = across[m]
            print(
                f"-- {m}, seeds {a['seeds'][0]}-{a['seeds'][-1]}: rotation within 2 deg of the "
                f"own calibration {a['rot_err_own_le_2deg']} (of {len(names)}); quarter turns "
                f"{sum(len(q) for q in a['quarter_turns'])}; angles over 5 deg "
                f"{sum(len(q) for q in a['angle_gt_5deg'])}"
            )
    meta = {
        **code_version(),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "opencv": cv2.__version__,
        "seed": args.seed,
        "seeds": max(args.seeds, 1),
        "wall_s": round(time.perf_counter() - t_start, 1),
    }
    print(f"\n{json.dumps(meta)}")
    if args.json:
        ref_out = {k: v for k, v in ref.items()}
        with open(args.json, "w") as fh:
            json.dump(
                jsonable(
                    {
                        "meta": meta,
                        "reference": ref_out,
                        "rows": rows,
                        "shared_lens": shared,
                        "peer": peers,
                        "summaries": sums,
                    }
                ),
                fh,
                indent=1,
                default=str,
            )


if __name__ == "__main__":
    main()
