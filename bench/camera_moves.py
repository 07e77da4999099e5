"""Camera-move naming in video (issue 12): clips rendered with known camera motion from real
photos, analysed by ``motionforms.video.analyze_video`` and scored per primitive (as CameraBench
does).

    python bench/camera_moves.py [--clips DIR] [--only NAME ...] [--frames 40] [--json FILE]

Clips (``bench/render_moves.py`` renders them and states the conventions, the rendering and its
choices): 25 fps, 640 x 448, f = 560 px at the first frame, principal point at the image centre,
written with ``cv2.VideoWriter`` (mp4v) and read back (the frame count and PSNR are checked):
the 14 moves alone (``--frames`` frames each), ``static`` (30 frames of one photo),
``composite`` (static 10 pairs, pan-right 30, zoom-in 25, roll-ccw 25: 91 frames) and
``pan-right+zoom-in`` (both at once). Ground truth: phases ``{"frames": [a, b], "primitives",
"rates"}``, the motion of the pairs (a, a+1) .. (b-1, b). Before anything is scored, the
conventions are asserted on projected points and the sign of each phase's motion is measured on
the decoded frames (SIFT similarity from its first frame to its last one).

Scoring, against the product's ``to_dict()`` (``segments``: ``frames``, ``primitives``,
``rates`` {name: {"value", "std"}}; a missing or malformed key is a failure, so is an
exception of the analysis, never a crash):

* each GT phase is matched to the predicted segment that overlaps it most (in pairs);
* named: every phase's segment has exactly the GT primitives (as sets), and there is no other
  segment, except tiny ones (at most 2 pairs) within 2 frames of a clip end or of a GT phase
  boundary (a transition);
* boundaries: every GT phase boundary, the clip's ends included, has a predicted segment
  boundary within 2 frames;
* rates: each GT rate of a phase, from its segment's ``rates[name]["value"]``:
  |predicted - true| <= 0.1 |true| (zoom: on ratio - 1); ``translation_direction``: the angle
  between the directions <= 10 deg (its errors are in degrees, not %);
* also per clip: the share of consecutive pairs whose ``primitives`` equal their phase's.

The table per primitive counts the clips with that primitive in a phase; its rate error is the
median over those phases of the error of the primitive's own rate (a missing one counts as
infinite). ``--clips DIR`` keeps the clips and ``gt.json`` (default: a temporary directory).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
import render_moves as rm
from common import code_version, jsonable

TOL_FRAMES, TOL_RATE, TOL_DEG, TINY = 2, 0.10, 10.0, 2
TD = "translation_direction"


# --------------------------------------------------------------------------------------------
# clips


def check_phase_motion(frames: list, phase: dict) -> dict:
    """The content motion over the phase (decoded frames), asserted to have the signs of its
    primitives (a static phase: none)."""
    a, b = phase["frames"]
    mo = rm.content_motion(frames[a], frames[b])
    size = {"dx": 2.0, "dy": 2.0, "rot_deg": 0.3, "scale": 0.01}  # what a move must reach
    for p in phase["primitives"]:
        if p == "static":
            still = abs(mo["dx"]) < 0.5 and abs(mo["dy"]) < 0.5 and abs(mo["scale"] - 1) < 2e-3
            assert still and abs(mo["rot_deg"]) < 0.05, (p, mo)
            continue
        key, sign = rm.EXPECTED_MOTION[p]
        v = mo[key] - (key == "scale")
        assert np.sign(v) == sign and abs(v) > size[key], (p, phase["frames"], mo)
    return {k: round(float(v), 4) for k, v in mo.items()}


def make_clips(specs: dict, folder: Path) -> dict:
    """Render, write and check every clip; the GT per clip."""
    photo, scene, gt = rm.load_photo(), None, {}
    for name, spec in specs.items():
        t0, stats = time.perf_counter(), {}
        if spec["source"] == "aloe" and scene is None:
            scene = rm.DepthScene()
        frames = rm.render_clip(spec, photo=photo, scene=scene, stats=stats)
        path = folder / f"{name}.mp4"
        back = rm.write_video(path, frames)
        checks = [check_phase_motion(back["frames"], ph) for ph in spec["phases"]]
        gt[name] = {
            "path": str(path), "n_frames": spec["n_frames"], "fps": back["fps"],
            "size": [rm.W, rm.H], "focal_px_first_frame": rm.FOCAL,
            "principal_point": list(rm.PP), "source": spec["source"], "phases": spec["phases"],
            "codec_psnr_db_min_mean": [round(x, 2) for x in back["psnr_db"]],
            "measured_content_motion": checks, "render_s": round(time.perf_counter() - t0, 2),
        }  # fmt: skip
        if "disoccluded" in stats:
            gt[name]["disoccluded_max"] = round(max(stats["disoccluded"]), 4)
        print(f"rendered {name}: {spec['n_frames']} frames, PSNR {back['psnr_db'][1]:.1f} dB, "
              f"{gt[name]['render_s']} s, content motion {checks[-1]}", flush=True)  # fmt: skip
    return gt


# --------------------------------------------------------------------------------------------
# scoring


def _rate_value(seg: dict | None, name: str):
    r = seg.get("rates", {}).get(name) if seg else None
    return r.get("value") if isinstance(r, dict) else None


def rate_error(name: str, pred, true) -> float | None:
    """Relative error (ratio - 1 for zoom) or, for translation_direction, the angle in degrees;
    None where the prediction is missing or not a number."""
    try:
        p = np.asarray(pred, dtype=float).ravel()
        t = np.asarray(true, dtype=float).ravel()
        if pred is None or p.size != t.size or not np.isfinite(p).all():
            return None
        if name == TD:
            n = np.linalg.norm(p) * np.linalg.norm(t)
            return math.degrees(math.acos(np.clip(p @ t / n, -1, 1))) if n > 0 else None
        p, t = (p[0] - 1, t[0] - 1) if name == "zoom" else (p[0], t[0])
        return abs(p - t) / abs(t)
    except (TypeError, ValueError):
        return None


def rate_ok(name: str, err: float | None) -> bool:
    return err is not None and err <= (TOL_DEG if name == TD else TOL_RATE)


def parse_segments(d) -> tuple[list[dict] | None, int]:
    """The predicted segments as {"frames", "primitives" (a set or None), "rates"}, and how many
    were malformed (no [start, end])."""
    segs = d.get("segments") if isinstance(d, dict) else None
    if not isinstance(segs, list):
        return None, 0
    out, bad = [], 0
    for s in segs:
        try:
            a, b = (int(x) for x in s["frames"])
        except (TypeError, ValueError, KeyError):
            bad += 1
            continue
        prims, rates = s.get("primitives"), s.get("rates")
        out.append({"frames": [a, b],
                    "primitives": set(map(str, prims)) if isinstance(prims, list | tuple) else None,
                    "rates": rates if isinstance(rates, dict) else {}})  # fmt: skip
    return out, bad


def pairs_right(d, phases: list[dict], n: int) -> float:
    """Share of the n - 1 consecutive pairs reported with their phase's primitives."""
    gt = {k: set(p["primitives"]) for p in phases for k in range(*p["frames"])}
    right = set()
    pairs = d.get("pairs") if isinstance(d, dict) else None
    for p in pairs if isinstance(pairs, list) else []:
        try:
            a, b = (int(x) for x in p["frames"])
            if b == a + 1 and set(p["primitives"]) == gt.get(a):
                right.add(a)
        except (TypeError, ValueError, KeyError):
            pass
    return len(right) / (n - 1)


def _names(seg: dict | None) -> list[str] | None:
    return None if seg is None or seg["primitives"] is None else sorted(seg["primitives"])


def score_clip(phases: list[dict], d, n: int) -> dict:
    segs, bad = parse_segments(d)
    res = {"named": False, "boundaries": False, "rates": False, "phases": [], "extra": [],
           "malformed_segments": bad, "pairs_right": pairs_right(d, phases, n)}  # fmt: skip
    used = set()
    for ph in phases:
        a, b = ph["frames"]
        ov = [min(b, s["frames"][1]) - max(a, s["frames"][0]) for s in segs or []]
        j = int(np.argmax(ov)) if ov and max(ov) > 0 else None
        seg = segs[j] if j is not None else None
        used.add(j)
        errs = {}
        for name, true in ph["rates"].items():
            pred = _rate_value(seg, name)
            e = rate_error(name, pred, true)
            errs[name] = {"true": true, "predicted": pred, "ok": rate_ok(name, e),
                          "error": None if e is None else e if name == TD else 100 * e,
                          "unit": "deg" if name == TD else "%"}  # fmt: skip
        res["phases"].append({
            "frames": [a, b], "primitives": ph["primitives"],
            "segment": None if seg is None else seg["frames"],
            "predicted": _names(seg),
            "named": seg is not None and seg["primitives"] == set(ph["primitives"]), "rates": errs,
        })  # fmt: skip
    if segs is None:
        res["problem"] = "no segments list in to_dict()"
        return res
    gtb = sorted({f for p in phases for f in p["frames"]})
    for i, s in enumerate(segs):
        if i in used:
            continue
        a, b = s["frames"]
        tiny = b - a <= TINY and any(a - TOL_FRAMES <= g <= b + TOL_FRAMES for g in gtb)
        res["extra"].append({"frames": [a, b], "tolerated": tiny, "predicted": _names(s)})
    pb = [f for s in segs for f in s["frames"]]
    res["boundaries"] = all(pb and min(abs(g - f) for f in pb) <= TOL_FRAMES for g in gtb)
    res["named"] = (not bad and all(p["named"] for p in res["phases"])
                    and all(e["tolerated"] for e in res["extra"]))  # fmt: skip
    res["rates"] = all(r["ok"] for p in res["phases"] for r in p["rates"].values())
    return res


def analyse(path: str) -> tuple[dict | None, str | None, float]:
    from motionforms.video import analyze_video

    t0 = time.perf_counter()
    try:
        d = analyze_video(path, progress=False).to_dict()
        return d, None, time.perf_counter() - t0
    except Exception as e:  # the product's failure is a row of the benchmark, not a crash
        return None, f"{type(e).__name__}: {e}", time.perf_counter() - t0


# --------------------------------------------------------------------------------------------
# report


def _fmt_err(r: dict) -> str:
    e = r["error"]
    if e is None:
        return "missing"
    return f"{e:.1f}{'°' if r['unit'] == 'deg' else '%'}"


def per_primitive(rows: list[dict]) -> list[dict]:
    out = []
    for prim in rm.PRIMITIVES:
        hits = [(r, p) for r in rows for p in r["score"]["phases"] if prim in p["primitives"]]
        if not hits:
            continue
        clips = {r["clip"]: r["score"] for r, _ in hits}
        rate = rm.RATE_OF.get(prim)
        errs = [p["rates"][rate] for _, p in hits if rate in p["rates"]] if rate else []
        vals = [math.inf if e["error"] is None else e["error"] for e in errs]
        out.append({
            "primitive": prim, "clips": len(clips),
            "named_right": sum(s["named"] for s in clips.values()),
            "boundaries_ok": sum(s["boundaries"] for s in clips.values()),
            "rates_ok": sum(e["ok"] for e in errs) if errs else None, "rate": rate,
            "rate_error_median": float(np.median(vals)) if vals else None,
            "unit": "deg" if rate == TD else "%",
        })  # fmt: skip
    return out


def print_report(rows: list[dict], table: list[dict]) -> None:
    def segs(ph):
        return ", ".join(f"{a}-{b} {'+'.join(map(str, p)) if isinstance(p, list | tuple) else '?'}"
                         for a, b, p in ph)  # fmt: skip

    print("\nper clip: GT phases | predicted segments (? = no primitives) | named | boundaries |"
          " rate errors | pairs right | analysis s | frames/s")  # fmt: skip
    for r in rows:
        s, d = r["score"], r["result"] if isinstance(r["result"], dict) else {}
        gt = segs((*p["frames"], p["primitives"]) for p in r["phases"])
        pred = segs((*x["frames"], x.get("primitives")) for x in d.get("segments") or []
                    if isinstance(x, dict) and isinstance(x.get("frames"), list)
                    and len(x["frames"]) == 2)  # fmt: skip
        rates = "; ".join(f"{k} {_fmt_err(v)}" for p in s["phases"] for k, v in p["rates"].items())
        t = d.get("timing") if isinstance(d, dict) else None
        fps = t.get("frames_per_s") if isinstance(t, dict) else None
        print(f"  {r['clip']:<18} GT [{gt}] | [{pred or r['error'] or '-'}] | "
              f"{'ok' if s['named'] else 'FAIL'} | {'ok' if s['boundaries'] else 'FAIL'} | "
              f"{rates or '-'} | {100 * s['pairs_right']:.0f} % | {r['analysis_s']:.1f} | "
              f"{fps}")  # fmt: skip
    print(f"\n{'primitive':<14} {'clips':>5} {'named right':>12} {'boundaries ok':>14} "
          f"{'rates ok':>9} {'rate error (median)':>20}")  # fmt: skip
    for t in table:
        e = t["rate_error_median"]
        unit = "°" if t["unit"] == "deg" else " %"
        es = "-" if e is None else "n/a" if math.isinf(e) else f"{e:.1f}{unit}"
        ro = "-" if t["rates_ok"] is None else t["rates_ok"]
        print(f"{t['primitive']:<14} {t['clips']:>5} {t['named_right']:>12} "
              f"{t['boundaries_ok']:>14} {ro:>9} {es:>20}")  # fmt: skip
    n = len(rows)
    tot = {k: sum(r["score"][k] for r in rows) for k in ("named", "boundaries", "rates")}
    print(f"\nclips: named right {tot['named']}/{n}, boundaries ok {tot['boundaries']}/{n}, "
          f"rates within tolerance {tot['rates']}/{n}; analysis errors "
          f"{sum(r['error'] is not None for r in rows)}")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--clips", type=Path, help="keep the clips (and gt.json) in this directory")
    ap.add_argument("--only", action="append", metavar="NAME",
                    help="clips whose name contains NAME (repeatable)")  # fmt: skip
    ap.add_argument("--frames", type=int, default=40, help="frames of each single-move clip")
    ap.add_argument("--json", help="write the summary, GT and per-clip results to this file")
    ap.add_argument("--reuse", action="store_true",
                    help="with --clips: analyse the clips already there again")  # fmt: skip
    args = ap.parse_args()
    if args.reuse and not (args.clips and (args.clips / "gt.json").exists()):
        ap.error("--reuse needs --clips DIR with a gt.json from an earlier run")
    if args.frames < 3:
        ap.error("--frames must be at least 3")
    t0 = time.perf_counter()
    rm.check_conventions()
    specs = {k: v for k, v in rm.clip_specs(args.frames).items()
             if not args.only or any(o in k for o in args.only)}  # fmt: skip
    if not specs:
        ap.error(f"no clip matches {args.only}; clips: {', '.join(rm.clip_specs())}")
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.clips or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        if args.reuse:
            gt = {k: v for k, v in json.loads((folder / "gt.json").read_text()).items()
                  if k in specs}  # fmt: skip
        else:
            gt = make_clips(specs, folder)
            (folder / "gt.json").write_text(json.dumps(jsonable(gt), indent=1))
        render_s = time.perf_counter() - t0
        rows = []
        for name, g in gt.items():
            d, err, dt = analyse(g["path"])
            score = score_clip(g["phases"], d, g["n_frames"])
            rows.append({"clip": name, "phases": g["phases"], "error": err, "analysis_s": dt,
                         "result": d, "score": score})  # fmt: skip
            print(f"analysed {name}: {dt:.1f} s, named {score['named']}, boundaries "
                  f"{score['boundaries']}, rates {score['rates']}{', ' + err if err else ''}",
                  flush=True)  # fmt: skip
    table = per_primitive(rows)
    print_report(rows, table)
    meta = {
        **code_version(), "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "opencv": cv2.__version__, "numpy": np.__version__, "frames": args.frames,
        "render_s": round(render_s, 1), "analysis_s": round(sum(r["analysis_s"] for r in rows), 1),
        "wall_s": round(time.perf_counter() - t0, 1),
    }  # fmt: skip
    print(f"\n{json.dumps(meta)}")
    if args.json:
        rendering = {
            "size": [rm.W, rm.H], "fps": rm.FPS, "focal_px_first_frame": rm.FOCAL,
            "principal_point": list(rm.PP), "photo": str(rm.PHOTO), "photo_scale": rm.PHOTO_SCALE,
            "aloe": str(rm.ALOE), "aloe_focal_px": rm.ALOE_FOCAL,
            "depth": f"Z = {rm.ALOE_FB} px m / (d + {rm.ALOE_DOFF} px)",
            "aloe_baseline_m": rm.ALOE_FB / rm.ALOE_FOCAL, "speed_m_per_frame": rm.SPEED,
        }  # fmt: skip
        for r in rows:  # the pairs are long: the segments and timing are what is scored
            d = r.pop("result")
            d = d if isinstance(d, dict) else {}
            r["segments"], r["timing"] = d.get("segments"), d.get("timing")
        out = {"meta": meta, "rendering": rendering, "per_primitive": table, "gt": gt,
               "clips": rows}  # fmt: skip
        with open(args.json, "w") as fh:
            json.dump(jsonable(out), fh, indent=1, default=str)


if __name__ == "__main__":
    main()
