"""Real two-view data (issue 10): the CMP homogr (GT: H) and kusvod2 (GT: F) pairs.

    python bench/realdata.py [--mode matches|images|both] [--pairs NAME ...] [--json FILE]
                             [--seed 0] [--seeds 1] [--data DIR] [--option STAGE.FIELD=VALUE ...]

Data: ``../shared/realdata`` (its README states the conventions, checked there). For each of
the 16 ``cmp_homogr_H`` pairs and the 16 ``cmp_kusvod2_F`` pairs:

* input: the tentative matches of ``<name>_pts.txt`` (rows ``xA yA 1 xB yB 1 flag``, flag 0),
  A = view 1, B = view 2; the flag-1 rows (or ``validation.pts`` of ``<name>_vpts.mat``) are the
  manual validation points, held back and used only for the error;
* mode ``matches``: ``analyze(xA, xB, image_size=..., seed=...)`` with its defaults (no focal);
  image sizes from the images where present, else ``validation.imsize`` of the .mat (which is
  ``[height, width]`` of view A, used for both views: the pairs without images are all of one
  size); mode ``images`` (pairs with both images): ``analyze_images(A, B, seed=...)``, the
  peers on the same SIFT matches (``motionforms.io.match_images``);
* error at the validation points: an H (``x_B ~ H x_A``): mean transfer error A -> B in px; an
  F (``x_B' F x_A = 0``): mean symmetric epipolar distance (of x_B to ``F x_A`` and of x_A to
  ``F' x_B``, averaged);
* peers on the same matches: OpenCV ``findHomography(xA, xB, USAC_MAGSAC)`` and
  ``findFundamentalMat(xA, xB, USAC_MAGSAC)`` at their defaults (H: 3 px reprojection
  threshold, confidence 0.995, 2000 iterations; F: 3 px, confidence 0.99, 1000 iterations),
  ``cv2.setRNGSeed(seed)`` before each; pycolmap ``estimate_homography_matrix`` and
  ``estimate_fundamental_matrix`` (LO-RANSAC, default options: 4 px, confidence 0.9999,
  ``random_seed=seed``), and the configuration that ``estimate_two_view_geometry`` decides on
  (SIMPLE_PINHOLE cameras, focal (W + H) / 2 px, no focal prior, i.e. uncalibrated):
  PLANAR / PANORAMIC / PLANAR_OR_PANORAMIC count as H, CALIBRATED / UNCALIBRATED as F;
* ratio ``ours / MAGSAC``: with the metric of the pair's ground-truth kind, against MAGSAC's
  model of that kind; ``inf`` (a failure, "wrong kind") where our selected kind is not the GT
  kind or nothing is selected.

With ``--seeds N`` the whole run is repeated with the seeds ``seed .. seed + N - 1`` (ours and
the peers alike; the tables of the first only) and summarised across them: on a few dozen real
matches a pair's outcome can change with the random samples (two forms within a tie, one far
better at the validation points than the other), so one seed's count and median move by a
pair or two from a change that touches the sampling only; compare changes over several seeds.

Also printed: the GT model's own error at the validation points (a check of the loading: the
homogr GT fits them to 0.00 px; corr and zoom have no GT F), the selected forms that are not
``ranking[0]`` of ``to_dict()``, and the reported cases whose parameters look implausible.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from pathlib import Path

import cv2
import numpy as np
import pycolmap
import scipy.io
from common import add_option_argument, code_version, jsonable, options_from

from motionforms.analysis import analyze, analyze_images
from motionforms.io import match_images

DATA = Path(__file__).resolve().parents[2] / "shared" / "realdata"
DATASETS = (("cmp_homogr_H", "H"), ("cmp_kusvod2_F", "F"))
H_CONFIGS = {"PLANAR", "PANORAMIC", "PLANAR_OR_PANORAMIC"}
F_CONFIGS = {"CALIBRATED", "UNCALIBRATED"}


# --------------------------------------------------------------------------------------------
# data


def _image(d: Path, name: str, view: str) -> Path | None:
    hits = sorted(p for p in d.glob(f"{name}{view}.*") if p.suffix.lower() in (".png", ".jpg"))
    return hits[0] if hits else None


def load_pair(d: Path, name: str) -> dict:
    """Matches, validation points, image sizes ((w1, h1), (w2, h2)) and the GT model (as
    stored: H maps B to A, F has x_A' F x_B = 0)."""
    P = np.loadtxt(d / f"{name}_pts.txt", ndmin=2)
    tent = P[P[:, 6] == 0]
    xA = tent[:, 0:2] / tent[:, 2:3]
    xB = tent[:, 3:5] / tent[:, 5:6]
    val = P[P[:, 6] == 1]
    mat = scipy.io.loadmat(d / f"{name}_vpts.mat")["validation"]
    if len(val):
        vA, vB, vsrc = val[:, 0:2] / val[:, 2:3], val[:, 3:5] / val[:, 5:6], "pts.txt flag 1"
    else:
        v = np.asarray(mat["pts"][0, 0], float)
        vA, vB, vsrc = (v[0:2] / v[2]).T, (v[3:5] / v[5]).T, "vpts.mat"
    imgs = _image(d, name, "A"), _image(d, name, "B")
    if all(imgs):
        sizes = []
        for p in imgs:
            h, w = cv2.imread(str(p), cv2.IMREAD_UNCHANGED).shape[:2]
            sizes.append((int(w), int(h)))
        sizes, ssrc = tuple(sizes), "images"
    else:
        h, w = (int(x) for x in np.ravel(mat["imsize"][0, 0])[:2])  # [height, width] of A
        sizes, ssrc = ((w, h), (w, h)), "vpts.mat imsize"
    gt = np.loadtxt(d / f"{name}_model.txt").reshape(3, 3)
    return {
        "xA": xA,
        "xB": xB,
        "vA": vA,
        "vB": vB,
        "validation_from": vsrc,
        "sizes": sizes,
        "sizes_from": ssrc,
        "images": imgs if all(imgs) else None,
        "gt": None if not np.any(gt) else gt,
    }


# --------------------------------------------------------------------------------------------
# errors


def _hom(x: np.ndarray) -> np.ndarray:
    return np.c_[x, np.ones(len(x))]


def transfer_error(H, a, b) -> float:
    """Mean ||proj(H a) - b|| (H maps view 1 = a to view 2 = b), px."""
    p = _hom(a) @ np.asarray(H, float).T
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.linalg.norm(p[:, :2] / p[:, 2:3] - b, axis=1)
    return float(np.mean(e)) if np.all(np.isfinite(e)) else math.inf


def epipolar_error(F, a, b) -> float:
    """Mean symmetric epipolar distance (b to the line F a, a to F' b, averaged), px;
    ``b' F a = 0``."""
    F = np.asarray(F, float)
    A, B = _hom(a), _hom(b)
    l2, l1 = A @ F.T, B @ F
    alg = np.abs(np.sum(B * l2, axis=1))
    with np.errstate(divide="ignore", invalid="ignore"):
        d = 0.5 * (
            alg / np.linalg.norm(l2[:, :2], axis=1) + alg / np.linalg.norm(l1[:, :2], axis=1)
        )
    return float(np.mean(d)) if np.all(np.isfinite(d)) else math.inf


def error(kind: str | None, M, a, b) -> float | None:
    if kind is None or M is None:
        return None
    return transfer_error(M, a, b) if kind == "H" else epipolar_error(M, a, b)


# --------------------------------------------------------------------------------------------
# peers


def opencv_magsac(xA, xB, seed: int) -> dict:
    out = {}
    a, b = np.ascontiguousarray(xA, np.float64), np.ascontiguousarray(xB, np.float64)
    t0 = time.perf_counter()
    cv2.setRNGSeed(seed)
    H, mh = cv2.findHomography(a, b, cv2.USAC_MAGSAC)
    cv2.setRNGSeed(seed)
    F, mf = cv2.findFundamentalMat(a, b, cv2.USAC_MAGSAC)
    out["time_s"] = time.perf_counter() - t0
    out["H"] = None if H is None or H.shape != (3, 3) else H
    out["F"] = None if F is None or F.shape != (3, 3) else F
    out["H_inliers"] = None if mh is None else int(mh.sum())
    out["F_inliers"] = None if mf is None else int(mf.sum())
    return out


def colmap(xA, xB, sizes, seed: int) -> dict:
    a, b = np.ascontiguousarray(xA, np.float64), np.ascontiguousarray(xB, np.float64)
    opts = pycolmap.RANSACOptions()
    opts.random_seed = seed
    t0 = time.perf_counter()
    h = pycolmap.estimate_homography_matrix(a, b, opts)
    f = pycolmap.estimate_fundamental_matrix(a, b, opts)
    cams = [
        pycolmap.Camera(
            model="SIMPLE_PINHOLE", width=w, height=hh, params=[(w + hh) / 2, w / 2, hh / 2]
        )
        for w, hh in sizes
    ]
    tvo = pycolmap.TwoViewGeometryOptions()
    tvo.ransac.random_seed = seed
    idx = np.c_[np.arange(len(a)), np.arange(len(a))].astype(np.uint32)
    try:
        geo = pycolmap.estimate_two_view_geometry(cams[0], a, cams[1], b, idx, tvo)
        cfg = geo.config  # an int in pycolmap 4.x, the enum in older versions
        config = getattr(cfg, "name", None) or pycolmap.TwoViewGeometryConfiguration(cfg).name
    except Exception as e:  # pragma: no cover - reported, not fatal
        config = f"error: {e}"
    out = {"time_s": time.perf_counter() - t0, "config": config}
    out["H"] = None if h is None else np.asarray(h["H"])
    out["F"] = None if f is None else np.asarray(f["F"])
    out["H_inliers"] = None if h is None else int(h["num_inliers"])
    out["F_inliers"] = None if f is None else int(f["num_inliers"])
    out["kind"] = "H" if config in H_CONFIGS else "F" if config in F_CONFIGS else None
    return out


# --------------------------------------------------------------------------------------------
# one pair


def _pv(p: dict | None, key: str):
    v = (p or {}).get(key)
    return None if not isinstance(v, dict) else v.get("value")


def implausible(params: dict, sizes) -> list[str]:
    """Why a reported case's parameters look implausible for a camera (empty: they do not)."""
    if not params or params.get("case") is None:
        return []
    (w, h), (w2, h2) = sizes
    why = []
    for key in ("focal_px", "focal_1_px", "focal_2_px"):
        v = _pv(params, key)
        ww = w2 if key == "focal_2_px" else w
        if v is not None and not 0.3 * ww <= v <= 20 * ww:
            why.append(f"{key}={v:.0f} ({v / ww:.2f} W)")
    r = _pv(params, "focal_ratio")
    if r is not None and not 0.05 <= r <= 20:
        why.append(f"focal_ratio={r:.3g}")
    for key in ("principal_point_px", "principal_point_1_px", "principal_point_2_px"):
        v = _pv(params, key)
        ww, hh = (w2, h2) if key == "principal_point_2_px" else (w, h)
        if v is not None and None not in v and (abs(v[0] - ww / 2) > ww or abs(v[1] - hh / 2) > hh):
            why.append(f"{key}=({v[0]:.0f}, {v[1]:.0f})")
    for key in ("skew_px", "skew_1_px", "skew_2_px"):
        v = _pv(params, key)
        if v is not None and abs(v) > 0.2 * w:
            why.append(f"{key}={v:.0f}")
    return why


def compact_params(params: dict) -> str:
    parts = []
    for k, v in (params or {}).items():
        if not isinstance(v, dict) or "value" not in v:
            continue
        val, std = v["value"], v.get("std")
        if isinstance(val, list):
            s = "(" + ", ".join("-" if x is None else f"{x:.3g}" for x in val) + ")"
        else:
            s = "-" if val is None else f"{val:.4g}"
            if std is not None and val is not None:
                s += f"±{std:.2g}"
        parts.append(f"{k}={s}")
    return " ".join(parts)


#: The AnalyzeOptions of ``--option`` (the defaults without it).
OPTIONS = None


def run_ours(mode: str, pair: dict, seed: int):
    t0 = time.perf_counter()
    if mode == "matches":
        an = analyze(pair["xA"], pair["xB"], image_size=pair["sizes"], seed=seed, options=OPTIONS)
        xA, xB, sizes = pair["xA"], pair["xB"], pair["sizes"]
    else:
        A, B = pair["images"]
        an = analyze_images(A, B, seed=seed, options=OPTIONS)
        t_an = time.perf_counter() - t0
        xA, xB, sizes = match_images(A, B, method="sift", both_sizes=True)
        if len(xA) != an.input["matches"]:
            raise RuntimeError(
                f"match_images gave {len(xA)} matches, analyze_images {an.input['matches']}"
            )
        return an, t_an, xA, xB, sizes
    return an, time.perf_counter() - t0, xA, xB, sizes


def evaluate(dataset: str, gt_kind: str, name: str, pair: dict, mode: str, seed: int) -> dict:
    an, t, xA, xB, sizes = run_ours(mode, pair, seed)
    d = an.to_dict()
    sel = d["selected"]
    kind = sel["kind"] if sel else None
    M = an.matrix_px() if an.selected is not None else None
    vA, vB = pair["vA"], pair["vB"]
    uA, uB = vA, vB  # ours in the frame of matrix_px: undistorted where a lens was adopted
    if an.selected is not None and hasattr(an, "undistort_px"):
        uA, uB = an.undistort_px(vA, 1), an.undistort_px(vB, 2)
    cvr = opencv_magsac(xA, xB, seed)
    cmr = colmap(xA, xB, sizes, seed)
    err_own = error(kind, M, uA, uB)
    err = {
        "ours": err_own,
        "magsac_H": error("H", cvr["H"], vA, vB),
        "magsac_F": error("F", cvr["F"], vA, vB),
        "colmap_H": error("H", cmr["H"], vA, vB),
        "colmap_F": error("F", cmr["F"], vA, vB),
    }
    gt = pair["gt"]
    if gt is not None:  # stored: H maps B to A; F with x_A' F x_B = 0
        gt_M = np.linalg.inv(gt) if gt_kind == "H" else gt.T
        err["gt"] = error(gt_kind, gt_M, vA, vB)
    else:
        err["gt"] = None

    def ratio(peer):
        if kind != gt_kind:
            return math.inf
        ref = err[f"{peer}_{gt_kind}"]
        if ref is None or err_own is None or not math.isfinite(ref):
            return None
        return err_own / ref if ref > 0 else math.inf

    params = d["parameters"] or {}
    hvf = d["h_vs_f"] or {}
    ranking_top = d["ranking"][0]["form"] if d["ranking"] else None
    row = {
        "dataset": dataset,
        "pair": name,
        "mode": mode,
        "gt_kind": gt_kind,
        "matches": an.input["matches"],
        "validation_points": len(vA),
        "validation_from": pair["validation_from"],
        "image_size": [list(s) for s in sizes],
        "sizes_from": "images" if mode == "images" else pair["sizes_from"],
        "status": d["status"],
        "status_reason": d["reason"],
        "kind": kind,
        "form": sel["form"] if sel else None,
        "dof": sel["dof"] if sel else None,
        "inliers": sel["inliers"] if sel else None,
        "rms_px": sel["rms_px"] if sel else None,
        "ranking_top": ranking_top,
        "ranking_mismatch": sel is not None and ranking_top != sel["form"],
        "case": params.get("case"),
        "case_form": params.get("case_form"),
        "case_reason": params.get("reason"),
        "case_parameters": compact_params(params),
        "assumed": params.get("assumed"),
        "implausible": implausible(params, sizes),
        "h_vs_f": {k: hvf.get(k) for k in ("h", "f", "chosen", "why", "planar_share")},
        "noise_px": d["noise_px"],
        "lens_per_px2": (d.get("distortion") or {}).get("lambda_per_px2"),
        "time_s": round(t, 3),
        "right_kind": kind == gt_kind,
        "err_px": err,
        "ratio_vs_magsac": ratio("magsac"),
        "ratio_vs_colmap": ratio("colmap"),
        "magsac_inliers": {"H": cvr["H_inliers"], "F": cvr["F_inliers"]},
        "magsac_time_s": round(cvr["time_s"], 4),
        "colmap_inliers": {"H": cmr["H_inliers"], "F": cmr["F_inliers"]},
        "colmap_config": cmr["config"],
        "colmap_kind": cmr["kind"],
        "colmap_time_s": round(cmr["time_s"], 4),
    }
    return row


# --------------------------------------------------------------------------------------------
# printing


def _f(x, nd=2) -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return f"{x:.{nd}f}"


def print_table(rows: list[dict], title: str) -> None:
    print(f"\n== {title} ==")
    hdr = (
        f"{'pair':<13} {'n':>4} {'st':<3} {'kind':<4} {'form':<5} {'dof':>3} {'hvf':<10} "
        f"{'noise':>5} {'t s':>5} {'ours':>7} {'mgH':>7} {'mgF':>7} {'cmH':>7} {'cmF':>7} "
        f"{'gt':>5} {'cm':<4} {'ratio':>6} {'r_cm':>6}  case / note"
    )
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        e = r["err_px"]
        hv = r["h_vs_f"]
        hvf = f"{hv.get('chosen') or '-'}:{(hv.get('why') or '-')[:8]}"
        note = r["case"] or ("no case" if r["status"] == "ok" else r["status_reason"] or "")
        if r["kind"] is None:
            note = "NOTHING SELECTED (wrong kind); " + (note or "")
        elif not r["right_kind"]:
            note = "WRONG KIND; " + (note or "")
        if r["ranking_mismatch"]:
            note += f"; ranking[0]={r['ranking_top']}"
        if r["implausible"]:
            note += "; implausible: " + ", ".join(r["implausible"])
        if r.get("lens_per_px2"):
            note += f"; lens {r['lens_per_px2']:.3g}/px2"
        print(
            f"{r['pair']:<13} {r['matches']:>4} {r['status'][:3]:<3} {r['kind'] or '-':<4} "
            f"{r['form'] or '-':<5} {_f(r['dof'], 0) if r['dof'] is not None else '-':>3} "
            f"{hvf:<10} {_f(r['noise_px']):>5} {_f(r['time_s'], 1):>5} {_f(e['ours']):>7} "
            f"{_f(e['magsac_H']):>7} {_f(e['magsac_F']):>7} {_f(e['colmap_H']):>7} "
            f"{_f(e['colmap_F']):>7} {_f(e['gt']):>5} {r['colmap_kind'] or '?':<4} "
            f"{_f(r['ratio_vs_magsac']):>6} {_f(r['ratio_vs_colmap']):>6}  {note}"
        )


def _median(xs):
    xs = [x for x in xs if x is not None]
    return float(np.median(xs)) if xs else None


def summary(rows: list[dict], mode: str) -> dict:
    rs = [r for r in rows if r["mode"] == mode]
    if not rs:
        return {}
    ratios = [r["ratio_vs_magsac"] for r in rs]
    right = [r for r in rs if r["right_kind"]]
    out = {
        "mode": mode,
        "pairs": len(rs),
        "right_kind": len(right),
        "right_kind_by_dataset": {
            ds: f"{sum(r['right_kind'] for r in rs if r['dataset'] == ds)}/"
            f"{sum(r['dataset'] == ds for r in rs)}"
            for ds, _ in DATASETS
        },
        "colmap_right_kind": sum(r["colmap_kind"] == r["gt_kind"] for r in rs),
        "median_ratio_vs_magsac": _median(ratios),
        "median_ratio_vs_magsac_right_kind": _median([r["ratio_vs_magsac"] for r in right]),
        "median_ratio_vs_magsac_by_dataset": {
            ds: _median([r["ratio_vs_magsac"] for r in rs if r["dataset"] == ds])
            for ds, _ in DATASETS
        },
        "ratio_le_1": sum(1 for x in ratios if x is not None and x <= 1),
        "median_ratio_vs_colmap": _median([r["ratio_vs_colmap"] for r in rs]),
        "ranking_mismatches": [r["pair"] for r in rs if r["ranking_mismatch"]],
        "cases_reported": sum(r["case"] is not None for r in rs),
        "implausible": [r["pair"] for r in rs if r["implausible"]],
        "failures": [
            r["pair"]
            for r in rs
            if not r["right_kind"]
            or (r["ratio_vs_magsac"] is not None and r["ratio_vs_magsac"] > 1)
        ],
        "total_time_s": round(sum(r["time_s"] for r in rs), 1),
    }
    return out


def print_summary(rows: list[dict], mode: str) -> dict:
    s = summary(rows, mode)
    if not s:
        return s
    rs = [r for r in rows if r["mode"] == mode]
    print(f"\n== summary, mode {mode} ==")
    print(
        f"right kind: {s['right_kind']}/{s['pairs']} ({s['right_kind_by_dataset']}); "
        f"pycolmap's configuration right: {s['colmap_right_kind']}/{s['pairs']}"
    )
    print(
        f"median ours/MAGSAC (GT kind, wrong kind = inf): {_f(s['median_ratio_vs_magsac'], 3)}"
        f" (right-kind pairs only: {_f(s['median_ratio_vs_magsac_right_kind'], 3)}; by dataset "
        + ", ".join(f"{k} {_f(v, 3)}" for k, v in s["median_ratio_vs_magsac_by_dataset"].items())
        + f"); ratio <= 1 on {s['ratio_le_1']}/{s['pairs']}; median ours/pycolmap "
        f"{_f(s['median_ratio_vs_colmap'], 3)}"
    )
    print(
        f"cases reported: {s['cases_reported']}/{s['pairs']}; selected != ranking[0]: "
        f"{len(s['ranking_mismatches'])} {s['ranking_mismatches']}"
    )
    print(f"time of ours: {s['total_time_s']} s in all")
    print(f"implausible cases ({len(s['implausible'])}):")
    for r in rs:
        if r["implausible"]:
            print(f"  {r['pair']}: {r['form']} {r['case']}: {'; '.join(r['implausible'])}")
            print(f"    {r['case_parameters']}")
    print(f"failures (wrong kind or ratio > 1): {len(s['failures'])}")
    for r in rs:
        if r["pair"] in s["failures"]:
            e = r["err_px"]
            print(
                f"  {r['pair']} ({r['gt_kind']}): {r['kind']} {r['form']} dof {r['dof']}, "
                f"ours {_f(e['ours'])} px, MAGSAC H {_f(e['magsac_H'])} F {_f(e['magsac_F'])},"
                f" ratio {_f(r['ratio_vs_magsac'])}; h_vs_f {r['h_vs_f']}"
            )
    return s


def across_seeds(runs: list[list[dict]], mode: str, first: int) -> dict:
    """The summaries of several seeds' runs, and across them: the mean right-kind count and
    the median over the pairs of each pair's median ratio (wrong kind = inf)."""
    per: dict[str, list[float]] = {}
    counts, medians, right = [], [], []
    for rows in runs:
        s = summary(rows, mode)
        counts.append(s["right_kind"])
        medians.append(s["median_ratio_vs_magsac"])
        right.append(s["median_ratio_vs_magsac_right_kind"])
        for r in rows:
            if r["mode"] == mode:
                ratio = r["ratio_vs_magsac"] if r["right_kind"] else math.inf
                per.setdefault(r["pair"], []).append(math.inf if ratio is None else ratio)
    out = {
        "mode": mode,
        "seeds": [first + k for k in range(len(runs))],
        "right_kind": counts,
        "mean_right_kind": round(float(np.mean(counts)), 2),
        "median_ratio_vs_magsac": medians,
        "median_ratio_vs_magsac_right_kind": right,
        "median_of_pair_medians": float(np.median([np.median(v) for v in per.values()])),
        "pairs_always_right": sum(all(np.isfinite(v)) for v in per.values()),
        "pairs_never_right": sum(not any(np.isfinite(v)) for v in per.values()),
    }
    print(
        f"\n== mode {mode}, seeds {out['seeds'][0]}-{out['seeds'][-1]} ==\nright kind "
        f"{counts} (mean {out['mean_right_kind']}); always right {out['pairs_always_right']}, "
        f"never {out['pairs_never_right']} of {len(per)}; median ratio "
        f"{[round(m, 3) for m in medians]} (right-kind pairs only "
        f"{[round(m, 3) for m in right]}); median of the pairs' medians "
        f"{out['median_of_pair_medians']:.3f}"
    )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--mode", choices=["matches", "images", "both"], default="matches")
    ap.add_argument("--pairs", nargs="+", help="restrict to these pair names")
    ap.add_argument("--json", help="write every row (and the summaries) to this file")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--seeds", type=int, default=1, help="repeat with this many seeds from --seed")
    ap.add_argument("--data", type=Path, default=DATA)
    add_option_argument(ap)
    args = ap.parse_args()
    global OPTIONS
    OPTIONS = options_from(args.option)
    modes = ["matches", "images"] if args.mode == "both" else [args.mode]
    rows, others = [], []
    t0 = time.perf_counter()
    for k in range(max(args.seeds, 1)):
        seed = args.seed + k
        out = rows if k == 0 else []
        for mode in modes:
            for dataset, gt_kind in DATASETS:
                d = args.data / dataset
                names = sorted(p.name[: -len("_pts.txt")] for p in d.glob("*_pts.txt"))
                names = [n for n in names if not args.pairs or n in args.pairs]
                part = []
                for name in names:
                    pair = load_pair(d, name)
                    if mode == "images" and pair["images"] is None:
                        continue
                    part.append(evaluate(dataset, gt_kind, name, pair, mode, seed))
                out.extend(part)
                if part and k == 0:
                    print_table(part, f"{dataset} (GT {gt_kind}), mode {mode}")
        if k:
            others.append(out)
    print(
        "\nerrors at the validation points, px: ours (in our selected kind's metric), MAGSAC H"
        " / F, pycolmap H / F, gt = the dataset's model; cm = pycolmap's configuration as H/F;"
        " ratio = ours / MAGSAC of the GT kind, r_cm = ours / pycolmap"
    )
    sums = [print_summary(rows, m) for m in modes]
    across = [across_seeds([rows, *others], m, args.seed) for m in modes] if others else []
    meta = {
        **code_version(),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "opencv": cv2.__version__,
        "pycolmap": pycolmap.__version__,
        "seed": args.seed,
        "seeds": max(args.seeds, 1),
        "wall_s": round(time.perf_counter() - t0, 1),
    }
    print(f"\n{json.dumps(meta)}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(
                jsonable({"meta": meta, "summaries": sums, "rows": rows, "across_seeds": across}),
                fh,
                indent=1,
                default=str,
            )


if __name__ == "__main__":
    main()
