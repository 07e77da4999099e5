"""Point tracks through a video: pyramidal Lucas–Kanade with a forward-backward check.

Consecutive frames move by a few pixels, so tracking corners (Shi–Tomasi) with pyramidal
Lucas–Kanade is both faster and more accurate than detecting and matching descriptors on every
frame. A track is kept only if tracking it back from the new frame returns within
``fb_max_px`` of where it started (Kalal et al.'s forward-backward error): occlusions,
pedestrians' edges and drifting points fail it. A slip by one period of a repeated texture
does not (it is the same both ways), so new corners whose window repeats within its own reach
are not tracked (:func:`distinct`). When fewer than ``redetect_share`` of the wanted corners
survive, new corners are detected away from the living tracks. Any two frames are then matched
by the tracks they share, which gives the long baselines for free.

A track chained over many frames carries a bias, not only noise: Lucas–Kanade's window does
not scale or turn with the image, and under a zoom or a roll each corner drifts by its own
texture, the same way in every frame (on rendered zooms the residuals of the exact homography
reached 0.6 px at 30 frames, correlated at 0.8 between the two halves of the baseline, and
read as parallax). :func:`remeasure` measures a key pair again, plane and parallax (Irani and
Anandan): the first frame warped by the pair's homography, then one Lucas–Kanade step to the
second frame, which then differs only by the parallax and the noise (0.1 px on those zooms).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..options import TrackingOptions

__all__ = ["Frames", "Tracks", "Tracker", "distinct", "remeasure"]


def distinct(grey: np.ndarray, pts: np.ndarray, half: int) -> np.ndarray:
    """Which corners ``pts`` (N, 2) have a window (2 half + 1 px a side) that no shift of 2 px
    or more, up to ``half`` each way (the window's own reach), resembles more than the best
    shift of 1 px does (sums of squared differences): elsewhere the window repeats, and
    Lucas–Kanade can settle on the copy. Corners too near the border to test are kept."""
    import cv2

    keep = np.ones(len(pts), bool)
    if half < 2:  # no shift of 2 px within reach
        return keep
    h, w = grey.shape
    g = grey.astype(np.float32)
    c = half  # the zero shift's index in the result
    for i, (x, y) in enumerate(np.rint(pts).astype(int)):
        if min(x, y) < 2 * half or x + 2 * half >= w or y + 2 * half >= h:
            continue
        tpl = g[y - half : y + half + 1, x - half : x + half + 1]
        ssd = cv2.matchTemplate(g[y - 2 * half : y + 2 * half + 1, x - 2 * half : x + 2 * half + 1],
                                tpl, cv2.TM_SQDIFF)  # fmt: skip
        one = ssd[c - 1 : c + 2, c - 1 : c + 2].copy()
        one[1, 1] = np.inf
        ssd[c - 1 : c + 2, c - 1 : c + 2] = np.inf
        keep[i] = ssd.min() >= one.min()
    return keep


@dataclass
class Tracks:
    """Track ids and positions per kept frame (``ids[k]`` sorted, ``xy[k]`` (N, 2) pixels)."""

    frames: list[int] = field(default_factory=list)
    ids: list[np.ndarray] = field(default_factory=list)
    xy: list[np.ndarray] = field(default_factory=list)

    def matches(self, a: int, b: int) -> tuple[np.ndarray, np.ndarray]:
        """Positions (x1, x2) of the tracks alive in both kept frames ``a`` and ``b``
        (positions in :attr:`frames`, not frame numbers)."""
        ia, ib = self.ids[a], self.ids[b]
        common, pa, pb = np.intersect1d(ia, ib, assume_unique=True, return_indices=True)
        return self.xy[a][pa], self.xy[b][pb]

    def shared(self, a: int, b: int) -> int:
        return int(np.intersect1d(self.ids[a], self.ids[b], assume_unique=True).size)


def _lucas_kanade(o: TrackingOptions) -> dict:
    """The pyramidal Lucas–Kanade arguments of ``cv2.calcOpticalFlowPyrLK``."""
    import cv2

    stop = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 20, 0.03)
    return dict(winSize=(o.window, o.window), maxLevel=o.levels, criteria=stop)


def _forward_backward(grey1, grey2, p0, lk: dict, fb_max_px: float, start: bool = False):
    """Points ``p0`` (N, 2) of ``grey1`` tracked to ``grey2`` (pixels, float64), and the mask
    of those kept: found both ways, back within ``fb_max_px`` of where they started, inside
    ``grey2``. With ``start`` each point starts from its own position in both directions
    (``OPTFLOW_USE_INITIAL_FLOW``) instead of the pyramid's guess."""
    import cv2

    p0 = np.asarray(p0, np.float32).reshape(-1, 1, 2)
    if start:
        lk = {**lk, "flags": cv2.OPTFLOW_USE_INITIAL_FLOW}
    p1, st, _ = cv2.calcOpticalFlowPyrLK(grey1, grey2, p0, p0.copy() if start else None, **lk)
    back, st2, _ = cv2.calcOpticalFlowPyrLK(grey2, grey1, p1, p0.copy() if start else None, **lk)
    h, w = grey2.shape[:2]
    p1 = p1.reshape(-1, 2).astype(np.float64)
    fb = np.linalg.norm(back.reshape(-1, 2) - p0.reshape(-1, 2), axis=1)
    inside = (p1[:, 0] >= 0) & (p1[:, 1] >= 0) & (p1[:, 0] <= w - 1) & (p1[:, 1] <= h - 1)
    return p1, (st.ravel() == 1) & (st2.ravel() == 1) & (fb < fb_max_px) & inside


class Tracker:
    """Feed grey frames in order with :meth:`add`; the tracks grow in :attr:`tracks`."""

    def __init__(self, size: tuple[int, int], options: TrackingOptions | None = None):
        import cv2

        self._cv2 = cv2
        self.options = (options or TrackingOptions()).check()
        o = self.options
        w, h = size
        self.min_distance = max(3.0, o.min_distance * max(w, h))
        self.lk = _lucas_kanade(o)
        self.tracks = Tracks()
        self._prev: np.ndarray | None = None
        self._next_id = 0

    def _detect(self, grey: np.ndarray, ids: np.ndarray, xy: np.ndarray):
        cv2, o = self._cv2, self.options
        want = o.corners - len(ids)
        if want <= 0:
            return ids, xy
        mask = np.full(grey.shape, 255, np.uint8)
        for x, y in xy.astype(int):
            cv2.circle(mask, (int(x), int(y)), int(self.min_distance), 0, -1)
        pts = cv2.goodFeaturesToTrack(grey, want, o.quality, self.min_distance, mask=mask,
                                      blockSize=o.block)  # fmt: skip
        if pts is None:
            return ids, xy
        new = pts.reshape(-1, 2).astype(np.float64)
        if o.distinct:
            new = new[distinct(grey, new, o.window // 2)]
        new_ids = np.arange(self._next_id, self._next_id + len(new))
        self._next_id += len(new)
        return np.concatenate([ids, new_ids]), np.concatenate([xy, new])

    def add(self, frame: int, grey: np.ndarray) -> None:
        o = self.options
        t = self.tracks
        if self._prev is None or not t.ids or len(t.ids[-1]) == 0:
            ids, xy = self._detect(grey, np.zeros(0, np.int64), np.zeros((0, 2)))
        else:
            p1, keep = _forward_backward(self._prev, grey, t.xy[-1], self.lk, o.fb_max_px)
            ids, xy = t.ids[-1][keep], p1[keep]
            if len(ids) < o.redetect_share * o.corners:
                ids, xy = self._detect(grey, ids, xy)
        order = np.argsort(ids, kind="stable")
        t.frames.append(frame)
        t.ids.append(ids[order])
        t.xy.append(xy[order])
        self._prev = grey


class Frames:
    """The kept frames, JPEG-compressed in memory (quality ``quality``: a grey level of error,
    far below a video codec's), for :func:`remeasure`, up to ``max_bytes`` (the frames after
    that are not kept: their key pairs are not measured again); the last few decoded are
    cached."""

    CACHE = 4

    def __init__(self, quality: int = 95, max_bytes: int = 1 << 30):
        import cv2

        self._cv2, self.quality, self.max_bytes = cv2, int(quality), int(max_bytes)
        self._data: dict[int, np.ndarray] = {}
        self._cache: dict[int, np.ndarray] = {}
        self.nbytes = 0

    def add(self, frame: int, grey: np.ndarray) -> None:
        if self.nbytes >= self.max_bytes:
            return
        ok, buf = self._cv2.imencode(".jpg", grey, [self._cv2.IMWRITE_JPEG_QUALITY, self.quality])
        if ok and self.nbytes + buf.nbytes <= self.max_bytes:
            self._data[frame] = buf
            self.nbytes += int(buf.nbytes)

    def __contains__(self, frame: int) -> bool:
        return frame in self._data

    def __getitem__(self, frame: int) -> np.ndarray:
        if frame not in self._cache:
            if len(self._cache) >= self.CACHE:
                self._cache.pop(next(iter(self._cache)))
            self._cache[frame] = self._cv2.imdecode(self._data[frame], self._cv2.IMREAD_GRAYSCALE)
        return self._cache[frame]


def remeasure(grey1: np.ndarray, grey2: np.ndarray, x1: np.ndarray, H: np.ndarray,
              options: TrackingOptions | None = None) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The points ``x1`` of ``grey1`` found again in ``grey2``, measured across the pair:
    ``grey1`` warped by the pair's homography ``H`` (pixels, x2 ~ H x1), each point started
    at its prediction ``H x1`` and moved by Lucas–Kanade to ``grey2``, kept where tracking
    back returns within ``fb_max_px``. Returns the positions (N, 2) and the mask of kept ones
    (the others are not measured: a prediction outside the reach of the image, a track lost).
    Where the pair is a plane or a rotation the two
    images then differ by the noise only, whatever the chained tracks' drift."""
    import cv2

    o = (options or TrackingOptions()).check()
    h, w = grey2.shape[:2]
    H = np.asarray(H, float)
    keep = np.zeros(len(x1), bool)
    if len(x1) == 0 or not np.isfinite(H).all():
        return np.asarray(x1, float).copy(), keep
    warped = cv2.warpPerspective(grey1, H, (w, h), flags=cv2.INTER_LINEAR)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.column_stack([x1, np.ones(len(x1))]) @ H.T
        p = p[:, :2] / p[:, 2:]
    seen = np.isfinite(p).all(axis=1) & (np.abs(p) < 4 * max(w, h)).all(axis=1)
    if not seen.any():
        return np.asarray(x1, float).copy(), keep
    q, keep[seen] = _forward_backward(warped, grey2, p[seen], _lucas_kanade(o), o.fb_max_px,
                                      start=True)  # fmt: skip
    out = np.zeros((len(seen), 2))
    out[seen] = q
    return out, keep
