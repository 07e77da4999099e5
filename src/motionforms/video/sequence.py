"""From the pairs' motions to the phases of the sequence: key pairs, focal, readings, names.

:class:`Sequence` holds what the reading of any run of frames needs (the tracks, the
consecutive pairs' fits, the focal) and reads a phase (:meth:`Sequence.read`): its key pairs
analysed by the papers' method, its model (the camera turned and zoomed, or it moved), its
rates, totals and names. :meth:`Sequence.phases` reads the change points' phases and merges
neighbours that read the same, or a moving phase and a neighbour that moves the image alike
and shows the move's parallax or is too short to have shown it (:meth:`Sequence._alike`): a
translation's image motion changes as the tracks on the near and the far surfaces come and
go, so its change points cut one move in several.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .. import catalog
from ..analysis import DEFAULT_MIN_NOISE_PX, MIN_MATCHES, analyze
from ..estimation.geometry import epipolar_residuals
from ..options import VideoOptions
from .motion import RotationMotion, TranslationMotion, fit_rotation, fit_translation
from .phases import change_points, combine
from .primitives import name_primitives
from .tracking import Frames, Tracks, remeasure

__all__ = ["Sequence", "analysed", "rate", "reading"]

_ROT = ("pan_deg", "tilt_deg", "roll_deg")
_AXIS = {"pan_deg": 1, "tilt_deg": 0, "roll_deg": 2}  # the rotation vector's component


def rate(value: float, std: float, digits: int = 6) -> dict:
    return {"value": round(float(value), digits), "std": round(float(std), digits)}


def _direction(C, std) -> dict:
    return {"value": [round(float(v), 5) for v in C], "std": [round(float(v), 5) for v in std]}


def analysed(x1, x2, size, focal, principal_point, cases, seed, opts, floor,
             distortion: bool = True, lens=None) -> dict:  # fmt: skip
    """The papers' analysis of one pair, as the JSON's pair fields (and ``_analysis``);
    ``lens``: the clip's known lens (``analyze``'s)."""
    if len(x1) < max(MIN_MATCHES, opts.min_tracks):
        return {"status": "degenerate", "reason": f"only {len(x1)} matches", "selected": None}
    # the frame-0 focal, given to first views that may have zoomed since: not judged there
    options = replace(
        opts.analysis,
        plausibility=replace(opts.analysis.plausibility, given_focal_first_view=False),
    )
    a = analyze(x1, x2, image_size=size, focal=focal, principal_point=principal_point,
                seed=seed, cases=cases, min_noise_px=floor, distortion=distortion,
                lens=lens, options=options)  # fmt: skip
    d = a.to_dict()
    out = {k: d[k] for k in ("status", "reason", "selected", "parameters", "noise_px")}
    par = (a.h_vs_f or {}).get("parallax")
    out["parallax_z"] = None if not par else par.get("z")
    out["_analysis"] = a
    return out


def moving_f(an, measured: bool = False):
    """The F of a pair that shows that the camera moved, or None: the selected F, or the best
    F where the criterion prefers it and its parallax is significant although the selection
    kept the H for its planar share. That share (COLMAP's test, in the selection)
    guards a reconstruction against a plane's degenerate F; whether the camera moved is
    asked of the criterion and the parallax, and a far wall holding most tracks behind a near
    object is a video's common case of a share above it with a translation. With
    ``measured`` (the pair measured again across its baseline, :func:`.tracking.remeasure`,
    so that the plane hypothesis leaves noise only), parallax beyond chance is enough: the
    criterion keeps the H of a slow dolly whose parallax only a fifth of the tracks carry."""
    if an is None or an.status != "ok":
        return None
    if an.selected.kind == "F":
        return an.selected
    hf = an.h_vs_f or {}  # "planar": the F won by the criterion and showed parallax
    if hf.get("why") == "planar" or (measured and (hf.get("parallax") or {}).get("significant")):
        return next((c for c in an.ranking if c.form == hf["f"]), None)
    return None


def turns(form: str) -> bool:
    """Whether some case of the form rotates (the catalog's common description of its cases
    says "no rotation" where none does)."""
    return "no rotation" not in catalog.form(form).common.split("; ")


def translation(an, cand, x1, x2, centre, f) -> TranslationMotion | None:
    """The rotation-and-translation case fitted to the F's inliers (through its lens model);
    a pure translation where no case of the F's form rotates (the papers' selection said so:
    over a long baseline a wrong focal would otherwise turn into a spurious rotation)."""
    F = an.matrix_px(cand)
    u1, u2 = an.undistort_px(x1, 1), an.undistort_px(x2, 2)
    inl = np.abs(epipolar_residuals(F, u1, u2)) <= 3 * max(an.sigma * an.coordinates.scale, 1e-3)
    return fit_translation(u1[inl], u2[inl], centre, f, F, rotation=turns(cand.form))


def floors(px: float, f: float, size) -> dict:
    """The smallest visible rates: ``px`` pixels of image motion per frame, at the centre for
    a pan or tilt, at the border for a roll or a zoom (:mod:`.primitives`)."""
    border = float(np.hypot(*size)) / 2
    return {"pan_deg": np.degrees(px / f), "tilt_deg": np.degrees(px / f),
            "roll_deg": np.degrees(px / border), "zoom": px / border}  # fmt: skip


def translation_floors(noise: float, frames: int, flow: float, z: float, f: float, size) -> dict:
    """The smallest visible rates of a moving camera whose key pairs' noise is ``noise`` px
    over ``frames`` frames: a rotation's as :func:`floors`; a component of the direction's
    must move the image by z noise levels against the translation's own image motion
    ``flow`` (px): a sideways or vertical component moves it by ``f |C| / Z``, a forward one
    by ``r |C| / Z`` at the border ``r`` only."""
    lim = floors(z * noise / frames, f, size)
    share = z * noise / max(flow, 1e-12)
    r = float(np.hypot(*size)) / 2
    lim["translation"] = [share, share, share * max(f / r, 1.0)]
    return lim


def reading(an, x1, x2, centre, f, frames: int, size, opts) -> dict:
    """Primitives and per-frame rates of a pair on its own (the first frame against the last):
    the translation case where it shows that the camera moved, else the rotation-and-zoom."""
    rates: dict = {}
    z = opts.significance
    cand = moving_f(an)
    t = translation(an, cand, x1, x2, centre, f) if cand is not None else None
    if t is not None:
        rates["translation_direction"] = _direction(t.C, np.sqrt(np.diag(t.cov_C)))
        rho, srho = t.rho, np.sqrt(np.diag(t.cov_rho))
        lim = translation_floors(t.sigma, frames, t.flow_px, z, f, size)
    else:
        m = fit_rotation(x1, x2, centre, f, samples=opts.samples) if len(x1) >= 4 else None
        if m is None:
            return {"primitives": [], "rates": {}}
        rho, srho = m.rho, m.std[:3]
        lim = floors(z * m.sigma / frames, f, size)
        s = m.s ** (1 / frames)
        rates["zoom"] = rate(s, s * m.std[3] / frames, 8)
    for key in _ROT:
        i = _AXIS[key]
        rates[key] = rate(np.degrees(rho[i]) / frames, np.degrees(srho[i]) / frames)
    return {"primitives": name_primitives(rates, z, lim), "rates": rates}


def keyframes(tracks: Tracks, a: int, b: int, share: float) -> list[int]:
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


@dataclass
class Reading:
    """A phase read: its JSON segment, its pairs' entries, whether the camera moved."""

    a: int
    b: int
    segment: dict
    rows: list[dict]
    moved: bool = False
    fitted: bool = True
    keys: list = field(default_factory=list)


@dataclass
class Sequence:
    """Everything the reading of a run of frames needs (see the module docstring)."""

    size: tuple[int, int]
    fps: float
    tracks: Tracks
    motions: list[RotationMotion | None]
    centre: np.ndarray
    f0: float  # the working focal the pairs were fitted at
    focal: float | None  # the user's
    cases: bool
    seed: int
    opts: VideoOptions
    bar: object = None
    frames: Frames | None = None  # the kept frames, by frame number, for :meth:`remeasured`
    #: whether the key pairs test for a lens (not where the tracks are undistorted already)
    lens_tests: bool = True
    _keys: dict = field(default_factory=dict)
    focal_info: dict = field(default_factory=dict)

    def __post_init__(self):
        logs = np.array([np.log(m.s) if m else 0.0 for m in self.motions])
        self.zoom_at = np.concatenate([[0.0], np.cumsum(logs)])  # log focal ratio to frame 0
        self.f_ref, self.rel = np.log(self.focal or self.f0), 0.0
        self.fitted_at = [self.f0] * len(self.motions)  # the focal each pair was fitted at

    # ---------------------------------------------------------------------------- key pairs

    def key(self, ka: int, kb: int, cases: bool = True) -> dict:
        """The papers' analysis of the pair of kept frames ``ka``, ``kb`` (cached); without
        ``cases`` (the halves that only test for a move), no backtracking."""
        if (ka, kb) in self._keys and cases and not self._keys[ka, kb]["_cases"]:
            del self._keys[ka, kb]  # analysed for the move only: now with its cases
        if (ka, kb) not in self._keys:
            e = self._entry(*self.tracks.matches(ka, kb), ka, kb, cases)
            moved = moving_f(e.get("_analysis"))
            if moved is None and (e.get("parallax_z") or 0.0) > self.opts.significance:
                e = self.remeasured(e, cases)
                moved = moving_f(e.get("_analysis"), measured="remeasured" in e)
            e["_moving"], e["_moving_f"] = (e if moved is not None else None), moved
            self._keys[ka, kb] = e
        return self._keys[ka, kb]

    def remeasured(self, e: dict, cases: bool) -> dict:
        """Key pair ``e`` analysed again on its tracks measured across the pair
        (:func:`.tracking.remeasure`, by the best H), where the frames are kept and no lens
        was adopted; ``e`` as it was otherwise. Through an adopted lens model the warp is
        possible, but a lens model that absorbed part of the parallax would stay: a held-out
        truck right, whose key pairs had adopted a division model with 73 px at the corner
        (the analysis now refuses it: it makes the F fit worse), read again through it as a
        pan right with a truck left (the sign wrong). Without the lens
        model, a pan through a lens of that strength reads as a pan with a truck and a dolly
        (the distortion's residuals are parallax to an H): the lens stays, and such pairs
        keep their reading (a truck or a dolly read as a pan or a zoom). Measured again, the
        pair is analysed without a lens model: the frames and their lens are the same, and
        the tracks' analysis adopted none (across a default dolly's 4-frame key pair, the
        tracks measured again had adopted one that took all of its parallax, z 5.2 -> -2.9)."""
        an = e.get("_analysis")
        x1, _, ka, kb = e["_x"]
        fr = self.tracks.frames
        kept = self.frames is not None and fr[ka] in self.frames and fr[kb] in self.frames
        if not kept or an is None or an.status != "ok" or (an.distortion or {}).get("adopted"):
            return e
        H = an.matrix_px(next(c for c in an.ranking if c.kind == "H"))
        x2, keep = remeasure(self.frames[fr[ka]], self.frames[fr[kb]], x1, H,
                             self.opts.tracking)  # fmt: skip
        if keep.sum() < max(MIN_MATCHES, self.opts.min_tracks):
            return e  # too few measured again: the tracks' reading stands
        again = {"tracks": len(keep), "kept": int(keep.sum()),
                 "parallax_z_tracked": e.get("parallax_z")}  # fmt: skip
        return self._entry(x1[keep], x2[keep], ka, kb, cases, lens=False, remeasured=again)

    def _entry(self, x1, x2, ka: int, kb: int, cases: bool, lens: bool = True,
               **extra) -> dict:  # fmt: skip
        """The JSON entry of key pair ``ka``, ``kb`` on matches ``x1``, ``x2`` (``extra``
        after its ``matches``), with the papers' analysis (``lens``: whether it may adopt a
        lens model) and what the reading needs."""
        fr = self.tracks.frames
        e = {"frames": [fr[ka], fr[kb]], "kind_of_pair": "key", "matches": len(x1), **extra}
        e.update(analysed(x1, x2, self.size, self.focal, self.centre, self.cases and cases,
                          self.seed, self.opts, DEFAULT_MIN_NOISE_PX,
                          lens and self.lens_tests))  # fmt: skip
        e["_x"], e["_cases"] = (x1, x2, ka, kb), cases
        return e

    def moving(self, e: dict) -> dict | None:
        """The pair that shows that the camera moved over key pair ``e``: itself where the
        papers' criterion selects an F, else the first of the shorter baselines from its start
        that does, in half-octave steps (``ladder``) down to 2 frames.

        As Torr's and libmv's key frames, the baseline is where the evidence for an F is: a
        translation's parallax grows with the baseline, but so does the loss of the tracks
        that carry it (near points move fastest, out of the image or of the tracker's reach),
        and where one far surface keeps most of the remaining tracks a dolly's H explains them
        within the noise. A slow dolly's F wins in a window of baselines (at 36 of 48 frames,
        not at 24 or 48), which octave steps miss; a rotating camera gives an H at every one.
        The search stops at a baseline without parallax beyond chance (issue 10's test, the
        analysis's ``h_vs_f``): parallax grows with the baseline, and where none shows there
        is none for a shorter one to find (most key pairs of a turning camera stop at once)."""
        if "_moving_of" not in e:
            ka = e["_x"][2]
            found = e["_moving"]
            z = e.get("parallax_z") or 0.0
            for span in self.ladder(e["_x"][3] - ka):
                if found is not None or z < self.opts.significance:
                    break
                sub = self.key(ka, ka + span, cases=False)
                found, z = sub["_moving"], sub.get("parallax_z") or 0.0
            e["_moving_of"] = found
        return e["_moving_of"]

    @staticmethod
    def ladder(span: int) -> list[int]:
        """Baselines shorter than ``span`` in half-octave steps, longest first, down to 2."""
        out, s = [], span / np.sqrt(2)
        while round(s) >= 2:
            if not out or round(s) < out[-1]:
                out.append(round(s))
            s /= np.sqrt(2)
        return [b for b in out if b < span]

    def shown_at(self, e: dict) -> int | None:
        """The shortest baseline (down the ladder from ``e``'s start) at which the move shows."""
        m = self.moving(e)
        if m is None:
            return None
        ka, kb = m["_x"][2], m["_x"][3]
        for span in self.ladder(kb - ka):
            if self.key(ka, ka + span, False)["_moving"] is None:
                break
            kb = ka + span
        return kb - ka

    def keys(self, a: int, b: int) -> list[dict]:
        ks = keyframes(self.tracks, a, b, self.opts.key_shared)
        return [self.key(ka, kb) for ka, kb in zip(ks, ks[1:])]

    def _moved(self, entries: list[dict]) -> bool:
        """Most of the key pairs' baseline shows that the camera moved."""
        span = sum(e["_x"][3] - e["_x"][2] for e in entries) or 1
        moved = sum(e["_x"][3] - e["_x"][2] for e in entries if self.moving(e) is not None)
        return moved > span / 2

    def focal_at(self, k: int) -> float:
        return float(np.exp(self.f_ref + self.zoom_at[k]))

    # -------------------------------------------------------------------------------- focal

    def estimate_focal(self, runs: list[tuple[int, int]]) -> dict:
        """The focal from the key pairs of the phases that turned (Hartley), carried to frame
        0 by the zoom ratios; a focal outside the plausible fields of view is not a camera's."""
        opts = self.opts
        lo, hi = opts.analysis.plausibility.fov_deg
        w = self.size[0]
        f_lo, f_hi = w / 2 / np.tan(np.radians(hi) / 2), w / 2 / np.tan(np.radians(lo) / 2)
        est = []
        for a, b in runs if not self.focal else []:
            entries = self.keys(a, b)
            if self._moved(entries):
                continue
            for e in entries:
                if e.get("_analysis") is None:
                    continue
                x1, x2, ka, kb = e["_x"]
                m = fit_rotation(x1, x2, self.centre, self.f0, estimate_focal=True,
                                 samples=opts.samples, seed=self.seed)  # fmt: skip
                if m is None or not np.isfinite(m.focal_std or np.inf):
                    continue
                e["focal_px"] = rate(m.focal, m.focal_std, 2)
                if m.focal_std < opts.focal_rel_std * m.focal and f_lo <= m.focal <= f_hi:
                    est.append((np.log(m.focal) - self.zoom_at[ka], m.focal_std / m.focal))
        if self.focal:
            source, rel = "given", 0.0
        elif est:
            # the key pairs' estimates averaged, the error inflated by their dispersion where
            # it exceeds their own errors (Birge's ratio: the tracks' systematic errors)
            v, s = np.array(est).T
            tot, se, _ = combine(v, s)
            self.f_ref, rel, source = tot / len(v), se / len(v), "estimated"
        else:
            rel, source = None, "assumed"
        self.rel = rel or 0.0
        self.focal_known = rel is not None
        f = float(np.exp(self.f_ref))
        self.focal_info = {"value_px": round(f, 2),
                           "std_px": None if rel is None else round(float(f * rel), 2),
                           "source": source, "at_frame": self.tracks.frames[0]}  # fmt: skip
        return self.focal_info

    def _refit(self) -> bool:
        """The consecutive pairs fitted again at the focal of their frame, where it is known
        and not the working one: the perspective terms of a pan at a wrong focal bias it (5 %
        at 40 % off)."""
        if not self.focal_known:
            return False
        changed = False
        for k, m in enumerate(self.motions):
            f = self.focal_at(k)
            if m is None or abs(np.log(f / self.fitted_at[k])) < 1e-6:
                continue
            x1, x2 = self.tracks.matches(k, k + 1)
            c = self.fitted_at[k] / f
            start = replace(m, rho=m.rho * [c, c, 1], focal=f)
            new = fit_rotation(x1, x2, self.centre, f, start=start)
            if new is not None:
                self.motions[k], self.fitted_at[k], changed = new, f, True
        return changed

    def pair_rates(self, k: int) -> dict | None:
        """Consecutive pair ``k`` read as a turn and zoom, at the focal of its frame:
        {key: (value, std)} per frame, ``log_zoom`` for the zoom."""
        m = self.motions[k]
        if m is None:
            return None
        c = self.fitted_at[k] / self.focal_at(k)  # the shift measured is f * rho
        out = {}
        for key in _ROT:
            i = _AXIS[key]
            v, s = np.degrees(m.rho[i]), np.degrees(m.std[i])
            if key != "roll_deg":
                v, s = v * c, float(np.hypot(s * c, v * c * self.rel))
            out[key] = (float(v), float(s))
        out["log_zoom"] = (float(np.log(m.s)), float(m.std[3]))
        return out

    # ------------------------------------------------------------------------------ phases

    def _cuts(self) -> list[list[tuple[int, int, bool]]]:
        """The change points of the pairs' image motion, in groups of neighbours that the
        consecutive pairs alone name alike (read as one before any key pair is analysed:
        a pan's rate that wavers cuts it in several, a translation's as its tracks come and
        go)."""
        motions, n = self.motions, len(self.motions)
        half = float(np.hypot(*self.size)) / 2
        y, sd = np.zeros((n, 4)), np.ones((n, 4))
        for k, m in enumerate(motions):  # image motion in px: shift x, shift y, turn, scale
            if m is not None:
                f = self.fitted_at[k]
                y[k] = [f * m.rho[1], f * m.rho[0], half * m.rho[2], half * np.log(m.s)]
                sd[k] = m.std[[1, 0, 2, 3]] * [f, f, half, half]
        runs, k = [], 0  # runs of fitted pairs, cut by the pairs that could not be fitted
        while k < n:
            j = k
            while j < n and (motions[j] is None) == (motions[k] is None):
                j += 1
            runs.append((k, j, motions[k] is not None))
            k = j
        groups: list[list[tuple[int, int, bool]]] = []
        for a, b, fitted in runs:
            if not fitted:
                groups.append([(a, b, False)])
                continue
            for p, q in change_points(y[a:b], sd[a:b]):
                last = groups[-1] if groups else None
                if (
                    last
                    and last[-1][2]
                    and last[-1][1] == a + p
                    and self._pair_names(last[0][0], a + p) == self._pair_names(a + p, a + q)
                ):
                    last.append((a + p, a + q, True))
                else:
                    groups.append([(a + p, a + q, True)])
        return groups

    def _consecutive(self, a: int, b: int) -> tuple[dict, float]:
        """The consecutive pairs ``a .. b`` read as a turn and zoom: {key: (total, its
        standard error)} (``log_zoom`` for the zoom) and their median noise (px)."""
        pp = [p for p in (self.pair_rates(k) for k in range(a, b)) if p]
        totals = {key: combine([p[key][0] for p in pp], [p[key][1] for p in pp])[:2]
                  for key in (*_ROT, "log_zoom")}  # fmt: skip
        return totals, float(np.median([self.motions[k].sigma for k in range(a, b)]))

    def _pair_names(self, a: int, b: int) -> list[str]:
        """The names the consecutive pairs ``a .. b`` give as a turn and zoom."""
        totals, noise = self._consecutive(a, b)
        n, rates = b - a, {}
        for key, (tot, se) in totals.items():
            if key == "log_zoom":
                rates["zoom"] = {"value": np.exp(tot / n), "std": se / n}
            else:
                rates[key] = {"value": tot / n, "std": se / n}
        z = self.opts.significance
        return name_primitives(rates, z, floors(z * noise / n, self.focal_at(a), self.size))

    def phases(self) -> list[Reading]:
        """Change points, readings, and the merging of neighbours that read alike; twice when
        the focal shows. The focal comes from the phases that the first reading found turning
        (their key pairs, once merged, span the turns); the pairs are then fitted at it and the
        sequence cut and read again (at a wrong focal a pan's perspective terms leak into its
        scale, which moves as the tracks cross the image). The key pairs' analyses do not
        depend on the focal and are reused."""
        first = self._read_all(self._cuts())
        self.estimate_focal([(r.a, r.b) for r in first if r.fitted and not r.moved])
        return self._read_all(self._cuts()) if self._refit() else first

    def _read_all(self, groups: list[list[tuple[int, int, bool]]]) -> list[Reading]:
        done: list[Reading] = []
        for i, group in enumerate(groups):
            for r in self._read_group(group):
                while done and r.fitted and done[-1].fitted and self._alike(done[-1], r):
                    r = self.read(done.pop().a, r.b)
                done.append(r)
            if self.bar:
                self.bar(i + 1, len(groups))
        return done

    def _read_group(self, group: list[tuple[int, int, bool]]) -> list[Reading]:
        """A group of change points read as one; where it moved, its pieces read one by one
        and merged as neighbours are (:meth:`_alike`): a pedestal's pairs read as a tilt, and
        a pedestal then a tilt had become one phase read as both (with the translation against
        its sign)."""
        a, b, fitted = group[0][0], group[-1][1], group[0][2]
        if not fitted:
            return [self.unfitted(a, b)]
        whole = self.read(a, b)
        if not whole.moved or len(group) == 1:
            return [whole]
        out: list[Reading] = []
        for p, q, _ in group:
            r = self.read(p, q)
            # pieces that both moved are the one move (a short piece's translation fit can
            # name a turn with it that the whole does not show)
            while out and ((out[-1].moved and r.moved) or self._alike(out[-1], r)):
                r = self.read(out.pop().a, q)
            out.append(r)
        return out

    def _alike(self, p: Reading, q: Reading) -> bool:
        """Neighbours are one phase when they read the same, or when one moved and the other
        moves the image alike (the consecutive pairs name in it a part of what they name in
        the mover, and not "static") and either

        * shows parallax beyond chance on every key pair (:func:`.selection.parallax`),
          only not enough for the criterion to prefer the F: the move went on, with fewer of
          the near tracks that carry it (they move fastest and leave the image first: a
          pedestal's last frames had read as a tilt); or
        * shows no less parallax than the mover's key pair of the same baseline beside the
          cut, within chance (their z-scores differ by at most ``significance`` times
          sqrt 2): nothing says the move stopped, as when the other is too short for either
          to show it. Where the mover shows more, beyond chance, the move stopped (a
          pedestal, then a tilt). A consecutive pair (no baseline) joins a mover whose move
          showed.

        A translation's image motion changes as the tracks on the near and the far surfaces
        come and go, which cuts one move in several; where the image motion differs (a
        pedestal, then a tilt the other way), the cut stands."""
        if p.segment["primitives"] == q.segment["primitives"]:
            return True
        if p.moved == q.moved:
            return False
        mover, other = (p, q) if p.moved else (q, p)
        names = set(self._pair_names(other.a, other.b))
        if "static" in names or not names <= set(self._pair_names(mover.a, mover.b)):
            return False
        sig = self.opts.significance
        if other.keys and all((e.get("parallax_z") or 0.0) > sig for e in other.keys):
            return True
        base = max((e["_x"][3] - e["_x"][2] for e in other.keys), default=0)
        base = min(base, mover.b - mover.a)
        if base < 2:  # a consecutive pair: no parallax to compare
            return any(self.shown_at(e) is not None for e in mover.keys)
        # the mover's key pair of that baseline beside the cut, against the other's
        ka = mover.a if mover.a >= other.b else mover.b - base
        z_mover = self.key(ka, ka + base, cases=False).get("parallax_z") or 0.0
        z_other = min(e.get("parallax_z") or 0.0 for e in other.keys)
        return z_mover - z_other <= sig * np.sqrt(2)

    def unfitted(self, a: int, b: int) -> Reading:
        fr = self.tracks.frames
        seg = self._segment(a, b)
        seg.update(primitives=[], rates={}, totals={}, model=None, form=None, case=None,
                   description="too few tracks", words="not enough tracks to say")  # fmt: skip
        rows = [{"frames": [fr[k], fr[k + 1]], "kind_of_pair": "consecutive", "matches": 0,
                 "status": "degenerate", "reason": "too few tracks", "primitives": [],
                 "rates": {}} for k in range(a, b)]  # fmt: skip
        return Reading(a, b, seg, rows, fitted=False)

    def _segment(self, a: int, b: int) -> dict:
        fr, fps = self.tracks.frames, self.fps
        times = [round(fr[a] / fps, 3), round(fr[b] / fps, 3)] if fps else None
        return {"frames": [fr[a], fr[b]], "pairs": b - a, "time_s": times}

    def read(self, a: int, b: int) -> Reading:
        """One phase: its model (turned or moved), rates, totals, names; its pairs' entries."""
        z = self.opts.significance
        entries = self.keys(a, b)
        n = b - a
        rates: dict = {}
        totals: dict = {}
        moved = self._moved(entries)
        moving = []
        if moved:
            for e in entries:
                m = self.moving(e)
                if m is not None:
                    x1, x2, ka, kb = m["_x"]
                    an = m["_analysis"]
                    t = translation(an, m["_moving_f"], x1, x2, self.centre, self.focal_at(ka))
                    if t is not None:
                        moving.append((t, kb - ka))
            moved = bool(moving)
        if moved:
            lim = self._translation(moving, n, rates, totals)
            model = "rotation and translation (p3g1f2s1c1, R4, T2)"
        else:
            lim = self._rotation(entries, a, b, rates, totals)
            model = "rotation and zoom (p3g1f3s1c1, R4, T1)"
        prims = name_primitives(rates, z, lim)
        key = next((e for e in entries if e.get("selected")), None)
        form = key["selected"]["form"] if key else None
        case = (key.get("parameters") or {}).get("case") if key else None
        seg = self._segment(a, b)
        seg.update(primitives=prims, rates=rates, totals=totals, model=model, form=form,
                   case=case, description=catalog.form(form).description if form else
                   "no form selected", words=_words(prims, rates, totals))  # fmt: skip
        rows = []
        fr = self.tracks.frames
        for k in range(a, b):
            m, p = self.motions[k], self.pair_rates(k)
            row = {"frames": [fr[k], fr[k + 1]], "kind_of_pair": "consecutive",
                   "matches": int(m.inliers.size), "inliers": int(m.inliers.sum()),
                   "noise_px": round(m.sigma, 4), "status": "ok", "primitives": prims}  # fmt: skip
            if moved:
                row["rates"] = {k_: rates[k_] for k_ in ("translation_direction", *_ROT)}
                row["rates_from"] = "the phase's key pairs (a translation shows over many frames)"
            else:
                row["rates"] = {k_: rate(*p[k_]) for k_ in _ROT}
                lz, slz = p["log_zoom"]
                row["rates"]["zoom"] = rate(np.exp(lz), np.exp(lz) * slz, 8)
            rows.append(row)
        for e in entries:
            rows.append({**e, "primitives": prims, "rates": rates, "rates_from": "the phase"})
        return Reading(a, b, seg, rows, moved, keys=entries)

    def _translation(self, moving, n, rates, totals) -> dict:
        """A moving phase's direction (the key pairs' unit directions averaged with weights
        1 / their variance: a unit vector's covariance is singular along it), its rotation, and
        the smallest visible rates: over the phase, z times the key pairs' noise (a rotation),
        or that noise against the translation's own image motion (a direction component)."""
        w = np.array([1 / max(np.trace(t.cov_C), 1e-18) for t, _ in moving])
        w /= w.sum()
        C = sum(wk * t.C for wk, (t, _) in zip(w, moving))
        C /= np.linalg.norm(C)
        cov = sum(wk**2 * t.cov_C for wk, (t, _) in zip(w, moving))
        rates["translation_direction"] = _direction(C, np.sqrt(np.maximum(np.diag(cov), 0)))
        frames = sum(bl for _, bl in moving)
        rho = np.degrees(sum(t.rho for t, _ in moving))
        srho = np.degrees(np.sqrt(sum(np.diag(t.cov_rho) for t, _ in moving)))
        for key in _ROT:
            i = _AXIS[key]
            rates[key] = rate(rho[i] / frames, srho[i] / frames)
            totals[key] = rate(rho[i] * n / frames, srho[i] * n / frames)
        noise = float(np.median([t.sigma for t, _ in moving]))
        flow = sum(t.flow_px for t, _ in moving)
        z = self.opts.significance
        return translation_floors(noise, frames, flow, z, self.focal_at(0), self.size)

    def _rotation(self, entries, a, b, rates, totals) -> dict:
        """A turning phase's rates and totals. Two measures of its totals: the sum of its
        consecutive pairs, and the chain of its key pairs (long baselines, less drift); the
        key pairs' is reported, and the gap between the two is added to its standard error as
        the systematic error. The smallest visible rates: z point-noises over the phase."""
        n = b - a
        consecutive, noise = self._consecutive(a, b)
        keyrot = []
        for e in entries:
            x1, x2, ka, kb = e["_x"]
            m = fit_rotation(x1, x2, self.centre, self.focal_at(ka), samples=self.opts.samples)
            if m is None:
                keyrot = None
                break
            keyrot.append(m)
        for key, (tot, se) in consecutive.items():
            if keyrot:
                if key == "log_zoom":
                    kt = sum(np.log(m.s) for m in keyrot)
                    ks = np.sqrt(sum(m.std[3] ** 2 for m in keyrot))
                else:
                    i = _AXIS[key]
                    kt = sum(np.degrees(m.rho[i]) for m in keyrot)
                    ks = np.sqrt(sum(np.degrees(m.std[i]) ** 2 for m in keyrot))
                    if key != "roll_deg":
                        ks = float(np.hypot(ks, kt * self.rel))
                tot, se = kt, float(np.hypot(ks, kt - tot))
            if key == "log_zoom":
                rates["zoom"] = rate(np.exp(tot / n), np.exp(tot / n) * se / n, 8)
                totals["zoom"] = rate(np.exp(tot), np.exp(tot) * se)
            else:
                rates[key] = rate(tot / n, se / n)
                totals[key] = rate(tot, se)
        # the noise of a point in the measures that gave the totals (the key pairs' residuals
        # hold the model's own errors too: a principal point a little off, over many frames)
        if keyrot:
            noise = max(noise, float(np.median([m.sigma for m in keyrot])))
        return floors(self.opts.significance * noise / n, self.focal_at(a), self.size)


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
