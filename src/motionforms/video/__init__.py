"""Video in: what the camera did, phase by phase, named and measured.

The data flow (one module each):

1. :mod:`.tracking`: Lucas–Kanade tracks through the frames, checked forward and backward;
2. :mod:`.motion`: each consecutive pair's rotation-and-zoom case of a video camera, fitted
   robustly (its rotation, focal ratio and their standard errors);
3. :mod:`.phases`: the change points of that motion, by a penalised piecewise-constant model;
4. key pairs: within each phase, frames as far apart as the tracks allow, analysed by the
   papers' method (every form, the selection, the cases: :func:`motionforms.analyze`). An H
   there means the camera turned or zoomed; an F (parallax) means it moved, and the phase's
   motion is the rotation-and-translation case fitted to that pair. The long baseline is also
   where the focal shows (Hartley's self-calibration of a rotating camera), and one focal
   serves the whole video through the zoom ratios;
5. :mod:`.primitives`: CameraBench's names (pan-right, zoom-in, dolly-out, ...) for the rates
   that are significant, per phase from all its pairs, with totals.

A frame that does not decode, or a pair with too few tracks, is recorded with its reason; the
sequence goes on.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import catalog
from ..analysis import DEFAULT_MIN_NOISE_PX, FEATURE_MIN_NOISE_PX, MIN_MATCHES, analyze
from ..errors import TooFewFramesError, VideoError
from ..io.files import existing_file
from ..options import VideoOptions
from ..progress import progress_bar
from .motion import RotationMotion, fit_rotation, fit_translation
from .phases import change_points, combine
from .primitives import PRIMITIVES, name_primitives
from .tracking import Tracker, Tracks

__all__ = ["PRIMITIVES", "VideoError", "TooFewFramesError", "VideoAnalysis", "analyze_video"]

_THUMB_WIDTH = 320


@dataclass
class VideoAnalysis:
    path: str
    fps: float
    size: tuple[int, int]
    frames_read: int
    bad_frames: list[int]
    pairs: list[dict] = field(default_factory=list)
    segments: list[dict] = field(default_factory=list)
    focal: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)
    #: frame -> (grey thumbnail, its scale, tracked points there and in the next frame, px)
    thumbnails: dict = field(default_factory=dict, repr=False)

    def summary(self) -> str:
        """The phases in words: ``frames 0-40: pan right 0.15 deg/frame (6.0 deg in all)``."""
        return "; then ".join(f"frames {s['frames'][0]}-{s['frames'][1]}: {s['words']}"
                              for s in self.segments)  # fmt: skip

    def to_dict(self) -> dict:
        return {
            "video": {"path": self.path, "fps": self.fps, "size": list(self.size),
                      "frames_read": self.frames_read, "bad_frames": self.bad_frames},
            "focal": self.focal,
            "pairs": self.pairs,
            "segments": self.segments,
            "timing": self.timing,
        }  # fmt: skip


def _frames(cap, step: int, max_frames: int | None, stats: dict, max_bad: int = 50):
    """(index, grey) of the kept frames; ``stats`` counts the frames read and lists those
    that did not decode."""
    import cv2

    index, kept, run = -1, 0, 0
    total = cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0
    while max_frames is None or kept < max_frames:
        ok, frame = cap.read()
        index += 1
        if not ok:
            # end of the stream, or a frame that does not decode: try to go past it
            run += 1
            if index < total - 1 and run <= max_bad:
                stats["bad"].append(index)
                continue
            break
        run = 0
        stats["read"] += 1
        if index % step:
            continue
        kept += 1
        yield index, (cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY) if frame.ndim == 3 else frame)


def _rate(value: float, std: float, digits: int = 6) -> dict:
    return {"value": round(float(value), digits), "std": round(float(std), digits)}


def _too_few(path, read: int, kept: int, step: int) -> TooFewFramesError:
    if read >= 2 and step > 1:
        return TooFewFramesError(f"{path}: step {step} keeps only {kept} of the {read} frames "
                                 "read, and a pair needs 2: give a smaller step")  # fmt: skip
    if read >= 2:
        return TooFewFramesError(f"{path}: only {kept} of the {read} frames read has the first "
                                 "frame's size, and a pair needs 2 of the same size")  # fmt: skip
    return TooFewFramesError(
        f"{path}: only {read} frame could be read, and a pair needs 2: give a video of at "
        "least two frames (for two still images use `motionforms analyze IMAGE1 IMAGE2`)"
    )


def analyze_video(
    path: str | Path,
    *,
    pairs: str = "consecutive",
    step: int = 1,
    max_frames: int | None = None,
    focal: float | None = None,
    principal_point=None,
    features: str = "sift",
    cases: bool = True,
    seed: int = 0,
    progress: bool = True,
    options: VideoOptions | None = None,
) -> VideoAnalysis:
    """Name and measure the camera's moves in a video (see the module docstring).

    ``pairs="first-last"`` or ``"both"`` adds the first frame against the last, matched by
    ``features`` (SIFT or ORB: the tracks rarely last that long). ``focal`` (px) and
    ``principal_point`` are the camera's if known; by default the principal point is the image
    centre and the focal is estimated where the video shows it (a pan or tilt over a few
    degrees), else assumed (the image diagonal) and said so in :attr:`VideoAnalysis.focal`.
    """
    import cv2

    from ..io.images import match_features

    if pairs not in ("consecutive", "first-last", "both"):
        raise VideoError(f"pairs must be consecutive, first-last or both, not {pairs!r}")
    if step < 1:
        raise VideoError(f"step must be at least 1, got {step}")
    if max_frames is not None and max_frames < 2:
        raise VideoError(f"max_frames must be at least 2 (a pair of frames), got {max_frames}")
    opts = (options or VideoOptions()).check()
    path = existing_file(path, "video", VideoError)
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise VideoError(f"{path} cannot be opened as a video (not a video, or no decoder)")
    fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
    t0 = time.perf_counter()
    tracker: Tracker | None = None
    frames: list[int] = []
    motions: list[RotationMotion | None] = []
    thumbs: dict[int, np.ndarray] = {}
    first = last = None
    size = centre = None
    stats: dict = {"read": 0, "bad": []}
    bad = stats["bad"]
    f0 = 0.0
    t_track = t_fit = 0.0
    for index, grey in _frames(cap, step, max_frames, stats):
        if size is None:
            size = (grey.shape[1], grey.shape[0])
            centre = (np.array(principal_point, float) if principal_point is not None
                      else np.array([(size[0] - 1) / 2, (size[1] - 1) / 2]))  # fmt: skip
            f0 = float(focal) if focal else float(np.hypot(*size))
            tracker = Tracker(size, opts.tracking)
            first = grey
        elif (grey.shape[1], grey.shape[0]) != size:
            bad.append(index)
            continue
        t1 = time.perf_counter()
        tracker.add(index, grey)
        t_track += time.perf_counter() - t1
        frames.append(index)
        scale = min(1.0, _THUMB_WIDTH / size[0])
        thumbs[index] = cv2.resize(grey, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        last = grey
        if len(frames) > 1:
            t1 = time.perf_counter()
            x1, x2 = tracker.tracks.matches(len(frames) - 2, len(frames) - 1)
            m = None
            if len(x1) >= opts.min_tracks:
                m = fit_rotation(x1, x2, centre, f0, samples=opts.samples, seed=seed)
            motions.append(m)
            t_fit += time.perf_counter() - t1
    cap.release()
    if not frames:
        raise VideoError(f"{path}: no frame could be decoded")
    read = stats["read"]
    if len(frames) < 2:
        raise _too_few(path, read, len(frames), step)
    result = VideoAnalysis(str(path), fps, size, read, bad)
    tracks = tracker.tracks
    bar = progress_bar("video phases") if progress else None
    t1 = time.perf_counter()
    _interpret(result, tracks, motions, centre, f0, focal, cases, seed, opts, bar)
    t_key = time.perf_counter() - t1
    if pairs in ("first-last", "both"):
        x1, x2 = match_features(first, last, method=features)
        entry = {"frames": [frames[0], frames[-1]], "kind_of_pair": "first-last",
                 "matches": len(x1)}  # fmt: skip
        entry.update(_analysed(x1, x2, size, focal, principal_point, cases, seed, opts,
                               FEATURE_MIN_NOISE_PX))  # fmt: skip
        entry.update(_reading(entry.pop("_analysis", None), x1, x2, centre,
                              result.focal["value_px"], len(frames) - 1, size, opts))  # fmt: skip
        result.pairs.append(entry)
    for s in result.segments:  # a thumbnail per phase, with the tracks' flow drawn
        k = frames.index(s["frames"][0])
        k = min(k + (frames.index(s["frames"][1]) - k) // 2, len(frames) - 2)
        x1, x2 = tracks.matches(k, k + 1)
        result.thumbnails[frames[k]] = (thumbs[frames[k]], min(1.0, _THUMB_WIDTH / size[0]), x1, x2)
        s["thumbnail_frame"] = frames[k]
    wall = time.perf_counter() - t0
    result.timing = {
        "wall_s": round(wall, 3),
        "tracking_s": round(t_track, 3),
        "pair_fits_s": round(t_fit, 3),
        "key_pairs_s": round(t_key, 3),
        "frames_per_s": round(len(frames) / wall, 2) if wall else None,
    }
    return result


def _analysed(x1, x2, size, focal, principal_point, cases, seed, opts, floor) -> dict:
    """The papers' analysis of one pair, as the JSON's pair fields."""
    if len(x1) < max(MIN_MATCHES, opts.min_tracks):
        return {"status": "degenerate", "reason": f"only {len(x1)} matches", "selected": None}
    a = analyze(x1, x2, image_size=size, focal=focal, principal_point=principal_point,
                seed=seed, cases=cases, min_noise_px=floor, options=opts.analysis)  # fmt: skip
    d = a.to_dict()
    out = {k: d[k] for k in ("status", "reason", "selected", "parameters", "noise_px")}
    out["_analysis"] = a
    return out


def _floors(px: float, f: float, size) -> dict:
    """The smallest visible rates: ``px`` pixels of image motion per frame, at the centre for
    a pan or tilt, at the border for a roll or a zoom (:mod:`.primitives`)."""
    border = float(np.hypot(*size)) / 2
    return {"pan_deg": np.degrees(px / f), "tilt_deg": np.degrees(px / f),
            "roll_deg": np.degrees(px / border), "zoom": px / border}  # fmt: skip


def _reading(an, x1, x2, centre, f, frames: int, size, opts) -> dict:
    """Primitives and per-frame rates of a pair on its own (the first frame against the last):
    the translation case where its analysis selected an F, else the rotation-and-zoom case."""
    rates: dict = {}
    floors = None
    if an is not None and an.status == "ok" and an.selected.kind == "F":
        F = an.matrix_px()
        u1, u2 = an.undistort_px(x1, 1), an.undistort_px(x2, 2)
        inl = np.abs(_sampson_px(F, u1, u2)) <= 3 * max(an.sigma * an.coordinates.scale, 1e-3)
        t = fit_translation(u1[inl], u2[inl], centre, f, F)
        if t is not None:
            rates["translation_direction"] = {"value": [round(float(v), 5) for v in t.C],
                                              "std": [round(float(v), 5) for v in
                                                      np.sqrt(np.diag(t.cov_C))]}  # fmt: skip
            rho, srho = t.rho, np.sqrt(np.diag(t.cov_rho))
    if not rates:
        m = fit_rotation(x1, x2, centre, f, samples=opts.samples) if len(x1) >= 4 else None
        if m is None:
            return {"primitives": [], "rates": {}}
        rho, srho = m.rho, m.std[:3]
        floors = _floors(opts.significance * m.sigma / frames, f, size)
        s = m.s ** (1 / frames)
        rates["zoom"] = _rate(s, s * m.std[3] / frames, 8)
    for i, key in zip((1, 0, 2), ("pan_deg", "tilt_deg", "roll_deg")):
        rates[key] = _rate(np.degrees(rho[i]) / frames, np.degrees(srho[i]) / frames)
    return {"primitives": name_primitives(rates, opts.significance, floors), "rates": rates}


def _keyframes(tracks: Tracks, a: int, b: int, share: float) -> list[int]:
    """Key frames (positions) from ``a`` to ``b``: each as far from the previous as keeps
    ``share`` of its tracks."""
    keys = [a]
    while keys[-1] < b:
        k = keys[-1]
        n = len(tracks.ids[k])
        j = k + 1
        while j < b and tracks.shared(k, j + 1) >= share * n:
            j += 1
        keys.append(j)
    return keys


def _sampson_px(F: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    p1, p2 = np.c_[x1, np.ones(len(x1))], np.c_[x2, np.ones(len(x2))]
    l2, l1 = p1 @ F.T, p2 @ F
    num = np.einsum("ij,ij->i", p2, l2)
    return num / np.sqrt(l2[:, 0] ** 2 + l2[:, 1] ** 2 + l1[:, 0] ** 2 + l1[:, 1] ** 2)


def _interpret(result, tracks, motions, centre, f0, focal, cases, seed, opts, bar) -> None:
    """Phases, key pairs, focal, rates and names (steps 3 to 5 of the module docstring)."""
    frames = tracks.frames
    half_diag = float(np.hypot(*result.size)) / 2
    n = len(motions)
    logs = np.array([np.log(m.s) if m else 0.0 for m in motions])
    zoom_at = np.concatenate([[0.0], np.cumsum(logs)])  # log focal ratio to frame 0
    # the image motion of each pair, in px at the border: shift x, shift y, turn, scale
    y = np.zeros((n, 4))
    sd = np.ones((n, 4))
    for k, m in enumerate(motions):
        if m is not None:
            y[k] = [f0 * m.rho[1], f0 * m.rho[0], half_diag * m.rho[2], half_diag * np.log(m.s)]
            sd[k] = m.std[[1, 0, 2, 3]] * [f0, f0, half_diag, half_diag]
    runs, k = [], 0  # runs of fitted pairs, cut by the pairs that could not be fitted
    while k < n:
        j = k
        while j < n and (motions[j] is None) == (motions[k] is None):
            j += 1
        runs.append((k, j, motions[k] is not None))
        k = j
    phases = []
    for a, b, fitted in runs:
        if not fitted:
            phases.append((a, b, False))
            continue
        phases += [(a + p, a + q, True) for p, q in change_points(y[a:b], sd[a:b])]
    # key pairs: the papers' analysis over the longest baselines the tracks allow
    keyed = []
    for i, (a, b, fitted) in enumerate(phases):
        keys = _keyframes(tracks, a, b, opts.key_shared) if fitted else []
        entries = []
        for ka, kb in zip(keys, keys[1:]):
            x1, x2 = tracks.matches(ka, kb)
            e = {"frames": [frames[ka], frames[kb]], "kind_of_pair": "key", "matches": len(x1)}
            e.update(_analysed(x1, x2, result.size, focal, centre, cases, seed, opts,
                               DEFAULT_MIN_NOISE_PX))  # fmt: skip
            e["_x"] = (x1, x2, ka, kb)
            entries.append(e)
        keyed.append(entries)
        if bar:
            bar(i + 1, len(phases))
    # the focal: from the rotation phases' key pairs, carried to frame 0 by the zoom ratios
    est = []
    for entries in keyed:
        for e in entries:
            a_ = e.get("_analysis")
            if a_ is None or a_.selected is None or a_.selected.kind != "H" or focal:
                continue
            x1, x2, ka, kb = e["_x"]
            m = fit_rotation(x1, x2, centre, f0, estimate_focal=True, samples=opts.samples,
                             seed=seed)  # fmt: skip
            if m is None or not np.isfinite(m.focal_std or np.inf):
                continue
            e["focal_px"] = _rate(m.focal, m.focal_std, 2)
            if m.focal_std < opts.focal_rel_std * m.focal:
                est.append((np.log(m.focal) - zoom_at[ka], m.focal_std / m.focal))
    if focal:
        f_ref, f_rel, source = np.log(focal), 0.0, "given"
    elif est:
        v, s = np.array(est).T
        w = 1 / s**2
        f_ref, f_rel, source = (w * v).sum() / w.sum(), 1 / np.sqrt(w.sum()), "estimated"
    else:
        f_ref, f_rel, source = np.log(f0), None, "assumed (the image diagonal): angles uncertain"
    result.focal = {"value_px": round(float(np.exp(f_ref)), 2),
                    "std_px": None if f_rel is None else round(float(np.exp(f_ref) * f_rel), 2),
                    "source": source, "at_frame": frames[0]}  # fmt: skip
    rel = 0.0 if f_rel is None else f_rel
    # rates per pair (rotation reading) at the focal of its frame
    per_pair = []
    for k, m in enumerate(motions):
        if m is None:
            per_pair.append(None)
            continue
        f = np.exp(f_ref + zoom_at[k])
        c = f0 / f  # the shift measured is f0 * rho at the working focal
        pan, tilt, roll = np.degrees(m.rho[[1, 0, 2]]) * [c, c, 1]
        sp, st, sr = np.degrees(m.std[[1, 0, 2]]) * [c, c, 1]
        per_pair.append({
            "pan_deg": (pan, float(np.hypot(sp, pan * rel))),
            "tilt_deg": (tilt, float(np.hypot(st, tilt * rel))),
            "roll_deg": (roll, sr),
            "log_zoom": (np.log(m.s), m.std[3]),
        })  # fmt: skip

    def focal_at(k):
        return float(np.exp(f_ref + zoom_at[k]))

    done = []  # (a, b, fitted, entries, seg, pair entries); same-named neighbours merged
    for (a, b, fitted), entries in zip(phases, keyed):
        seg, rows = _phase(result, tracks, motions, per_pair, a, b, fitted, entries, centre,
                           focal_at, rel, opts)  # fmt: skip
        if done and fitted and done[-1][2] and done[-1][4]["primitives"] == seg["primitives"]:
            a0, _, _, e0, _, _ = done.pop()
            a, entries = a0, e0 + entries
            seg, rows = _phase(result, tracks, motions, per_pair, a, b, fitted, entries, centre,
                               focal_at, rel, opts)  # fmt: skip
        done.append((a, b, fitted, entries, seg, rows))
    result.segments = [d[4] for d in done]
    result.pairs = [r for d in done for r in d[5]]
    for p in result.pairs:
        p.pop("_analysis", None)
        p.pop("_x", None)
    result.pairs.sort(key=lambda p: (p["frames"][0], p["kind_of_pair"] != "consecutive"))


def _phase(result, tracks, motions, per_pair, a, b, fitted, entries, centre, focal_at, rel, opts):
    """One phase: its model (turn or move), rates, totals and names, and its pairs' entries."""
    frames = tracks.frames
    fps = result.fps
    times = [round(frames[a] / fps, 3), round(frames[b] / fps, 3)] if fps else None
    seg = {"frames": [frames[a], frames[b]], "pairs": b - a, "time_s": times}
    rows = []
    if not fitted:
        seg.update(primitives=[], rates={}, totals={}, model=None, form=None, case=None,
                   description="too few tracks", words="not enough tracks to say")  # fmt: skip
        for k in range(a, b):
            rows.append({"frames": [frames[k], frames[k + 1]], "kind_of_pair": "consecutive",
                         "matches": 0, "status": "degenerate", "reason": "too few tracks",
                         "primitives": [], "rates": {}})  # fmt: skip
        return seg, rows
    moving = []  # the key pairs whose analysis found parallax: the camera moved
    for e in entries:
        an = e.get("_analysis")
        if an is not None and an.status == "ok" and an.selected.kind == "F":
            x1, x2, ka, kb = e["_x"]
            F = an.matrix_px()
            u1, u2 = an.undistort_px(x1, 1), an.undistort_px(x2, 2)
            d = np.abs(_sampson_px(F, u1, u2))
            inl = d <= 3 * max(an.sigma * an.coordinates.scale, 1e-3)
            t = fit_translation(u1[inl], u2[inl], centre, focal_at(ka), F)
            if t is not None:
                moving.append((t, kb - ka))
    n = b - a
    key_frames = sum(e["_x"][3] - e["_x"][2] for e in entries) or 1
    translating = sum(bl for _, bl in moving) > key_frames / 2
    rates, totals = {}, {}
    names = ("pan_deg", "tilt_deg", "roll_deg")
    if translating:
        # the direction: inverse-covariance mean of the key pairs' directions
        infos = [np.linalg.pinv(t.cov_C) for t, _ in moving]
        W = sum(infos)
        C = np.linalg.pinv(W) @ sum(i @ t.C for i, (t, _) in zip(infos, moving))
        C /= np.linalg.norm(C)
        sC = np.sqrt(np.maximum(np.diag(np.linalg.pinv(W)), 0))
        rates["translation_direction"] = {"value": [round(float(v), 5) for v in C],
                                          "std": [round(float(v), 5) for v in sC]}  # fmt: skip
        moved = sum(bl for _, bl in moving)
        rho = np.degrees(sum(t.rho for t, _ in moving))
        srho = np.degrees(np.sqrt(sum(np.diag(t.cov_rho) for t, _ in moving)))
        for i, key in zip((1, 0, 2), names):
            rates[key] = _rate(rho[i] / moved, srho[i] / moved)
            totals[key] = _rate(rho[i] * n / moved, srho[i] * n / moved)
        model = "rotation and translation (p3g1f2s1c1, R4, T2)"
    else:
        # two measures of the phase's totals: the sum of its consecutive pairs, and the chain
        # of its key pairs (long baselines, less drift); the key pairs' is reported, and the
        # gap between the two is the systematic error added to its standard error
        pp = [per_pair[k] for k in range(a, b) if per_pair[k]]
        keyrot = []
        for e in entries:
            x1, x2, ka, kb = e["_x"]
            m = fit_rotation(x1, x2, centre, focal_at(ka), samples=opts.samples)
            if m is None:
                keyrot = None
                break
            keyrot.append(m)
        cons = {}
        for key in (*names, "log_zoom"):
            cons[key] = combine([p[key][0] for p in pp], [p[key][1] for p in pp])[:2]
        for i, key in zip((1, 0, 2, 3), (*names, "log_zoom")):
            tot, se = cons[key]
            if keyrot:
                if i < 3:
                    kt = sum(np.degrees(m.rho[i]) for m in keyrot)
                    ks = np.sqrt(sum(np.degrees(m.std[i]) ** 2 for m in keyrot))
                    if i < 2:
                        ks = float(np.hypot(ks, kt * rel))
                else:
                    kt = sum(np.log(m.s) for m in keyrot)
                    ks = np.sqrt(sum(m.std[3] ** 2 for m in keyrot))
                tot, se = kt, float(np.hypot(ks, kt - tot))
            if key == "log_zoom":
                rates["zoom"] = _rate(np.exp(tot / n), np.exp(tot / n) * se / n, 8)
                totals["zoom"] = _rate(np.exp(tot), np.exp(tot) * se)
            else:
                rates[key] = _rate(tot / n, se / n)
                totals[key] = _rate(tot, se)
        model = "rotation and zoom (p3g1f3s1c1, R4, T1)"
    noise = float(np.median([motions[k].sigma for k in range(a, b)]))
    floors = _floors(opts.significance * noise / n, focal_at(a), result.size)
    prims = name_primitives(rates, opts.significance, floors)
    key = next((e for e in entries if e.get("selected")), None)
    form = key["selected"]["form"] if key else None
    case = (key.get("parameters") or {}).get("case") if key else None
    desc = catalog.form(form).description if form else "no form selected"
    seg.update(primitives=prims, rates=rates, totals=totals, model=model, form=form, case=case,
               description=desc, words=_words(prims, rates, totals))  # fmt: skip
    for k in range(a, b):
        m, p = motions[k], per_pair[k]
        entry = {"frames": [frames[k], frames[k + 1]], "kind_of_pair": "consecutive",
                 "matches": int(m.inliers.size), "inliers": int(m.inliers.sum()),
                 "noise_px": round(m.sigma, 4), "status": "ok", "primitives": prims}  # fmt: skip
        r = {key: _rate(*p[key]) for key in names}
        r["zoom"] = _rate(np.exp(p["log_zoom"][0]), np.exp(p["log_zoom"][0]) * p["log_zoom"][1], 8)
        if translating:
            r = {"translation_direction": rates["translation_direction"],
                 **{key: rates[key] for key in names}}  # fmt: skip
            entry["rates_from"] = "the phase's key pairs (a translation shows over many frames)"
        entry["rates"] = r
        rows.append(entry)
    for e in entries:
        rows.append({**e, "primitives": prims, "rates": rates, "rates_from": "the phase"})
    return seg, rows


_WORDS = {"pan_deg": ("pan", "right", "left", "deg"), "tilt_deg": ("tilt", "up", "down", "deg"),
          "roll_deg": ("roll", "clockwise", "counter-clockwise", "deg")}  # fmt: skip


def _words(prims: list[str], rates: dict, totals: dict) -> str:
    if prims == ["static"]:
        return "static"
    out = []
    for key, (noun, pos, neg, unit) in _WORDS.items():
        if any(p.startswith(noun) for p in prims):
            v, t = rates[key]["value"], totals[key]["value"]
            out.append(f"{noun} {pos if v > 0 else neg} {abs(v):.3g} {unit}/frame "
                       f"({abs(t):.3g} {unit} in all)")  # fmt: skip
    if any(p.startswith("zoom") for p in prims):
        v, t = rates["zoom"]["value"], totals["zoom"]["value"]
        out.append(f"zoom {'in' if v > 1 else 'out'} {100 * abs(v - 1):.3g} %/frame "
                   f"(x{t:.3g} in all)")  # fmt: skip
    moves = [p for p in prims if p.split("-")[0] in ("dolly", "truck", "pedestal")]
    if moves:
        c = rates["translation_direction"]["value"]
        out.append(" and ".join(m.replace("-", " ") for m in moves)
                   + f" (direction {c[0]:+.2f}, {c[1]:+.2f}, {c[2]:+.2f})")  # fmt: skip
    return ", with ".join(out)
