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


def _page(title: str, body: str) -> str:
    return (
        f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{_STYLE}</style></head><body><h1>{html.escape(title)}</h1>{body}</body></html>"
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


def _parameters_table(params: dict) -> str:
    rows = []
    for k, v in params.items():
        if isinstance(v, dict) and "value" in v:
            val = v["value"]
            std = v.get("std")
            fmt = lambda x: "—" if x is None else f"{x:.6g}"  # noqa: E731
            if isinstance(val, list):
                shown = ", ".join(fmt(a) for a in val)
                err = ", ".join(fmt(a) for a in std) if isinstance(std, list) else fmt(std)
            else:
                shown, err = fmt(val), fmt(std)
            rows.append(f"<tr><td>{html.escape(k)}</td><td>{shown}</td><td>± {err}</td></tr>")
    return (
        "<table><tr><th>parameter</th><th>value</th><th>std. error</th></tr>"
        + "".join(rows)
        + "</table>"
    )


def pair_report(directory: str | Path, analysis, img1, img2) -> Path:
    """Write ``index.html`` for one pair: matches, evidence, the selected model, parameters."""
    d = analysis.to_dict()
    x1, x2 = analysis.x1, analysis.x2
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
            "<p>cases: <code>" + html.escape(" ⊕ ".join(s["cases"][:6])) + "</code></p>",
            f"<img src='{_png(_matches_figure(img1, img2, x1, x2, inl))}'>",
            f"<img src='{_png(_evidence_figure(d['ranking'], d['input']['criterion']))}'>",
            f"<img src='{_png(_model_figure(img1, img2, s, x1, x2, inl))}'>",
        ]
        p = d["parameters"]
        if p and not p.get("case"):
            body.append(f"<p>{html.escape(p.get('reason', ''))}</p>")
        elif p:
            body += [f"<h2>Case {html.escape(p.get('case', ''))}</h2>",
                     f"<p>{html.escape(p.get('case_description', ''))}</p>",
                     _parameters_table(p)]  # fmt: skip
    body.append("<h2>Data</h2><pre>" + html.escape(json.dumps(d, indent=1)[:20000]) + "</pre>")
    out = directory / "index.html"
    out.write_text(_page("motionforms: two views", "".join(body)), encoding="utf-8")
    return out


def video_report(directory: str | Path, video) -> Path:
    """Write ``index.html`` for a video: the timeline of forms and of the parameters."""
    plt = _plt()
    d = video.to_dict()
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    cons = [p for p in d["pairs"] if p["kind_of_pair"] == "consecutive"]
    forms = sorted({p["selected"]["form"] for p in cons if p["selected"]},
                   key=lambda f: (f[0], int(f[1:])))  # fmt: skip
    fig, ax = plt.subplots(figsize=(12, 1 + 0.35 * max(len(forms), 1)))
    for p in cons:
        if p["selected"]:
            ax.plot(p["frames"], [forms.index(p["selected"]["form"])] * 2, lw=6, color="tab:blue")
        else:
            ax.plot(p["frames"], [-1, -1], lw=6, color="tab:red")
    ax.set_yticks(range(-1, len(forms)), ["degenerate", *forms])
    ax.set_xlabel("frame")
    ax.set_title("selected form of each consecutive pair")
    body = [f"<p>{html.escape(video.path)}: {d['video']['frames_read']} frames, "
            f"{len(d['pairs'])} pairs; timing {html.escape(json.dumps(d['timing']))}</p>",
            f"<img src='{_png(fig)}'>"]  # fmt: skip
    keys = ["rotation_angle_deg", "focal_ratio", "focal_px"]
    series = {k: [(p["frames"][1], p["parameters"][k]["value"]) for p in cons
                  if p.get("parameters") and isinstance(p["parameters"].get(k), dict)
                  and isinstance(p["parameters"][k]["value"], float)] for k in keys}  # fmt: skip
    series = {k: v for k, v in series.items() if v}
    if series:
        fig, axes = plt.subplots(len(series), 1, figsize=(12, 2.2 * len(series)), squeeze=False)
        for ax, (k, v) in zip(axes[:, 0], series.items()):
            ax.plot(*zip(*v), ".-")
            ax.set_ylabel(k)
        axes[-1, 0].set_xlabel("frame")
        body.append(f"<img src='{_png(fig)}'>")
    rows = "".join(
        f"<tr><td>{s['frames'][0]}–{s['frames'][1]}</td><td>{s['form'] or '—'}</td>"
        f"<td>{html.escape(str(s['description']))}</td></tr>"
        for s in d["segments"]
    )
    head = "<tr><th>frames</th><th>form</th><th>motion</th></tr>"
    body.append(f"<h2>Motion phases</h2><table>{head}{rows}</table>")
    out = directory / "index.html"
    out.write_text(_page("motionforms: video", "".join(body)), encoding="utf-8")
    return out
