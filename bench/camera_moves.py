"""Camera-move naming in video (issue 12): clips rendered with known camera motion from real
photos, analysed by ``motionforms.video.analyze_video`` and scored per primitive (as CameraBench
does).

    python bench/camera_moves.py [--clips DIR] [--only NAME ...] [--frames 40] [--json FILE]
    python bench/camera_moves.py --variants N | --variant SEED ... [--clips DIR] [--json FILE]
    python bench/camera_moves.py --through-lens=-5e-7 [--lens=-5e-7] [--clips DIR] ...

``--through-lens LAMBDA``: the clips rendered through a radial lens (division model about the
principal point, ``render_moves.through_lens``); ``--lens LAMBDA``: that lens given to
``analyze_video`` (its ``lens=``), as a user who knows the camera's would.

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

Held-out sets (``--variant SEED``, repeatable, or ``--variants N``: seeds 0 .. N-1): instead of
the default clips, a set drawn from the seed by ``render_moves.variant_specs`` (its docstring
and the constants above it say what is drawn: other photos at a scale that covers the motion,
a focal per clip, rates from wider ranges with random signs, lengths, pairs of moves at once,
composites of 2-4 phases, 3 translations and a DIBR composite with a translation then a
rotation), nothing of it tuned on the product. Each set is rendered in ``DIR/variant-SEED``
and scored as the default one; printed per set: the same tables, then each failing clip with
its GT (rates, focal, photo), the segments predicted with their rates, what is wrong and the
focal the product used; then the table per primitive and the totals over all sets. Clip
names are prefixed by their seed (``0:pan-left``); ``--json`` has every set's GT, rows (with
the product's focal) and tables, and the totals.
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
    photos, scene, gt = {}, None, {}
    for name, spec in specs.items():
        t0, stats = time.perf_counter(), {}
        if spec["source"] == "aloe" and scene is None:
            scene = rm.DepthScene()
        key = (spec.get("photo", str(rm.PHOTO)), spec.get("photo_scale", rm.PHOTO_SCALE))
        if spec["source"] == "photo" and key not in photos:
            photos[key] = rm.load_photo(Path(key[0]), key[1])
        frames = rm.render_clip(spec, photo=photos.get(key), scene=scene, stats=stats)
        if THROUGH_LENS:
            frames = rm.through_lens(frames, THROUGH_LENS)
        path = folder / f"{name}.mp4"
        back = rm.write_video(path, frames)
        checks = [check_phase_motion(back["frames"], ph) for ph in spec["phases"]]
        gt[name] = {
            "path": str(path), "n_frames": spec["n_frames"], "fps": back["fps"],
            "size": [rm.W, rm.H], "focal_px_first_frame": spec.get("focal_px", rm.FOCAL),
            "principal_point": list(rm.PP), "source": spec["source"], "phases": spec["phases"],
            "codec_psnr_db_min_mean": [round(x, 2) for x in back["psnr_db"]],
            "measured_content_motion": checks, "render_s": round(time.perf_counter() - t0, 2),
            "lens_per_px2": THROUGH_LENS,
        }  # fmt: skip
        if "disoccluded" in stats:
            gt[name]["disoccluded_max"] = round(max(stats["disoccluded"]), 4)
        if "focal_px" in spec:  # a variant's
            gt[name]["hfov_deg_first_frame"] = round(
                2 * math.degrees(math.atan(rm.W / 2 / spec["focal_px"])), 2
            )
            if spec["source"] == "photo":
                gt[name] |= {"photo": spec["photo"], "photo_scale": spec["photo_scale"]}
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


#: ``analyze_video``'s ``lens`` (``--lens``): None or a known lambda per px^2.
LENS = None
#: The clips rendered through a division-model lens of this lambda per px^2 (``--through-lens``).
THROUGH_LENS = 0.0


def analyse(path: str) -> tuple[dict | None, str | None, float]:
    from motionforms.video import analyze_video

    t0 = time.perf_counter()
    try:
        d = analyze_video(path, progress=False, lens=LENS).to_dict()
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


def _print_primitives(table: list[dict]) -> None:
    print(f"\n{'primitive':<14} {'clips':>5} {'named right':>12} {'boundaries ok':>14} "
          f"{'rates ok':>9} {'rate error (median)':>20}")  # fmt: skip
    for t in table:
        e = t["rate_error_median"]
        unit = "°" if t["unit"] == "deg" else " %"
        es = "-" if e is None else "n/a" if math.isinf(e) else f"{e:.1f}{unit}"
        ro = "-" if t["rates_ok"] is None else t["rates_ok"]
        print(f"{t['primitive']:<14} {t['clips']:>5} {t['named_right']:>12} "
              f"{t['boundaries_ok']:>14} {ro:>9} {es:>20}")  # fmt: skip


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
    _print_primitives(table)
    n = len(rows)
    tot = {k: sum(r["score"][k] for r in rows) for k in ("named", "boundaries", "rates")}
    print(f"\nclips: named right {tot['named']}/{n}, boundaries ok {tot['boundaries']}/{n}, "
          f"rates within tolerance {tot['rates']}/{n}; analysis errors "
          f"{sum(r['error'] is not None for r in rows)}")  # fmt: skip


def totals(rows: list[dict]) -> dict:
    return {"clips": len(rows), **{k: sum(r["score"][k] for r in rows)
                                    for k in ("named", "boundaries", "rates")},
            "analysis_errors": sum(r["error"] is not None for r in rows)}  # fmt: skip


def _gt_words(ph: dict) -> str:
    r = ph["rates"]
    rates = [f"{k} {v:+.4g}" if k != "zoom" else f"zoom {100 * (v - 1):+.3g} %"
             for k, v in r.items() if k != TD]  # fmt: skip
    if "speed_m_per_frame" in ph:
        rates.append(f"{100 * ph['speed_m_per_frame']:.2g} cm/frame")
    return f"{ph['frames'][0]}-{ph['frames'][1]} {'+'.join(ph['primitives'])}" + (
        f" ({', '.join(rates)})" if rates else ""
    )


def print_failures(rows: list[dict], gt: dict) -> None:
    """Each clip not right on all three counts: its GT (rates, focal, source), the segments
    predicted with their rates, what is wrong and the focal the product used."""
    bad = [r for r in rows if not all(r["score"][k] for k in ("named", "boundaries", "rates"))]
    print(f"\nfailures ({len(bad)} of {len(rows)} clips):")
    for r in bad:
        g, s = gt[r["clip"]], r["score"]
        src = (
            f"{Path(g['photo']).name} x{g['photo_scale']}"
            if g.get("photo")
            else f"aloe DIBR, disoccluded <= {100 * g.get('disoccluded_max', 0):.1f} %"
        )
        foc = r.get("focal") or {}
        print(f"  {r['clip']}: {g['n_frames']} frames, hfov {g.get('hfov_deg_first_frame')} deg "
              f"(f {g['focal_px_first_frame']} px; product {foc.get('value_px')} px, "
              f"{foc.get('source')}), {src}")  # fmt: skip
        print(f"    GT:   {'; '.join(_gt_words(ph) for ph in g['phases'])}")
        segs = r["result"].get("segments") if isinstance(r["result"], dict) else None
        for x in segs or []:
            rates = {k: v.get("value") for k, v in (x.get("rates") or {}).items()
                     if isinstance(v, dict)}  # fmt: skip
            words = ", ".join(f"{k} {100 * (v - 1):+.3g} %" if k == "zoom" else
                              f"{k} {np.round(v, 3).tolist()}" if k == TD else f"{k} {v:+.4g}"
                              for k, v in rates.items() if v is not None)  # fmt: skip
            print(f"    pred: {x.get('frames')} {'+'.join(x.get('primitives') or ['?'])} "
                  f"({words})")  # fmt: skip
        if r["error"]:
            print(f"    error: {r['error']}")
        for ph in s["phases"]:
            if not ph["named"]:
                print(f"    phase {ph['frames']} {'+'.join(ph['primitives'])}: segment "
                      f"{ph['segment']} named {ph['predicted']}")  # fmt: skip
            for k, e in ph["rates"].items():
                if not e["ok"]:
                    print(f"    phase {ph['frames']} {k}: true {e['true']}, predicted "
                          f"{e['predicted']}, error {_fmt_err(e)}")  # fmt: skip
        for e in s["extra"]:
            if not e["tolerated"]:
                print(f"    extra segment {e['frames']} {e['predicted']}")
        if not s["boundaries"]:
            pb = {f for x in segs or [] if isinstance(x, dict) for f in x.get("frames") or []}
            gtb = sorted({f for p in g["phases"] for f in p["frames"]})
            miss = [b for b in gtb if not pb or min(abs(b - f) for f in pb) > TOL_FRAMES]
            print(f"    GT boundaries without a predicted one within {TOL_FRAMES}: {miss}")


def run_set(specs: dict, folder: Path, reuse: bool, prefix: str = "") -> tuple[dict, list]:
    """Render (or reuse) the clips of ``specs`` in ``folder`` and analyse them: the GT and
    the rows (clip names prefixed by ``prefix``)."""
    folder.mkdir(parents=True, exist_ok=True)
    if reuse:
        gt = {k: v for k, v in json.loads((folder / "gt.json").read_text()).items()
              if k in specs}  # fmt: skip
    else:
        gt = make_clips(specs, folder)
        (folder / "gt.json").write_text(json.dumps(jsonable(gt), indent=1))
    rows = []
    for name, g in gt.items():
        d, err, dt = analyse(g["path"])
        score = score_clip(g["phases"], d, g["n_frames"])
        rows.append({"clip": prefix + name, "phases": g["phases"], "error": err,
                     "analysis_s": dt, "result": d, "score": score})  # fmt: skip
        print(f"analysed {prefix}{name}: {dt:.1f} s, named {score['named']}, boundaries "
              f"{score['boundaries']}, rates {score['rates']}{', ' + err if err else ''}",
              flush=True)  # fmt: skip
    return gt, rows


def _slim(rows: list[dict]) -> None:
    for r in rows:  # the pairs are long: the segments and timing are what is scored
        d = r.pop("result")
        d = d if isinstance(d, dict) else {}
        r["segments"], r["timing"] = d.get("segments"), d.get("timing")
        r["lens"] = d.get("lens")


def run_variants(args, seeds: list[int], t0: float) -> None:
    """The held-out sets (``render_moves.variant_specs``), each scored as the default one,
    and the totals over them."""
    out, every = {}, []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seeds:
            specs = {k: v for k, v in rm.variant_specs(seed).items()
                     if not args.only or any(o in k for o in args.only)}  # fmt: skip
            folder = (args.clips or Path(tmp)) / f"variant-{seed}"
            if args.reuse and not (folder / "gt.json").exists():
                raise SystemExit(f"--reuse: no {folder / 'gt.json'}")
            print(f"\n=== variant {seed}: {len(specs)} clips", flush=True)
            t1 = time.perf_counter()
            gt, rows = run_set(specs, folder, args.reuse, prefix=f"{seed}:")
            for r in rows:
                r["focal"] = r["result"].get("focal") if isinstance(r["result"], dict) else None
            gtp = {f"{seed}:{k}": v for k, v in gt.items()}
            table = per_primitive(rows)
            print(f"\n=== variant {seed}")
            print_report(rows, table)
            print_failures(rows, gtp)
            every += rows
            out[seed] = {"gt": gt, "per_primitive": table, "totals": totals(rows),
                         "wall_s": round(time.perf_counter() - t1, 1), "clips": rows}  # fmt: skip
    table = per_primitive(every)
    if len(seeds) > 1:
        print(f"\n=== all variants ({', '.join(map(str, seeds))}): per primitive")
        _print_primitives(table)
        tot = totals(every)
        for seed in seeds:
            t = out[seed]["totals"]
            print(f"variant {seed}: named right {t['named']}/{t['clips']}, boundaries ok "
                  f"{t['boundaries']}/{t['clips']}, rates {t['rates']}/{t['clips']}")  # fmt: skip
        n = tot["clips"]
        print(f"all: named right {tot['named']}/{n}, boundaries ok {tot['boundaries']}/{n}, "
              f"rates within tolerance {tot['rates']}/{n}; analysis errors "
              f"{tot['analysis_errors']}")  # fmt: skip
    meta = {
        **code_version(), "machine": f"{platform.machine()}, {os.cpu_count()} cores",
        "opencv": cv2.__version__, "numpy": np.__version__, "variants": seeds,
        "analysis_s": round(sum(r["analysis_s"] for r in every), 1),
        "wall_s": round(time.perf_counter() - t0, 1),
    }  # fmt: skip
    print(f"\n{json.dumps(meta)}")
    if args.json:
        for v in out.values():
            _slim(v["clips"])
        drawn = {
            "size": [rm.W, rm.H], "fps": rm.FPS, "principal_point": list(rm.PP),
            "photos": [str(p) for p in rm.VARIANT_PHOTOS], "ranges_per_frame": rm.RANGES,
            "hfov_deg_first_frame": rm.HFOV_DEG, "frame_hfov_deg": rm.FRAME_HFOV_DEG,
            "clip_frames": rm.CLIP_FRAMES, "phase_pairs": rm.PHASE_FRAMES,
            "max_zoom_ratio": rm.MAX_ZOOM_RATIO, "max_dibr_path_m": rm.MAX_PATH_M,
            "max_dibr_offset_m": rm.MAX_OFFSET_M,
            "aloe": str(rm.ALOE), "aloe_focal_px": rm.ALOE_FOCAL,
            "depth": f"Z = {rm.ALOE_FB} px m / (d + {rm.ALOE_DOFF} px)",
        }  # fmt: skip
        res = {"meta": meta, "drawing": drawn, "per_primitive": table, "totals": totals(every),
               "variants": out}  # fmt: skip
        with open(args.json, "w") as fh:
            json.dump(jsonable(res), fh, indent=1, default=str)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--clips", type=Path, help="keep the clips (and gt.json) in this directory")
    ap.add_argument("--only", action="append", metavar="NAME",
                    help="clips whose name contains NAME (repeatable)")  # fmt: skip
    ap.add_argument("--frames", type=int, default=40, help="frames of each single-move clip")
    ap.add_argument("--through-lens", type=float, default=0.0, metavar="LAMBDA",
                    help="render the clips through a radial lens of this lambda per px^2 "
                    "(division model; --through-lens=-5e-7: 32 px at the corner)")  # fmt: skip
    ap.add_argument("--lens", type=float, metavar="LAMBDA",
                    help="analyze_video's lens: the clips' known lambda per px^2 "
                    "(--lens=-5e-7)")  # fmt: skip
    ap.add_argument("--json", help="write the summary, GT and per-clip results to this file")
    ap.add_argument("--reuse", action="store_true",
                    help="with --clips: analyse the clips already there again")  # fmt: skip
    ap.add_argument(
        "--variant",
        type=int,
        action="append",
        metavar="SEED",
        help="a held-out set of clips drawn from SEED instead (repeatable)",
    )
    ap.add_argument("--variants", type=int, metavar="N",
                    help="the held-out sets of seeds 0 .. N-1, and their totals")  # fmt: skip
    args = ap.parse_args()
    global LENS, THROUGH_LENS
    LENS, THROUGH_LENS = args.lens, args.through_lens
    if args.variant is not None or args.variants is not None:
        seeds = sorted(set(args.variant or []) | set(range(args.variants or 0)))
        if not seeds:
            ap.error("--variants must be at least 1")
        if args.reuse and not args.clips:
            ap.error("--reuse needs --clips DIR with the variants' gt.json from an earlier run")
        rm.check_conventions()
        return run_variants(args, seeds, time.perf_counter())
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
        _slim(rows)
        out = {"meta": meta, "rendering": rendering, "per_primitive": table, "gt": gt,
               "clips": rows}  # fmt: skip
        with open(args.json, "w") as fh:
            json.dump(jsonable(out), fh, indent=1, default=str)


if __name__ == "__main__":
    main()
