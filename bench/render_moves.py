"""Clips with known camera motion rendered from real photos (issue 12): the renderer of
``bench/camera_moves.py``, importable by tests (with ``bench/`` on ``sys.path``).

Conventions (camera frame as OpenCV: x right, y down, z forward), derived here from the
definitions, not taken from motionforms. A camera has a rotation ``R`` (camera to world: its
columns are the camera's axes in the world), a centre ``C`` and a focal ``f`` in px (principal
point at the image centre, square pixels); it sees a world point X at ``K(f) R^T (X - C)``.
Per-frame rates, signed, in the camera frame of the first frame of the pair:

* ``pan_deg`` > 0 turns the camera right: ``R <- R Ry(pan)`` (its z axis toward its +x), so the
  image content moves left;
* ``tilt_deg`` > 0 turns it up: ``R <- R Rx(tilt)`` (z toward -y, y is down), content moves down;
* ``roll_deg`` > 0 turns it clockwise as seen from behind: ``R <- R Rz(roll)`` (x toward +y),
  the content turns counter-clockwise on screen;
* moves at once (a pan and a roll together) are one angular velocity: ``R <- R exp([w]x)``,
  ``w = (tilt, pan, roll)`` in radians about the camera's x, y, z axes (the camera's rotation
  vector per frame; ``Ry(pan) Rz(roll)`` would be ``w`` plus a tilt of ``pan roll / 2``, which
  a precise enough product sees); one of them alone is exactly ``Ry``, ``Rx`` or ``Rz``;
* ``zoom``: ``f <- f * zoom`` (> 1 = in);
* ``translation_direction`` d (unit) with ``speed_m_per_frame`` s: ``C <- C + R d s``;
  dolly-in d = +z, truck-right +x, pedestal-up -y.

``check_conventions()`` asserts these signs on projected points; ``content_motion()`` measures
them on rendered frames (``camera_moves.py`` does both before it scores anything). The path is
anchored at its middle frame (R = I, C = 0 there), which is the view of the source photo: the
source then only has to cover half the motion each way.

* Rotations and zoom (``render_homography``): exact homographies of a photo,
  ``cmp_homogr_H/BrusselsA.jpg`` scaled by 0.65 (INTER_AREA, 1113 x 889) and taken as the middle
  frame's view at 1:1: frame k = ``warpPerspective`` with ``K_photo R_k K_k^-1`` (bilinear).
* Translations (``render_dibr``): depth-image-based rendering of ``aloeL.jpg`` (1282 x 1110) with
  ``aloeGT.png``: the source camera has f = 700 px (the 640 x 448 crop at f = 560 covers its
  central 800 x 560 px, a 0.8 downscale) and depth ``Z = 560 px m / (d + 69 px)`` (f = 700 px,
  baseline 0.8 m, an offset of 69 px between the rectified principal points, as Middlebury's
  ``doffs``): the GT's 43..211 px map to 5.0..2.0 m (the plant 2.0-3.3 m, the cloth behind it
  4.3-5.0 m). Unknown disparities (0: seen by the left view only, i.e. background) take the
  smaller of the nearest valid ones left and right on the row; a bilateral filter (9 px,
  sigma 2 px of disparity, 4 px of space) then removes the integer steps of the GT (1 px of
  disparity = 1 % of depth: terraces that would tear) but keeps the depth edges. A frame: the
  source pixels' 3-D points are splatted (2 x 2 px each, z-buffer) into a depth image; its empty
  pixels (disocclusions) take the farthest depth around (grown 1 px at a time); each pixel's
  colour is then looked up backwards in the source (bilinear) and its depth refined there
  (fixed point, 4 steps, so the texture moves sub-pixel exactly); where the source sees another
  surface (depth off by > 3 %: disoccluded) the colour is grown in from the background
  neighbours only (those not in front of a farther surface within 3 px), so no foreground
  bleeds in; the backward lookups must all fall inside the source (else ValueError).

Held-out sets (``variant_specs(seed)``): the same renderers with a focal per clip (``focal_px``
at the first frame, ``camera_path(..., focal=)``) and, for a homography clip, a photo of
VARIANT_PHOTOS at the smallest scale that covers its whole path (``photo``, ``photo_scale``).
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

DATA = Path(__file__).resolve().parents[2] / "shared" / "realdata"
PHOTO = DATA / "cmp_homogr_H" / "BrusselsA.jpg"
ALOE = DATA / "opencv_samples" / "aloe_rectified_stereo"
W, H, FOCAL, FPS = 640, 448, 560.0, 25
PP = ((W - 1) / 2, (H - 1) / 2)  # pixel centres at integer coordinates, as cv2.remap
PHOTO_SCALE = 0.65
ALOE_FOCAL, ALOE_FB, ALOE_DOFF = 700.0, 560.0, 69.0  # px, px*m, px: Z = FB / (d + DOFF)
DEPTH_TOL = 0.03

PRIMITIVES = ("static", "pan-left", "pan-right", "tilt-up", "tilt-down", "roll-cw", "roll-ccw",
              "zoom-in", "zoom-out", "dolly-in", "dolly-out", "truck-left", "truck-right",
              "pedestal-up", "pedestal-down")  # fmt: skip
RATE_OF = {p: r for r, ps in (("pan_deg", "pan"), ("tilt_deg", "tilt"), ("roll_deg", "roll"),
           ("zoom", "zoom"), ("translation_direction", "dolly truck pedestal"))
           for p in PRIMITIVES if p.split("-")[0] in ps.split()}  # fmt: skip
TRANSLATION = {"dolly-in": (0, 0, 1), "dolly-out": (0, 0, -1), "truck-right": (1, 0, 0),
               "truck-left": (-1, 0, 0), "pedestal-up": (0, -1, 0),
               "pedestal-down": (0, 1, 0)}  # fmt: skip
# per-frame GT rates of the single-move clips (pan/tilt 0.15-0.3 deg, roll 0.3-0.5 deg,
# zoom 0.5 %, translation 1.5-2 cm at 2-5 m)
MOVES = {
    "pan-right": {"pan_deg": 0.3}, "pan-left": {"pan_deg": -0.2},
    "tilt-up": {"tilt_deg": 0.25}, "tilt-down": {"tilt_deg": -0.15},
    "roll-cw": {"roll_deg": 0.5}, "roll-ccw": {"roll_deg": -0.3},
    "zoom-in": {"zoom": 1.005}, "zoom-out": {"zoom": 0.995},
    **{k: {"translation_direction": list(map(float, v))} for k, v in TRANSLATION.items()},
}  # fmt: skip
SPEED = {"dolly": 0.02, "truck": 0.015, "pedestal": 0.015}  # m per frame


def phase(a: int, b: int, *primitives: str, **rates) -> dict:
    """A GT phase: the motion of the pairs (a, a+1) .. (b-1, b)."""
    out = {"frames": [a, b], "primitives": list(primitives), "rates": rates}
    t = [p for p in primitives if p in TRANSLATION]
    if t:
        out["rates"].setdefault("translation_direction", list(map(float, TRANSLATION[t[0]])))
        out["speed_m_per_frame"] = SPEED[t[0].split("-")[0]]
    return out


def clip_specs(n: int = 40) -> dict[str, dict]:
    """The benchmark's clips: name -> {"n_frames", "source", "phases"}."""
    specs = {"static": [phase(0, 29, "static")]}
    specs |= {m: [phase(0, n - 1, m, **r)] for m, r in MOVES.items()}
    specs["composite"] = [phase(0, 10, "static"), phase(10, 40, "pan-right", pan_deg=0.25),
                          phase(40, 65, "zoom-in", zoom=1.005),
                          phase(65, 90, "roll-ccw", roll_deg=-0.4)]  # fmt: skip
    specs["pan-right+zoom-in"] = [phase(0, n - 1, "pan-right", "zoom-in", pan_deg=0.2, zoom=1.005)]
    return {
        k: {"n_frames": ph[-1]["frames"][1] + 1, "phases": ph,
            "source": "aloe" if any("speed_m_per_frame" in p for p in ph) else "photo"}
        for k, ph in specs.items()
    }  # fmt: skip


# --------------------------------------------------------------------------------------------
# camera path


def rotation(pan: float = 0.0, tilt: float = 0.0, roll: float = 0.0) -> np.ndarray:
    """Camera-to-world increment Ry(pan) Rx(tilt) Rz(roll), degrees, about the camera's axes."""
    (cp, sp), (ct, st), (cr, sr) = ((np.cos(a), np.sin(a)) for a in np.radians([pan, tilt, roll]))
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])  # z -> +x: turns right
    Rx = np.array([[1, 0, 0], [0, ct, -st], [0, st, ct]])  # z -> -y: turns up
    Rz = np.array([[cr, -sr, 0], [sr, cr, 0], [0, 0, 1]])  # x -> +y: clockwise from behind
    return Ry @ Rx @ Rz


def turn(pan: float = 0.0, tilt: float = 0.0, roll: float = 0.0) -> np.ndarray:
    """Camera-to-world increment of a frame turning at the angular velocity (tilt, pan, roll)
    (degrees about the camera's x, y, z axes): exp([w]x); a single one is ``rotation``'s, bit
    for bit."""
    return cv2.Rodrigues(np.radians([tilt, pan, roll]).reshape(3, 1))[0]


def intrinsics(f: float, pp=PP) -> np.ndarray:
    return np.array([[f, 0, pp[0]], [0, f, pp[1]], [0, 0, 1.0]])


def camera_path(phases: list[dict], n: int, ref: int | None = None, focal: float = FOCAL):
    """Per frame R (n, 3, 3; camera to world), C (n, 3) and f (n,), f[0] = ``focal``, anchored
    at frame ``ref`` (default the middle one): R[ref] = I, C[ref] = 0."""
    R, C, f = np.empty((n, 3, 3)), np.zeros((n, 3)), np.full(n, float(focal))
    R[0] = np.eye(3)
    for k in range(n - 1):
        ph = next((p for p in phases if p["frames"][0] <= k < p["frames"][1]), {})
        r = ph.get("rates", {})
        d = np.asarray(r.get("translation_direction", (0, 0, 0)), float)
        C[k + 1] = C[k] + R[k] @ d * ph.get("speed_m_per_frame", 0.0)
        R[k + 1] = R[k] @ turn(r.get("pan_deg", 0), r.get("tilt_deg", 0), r.get("roll_deg", 0))
        f[k + 1] = f[k] * r.get("zoom", 1.0)
    ref = n // 2 if ref is None else ref
    return R[ref].T @ R, (C - C[ref]) @ R[ref], f


def project(X: np.ndarray, R: np.ndarray, C: np.ndarray, f: float) -> np.ndarray:
    """Pixel coordinates (m, 2) of world points X (m, 3) in the camera (R, C, f)."""
    q = (X - C) @ R @ intrinsics(f).T
    return q[:, :2] / q[:, 2:]


def check_conventions() -> None:
    """Assert the signs of the definitions on projected points (a point ahead at 3 m, the image
    centre, and one right of it) after one frame of each move, from the first frame."""
    X = np.array([[0.0, 0, 3], [1, 0, 3]])
    want = {"pan-right": (0, 0, -1), "pan-left": (0, 0, 1), "tilt-up": (0, 1, 1),
            "tilt-down": (0, 1, -1), "roll-cw": (1, 1, -1), "roll-ccw": (1, 1, 1),
            "zoom-in": (1, 0, 1), "zoom-out": (1, 0, -1), "dolly-in": (1, 0, 1),
            "dolly-out": (1, 0, -1), "truck-right": (0, 0, -1), "truck-left": (0, 0, 1),
            "pedestal-up": (0, 1, 1), "pedestal-down": (0, 1, -1)}  # fmt: skip
    for move, (point, axis, sign) in want.items():
        R, C, f = camera_path(clip_specs(2)[move]["phases"], 2, ref=0)
        x0, x1 = (project(X, R[k], C[k], f[k])[point, axis] for k in (0, 1))
        assert np.sign(x1 - x0) == sign, (move, x0, x1)  # e.g. pan-right: the centre moves left


def content_motion(a: np.ndarray, b: np.ndarray) -> dict:
    """The similarity from frame a to frame b (SIFT, RANSAC): content shift of the image centre
    (px), on-screen rotation (deg, > 0 = clockwise as y is down) and scale."""
    sift = cv2.SIFT_create(3000)
    (ka, da), (kb, db) = (sift.detectAndCompute(cv2.cvtColor(i, cv2.COLOR_BGR2GRAY), None)
                          for i in (a, b))  # fmt: skip
    m = [p[0] for p in cv2.BFMatcher().knnMatch(da, db, k=2)
         if len(p) == 2 and p[0].distance < 0.8 * p[1].distance]  # fmt: skip
    pa = np.float32([ka[x.queryIdx].pt for x in m])
    pb = np.float32([kb[x.trainIdx].pt for x in m])
    M, _ = cv2.estimateAffinePartial2D(pa, pb, method=cv2.RANSAC, ransacReprojThreshold=2.0)
    c = np.array(PP)
    dx, dy = M[:, :2] @ c + M[:, 2] - c
    return {"dx": dx, "dy": dy, "rot_deg": np.degrees(np.arctan2(M[1, 0], M[0, 0])),
            "scale": float(np.hypot(M[0, 0], M[1, 0]))}  # fmt: skip


# sign of the content's motion from the first frame to the last one, per primitive
EXPECTED_MOTION = {"pan-right": ("dx", -1), "pan-left": ("dx", 1), "tilt-up": ("dy", 1),
                   "tilt-down": ("dy", -1), "roll-cw": ("rot_deg", -1),
                   "roll-ccw": ("rot_deg", 1), "zoom-in": ("scale", 1), "zoom-out": ("scale", -1),
                   "dolly-in": ("scale", 1), "dolly-out": ("scale", -1),
                   "truck-right": ("dx", -1), "truck-left": ("dx", 1),
                   "pedestal-up": ("dy", 1), "pedestal-down": ("dy", -1)}  # fmt: skip


# --------------------------------------------------------------------------------------------
# renderers


def load_photo(path: Path = PHOTO, scale: float = PHOTO_SCALE) -> np.ndarray:
    im = cv2.imread(str(path))
    if im is None:
        raise FileNotFoundError(path)
    return cv2.resize(im, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)


def render_homography(photo: np.ndarray, R: np.ndarray, f: np.ndarray, f_ref: float) -> list:
    """Frames of a rotating / zooming camera: the photo is the view of the path's anchor frame
    (R = I) with focal ``f_ref`` and its centre as principal point."""
    h, w = photo.shape[:2]
    Kp = intrinsics(f_ref, ((w - 1) / 2, (h - 1) / 2))
    corners = np.array([[0, 0, 1], [W - 1, 0, 1], [0, H - 1, 1], [W - 1, H - 1, 1.0]]).T
    frames = []
    for Rk, fk in zip(R, f):
        M = Kp @ Rk @ np.linalg.inv(intrinsics(fk))  # output pixel -> photo pixel
        q = M @ corners
        q = q[:2] / q[2]  # the output's corners inside the photo: all of it is (a convex image)
        if q.min() < 0 or (q[0] > w - 1).any() or (q[1] > h - 1).any():
            raise ValueError(f"the photo does not cover the view (corners {q.T.round(1)})")
        flags = cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP
        frames.append(cv2.warpPerspective(photo, M, (W, H), flags=flags))
    return frames


class DepthScene:
    """The Aloe left view with a depth per pixel (see the module docstring)."""

    def __init__(self, folder: Path = ALOE):
        self.image = cv2.imread(str(folder / "aloeL.jpg"))
        d = cv2.imread(str(folder / "aloeGT.png"), cv2.IMREAD_UNCHANGED).astype(np.float32)
        h, w = d.shape
        self.disparity_unknown = float((d == 0).mean())
        valid, cols = d > 0, np.arange(w)
        left = np.maximum.accumulate(np.where(valid, cols, -1), axis=1)
        right = np.minimum.accumulate(np.where(valid, cols, w)[:, ::-1], axis=1)[:, ::-1]
        rows = np.arange(h)[:, None]
        dl = np.where(left >= 0, d[rows, left.clip(0)], np.inf)
        dr = np.where(right < w, d[rows, right.clip(max=w - 1)], np.inf)
        d = np.where(valid, d, np.minimum(dl, dr))  # the background side of the hole
        d = cv2.bilateralFilter(d, 9, 2.0, 4.0)
        self.Z = (ALOE_FB / (d + ALOE_DOFF)).astype(np.float32)
        self.K = intrinsics(ALOE_FOCAL, ((w - 1) / 2, (h - 1) / 2))
        u, v = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
        rays = np.stack([u, v, np.ones_like(u)], -1).reshape(-1, 3) @ np.linalg.inv(self.K).T
        self.points = (rays * self.Z.reshape(-1, 1)).astype(np.float32)


def _grow(values: np.ndarray, known: np.ndarray, weight: np.ndarray | None = None) -> np.ndarray:
    """Fill the unknown pixels from their known neighbours, 1 px per step: with ``weight``
    None the maximum (a depth: the farthest surface), else the mean of the pixels with weight 1
    (which the filled pixels join; where no such pixel is left around a hole, of any known one)."""
    values, known = values.copy(), known.copy()
    w = None if weight is None else weight.astype(np.float32)
    k3 = np.ones((3, 3), np.uint8)
    while not known.all():
        if w is None:
            grown = cv2.dilate(np.where(known, values, 0).astype(np.float32), k3)
            new = ~known & (grown > 0)
            values[new] = grown[new]
        else:
            ws = cv2.boxFilter(w, -1, (3, 3), normalize=False)
            cs = cv2.boxFilter(values * w[..., None], -1, (3, 3), normalize=False)
            new = ~known & (ws > 0)
            values[new] = cs[new] / ws[new, None]
            w[new] = 1
        if not new.any():
            if w is None or (w >= known).all():
                raise ValueError("nothing to fill the holes from")
            w = np.maximum(w, known)  # a hole among foreground only: from any neighbour
        known |= new
    return values


def _mirror(col: np.ndarray, hole: np.ndarray, bg: np.ndarray, epipole: np.ndarray,
            reach: int = 96):  # fmt: skip
    """Fill disoccluded pixels with the background mirrored across the hole's background edge
    along the parallax direction (through the epipole): the texture goes on continuously from
    the visible background. Returns the colours and the pixels still to fill."""
    ys, xs = np.nonzero(hole)
    p = np.stack([xs, ys], 1).astype(np.float64)
    d = epipole[:2] - p * epipole[2]
    n = np.linalg.norm(d, axis=1, keepdims=True)
    d = np.where(n > 1e-9, d / np.maximum(n, 1e-12), (1.0, 0.0))

    def at(q):  # nearest pixel of the points q, and whether it is in the image
        qx, qy = np.rint(q[:, 0]).astype(np.int64), np.rint(q[:, 1]).astype(np.int64)
        inside = (qx >= 0) & (qx < W) & (qy >= 0) & (qy < H)
        return qx.clip(0, W - 1), qy.clip(0, H - 1), inside

    best = np.full(len(p), np.inf)  # the distance to the background edge, and its side
    side = np.zeros(len(p))
    for s in (1.0, -1.0):
        todo = np.ones(len(p), bool)
        for step in range(1, reach):
            qx, qy, inside = at(p + s * step * d)
            todo &= inside
            hit = todo & ~hole[qy, qx]
            better = hit & bg[qy, qx] & (step < best)
            best[better], side[better] = step, s
            todo &= ~hit
            if not todo.any():
                break
    ok = np.isfinite(best)
    m = p + (side * 2 * np.where(ok, best, 0))[:, None] * d  # the mirror image of p
    qx, qy, inside = at(m)
    ok &= inside & bg[qy, qx]
    src = m[ok].astype(np.float32).reshape(-1, 1, 2)
    col = col.copy()
    if len(src):
        col[ys[ok], xs[ok]] = cv2.remap(col, src[..., 0], src[..., 1], cv2.INTER_LINEAR)[:, 0]
    left = hole.copy()
    left[ys[ok], xs[ok]] = False
    return col, left


def render_dibr(scene: DepthScene, R: np.ndarray, C: np.ndarray, f: np.ndarray,
                stats: dict | None = None) -> list:  # fmt: skip
    """Frames of a moving camera: real parallax from the scene's depth (module docstring);
    ``stats`` (if given) gets the fraction of disoccluded pixels per frame."""
    h, w = scene.Z.shape
    img = scene.image.astype(np.float32)
    u, v = np.meshgrid(np.arange(W, dtype=np.float64), np.arange(H, dtype=np.float64))
    pix = np.stack([u, v, np.ones_like(u)], -1)
    frames, holes = [], []
    for Rk, Ck, fk in zip(R, C, f):
        # forward: splat the source points' depth, nearest wins
        q = (scene.points - Ck.astype(np.float32)) @ Rk.astype(np.float32)
        z = q[:, 2]
        x, y = fk * q[:, 0] / z + PP[0], fk * q[:, 1] / z + PP[1]
        m = (z > 0.1) & (x > -1) & (x < W) & (y > -1) & (y < H)
        x, y, z = x[m], y[m], z[m]
        ix, iy = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
        zbuf = np.full(W * H, np.inf, np.float32)
        for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):
            jx, jy = ix + dx, iy + dy
            m = (jx >= 0) & (jx < W) & (jy >= 0) & (jy < H)
            np.minimum.at(zbuf, jy[m] * W + jx[m], z[m])
        zbuf = zbuf.reshape(H, W)
        D = _grow(zbuf, np.isfinite(zbuf)).astype(np.float64)
        # backward: colour (and depth) looked up in the source, sub-pixel
        ray = pix @ np.linalg.inv(intrinsics(fk)).T @ Rk.T  # world direction of depth 1
        for _ in range(4):
            P = Ck + D[..., None] * ray
            uv = P @ scene.K.T
            mx, my = (uv[..., i] / uv[..., 2] for i in (0, 1))
            mx, my = mx.astype(np.float32), my.astype(np.float32)
            Zs = cv2.remap(scene.Z, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            same = np.abs(Zs - P[..., 2]) <= DEPTH_TOL * P[..., 2]
            move = same | (Zs > P[..., 2])  # refine, or leave a surface spilt over the edge
            D = np.where(move, (Zs - Ck[2]) / ray[..., 2], D)
        if mx.min() < 0 or my.min() < 0 or mx.max() > w - 1 or my.max() > h - 1:
            raise ValueError("the source does not cover the view")
        col = cv2.remap(img, mx, my, cv2.INTER_LINEAR)
        hole = ~same
        bg = ~hole & (D >= (1 - DEPTH_TOL) * cv2.dilate(D, np.ones((7, 7), np.uint8)))
        epipole = -intrinsics(fk) @ Rk.T @ Ck  # of the source camera: the parallax direction
        col, left = _mirror(col, hole, bg, epipole)
        col = _grow(col, ~left, bg | (hole & ~left))
        holes.append(float(hole.mean()))
        frames.append(np.clip(col + 0.5, 0, 255).astype(np.uint8))
    if stats is not None:
        stats["disoccluded"] = holes
    return frames


def render_clip(spec: dict, photo: np.ndarray | None = None, scene: DepthScene | None = None,
                stats: dict | None = None) -> list:  # fmt: skip
    """The frames (BGR uint8, H x W) of a clip of ``clip_specs`` or ``variant_specs`` (its
    ``focal_px`` at the first frame, default FOCAL; its ``photo`` and ``photo_scale`` where
    ``photo`` is not given)."""
    R, C, f = camera_path(spec["phases"], spec["n_frames"], focal=spec.get("focal_px", FOCAL))
    ref = spec["n_frames"] // 2
    if spec["source"] == "aloe":
        return render_dibr(scene or DepthScene(), R, C, f, stats)
    if photo is None:
        photo = load_photo(Path(spec.get("photo", PHOTO)), spec.get("photo_scale", PHOTO_SCALE))
    return render_homography(photo, R, f, f[ref])


def through_lens(frames: list, lam_px2: float) -> list:
    """The frames seen through a radial lens: the division model ``x_u = x_d / (1 + lambda
    |x_d|^2)`` about the principal point (``lam_px2`` per px^2; negative: barrel), each
    distorted pixel sampled from the rendered (undistorted) frame, black where that falls
    outside it (the corners of a barrel lens)."""
    yy, xx = np.mgrid[0:H, 0:W].astype(np.float64)
    dx, dy = xx - PP[0], yy - PP[1]
    k = 1.0 / (1.0 + lam_px2 * (dx * dx + dy * dy))
    mx, my = (PP[0] + dx * k).astype(np.float32), (PP[1] + dy * k).astype(np.float32)
    return [cv2.remap(f, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
            for f in frames]  # fmt: skip


def write_video(path: Path, frames: list) -> dict:
    """Write through mp4v and read it back: the frame count and PSNR of the decoded frames."""
    wr = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), FPS, (W, H))
    if not wr.isOpened():
        raise RuntimeError(f"cv2.VideoWriter cannot write {path} with mp4v")
    for fr in frames:
        wr.write(fr)
    wr.release()
    cap, back = cv2.VideoCapture(str(path)), []
    while (r := cap.read())[0]:
        back.append(r[1])
    if len(back) != len(frames) or back[0].shape != frames[0].shape:
        raise RuntimeError(f"{path}: {len(back)} frames read back of {len(frames)}")
    psnr = [cv2.PSNR(a, b) for a, b in zip(frames, back)]
    return {"frames": back, "fps": cap.get(cv2.CAP_PROP_FPS), "psnr_db": [min(psnr), np.mean(psnr)]}


# --------------------------------------------------------------------------------------------
# held-out variants (``camera_moves.py --variant SEED``): clips drawn from a seed, not tuned on

# real photos large enough to cover a 640 x 448 view (BrusselsA, the default set's, left out;
# LePoint*, adam, city, corr and plant are narrower than the view: they cannot cover it 1:1)
VARIANT_PHOTOS = tuple(DATA / p for p in (
    "cmp_homogr_H/BostonA.jpg", "cmp_homogr_H/BruggeSquareA.jpg",
    "cmp_homogr_H/CapitalRegionA.jpg", "cmp_homogr_H/ExtremeZoomA.png",
    "cmp_homogr_H/WhiteBoardA.jpg", "cmp_homogr_H/boatA.png",
    "opencv_samples/graffiti_H13/graf1.png", "cmp_kusvod2_F/bookshA.png",
    "cmp_kusvod2_F/castleA.png", "cmp_kusvod2_F/kampaA.png", "cmp_kusvod2_F/leafsA.jpg",
    "cmp_kusvod2_F/shoutA.png", "cmp_kusvod2_F/zoomA.png",
    "opencv_samples/leuven_calibrated_pair/leuvenA.jpg"))  # fmt: skip
# per-frame magnitudes, drawn uniformly (zoom: |ratio - 1|), all above what a camera would still
# call static; signs drawn with probability 1/2
RANGES = {"pan_deg": (0.05, 0.5), "tilt_deg": (0.05, 0.5), "roll_deg": (0.1, 1.0),
          "zoom": (0.002, 0.015), "speed_m_per_frame": (0.005, 0.03)}  # fmt: skip
HFOV_DEG = (40.0, 90.0)  # the first frame's horizontal field of view, drawn uniformly
FRAME_HFOV_DEG = (15.0, 120.0)  # every frame's (a zoom's), else drawn again
CLIP_FRAMES, PHASE_FRAMES = (20, 80), (15, 40)  # frames of a one-phase clip, pairs of a phase
MAX_ZOOM_RATIO = 2.5  # largest / smallest focal of a clip: the photo is sampled at <= 1.6 px / px
MAX_PATH_M = 0.8  # a DIBR clip's path length (the default dolly's is 0.78 m)
MAX_OFFSET_M = 0.4  # and its farthest centre from the source's (the default's: 0.39 m)
FAMILIES = {"pan": ("pan_deg", "pan-right", "pan-left"),
            "tilt": ("tilt_deg", "tilt-up", "tilt-down"),
            "roll": ("roll_deg", "roll-cw", "roll-ccw"),
            "zoom": ("zoom", "zoom-in", "zoom-out")}  # fmt: skip
_SIZES: dict = {}


def draw_move(rng: np.random.Generator, family: str, sign: int = 0) -> dict:
    """A move of ``family`` (pan, tilt, roll, zoom, static, translation or one of TRANSLATION's
    primitives), its rate drawn from RANGES (``sign`` 0: random): {"primitives", "rates"}
    (and "speed_m_per_frame" for a translation)."""
    if family == "static":
        return {"primitives": ["static"], "rates": {}}
    if family == "translation" or family in TRANSLATION:
        p = str(rng.choice(list(TRANSLATION))) if family == "translation" else family
        speed = round(float(rng.uniform(*RANGES["speed_m_per_frame"])), 4)
        return {"primitives": [p], "speed_m_per_frame": speed,
                "rates": {"translation_direction": list(map(float, TRANSLATION[p]))}}  # fmt: skip
    name, pos, neg = FAMILIES[family]
    sign = sign or (1 if rng.random() < 0.5 else -1)
    v = sign * float(rng.uniform(*RANGES[name]))
    return {"primitives": [pos if sign > 0 else neg],
            "rates": {name: round(1 + v if name == "zoom" else v, 6)}}  # fmt: skip


def combine(*moves: dict) -> dict:
    out = {"primitives": [p for m in moves for p in m["primitives"]], "rates": {}}
    for m in moves:
        out["rates"] |= m["rates"]
        if "speed_m_per_frame" in m:
            out["speed_m_per_frame"] = m["speed_m_per_frame"]
    return out


def as_phases(moves: list[dict], pairs: list[int]) -> list[dict]:
    """GT phases of consecutive moves lasting ``pairs`` pairs each."""
    ends = np.cumsum([0, *pairs])
    return [{"frames": [int(a), int(b)], **m} for m, a, b in zip(moves, ends[:-1], ends[1:])]


def photo_scale_needed(R: np.ndarray, f: np.ndarray, f_ref: float, size) -> float:
    """The smallest scale of a photo of ``size`` (w, h) that, taken as the anchor's view at
    ``f_ref`` (``render_homography``), covers every frame of the path with a pixel to spare
    (inf where a frame looks away from it)."""
    corners = np.array([[0, 0, 1], [W - 1, 0, 1], [0, H - 1, 1], [W - 1, H - 1, 1.0]]).T
    q = R @ np.linalg.inv(np.stack([intrinsics(fk) for fk in f])) @ corners  # (n, 3, 4)
    if (q[:, 2] <= 0).any():
        return math.inf
    x, y = (np.abs(f_ref * q[:, i] / q[:, 2]).max() for i in (0, 1))
    return max((2 * (x + 1) + 1) / size[0], (2 * (y + 1) + 1) / size[1])


def aloe_geometry() -> tuple[int, int, float, float]:
    """The DIBR source's width, height and depth range (m), without building the scene."""
    if "aloe" not in _SIZES:
        d = cv2.imread(str(ALOE / "aloeGT.png"), cv2.IMREAD_UNCHANGED)
        v = d[d > 0].astype(float)
        _SIZES["aloe"] = (d.shape[1], d.shape[0], ALOE_FB / (v.max() + ALOE_DOFF),
                          ALOE_FB / (v.min() + ALOE_DOFF))  # fmt: skip
    return _SIZES["aloe"]


def dibr_covers(R: np.ndarray, C: np.ndarray, f: np.ndarray, margin: float = 0.05) -> bool:
    """Whether ``render_dibr``'s backward lookups stay inside the source on this path: the
    view's corners on the planes of the nearest and farthest depth (5 % beyond) fall inside it
    with 2 px to spare (at a fixed depth a view maps to the source by a homography, so its
    corners bound it; a pixel between the two depths lies between its two images)."""
    w, h, z0, z1 = aloe_geometry()
    K = intrinsics(ALOE_FOCAL, ((w - 1) / 2, (h - 1) / 2))
    corners = np.array([[0, 0, 1], [W - 1, 0, 1], [0, H - 1, 1], [W - 1, H - 1, 1.0]]).T
    for Rk, Ck, fk in zip(R, C, f):
        ray = Rk @ np.linalg.inv(intrinsics(fk)) @ corners
        if (ray[2] <= 0).any():
            return False
        for z in (z0 * (1 - margin), z1 * (1 + margin)):
            t = (z - Ck[2]) / ray[2]
            if (t <= 0.1).any():
                return False
            uv = K @ (Ck[:, None] + t * ray)
            u, v = uv[0] / uv[2], uv[1] / uv[2]
            if u.min() < 2 or v.min() < 2 or u.max() > w - 3 or v.max() > h - 3:
                return False
    return True


def _photo_size(path: Path) -> tuple[int, int]:
    if path not in _SIZES:
        im = cv2.imread(str(path))
        if im is None:
            raise FileNotFoundError(path)
        _SIZES[path] = (im.shape[1], im.shape[0])
    return _SIZES[path]


def place(rng: np.random.Generator, spec: dict) -> bool:
    """Whether the clip can be rendered as drawn: every frame's field of view in
    FRAME_HFOV_DEG, the zoom within MAX_ZOOM_RATIO; a photo clip gets a photo drawn among those
    that cover it at a scale <= 1 (the smallest scale that covers it, 2 % to spare: most of
    the photo is seen) and none is no; a DIBR clip must stay within MAX_PATH_M, MAX_OFFSET_M
    (its disocclusions then as large as the default set's) and the source."""
    n = spec["n_frames"]
    R, C, f = camera_path(spec["phases"], n, focal=spec["focal_px"])
    hfov = 2 * np.degrees(np.arctan(W / 2 / f))
    if hfov.min() < FRAME_HFOV_DEG[0] or hfov.max() > FRAME_HFOV_DEG[1]:
        return False
    if f.max() / f.min() > MAX_ZOOM_RATIO:
        return False
    if spec["source"] == "aloe":
        path = float(np.linalg.norm(np.diff(C, axis=0), axis=1).sum())
        offset = float(np.linalg.norm(C, axis=1).max())
        return path <= MAX_PATH_M and offset <= MAX_OFFSET_M and dibr_covers(R, C, f)
    need = {p: photo_scale_needed(R, f, f[n // 2], _photo_size(p)) for p in VARIANT_PHOTOS}
    ok = [p for p, s in need.items() if s <= 1 / 1.02]
    if not ok:
        return False
    p = ok[int(rng.integers(len(ok)))]
    spec["photo"] = str(p)
    spec["photo_scale"] = math.ceil(1.02 * need[p] * 1e4) / 1e4
    return True


def variant_specs(seed: int) -> dict[str, dict]:
    """A held-out set of clips drawn from ``seed`` (numpy's default Generator), named as
    ``clip_specs``' (each with its ``focal_px`` at the first frame, and ``photo`` /
    ``photo_scale`` for a photo clip): ``static``; the 8 rotations and zooms alone; 3 pairs of
    them at once (``pan-left+tilt-up``: 3 of the 6 pairs of families, random signs); 2 photo
    composites (``composite-1``, ``-2``: 2-4 phases of PHASE_FRAMES pairs each, among static,
    one move and a pair of moves, consecutive phases named differently); 3 translations (3 of
    the 6) and ``aloe-composite`` (DIBR: 2-4 phases with a translation followed by a rotation
    of the same camera, the others static, translations or rotations and zooms). A one-phase
    clip has CLIP_FRAMES frames; the focal is drawn from HFOV_DEG; a clip that cannot be
    rendered as drawn (``place``) is drawn again, whole."""
    rng = np.random.default_rng(seed)
    specs: dict[str, dict] = {}
    fams = list(FAMILIES)

    def n_pairs(lo_hi=(CLIP_FRAMES[0] - 1, CLIP_FRAMES[1] - 1)):
        return int(rng.integers(lo_hi[0], lo_hi[1] + 1))

    def add(name, source, draw):
        for _ in range(1000):
            hfov = float(rng.uniform(*HFOV_DEG))
            phases = draw()
            spec = {"n_frames": phases[-1]["frames"][1] + 1, "source": source, "phases": phases,
                    "focal_px": round(W / 2 / math.tan(math.radians(hfov) / 2), 2)}  # fmt: skip
            if place(rng, spec):
                specs[name or "+".join(phases[0]["primitives"])] = spec
                return
        raise RuntimeError(f"variant {seed}: no renderable draw of {name}")

    def composite(pick, fixed=None):
        while True:
            k = int(rng.integers(2, 5))
            moves = [pick() for _ in range(k)]
            if fixed:
                i = int(rng.integers(k - 1))
                moves[i : i + 2] = fixed()
            names = [sorted(m["primitives"]) for m in moves]
            if all(a != b for a, b in zip(names, names[1:])):
                return as_phases(moves, [n_pairs(PHASE_FRAMES) for _ in moves])

    def photo_phase():
        kind = str(rng.choice(["static", "one", "pair"], p=[0.25, 0.6, 0.15]))
        if kind == "static":
            return draw_move(rng, "static")
        a, b = rng.choice(fams, 2, replace=False)
        return draw_move(rng, a) if kind == "one" else combine(draw_move(rng, a), draw_move(rng, b))

    def aloe_phase():
        kind = str(rng.choice(["static", "translation", *fams], p=[0.3, 0.3, *[0.1] * 4]))
        return draw_move(rng, kind)

    add("static", "photo", lambda: as_phases([draw_move(rng, "static")], [n_pairs()]))
    for fam in fams:
        for sign in (-1, 1) if fam == "pan" else (1, -1):  # clip_specs' order
            name = FAMILIES[fam][1 if sign > 0 else 2]
            add(name, "photo", lambda f=fam, s=sign: as_phases([draw_move(rng, f, s)], [n_pairs()]))
    pairs = [(a, b) for i, a in enumerate(fams) for b in fams[i + 1 :]]
    for j in rng.choice(len(pairs), 3, replace=False):
        a, b = pairs[j]
        draw = rng.choice([-1, 1], 2)
        add(None, "photo",
            lambda a=a, b=b, s=draw: as_phases([combine(draw_move(rng, a, int(s[0])),
                                                        draw_move(rng, b, int(s[1])))],
                                               [n_pairs()]))  # fmt: skip
    for i in (1, 2):
        add(f"composite-{i}", "photo", lambda: composite(photo_phase))
    for j in rng.choice(len(TRANSLATION), 3, replace=False):
        t = list(TRANSLATION)[j]
        add(t, "aloe", lambda t=t: as_phases([draw_move(rng, t)], [n_pairs()]))

    def translate_then_turn():
        return [draw_move(rng, "translation"), draw_move(rng, str(rng.choice(fams[:3])))]

    add("aloe-composite", "aloe", lambda: composite(aloe_phase, translate_then_turn))
    return specs
