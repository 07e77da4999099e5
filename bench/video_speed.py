"""Video speed (issue 12): frames per second of ``analyze_video`` against a plain OpenCV pipeline.

    python bench/video_speed.py [--frames 200] [--clip-frames 120] [--repeat 3] [--json PATH]

Two videos: OpenCV's ``vtest.avi`` (768 x 576, static camera, the first ``--frames`` frames)
and a 640 x 448 clip rendered here (``--clip-frames`` frames, 25 fps, ``mp4v`` in a temporary
``.mp4``): a pan of 0.2 deg/frame over ``BruggeSquareA.jpg``, frame k the photo warped by the
exact homography K R_k K^-1 (f = 560 px, principal point at the centre), so every consecutive
pair is the pure rotation K R(0.2 deg) K^-1.

* ours: ``analyze_video(path, max_frames=N, progress=False)`` with every other argument at its
  default ("everything on": features, matching, every form, the selection, the cases);
* peer: ``cv2.VideoCapture`` decoding, grey, ``cv2.ORB_create(2000)``, ``BFMatcher`` Hamming
  with cross-check, then ``findHomography`` and ``findFundamentalMat`` with ``USAC_MAGSAC``
  (1 px, confidence 0.99) on every consecutive pair.

Frames/s = frames processed / wall time, decoding included. One short untimed call of each
first (numba compiles on first use, or loads its on-disk cache: the process's first 5-frame
call and a second one are reported as ``ours_5_frames_s`` cold / warm), then ``--repeat``
interleaved (ours, peer) runs: medians and the ratio ours / peer fps (above 1: ours faster).
OpenCV's thread count is left at its default (reported as ``cv2_threads``); both sides use it.
The peer's per-stage seconds (decode + grey, ORB, match, USAC) are those of its median run.
Goal (issue 12): ours no slower than the peer, and at least 25 fps.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
from common import code_version, jsonable

REAL = Path("/work/shared/realdata")
VTEST = REAL / "opencv_samples/vtest_static_camera/vtest.avi"
PHOTO = REAL / "cmp_homogr_H/BruggeSquareA.jpg"
GOAL_FPS = 25.0  # the goal: the clip's own frame rate


def render_pan(path: str, n: int, size=(640, 448), f=560.0, deg=0.2, fps=25.0) -> str:
    """Write ``n`` frames of a pan (yaw ``deg`` per frame, centred on the photo) to ``path``."""
    w, h = size
    K = np.array([[f, 0, w / 2], [0, f, h / 2], [0, 0, 1]])
    Ki = np.linalg.inv(K)
    yaws = np.radians(deg * (np.arange(n) - (n - 1) / 2))

    def R(a):
        return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])

    # the reference view's pixels that the frames see, to scale the photo just over them
    corners = np.array([[0, 0, 1], [w, 0, 1], [0, h, 1], [w, h, 1]], float).T
    seen = np.hstack([K @ R(a).T @ Ki @ corners for a in yaws])
    seen = seen[:2] / seen[2] - np.array([[w / 2], [h / 2]])
    photo = cv2.imread(str(PHOTO))
    ph, pw = photo.shape[:2]
    scale = 1.02 * max(2 * np.abs(seen[0]).max() / pw, 2 * np.abs(seen[1]).max() / ph)
    photo = cv2.resize(photo, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    to_ref = np.array([[1, 0, w / 2 - photo.shape[1] / 2], [0, 1, h / 2 - photo.shape[0] / 2],
                       [0, 0, 1]])  # fmt: skip
    out = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"mp4v"), fps, size)
    if not out.isOpened():
        raise SystemExit(f"cv2.VideoWriter cannot write mp4v to {path}")
    for a in yaws:
        out.write(cv2.warpPerspective(photo, K @ R(a) @ Ki @ to_ref, size, flags=cv2.INTER_LINEAR))
    out.release()
    return path


def peer(path: str, n: int | None) -> dict:
    """The plain OpenCV pipeline on the first ``n`` frames: frames, wall and per-stage seconds."""
    orb = cv2.ORB_create(2000)
    bf = cv2.BFMatcher(cv2.NORM_HAMMING, crossCheck=True)
    st = dict.fromkeys(("decode", "orb", "match", "usac"), 0.0)
    t0 = time.perf_counter()
    cap, prev, frames = cv2.VideoCapture(path), None, 0
    while n is None or frames < n:
        t = time.perf_counter()
        ok, img = cap.read()
        if not ok:
            break
        grey = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
        t1 = time.perf_counter()
        kp, des = orb.detectAndCompute(grey, None)
        t2 = time.perf_counter()
        st["decode"], st["orb"], frames = st["decode"] + t1 - t, st["orb"] + t2 - t1, frames + 1
        if prev is not None and des is not None and prev[1] is not None:
            m = bf.match(prev[1], des)
            x1 = np.float64([prev[0][a.queryIdx].pt for a in m]).reshape(-1, 2)
            x2 = np.float64([kp[a.trainIdx].pt for a in m]).reshape(-1, 2)
            t3 = time.perf_counter()
            if len(m) >= 8:
                cv2.findHomography(x1, x2, cv2.USAC_MAGSAC, 1.0)
                cv2.findFundamentalMat(x1, x2, cv2.USAC_MAGSAC, 1.0, 0.99)
            st["match"], st["usac"] = st["match"] + t3 - t2, st["usac"] + time.perf_counter() - t3
        prev = (kp, des)
    cap.release()
    return {"frames": frames, "wall_s": time.perf_counter() - t0, "stages_s": st}


def ours(path: str, n: int | None) -> dict:
    """``analyze_video`` with its defaults; keyword arguments it no longer takes are dropped."""
    from motionforms.video import analyze_video

    kw = {"max_frames": n, "progress": False}
    while True:
        try:
            t0 = time.perf_counter()
            v = analyze_video(path, **kw)
            wall = time.perf_counter() - t0
            break
        except TypeError as e:  # the video module is being rewritten: an argument may be gone
            gone = next((k for k in kw if f"'{k}'" in str(e)), None)
            if gone is None:
                raise
            kw.pop(gone)
    d = v.to_dict()
    frames = d.get("video", {}).get("frames_read") or len(d.get("pairs", [])) + 1
    return {"frames": frames, "wall_s": wall, "timing": d.get("timing"), "kwargs": kw,
            "summary": v.summary() if hasattr(v, "summary") else None}  # fmt: skip


def bench(name: str, path: str, n: int | None, repeat: int) -> dict:
    cap = cv2.VideoCapture(path)
    prop = [cap.get(p) for p in (cv2.CAP_PROP_FRAME_WIDTH, cv2.CAP_PROP_FRAME_HEIGHT,
                                 cv2.CAP_PROP_FPS, cv2.CAP_PROP_FRAME_COUNT)]  # fmt: skip
    info = {"video": name, "path": path, "frames_asked": n, "size": [int(prop[0]), int(prop[1])],
            "video_fps": prop[2], "frames_in_file": int(prop[3])}  # fmt: skip
    cap.release()
    ours(path, 5), peer(path, 5)  # warm-up, untimed
    runs = {"ours": [], "peer": []}
    for _ in range(repeat):
        runs["ours"].append(ours(path, n))
        runs["peer"].append(peer(path, n))
    med = {}
    for k, rs in runs.items():
        fps = [r["frames"] / r["wall_s"] for r in rs]
        med[k] = {"fps": float(np.median(fps)), "fps_runs": fps,
                  **{a: b for a, b in rs[int(np.argsort(fps)[len(fps) // 2])].items()}}  # fmt: skip
    return {**info, **med,
            "ratio_ours_over_peer_fps": med["ours"]["fps"] / med["peer"]["fps"],
            "ours_meets_goal": med["ours"]["fps"] >= max(GOAL_FPS, med["peer"]["fps"])}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=200, help="first N frames of vtest.avi")
    ap.add_argument("--clip-frames", type=int, default=120, help="frames of the rendered pan")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", help="write the results here")
    args = ap.parse_args()
    machine = {"cpu_count": os.cpu_count(), "platform": platform.platform(),
               "python": platform.python_version(), "cv2": cv2.__version__,
               "cv2_threads": cv2.getNumThreads(), "numpy": np.__version__}  # fmt: skip
    try:
        import numba

        machine["numba_threads"] = numba.config.NUMBA_NUM_THREADS
    except ImportError:
        pass
    t0 = time.perf_counter()
    ours(str(VTEST), 5)  # the process's first call: numba's compilation or on-disk cache
    t1 = time.perf_counter()
    ours(str(VTEST), 5)
    machine["ours_5_frames_s"] = {"cold": t1 - t0, "warm": time.perf_counter() - t1}
    print(json.dumps(machine))
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        clip = render_pan(str(Path(tmp) / "pan_640x448.mp4"), args.clip_frames)
        for name, path, n in (("vtest.avi", str(VTEST), args.frames),
                              ("pan 640x448", clip, args.clip_frames)):  # fmt: skip
            r = bench(name, path, n, args.repeat)
            results.append(r)
            brief = {k: r[k] for k in ("video", "size", "video_fps")}
            brief |= {"ours_timing": r["ours"]["timing"], "peer_stages_s": r["peer"]["stages_s"],
                      "ours_summary": r["ours"]["summary"]}  # fmt: skip
            print(json.dumps(jsonable(brief), default=str), flush=True)
    print(f"\n{'video':14} {'frames':>6} {'ours fps':>9} {'peer fps':>9} {'ours/peer':>9} "
          f"{'goal':>5}")  # fmt: skip
    for r in results:
        print(f"{r['video']:14} {r['ours']['frames']:>6} {r['ours']['fps']:>9.2f} "
              f"{r['peer']['fps']:>9.2f} {r['ratio_ours_over_peer_fps']:>9.2f} "
              f"{'yes' if r['ours_meets_goal'] else 'no':>5}")  # fmt: skip
    print(f"goal: ours >= peer and >= {GOAL_FPS:g} fps; OpenCV threads {machine['cv2_threads']} "
          f"(default) on {machine['cpu_count']} CPUs")  # fmt: skip
    if args.json:
        out = {"machine": machine, "code": code_version(), "args": vars(args), "results": results}
        Path(args.json).write_text(json.dumps(jsonable(out), indent=1, default=str))


if __name__ == "__main__":
    main()
