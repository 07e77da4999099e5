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

import math
import queue
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis import FEATURE_MIN_NOISE_PX, SharedLens, far_outside, known_lens
from ..errors import InvalidInputError, LimitExceededError, TooFewFramesError, VideoError
from ..estimation.coordinates import Coordinates
from ..estimation.distortion import undistort
from ..io.files import existing_file, shown
from ..options import VideoOptions, real_number, whole_number
from ..progress import progress_bar
from .motion import RotationMotion, fit_rotation
from .primitives import PRIMITIVES
from .sequence import Sequence, analysed, reading
from .tracking import Frames, Tracker, Tracks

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
    #: the lens every track was undistorted by: given (``lens=``) or found by the clip's turns
    #: (``source``); None: none, each key pair tested for its own
    lens: dict | None = None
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
            "lens": self.lens,
            "pairs": self.pairs,
            "segments": self.segments,
            "timing": self.timing,
        }  # fmt: skip


def _frames(cap, step: int, max_frames: int | None, stats: dict, max_bad: int):
    """(index, grey) of the kept frames; ``stats`` counts the frames read and lists those
    that did not decode."""
    import cv2

    index, kept = -1, 0
    failed: list[int] = []  # the unreadable frames since the last one read
    total = cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0
    while max_frames is None or kept < max_frames:
        ok, frame = cap.read()
        index += 1
        if not ok:
            # end of the stream, or a frame that does not decode: try to go past it, but not
            # past max_bad in a row (a header may claim billions of frames; those past the
            # last one read are the stream's end, not bad frames)
            failed.append(index)
            if index < total - 1 and len(failed) <= max_bad:
                continue
            break
        stats["bad"].extend(failed)
        failed.clear()
        stats["read"] += 1
        if index % step:
            continue
        kept += 1
        yield index, (cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY) if frame.ndim == 3 else frame)


class _TrackingThread(threading.Thread):
    """Decodes the kept frames and tracks them; :meth:`items` yields, in order, each frame
    with the matches of its pair with the previous one (``None`` for the first), and raises
    here what went wrong there."""

    _END = object()

    #: Decoded frames waiting for the fits: at most 16, and at most 256 MB of them.
    QUEUE_BYTES = 256 << 20

    def __init__(self, cap, step, max_frames, stats, opts, frame_pixels: int = 0):
        super().__init__(daemon=True)
        self.args, self.opts = (cap, step, max_frames, stats, opts.max_unreadable), opts
        waiting = max(2, min(16, self.QUEUE_BYTES // max(1, frame_pixels)))
        self.queue: queue.Queue = queue.Queue(maxsize=waiting)
        self.tracker: Tracker | None = None
        self.frames = (Frames(opts.frame_quality, int(opts.frame_memory_mb * (1 << 20)))
                       if opts.remeasure else None)  # fmt: skip
        self.seconds = 0.0

    def run(self) -> None:
        try:
            size = None
            stats = self.args[3]
            for index, grey in _frames(*self.args):
                if size is None:
                    size = (grey.shape[1], grey.shape[0])
                    self.tracker = Tracker(size, self.opts.tracking)
                elif (grey.shape[1], grey.shape[0]) != size:
                    stats["bad"].append(index)
                    continue
                t1 = time.perf_counter()
                self.tracker.add(index, grey)
                if self.frames is not None:
                    self.frames.add(index, grey)
                t = self.tracker.tracks
                pair = (
                    t.matches(len(t.frames) - 2, len(t.frames) - 1)
                    if len(t.frames) > 1
                    else (None, None)
                )
                self.seconds += time.perf_counter() - t1
                self.queue.put((index, grey, *pair))
            self.queue.put(self._END)
        except BaseException as e:  # noqa: BLE001 - re-raised in the caller's thread
            self.queue.put(e)

    def items(self):
        while True:
            item = self.queue.get()
            if item is self._END:
                return
            if isinstance(item, BaseException):
                raise item
            yield item


def _check_arguments(pairs, step, max_frames, focal, principal_point, features, seed) -> None:
    """The video analysis's arguments, each checked before the video is opened."""

    def integer(v) -> bool:
        return whole_number(v) is not None

    def finite(v) -> bool:
        return real_number(v) is not None

    if not isinstance(pairs, str) or pairs not in ("consecutive", "first-last", "both"):
        raise VideoError(f"pairs must be consecutive, first-last or both, not {pairs!r}")
    if not integer(step) or step < 1:
        raise VideoError(f"step must be an integer of at least 1, got {step!r}")
    if max_frames is not None and (not integer(max_frames) or max_frames < 2):
        raise VideoError(
            f"max_frames must be an integer of at least 2 (a pair of frames), got {max_frames!r}"
        )
    if focal is not None and (not finite(focal) or focal <= 0):
        raise VideoError(f"focal must be a positive number of pixels, got {focal!r}")
    if principal_point is not None:
        pp = np.asarray(principal_point, dtype=object).ravel()
        if pp.size != 2 or not all(finite(v) for v in pp):
            raise VideoError(f"principal_point must be two finite pixels (cx, cy), got "
                             f"{principal_point!r}")  # fmt: skip
    if not isinstance(features, str) or features not in ("sift", "orb"):
        raise VideoError(f"features must be 'sift' or 'orb', not {features!r}")
    if not integer(seed) or seed < 0:
        raise VideoError(f"seed must be a non-negative integer, got {seed!r}")


def _clip_lens(lens, size, centre, opts: VideoOptions) -> tuple[SharedLens, dict]:
    """The clip's known lens (a number or a SharedLens) and its JSON, in analyze's bounds."""
    if not isinstance(lens, SharedLens):
        lens = SharedLens(float(real_number(lens)), 0.0, True)
    try:
        known_lens(lens, Coordinates.for_image(size, None, tuple(centre)), size,
                    opts.analysis.lens)  # fmt: skip
    except InvalidInputError as e:
        raise VideoError(str(e)) from None
    return lens, {**lens.to_dict(), "source": "given"}


def _rotations_lens(readings: list) -> tuple[SharedLens, dict] | None:
    """The camera's lens where the clip's turns show it: the division models that the key
    pairs of phases read as turning (and zooming), not moving, adopted with a homography (no
    parallax to trade with a lens, which an H cannot absorb), combined by their standard
    errors; None where none did. Not a lens of a moving phase's pairs: a translation's radial
    parallax and a radial lens trade for each other (a dolly's key pairs "find" -1.4e-6 where
    the lens is -5e-7, and its short baselines, homographies, lenses where there is none)."""
    lams, stds, pairs = [], [], []
    for e in (e for r in readings if not r.moved for e in r.keys):
        an = e.get("_analysis")
        d = (an.distortion or {}) if an is not None else {}
        std = d.get("lambda_per_px2_std")
        if (an is None or an.selected is None or an.selected.kind != "H" or not d.get("adopted")
                or std is None or not (np.isfinite(std) and std > 0)):  # fmt: skip
            continue
        lams.append(d["lambda_per_px2"])
        stds.append(std)
        pairs.append(e["frames"])
    if not lams:
        return None
    w = 1 / np.square(stds)
    lam = float(np.sum(w * np.asarray(lams)) / w.sum())
    std = float(1 / np.sqrt(w.sum()))
    lens = SharedLens(lam, std, True)
    return lens, {**lens.to_dict(), "source": "rotations", "pairs": pairs}


def _undistorted_tracks(tracks: Tracks, centre, lam_px2: float) -> Tracks:
    """The tracks with every position undistorted by the division model about ``centre``."""
    c = np.asarray(centre, float)
    xy = [c + undistort(x - c, lam_px2) for x in tracks.xy]
    return Tracks(list(tracks.frames), list(tracks.ids), xy)


def _rotations(tracks: Tracks, centre, f0: float, seed: int, opts: VideoOptions) -> list:
    """Each consecutive pair's rotation fit (as the streaming loop makes them) on ``tracks``."""
    motions: list[RotationMotion | None] = []
    for k in range(len(tracks.frames) - 1):
        x1, x2 = tracks.matches(k, k + 1)
        m = None
        if len(x1) >= opts.min_tracks:
            m = fit_rotation(x1, x2, centre, f0, samples=opts.samples, seed=seed,
                             prior=motions[-1] if motions else None)  # fmt: skip
        motions.append(m)
    return motions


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
    lens=None,
    options: VideoOptions | None = None,
) -> VideoAnalysis:
    """Name and measure the camera's moves in a video (see the module docstring).

    ``pairs="first-last"`` or ``"both"`` adds the first frame against the last, matched by
    ``features`` (SIFT or ORB: the tracks rarely last that long). ``focal`` (px) and
    ``principal_point`` are the camera's if known; by default the principal point is the image
    centre and the focal is estimated where the video shows it (a pan or tilt over a few
    degrees), else assumed (the image diagonal) and said so in :attr:`VideoAnalysis.focal`.

    ``lens``: the camera's known lens (a division model's lambda per px^2 about the principal
    point, or a :class:`~motionforms.analysis.SharedLens`), which undistorts every track
    before anything is fitted (the pairs' rotations, the key pairs, the focal); the key pairs
    then test for none and are not measured again on the (distorted) frames. None (default):
    each key pair tests for a lens of its own, and where those that read as homographies (the
    camera's turns and zooms) adopt one, the whole clip is read again through their combined
    lens (``VideoOptions.clip_lens``); a lens adopted with an F is not used (a translation's
    radial parallax and a radial lens trade for each other). :attr:`VideoAnalysis.lens` holds
    the lens used and where it came from.
    """
    import cv2

    from ..io.images import match_features

    _check_arguments(pairs, step, max_frames, focal, principal_point, features, seed)
    for name, v in (("cases", cases), ("progress", progress)):
        if not isinstance(v, (bool, np.bool_)):
            raise VideoError(f"{name} must be True or False, got {v!r}")
    if options is not None and not isinstance(options, VideoOptions):
        raise VideoError(f"options must be a VideoOptions, got {type(options).__name__}")
    opts = (options or VideoOptions()).check()
    if lens is not None and not isinstance(lens, SharedLens) and real_number(lens) is None:
        raise VideoError(
            f"lens must be None, a division model's lambda per px^2 or a SharedLens, got {lens!r}"
        )
    path = existing_file(path, "video", VideoError)
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise VideoError(f"{shown(path)} cannot be opened as a video (not a video, or no decoder)")
    w, h = (cap.get(p) for p in (cv2.CAP_PROP_FRAME_WIDTH, cv2.CAP_PROP_FRAME_HEIGHT))
    w, h = (int(v) if math.isfinite(v) and v > 0 else 0 for v in (w, h))  # 0: not said
    if w * h > opts.analysis.limits.max_pixels:
        cap.release()
        raise LimitExceededError(
            f"{shown(path)} has frames of {w} x {h} pixels, over the limit of "
            f"{opts.analysis.limits.max_pixels}: raise it with VideoOptions(analysis="
            "AnalyzeOptions(limits=LimitOptions(max_pixels=...))), or --max-pixels"
        )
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
    t_fit = 0.0
    # decoding and tracking (OpenCV, which releases the GIL) in a thread, the pairs' fits
    # (numpy) here: the two cores work at once; the order, hence the result, is the same
    if principal_point is not None and w > 0 and h > 0:  # 0: a container that does not say
        cx, cy = (float(v) for v in np.ravel(principal_point))
        if far_outside((cx, cy), w, h):
            cap.release()
            raise VideoError(
                f"principal_point ({cx:g}, {cy:g}) lies more than an image size outside the "
                f"{w} x {h} frames: give it in pixels of the frame"
            )
    track = _TrackingThread(cap, step, max_frames, stats, opts, w * h)
    track.start()
    for index, grey, x1, x2 in track.items():
        if size is None:
            size = (grey.shape[1], grey.shape[0])
            centre = (np.array(principal_point, float) if principal_point is not None
                      else np.array([(size[0] - 1) / 2, (size[1] - 1) / 2]))  # fmt: skip
            f0 = float(focal) if focal else float(np.hypot(*size))
            first = grey
        frames.append(index)
        thumb = min(1.0, _THUMB_WIDTH / size[0])
        thumbs[index] = cv2.resize(grey, None, fx=thumb, fy=thumb, interpolation=cv2.INTER_AREA)
        last = grey
        if x1 is not None:
            t1 = time.perf_counter()
            m = None
            if len(x1) >= opts.min_tracks:
                prior = motions[-1] if motions else None
                m = fit_rotation(x1, x2, centre, f0, samples=opts.samples, seed=seed,
                                 prior=prior)  # fmt: skip
            motions.append(m)
            t_fit += time.perf_counter() - t1
    track.join()
    tracker, t_track = track.tracker, track.seconds
    cap.release()
    if not frames:
        raise VideoError(f"{path}: no frame could be decoded")
    read = stats["read"]
    if len(frames) < 2:
        raise _too_few(path, read, len(frames), step)
    result = VideoAnalysis(str(path), fps, size, read, bad)
    tracks = raw_tracks = tracker.tracks
    kept_frames = track.frames
    t_lens = 0.0
    clip_lens = None
    if lens is not None:
        t2 = time.perf_counter()
        clip_lens, result.lens = _clip_lens(lens, size, centre, opts)
        if clip_lens.lambda_per_px2 != 0:
            tracks = _undistorted_tracks(tracks, centre, clip_lens.lambda_per_px2)
            motions = _rotations(tracks, centre, f0, seed, opts)
            kept_frames = None  # the frames are distorted: nothing is measured again on them
        t_lens = time.perf_counter() - t2
    bar = progress_bar("video phases") if progress else None
    t1 = time.perf_counter()
    seq = Sequence(size, fps, tracks, motions, centre, f0, focal, cases, seed, opts, bar,
                   frames=kept_frames, lens_tests=clip_lens is None)  # fmt: skip
    readings = seq.phases()
    found = _rotations_lens(readings) if clip_lens is None and opts.clip_lens else None
    if found is not None:  # the camera's lens, from its turns: the whole clip read through it
        t2 = time.perf_counter()
        clip_lens, result.lens = found
        tracks = _undistorted_tracks(raw_tracks, centre, clip_lens.lambda_per_px2)
        motions = _rotations(tracks, centre, f0, seed, opts)
        seq = Sequence(size, fps, tracks, motions, centre, f0, focal, cases, seed, opts, bar,
                       frames=None, lens_tests=False)  # fmt: skip
        readings = seq.phases()
        t_lens += time.perf_counter() - t2
    result.focal = seq.focal_info
    result.segments = [r.segment for r in readings]
    result.pairs = [row for r in readings for row in r.rows]
    for p in result.pairs:
        for k in ("_analysis", "_x", "_moving", "_moving_of", "_moving_f", "_cases"):
            p.pop(k, None)
    result.pairs.sort(key=lambda p: (p["frames"][0], p["kind_of_pair"] != "consecutive"))
    t_key = time.perf_counter() - t1
    if pairs in ("first-last", "both"):
        x1, x2 = match_features(first, last, method=features)
        entry = {"frames": [frames[0], frames[-1]], "kind_of_pair": "first-last",
                 "matches": len(x1)}  # fmt: skip
        entry.update(analysed(x1, x2, size, focal, centre, cases, seed, opts,
                              FEATURE_MIN_NOISE_PX, lens=clip_lens))  # fmt: skip
        entry.update(reading(entry.pop("_analysis", None), x1, x2, centre,
                             result.focal["value_px"], len(frames) - 1, size, opts))  # fmt: skip
        result.pairs.append(entry)
    for s in result.segments:  # a thumbnail per phase, with the tracks' flow drawn
        k = frames.index(s["frames"][0])
        k = min(k + (frames.index(s["frames"][1]) - k) // 2, len(frames) - 2)
        x1, x2 = raw_tracks.matches(k, k + 1)  # drawn on the frames as they are
        result.thumbnails[frames[k]] = (thumbs[frames[k]], thumb, x1, x2)
        s["thumbnail_frame"] = frames[k]
    wall = time.perf_counter() - t0
    result.timing = {
        "wall_s": round(wall, 3),
        "tracking_s": round(t_track, 3),
        "pair_fits_s": round(t_fit, 3),
        "key_pairs_s": round(t_key, 3),
        "lens_s": round(t_lens, 3),
        "frames_per_s": round(len(frames) / wall, 2) if wall else None,
    }
    return result
