"""Video in: the case of every frame pair, and the motion phases of the sequence.

Frames are decoded with OpenCV, features detected once per kept frame, and pairs analysed
(consecutive frames, the first against the last, or both, as the papers do). Consecutive pairs
with the same selected form make a *segment*: a motion phase ("frames 0-40: rotation about the
optical axis; 40-90: zoom"). A frame that does not decode, or a pair with too few matches, is
recorded with its reason; the sequence goes on.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import catalog
from .analysis import FEATURE_MIN_NOISE_PX, MIN_MATCHES, analyze
from .errors import TooFewFramesError, VideoError
from .io.files import existing_file
from .progress import progress_bar

__all__ = ["VideoError", "TooFewFramesError", "VideoAnalysis", "analyze_video"]


@dataclass
class VideoAnalysis:
    path: str
    fps: float
    size: tuple[int, int]
    frames_read: int
    bad_frames: list[int]
    pairs: list[dict] = field(default_factory=list)
    timing: dict = field(default_factory=dict)

    @property
    def segments(self) -> list[dict]:
        """Runs of consecutive pairs that the same form explains (first-last pairs excluded).

        A pair continues the current segment when it selects the segment's form, or a form of
        the same motion that differs only in the order of the rotation model.
        """
        out: list[dict] = []
        for p in self.pairs:
            if p.get("kind_of_pair") != "consecutive":
                continue
            form = p["selected"]["form"] if p["selected"] else None
            if out and out[-1]["frames"][1] == p["frames"][0] and _explains(out[-1]["form"], p):
                out[-1]["frames"][1] = p["frames"][1]
                out[-1]["pairs"] += 1
                continue
            desc = catalog.form(form).description if form else p.get("reason") or p["status"]
            out.append({"frames": list(p["frames"]), "form": form, "pairs": 1, "description": desc})
        for s in out:
            s["time_s"] = [round(f / self.fps, 3) for f in s["frames"]] if self.fps else None
        return out

    def summary(self) -> str:
        return "; ".join(
            f"frames {s['frames'][0]}-{s['frames'][1]}: {s['form'] or '-'} ({s['description']})"
            for s in self.segments
        )

    def to_dict(self) -> dict:
        return {
            "video": {"path": self.path, "fps": self.fps, "size": list(self.size),
                      "frames_read": self.frames_read, "bad_frames": self.bad_frames},
            "pairs": self.pairs,
            "segments": self.segments,
            "timing": self.timing,
        }  # fmt: skip


def _motion(form: str | None) -> str | None:
    """A form's description without the order of the rotation model: a 2-degree turn selects
    the exact or the first-order rotation about the same axis by a hair, the motion is one."""
    if form is None:
        return None
    d = catalog.form(form).description
    for w in ("first-order ", "second-order "):
        d = d.replace(w, "")
    return d


def _explains(form: str | None, pair: dict) -> bool:
    sel = pair["selected"]
    if form is None or sel is None:
        return form is None and sel is None
    return sel["form"] == form or _motion(sel["form"]) == _motion(form)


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
) -> VideoAnalysis:
    """Analyse the frame pairs of a video (see the module docstring)."""
    import cv2

    from .io.images import match_descriptors

    if pairs not in ("consecutive", "first-last", "both"):
        raise VideoError(f"pairs must be consecutive, first-last or both, not {pairs!r}")
    if step < 1:
        raise VideoError(f"step must be at least 1, got {step}")
    if max_frames is not None and max_frames < 2:
        raise VideoError(f"max_frames must be at least 2 (a pair of frames), got {max_frames}")
    path = existing_file(path, "video", VideoError)
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise VideoError(f"{path} cannot be opened as a video (not a video, or no decoder)")
    fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
    det = cv2.SIFT_create(nfeatures=4000) if features == "sift" else cv2.ORB_create(4000)
    t0 = time.perf_counter()
    bar = progress_bar("video pairs") if progress else None
    kept: list[tuple[int, tuple, np.ndarray | None]] = []  # (index, keypoints, descriptors)
    bad, size, index, t_feat, read = [], None, -1, 0.0, 0
    while max_frames is None or len(kept) < max_frames:
        ok, frame = cap.read()
        index += 1
        if not ok:
            # end of the stream, or a frame that does not decode: try to go past it
            total = cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0
            if index < total - 1:
                bad.append(index)
                continue
            break
        read += 1
        if index % step:
            continue
        grey = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY) if frame.ndim == 3 else frame
        if size is None:
            size = (grey.shape[1], grey.shape[0])
        elif (grey.shape[1], grey.shape[0]) != size:
            bad.append(index)
            continue
        t1 = time.perf_counter()
        kp, des = det.detectAndCompute(grey, None)
        t_feat += time.perf_counter() - t1
        kept.append((index, tuple(k.pt for k in kp), des))
    cap.release()
    if not kept:
        raise VideoError(f"{path}: no frame could be decoded")
    if len(kept) < 2:
        if read >= 2 and step > 1:  # the step left one frame
            raise TooFewFramesError(
                f"{path}: step {step} keeps only 1 of the {read} frames read, and a pair needs "
                "2: give a smaller step"
            )
        if read >= 2:
            raise TooFewFramesError(
                f"{path}: only 1 of the {read} frames read has the first frame's size, and a "
                "pair needs 2 of the same size"
            )
        raise TooFewFramesError(
            f"{path}: only {read} frame could be read, and a pair needs 2: give a video of at "
            "least two frames (for two still images use `motionforms analyze IMAGE1 IMAGE2`)"
        )
    todo = []
    if pairs in ("consecutive", "both"):
        todo += [(kept[i], kept[i + 1], "consecutive") for i in range(len(kept) - 1)]
    if pairs in ("first-last", "both") and len(kept) > 1:
        todo.append((kept[0], kept[-1], "first-last"))
    result = VideoAnalysis(str(path), fps, size, read, bad)
    t_match = t_an = 0.0
    for n, ((i, kp1, d1), (j, kp2, d2), kind) in enumerate(todo):
        t1 = time.perf_counter()
        x1, x2 = match_descriptors(kp1, d1, kp2, d2, features)
        t2 = time.perf_counter()
        t_match += t2 - t1
        entry = {"frames": [i, j], "kind_of_pair": kind, "matches": len(x1),
                 "time_s": [round(i / fps, 3), round(j / fps, 3)] if fps else None}  # fmt: skip
        if len(x1) < MIN_MATCHES:
            entry.update(status="degenerate", reason=f"only {len(x1)} matches", selected=None)
        else:
            a = analyze(x1, x2, image_size=size, focal=focal, principal_point=principal_point,
                        seed=seed, cases=cases, min_noise_px=FEATURE_MIN_NOISE_PX)  # fmt: skip
            d = a.to_dict()
            entry.update(status=d["status"], reason=d["reason"], selected=d["selected"],
                         parameters=d["parameters"], noise_px=d["noise_px"],
                         ranking=d["ranking"])  # fmt: skip
        t_an += time.perf_counter() - t2
        result.pairs.append(entry)
        if bar:
            bar(n + 1, len(todo))
    wall = time.perf_counter() - t0
    result.timing = {
        "wall_s": round(wall, 3),
        "features_s": round(t_feat, 3),
        "matching_s": round(t_match, 3),
        "analysis_s": round(t_an, 3),
        "frames_per_s": round(len(kept) / wall, 2) if wall else None,
        "frames_per_s_without_features": round(len(kept) / max(t_match + t_an, 1e-9), 2),
    }
    return result
