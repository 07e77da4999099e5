"""Self-contained HTML reports with plots (matplotlib, images embedded as PNG data URIs)."""

from __future__ import annotations

import base64
import html
import io
import json
from pathlib import Path

import numpy as np

__all__ = ["pair_report", "video_report"]

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em; max-width: 1100px; color: #222; }
h1 { font-size: 1.4em; } h2 { font-size: 1.1em; margin-top: 1.6em; }
table { border-collapse: collapse; } td, th { padding: 2px 10px; border-bottom: 1px solid #ddd; }
code { background: #f4f4f4; padding: 1px 4px; } img { max-width: 100%; }
.pattern td { font-family: monospace; text-align: center; min-width: 3em; }
"""


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    _plt().close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def _page(title: str, body: str, style: str = "") -> str:
    return (
        f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{_STYLE}{style}</style></head><body><h1>{html.escape(title)}</h1>{body}"
        "</body></html>"
    )


def _pattern_table(pattern) -> str:
    rows = "".join(
        "<tr>" + "".join(f"<td>{html.escape(p)}</td>" for p in pattern[3 * i : 3 * i + 3]) + "</tr>"
        for i in range(3)
    )
    return f"<table class='pattern'>{rows}</table>"


def _matches_figure(img1, img2, x1, x2, inliers):
    plt = _plt()
    h = max(img1.shape[0], img2.shape[0])
    canvas = np.zeros((h, img1.shape[1] + img2.shape[1]), dtype=img1.dtype)
    canvas[: img1.shape[0], : img1.shape[1]] = img1
    canvas[: img2.shape[0], img1.shape[1] :] = img2
    fig, ax = plt.subplots(figsize=(12, 12 * h / canvas.shape[1]))
    ax.imshow(canvas, cmap="gray")
    off = img1.shape[1]
    for sel, colour in ((~inliers, "tab:red"), (inliers, "tab:green")):
        idx = np.where(sel)[0][:400]
        for i in idx:
            ax.plot(
                [x1[i, 0], x2[i, 0] + off], [x1[i, 1], x2[i, 1]], color=colour, lw=0.5, alpha=0.6
            )
    ax.set_title(
        f"matches: {int(inliers.sum())} inliers (green), {int((~inliers).sum())} outliers (red)"
    )
    ax.axis("off")
    return fig


def _evidence_figure(ranking, criterion):
    plt = _plt()
    top = ranking[:12]
    fig, ax = plt.subplots(figsize=(8, 3.5))
    best = top[0]["criterion"]
    ax.barh([f"{r['form']} ({r['dof']} dof)" for r in top][::-1],
            [r["criterion"] - best for r in top][::-1], color="tab:blue")  # fmt: skip
    ax.set_xlabel(f"{criterion} minus the best's (lower is better)")
    ax.set_title("evidence: the best forms")
    return fig


def _model_figure(img1, img2, selected, x1, x2, inliers):
    plt = _plt()
    M = np.asarray(selected["matrix_px"])
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    if selected["kind"] == "H":
        import cv2

        h, w = img2.shape[:2]
        warped = cv2.warpPerspective(img1, M, (w, h))
        overlay = np.dstack([warped, img2, warped]).astype(np.uint8)
        axes[0].imshow(overlay)
        axes[0].set_title("first image warped by H (magenta) over the second (green)")
        diff = np.abs(warped.astype(float) - img2.astype(float))
        axes[1].imshow(diff, cmap="magma")
        axes[1].set_title("absolute difference")
    else:
        idx = np.where(inliers)[0]
        idx = idx[np.linspace(0, len(idx) - 1, min(20, len(idx))).astype(int)] if len(idx) else idx
        for ax, img, pts, F in ((axes[0], img1, x1, M.T), (axes[1], img2, x2, M)):
            ax.imshow(img, cmap="gray")
            other = x2 if F is M.T else x1
            for i in idx:
                a, b, c = F @ np.array([*other[i], 1.0])
                xs = np.array([0, img.shape[1]])
                if abs(b) > 1e-12:
                    ax.plot(xs, -(a * xs + c) / b, lw=0.6, color="yellow")
                ax.plot(*pts[i], "c+", ms=6)
            ax.set_xlim(0, img.shape[1])
            ax.set_ylim(img.shape[0], 0)
        axes[0].set_title("epipolar lines in the first image")
        axes[1].set_title("epipolar lines in the second image")
    for ax in axes:
        ax.axis("off")
    return fig


def _drawn(selected: dict, S1: np.ndarray, S2: np.ndarray) -> dict:
    """The selected model mapping the drawn (reduced) images' pixels."""
    M = np.asarray(selected["matrix_px"], float)
    if selected["kind"] == "H":
        M = S2 @ M @ np.linalg.inv(S1)
    else:
        M = np.linalg.inv(S2).T @ M @ np.linalg.inv(S1)
    return {**selected, "matrix_px": M.tolist()}


def _parameters_table(params: dict) -> str:
    """The case's physical parameters, their standard errors, and the errors with the assumed
    principal point's share (``std_centre``) where a case assumes it."""
    centre = any(isinstance(v, dict) and "std_centre" in v for v in params.values())
    fmt = lambda x: "—" if x is None else f"{x:.6g}"  # noqa: E731

    def shown(x):
        return ", ".join(fmt(a) for a in x) if isinstance(x, list) else fmt(x)

    rows = []
    for k, v in params.items():
        if isinstance(v, dict) and "value" in v:
            cells = [html.escape(k), shown(v["value"]), "± " + shown(v.get("std"))]
            if centre:
                c = v.get("std_centre")
                both = None if c is None else np.hypot(np.asarray(v["std"], float), c).tolist()
                cells.append("—" if both is None else "± " + shown(both))
            rows.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    head = ["parameter", "value", "std. error"] + (
        ["with the principal point's uncertainty"] if centre else []
    )
    return (
        "<table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>" + "".join(rows)
        + "</table>"
    )  # fmt: skip


#: Images are drawn at most this many pixels a side (a figure of 1200 px cannot show more;
#: an 8000 x 8000 pair drawn whole took 6.5 GB and 52 s).
DISPLAY_SIDE = 1600


def _for_display(img: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The image in grey (a colour one, as OpenCV reads it, is converted) reduced to
    :data:`DISPLAY_SIDE`, and the 3 x 3 map of its pixels (centres at integers) from the full
    image's."""
    if img.ndim == 3:
        img = img[..., :3].mean(axis=2).astype(img.dtype)
    h, w = img.shape[:2]
    s = min(1.0, DISPLAY_SIDE / max(h, w))
    if s == 1.0:
        return img, np.eye(3)
    import cv2

    small = cv2.resize(img, (max(1, round(w * s)), max(1, round(h * s))),
                       interpolation=cv2.INTER_AREA)  # fmt: skip
    sx, sy = small.shape[1] / w, small.shape[0] / h
    return small, np.array([[sx, 0, 0.5 * sx - 0.5], [0, sy, 0.5 * sy - 0.5], [0, 0, 1.0]])


def _mapped(S: np.ndarray, x: np.ndarray) -> np.ndarray:
    return x * np.diag(S)[:2] + S[:2, 2]


def pair_report(directory: str | Path, analysis, img1, img2) -> Path:
    """Write ``index.html`` for one pair: matches, evidence, the selected model, parameters.
    Large images are drawn reduced (:data:`DISPLAY_SIDE`); the numbers are full-resolution."""
    d = analysis.to_dict()
    img1, S1 = _for_display(np.asarray(img1))
    img2, S2 = _for_display(np.asarray(img2))
    x1, x2 = _mapped(S1, analysis.x1), _mapped(S2, analysis.x2)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    s = d["selected"]
    reason = ": " + html.escape(d["reason"]) if d["reason"] else ""
    body = [f"<p>{d['input']['matches']} matches, noise {d['noise_px']} px, status "
            f"<b>{d['status']}</b>{reason}</p>"]  # fmt: skip
    if s:
        inl = analysis.selected.inliers(analysis.sigma)
        body += [
            f"<h2>Selected: {s['form']} ({s['kind']}, {s['dof']} dof)</h2>",
            _pattern_table(s["pattern"]),
            f"<p>{html.escape(s['description'])}</p>",
            f"<p>Or: {html.escape(s['also'])}</p>" if s.get("also") else "",
            "<p>cases: <code>" + html.escape(" ⊕ ".join(s["cases"][:6])) + "</code></p>",
            f"<img src='{_png(_matches_figure(img1, img2, x1, x2, inl))}'>",
            f"<img src='{_png(_evidence_figure(d['ranking'], d['input']['criterion']))}'>",
            f"<img src='{_png(_model_figure(img1, img2, _drawn(s, S1, S2), x1, x2, inl))}'>",
        ]
        p = d["parameters"]
        if p and not p.get("case"):
            body.append(f"<p>{html.escape(p.get('reason', ''))}</p>")
        elif p:
            body += [f"<h2>Case {html.escape(p.get('case', ''))}</h2>",
                     f"<p>{html.escape(p.get('case_description', ''))}</p>",
                     *(f"<p>The matches cannot tell it from <code>{html.escape(q['case'])}"
                       f"</code> ({html.escape(q['differs'])}; criterion "
                       f"{q['criterion_gap']:+.2f}).</p>"
                       for q in p.get("equally_explained_by", [])),
                     _parameters_table(p)]  # fmt: skip
    body.append("<h2>Data</h2><pre>" + html.escape(json.dumps(d, indent=1)[:20000]) + "</pre>")
    out = directory / "index.html"
    out.write_text(_page("motionforms: two views", "".join(body)), encoding="utf-8")
    return out


#: The timeline's rows: each family of primitives and the colour of each direction (the
#: darker of a hue for the first direction, its lighter for the second).
_FAMILIES = {
    "pan": {"pan-right": "#1f77b4", "pan-left": "#9ecae9"},
    "tilt": {"tilt-up": "#e6550d", "tilt-down": "#fdae6b"},
    "roll": {"roll-cw": "#2ca02c", "roll-ccw": "#a1d99b"},
    "zoom": {"zoom-in": "#6a3d9a", "zoom-out": "#cab2d6"},
    "dolly": {"dolly-in": "#c62828", "dolly-out": "#f4a6a6"},
    "truck": {"truck-right": "#8c564b", "truck-left": "#d7b5a6"},
    "pedestal": {"pedestal-up": "#7a7a00", "pedestal-down": "#dbdb8d"},
    "static": {"static": "#9a9a9a"},
}
_DARK = {"#1f77b4", "#e6550d", "#2ca02c", "#6a3d9a", "#c62828", "#8c564b", "#7a7a00"}
#: The cumulative plots: rate key, label, and the value where it starts.
_CUMULATIVE = (("pan_deg", "pan (deg)\n+ right", 0.0), ("tilt_deg", "tilt (deg)\n+ up", 0.0),
               ("roll_deg", "roll (deg)\n+ clockwise", 0.0),
               ("zoom", "zoom factor\n> 1: in", 1.0))  # fmt: skip
_FONTS = {"font.size": 12, "axes.titlesize": 13, "axes.labelsize": 12, "xtick.labelsize": 11,
          "ytick.labelsize": 11, "legend.fontsize": 11}  # fmt: skip
_VIDEO_STYLE = """
.phases td { vertical-align: top; font-size: 0.92em; }
.phases td.num { text-align: right; white-space: nowrap; font-variant-numeric: tabular-nums; }
.phases code { word-break: break-all; } .phases span.num { white-space: nowrap; }
.prim { display: inline-block; padding: 0 6px; margin: 1px; border-radius: 3px;
  white-space: nowrap; }
.thumbs { display: flex; flex-wrap: wrap; gap: 18px; }
.thumbs figure { margin: 0; width: 520px; } .thumbs figcaption { font-size: 0.92em; }
.phases td.words { min-width: 11em; } .phases td.form { min-width: 12em; } .muted { color: #666; }
"""


def _seconds_axis(ax, fps: float) -> None:
    """Seconds on the top axis of a plot against frames."""
    if fps and np.isfinite(fps) and fps > 0:
        top = ax.secondary_xaxis("top", functions=(lambda f: f / fps, lambda t: t * fps))
        top.set_xlabel(f"time (s, {fps:g} frames/s)")


def _phase_labels(ax, segments, y: float) -> None:
    """The phases' numbers, centred over each phase, at axes height ``y``."""
    tr = ax.get_xaxis_transform()
    for k, s in enumerate(segments, 1):
        a, b = s["frames"]
        ax.text((a + b) / 2, y, str(k), transform=tr, ha="center", va="center", fontsize=11,
                bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "#999"})  # fmt: skip


def _timeline_figure(segments, fps: float):
    from matplotlib.patches import Patch

    plt = _plt()
    rows = ["phase", *_FAMILIES]
    lo = min(s["frames"][0] for s in segments)
    hi = max(s["frames"][1] for s in segments)
    fig, ax = plt.subplots(figsize=(12, 0.42 * len(rows) + 1.4))
    used: dict[str, str] = {}
    for k, s in enumerate(segments, 1):
        a, b = s["frames"]
        ax.broken_barh([(a, b - a)], (-0.4, 0.8), facecolors="#eeeeee" if k % 2 else "#dddddd",
                       edgecolor="white")  # fmt: skip
        ax.text((a + b) / 2, 0, str(k), ha="center", va="center", fontsize=11)
        if not s["primitives"]:
            ax.broken_barh([(a, b - a)], (0.6, len(rows) - 1.2), facecolors="white",
                           edgecolor="#888", hatch="//")  # fmt: skip
            used["no data (too few tracks)"] = "hatch"
        for p in s["primitives"]:
            family = p.split("-")[0]
            if family not in _FAMILIES:
                continue
            colour = _FAMILIES[family].get(p, "#444444")
            row = rows.index(family)
            ax.broken_barh([(a, b - a)], (row - 0.38, 0.76), facecolors=colour,
                           edgecolor="white")  # fmt: skip
            used[p] = colour
            if (b - a) > 0.06 * (hi - lo) and p != "static":
                ax.text((a + b) / 2, row, p.split("-", 1)[1], ha="center", va="center",
                        fontsize=11, color="white" if colour in _DARK else "black")  # fmt: skip
    ax.set_yticks(range(len(rows)), rows)
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_xlim(lo, hi)
    ax.set_xlabel("frame")
    ax.grid(axis="x", color="#ccc", lw=0.6)
    ax.set_axisbelow(True)
    _seconds_axis(ax, fps)
    order = [p for f in _FAMILIES.values() for p in f] + ["no data (too few tracks)"]
    handles = [Patch(facecolor="white", edgecolor="#888", hatch="//", label=p)
               if used[p] == "hatch" else Patch(facecolor=used[p], label=p)
               for p in order if p in used]  # fmt: skip
    if handles:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                  ncol=min(len(handles), 6), frameon=False)  # fmt: skip
    ax.set_title("camera moves named in each phase", pad=8)
    return fig


def _cumulative_series(pairs) -> tuple[dict, bool]:
    """Per rate key, (frames, running value) of the consecutive pairs' per-pair rates (summed;
    the zoom multiplied), NaN where a pair has no rate; and whether any pair had one."""
    cons = sorted((p for p in pairs if p.get("kind_of_pair") == "consecutive"),
                  key=lambda p: p["frames"][0])  # fmt: skip
    out, any_rate = {}, False
    for key, _, start in _CUMULATIVE:
        xs, ys, acc, gap = [], [], start, False
        for i, p in enumerate(cons):
            r = (p.get("rates") or {}).get(key)
            v = r.get("value") if isinstance(r, dict) else None
            if v is None or not np.isfinite(v):
                xs.append(p["frames"][1])
                ys.append(np.nan)
                gap = True
                continue
            if i == 0 or gap:
                xs.append(p["frames"][0])
                ys.append(acc)
            acc = acc * v if key == "zoom" else acc + v
            xs.append(p["frames"][1])
            ys.append(acc)
            gap, any_rate = False, True
        out[key] = (np.array(xs, float), np.array(ys, float))
    return out, any_rate


def _cumulative_figure(series: dict, segments, fps: float):
    plt = _plt()
    fig, axes = plt.subplots(len(_CUMULATIVE), 1, figsize=(12, 8.5), sharex=True)
    lo = min(s["frames"][0] for s in segments)
    hi = max(s["frames"][1] for s in segments)
    cuts = sorted({s["frames"][0] for s in segments[1:]})
    for ax, (key, label, start) in zip(axes, _CUMULATIVE):
        x, y = series[key]
        ax.plot(x, y, color="#1f4e9c", lw=2)
        ax.axhline(start, color="#888", lw=0.8)
        for c in cuts:
            ax.axvline(c, color="#c0392b", lw=1, ls="--")
        for s in segments:
            if not s["primitives"]:
                ax.axvspan(*s["frames"], facecolor="none", edgecolor="#aaa", hatch="//", lw=0)
        # each phase's total (the table's) from the line where the phase starts
        ok, marks = np.isfinite(y), []
        for s in segments:
            r = (s.get("totals") or {}).get(key)
            if not ok.any() or not isinstance(r, dict) or r.get("value") is None:
                continue
            at = float(np.interp(s["frames"][0], x[ok], y[ok]))
            end = at * r["value"] if key == "zoom" else at + r["value"]
            err = (at if key == "zoom" else 1.0) * (r.get("std") or 0.0)
            ax.errorbar(s["frames"][1], end, yerr=err, fmt="D", ms=6, color="#e67e00",
                        mec="black", mew=0.6, capsize=3, zorder=3)  # fmt: skip
            marks += [end - err, end + err]
        ax.set_ylabel(label)
        ax.grid(color="#e3e3e3", lw=0.6)
        finite = np.r_[y[ok], marks]
        # a flat line looks flat: at least a degree (or 1 % of zoom) either side of the start
        least = 0.01 if key == "zoom" else 1.0
        top = max(finite.max() if finite.size else start, start + least)
        bottom = min(finite.min() if finite.size else start, start - least)
        pad = 0.08 * (top - bottom)
        ax.set_ylim(bottom - pad, top + pad)
        ax.ticklabel_format(axis="y", useOffset=False, style="plain")
    axes[0].set_xlim(lo - 0.01 * (hi - lo), hi + 0.015 * (hi - lo))  # the last phase's ◆
    axes[-1].set_xlabel("frame")
    _seconds_axis(axes[0], fps)
    _phase_labels(axes[0], segments, 0.85)
    axes[0].set_title("cumulative angles and zoom factor since the first frame", pad=8)
    fig.align_ylabels(axes)
    return fig


def _magnification(flow: np.ndarray, width_px: float) -> tuple[float, float]:
    """The factor that draws the median flow about 3.5 % of the image's width (about 15 px in
    the page) and its 95th percentile at most 12 % (a walker in a static shot stays a short
    arrow), as 1, 2 or 5 times a power of ten from 1 to 100; and the median flow (px)."""
    if not len(flow):
        return 1.0, 0.0
    length = np.hypot(flow[:, 0], flow[:, 1])
    med, p95 = float(np.median(length)), float(np.percentile(length, 95))
    if not med > 0:
        return 1.0, med
    want = min(0.035 * width_px / med, 0.12 * width_px / p95)
    e = np.floor(np.log10(want))
    k = max(m * 10**e for m in (1, 2, 5) if m * 10**e <= want)
    return float(np.clip(k, 1, 100)), med


def _flow_figure(thumb, scale: float, x1, x2, k: float):
    """The thumbnail with each track's flow drawn ×``k``; an arrow longer than 15 % of the
    width is drawn at that length, in red; and how many were."""
    plt = _plt()
    h, w = thumb.shape[:2]
    W, H = w / scale, h / scale
    fig, ax = plt.subplots(figsize=(5.8, 5.8 * h / w))
    fig.subplots_adjust(0, 0, 1, 1)
    ax.imshow(thumb, cmap="gray", extent=(-0.5, W - 0.5, H - 0.5, -0.5), vmin=0, vmax=255)
    shortened = 0
    if len(x1):
        idx = np.unique(np.linspace(0, len(x1) - 1, min(len(x1), 250)).astype(int))
        a, d = x1[idx], (x2[idx] - x1[idx]) * k
        length = np.hypot(d[:, 0], d[:, 1])
        long = length > 0.15 * W
        d[long] *= (0.15 * W / length[long])[:, None]
        shortened = int(long.sum())
        for sel, colour in ((~long, "#ffd400"), (long, "#ff3b30")):
            if sel.any():
                ax.quiver(a[sel, 0], a[sel, 1], d[sel, 0], d[sel, 1], angles="xy",
                          scale_units="xy", scale=1, color=colour, width=0.0035, headwidth=4,
                          headlength=4.5, headaxislength=4, edgecolor="black",
                          linewidth=0.3)  # fmt: skip
        ax.plot(a[:, 0], a[:, 1], ".", ms=2.5, color="#00e5ff")
    ax.set_xlim(-0.5, W - 0.5)
    ax.set_ylim(H - 0.5, -0.5)
    ax.axis("off")
    return fig, shortened


def _pm(r, zoom: bool = False) -> tuple[str, str]:
    """``(value, "± std")``, the value to the std's second significant digit."""
    if not isinstance(r, dict) or not isinstance(r.get("value"), int | float):
        return "—", ""
    v, s = float(r["value"]), r.get("std")
    if not isinstance(s, int | float) or not np.isfinite(s) or s <= 0:
        return (f"×{v:.5g}" if zoom else f"{v:+.4g}"), ""
    dec = int(np.clip(1 - np.floor(np.log10(s)), 0, 6))
    return (f"×{v:.{dec}f}" if zoom else f"{v:+.{dec}f}"), f"± {s:.{dec}f}"


def _cell(r, zoom: bool = False) -> str:
    value, err = _pm(r, zoom)
    err = f"<br><span class='muted'>{err}</span>" if err else ""
    return f"<td class='num'>{value}{err}</td>"


def _chip(p: str) -> str:
    colour = _FAMILIES.get(p.split("-")[0], {}).get(p, "#dddddd")
    text = "white" if colour in _DARK else "black"
    return f"<span class='prim' style='background:{colour};color:{text}'>{html.escape(p)}</span>"


def _span(s) -> str:
    a, b = s["frames"]
    return f"{a}–{b}"


def _times(s) -> str:
    t = s.get("time_s")
    return f"{t[0]:.2f}–{t[1]:.2f}" if t else "—"


def _phases_table(segments) -> str:
    heads = ["#", "frames", "time (s)", "primitives", "in words", "pan (deg)", "tilt (deg)",
             "roll (deg)", "zoom", "model", "form / case"]  # fmt: skip
    rows = []
    for k, s in enumerate(segments, 1):
        t = s.get("totals") or {}
        prims = "".join(_chip(p) for p in s["primitives"]) or "<span class='muted'>no data</span>"
        model = html.escape(str(s.get("model") or "—"))
        direction = (s.get("rates") or {}).get("translation_direction")
        if direction:
            c, e = direction["value"], direction.get("std") or [0.0, 0.0, 0.0]
            value = ", ".join(f"{v:+.2f}" for v in c)
            err = ", ".join(f"{u:.2f}" for u in e)
            model += f"<br>direction (x, y, z):<br><span class='num'>({value})<br>± ({err})</span>"
        form = html.escape(str(s.get("form") or "—"))
        if s.get("form"):  # the form's description as its tooltip
            form = f"<b title='{html.escape(str(s.get('description') or ''))}'>{form}</b>"
        if s.get("case"):
            form += f"<br><code>{html.escape(str(s['case']))}</code>"
        cells = [f"<td>{k}</td>", f"<td class='num'>{_span(s)}</td>",
                 f"<td class='num'>{_times(s)}</td>", f"<td>{prims}</td>",
                 f"<td class='words'>{html.escape(str(s.get('words') or ''))}</td>",
                 _cell(t.get("pan_deg")), _cell(t.get("tilt_deg")), _cell(t.get("roll_deg")),
                 _cell(t.get("zoom"), zoom=True), f"<td>{model}</td>",
                 f"<td class='form'>{form}</td>"]  # fmt: skip
        rows.append("<tr>" + "".join(cells) + "</tr>")
    head = "<tr>" + "".join(f"<th>{h}</th>" for h in heads) + "</tr>"
    return f"<table class='phases'>{head}{''.join(rows)}</table>"


def _thumbnails(segments, thumbnails: dict, pairs) -> str:
    nxt = {p["frames"][0]: p["frames"][1] for p in pairs if p.get("kind_of_pair") == "consecutive"}
    out = []
    for k, s in enumerate(segments, 1):
        f = s.get("thumbnail_frame")
        caption = (f"<b>{k}.</b> frames {_span(s)}"
                   + (f" ({_times(s)} s)" if s.get("time_s") else "")
                   + f": {html.escape(str(s.get('words') or ''))}")  # fmt: skip
        item = thumbnails.get(f) if f is not None else None
        if item is None:
            out.append(f"<figure><p class='muted'>no thumbnail</p><figcaption>{caption}"
                       "</figcaption></figure>")  # fmt: skip
            continue
        thumb, scale, x1, x2 = item
        x1, x2 = np.asarray(x1, float).reshape(-1, 2), np.asarray(x2, float).reshape(-1, 2)
        k_, med = _magnification(x2 - x1, thumb.shape[1] / scale)
        fig, shortened = _flow_figure(thumb, scale, x1, x2, k_)
        to = nxt.get(f)
        what = (f"flow of {len(x1)} tracks from frame {f} to {to if to is not None else 'the next'}"
                f", drawn ×{k_:g} (median {med:.3g} px)" if len(x1)
                else f"frame {f}: no tracks")  # fmt: skip
        if shortened:
            what += f"; {shortened} longer drawn shortened (red)"
        out.append(f"<figure><img src='{_png(fig)}' "
                   f"alt='phase {k}'><figcaption>{caption}<br><span class='muted'>"
                   f"{html.escape(what)}</span></figcaption></figure>")  # fmt: skip
    return "<div class='thumbs'>" + "".join(out) + "</div>"


def _overview(d: dict, segments) -> str:
    v, f, t = d["video"], d.get("focal") or {}, d.get("timing") or {}
    size = "×".join(str(x) for x in v.get("size") or [])
    facts = [f"{size} px" if size else "size unknown",
             f"{v['fps']:g} frames/s" if v.get("fps") else "frame rate unknown",
             f"{v.get('frames_read', 0)} frames read"]  # fmt: skip
    if v.get("bad_frames"):
        facts.append(f"{len(v['bad_frames'])} did not decode")
    facts.append(f"{len(d.get('pairs') or [])} pairs")
    if f.get("value_px") is not None:
        std = f" ± {f['std_px']:g}" if f.get("std_px") else ""
        source = f.get("source", "")
        if source == "assumed":
            source = "assumed: the image diagonal, so the angles are uncertain"
        facts.append(f"focal {f['value_px']:g}{std} px ({source}, "
                     f"at frame {f.get('at_frame', 0)})")  # fmt: skip
    if t.get("wall_s") is not None:
        speed = f" ({t['frames_per_s']:g} frames/s)" if t.get("frames_per_s") else ""
        facts.append(f"analysed in {t['wall_s']:g} s{speed}")
    said = "; then ".join(f"frames {_span(s)}: {s.get('words') or ''}" for s in segments)
    return (
        f"<p><code>{html.escape(str(v.get('path', '')))}</code>: "
        f"{html.escape('; '.join(facts))}.</p><p><b>What the camera did:</b> "
        f"{html.escape(said or 'nothing could be said')}.</p>"
    )


def video_report(directory: str | Path, video) -> Path:
    """Write ``index.html`` for a video: a timeline of the named moves, the cumulative angles
    and zoom, a thumbnail per phase with its flow drawn, and the phases' table."""
    plt = _plt()
    d = video.to_dict()
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    segments = d.get("segments") or []
    pairs = d.get("pairs") or []
    fps = d["video"].get("fps") or 0.0
    thumbnails = getattr(video, "thumbnails", None) or {}
    body = [_overview(d, segments)]
    with plt.rc_context(_FONTS):
        if segments:
            timeline = _png(_timeline_figure(segments, fps))
            body.append(f"<h2>Timeline</h2><img src='{timeline}' alt='the named moves'>")
        table = _phases_table(segments) if segments else "<p>no phases</p>"
        body.append(f"<h2>Motion phases</h2>{table}")
        series, any_rate = _cumulative_series(pairs)
        if segments and any_rate:
            body.append(
                "<h2>Cumulative pan, tilt, roll and zoom</h2><p class='muted'>The running sum "
                "of the consecutive pairs' rates (the zoom: their product); ◆: each phase's "
                "total as in the table (from its key pairs, ± its standard error), from the "
                "line where the phase starts; dashed lines: the phases' boundaries; hatched: "
                "no data; no line: not measured (the zoom, where the camera moved).</p>"
                f"<img src='{_png(_cumulative_figure(series, segments, fps))}' "
                "alt='cumulative angles and zoom'>"
            )
        if segments:
            body.append(
                "<h2>A frame of each phase, with its flow</h2><p class='muted'>Arrows: each "
                "track's motion to the next frame, from its point (cyan), magnified by the "
                "factor given so that sub-pixel flows show. The picture moves against the "
                "camera: a pan right moves it left, a zoom in outwards.</p>"
                + _thumbnails(segments, thumbnails, pairs)
            )
    data = {k: d[k] for k in ("video", "focal", "timing", "segments") if k in d}
    text = html.escape(json.dumps(data, indent=1, default=str)[:40000])
    body.append(
        f"<h2>Data</h2><details><summary>the phases as JSON (the {len(pairs)} pairs: "
        f"<code>motionforms video FILE --json</code>)</summary><pre>{text}</pre></details>"
    )
    out = directory / "index.html"
    out.write_text(_page("motionforms: video", "".join(body), _VIDEO_STYLE), encoding="utf-8")
    return out
