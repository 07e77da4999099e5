"""HTML reports: self-contained pages with plots; rendered by headless Chromium if present."""

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from motionforms.analysis import analyze, analyze_images
from motionforms.io import read_image
from motionforms.report import _cumulative_series, _magnification, pair_report, video_report

DATA = Path(__file__).resolve().parents[2] / "shared" / "realdata" / "opencv_samples"
needs_data = pytest.mark.skipif(not DATA.exists(), reason="shared/realdata is not beside the repo")


def _render(page: Path, png: Path) -> None:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        return
    subprocess.run(
        [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={png.parent / 'chromium-profile'}", "--window-size=1200,1800",
         f"--screenshot={png}", page.as_uri()],
        check=True, capture_output=True, timeout=120,
    )  # fmt: skip
    assert png.stat().st_size > 20_000  # a page with pictures, not a blank one


@needs_data
@pytest.mark.slow
def test_pair_report(tmp_path):
    a_path, b_path = DATA / "graffiti_H13" / "graf1.png", DATA / "graffiti_H13" / "graf3.png"
    a = analyze_images(a_path, b_path)
    page = pair_report(tmp_path / "pair", a, read_image(a_path), read_image(b_path))
    text = page.read_text()
    assert text.count("data:image/png;base64,") == 3  # matches, evidence, model
    assert a.selected.form in text and "http" not in text.split("<pre>")[0]  # self-contained
    _render(page, tmp_path / "pair.png")


@needs_data
@pytest.mark.slow
def test_video_report(tmp_path):
    from motionforms.video import analyze_video

    v = analyze_video(DATA / "vtest_static_camera" / "vtest.avi", pairs="both", max_frames=6,
                      progress=False)  # fmt: skip
    page = video_report(tmp_path / "video", v)
    text = page.read_text()
    assert "Motion phases" in text and text.count("data:image/png;base64,") >= 1
    assert all(s["form"] == "H1" for s in v.segments)
    _render(page, tmp_path / "video.png")
    assert np.isfinite(v.timing["frames_per_s"])


# --------------------------------------------------------------------------------------------
# the video report from a VideoAnalysis-shaped object: no video decoded

NASTY = "<script>alert('x')</script> & co"


def _rates(pan=0.0, tilt=0.0, roll=0.0, zoom=None, direction=None) -> dict:
    r = {k: {"value": v, "std": 0.01} for k, v in
         (("pan_deg", pan), ("tilt_deg", tilt), ("roll_deg", roll))}  # fmt: skip
    if zoom is not None:
        r["zoom"] = {"value": zoom, "std": 1e-5}
    if direction is not None:
        r["translation_direction"] = {"value": direction, "std": [0.05, 0.05, 0.02]}
    return r


class FakeVideo:
    """Four phases (static, pan right + zoom in, no data, dolly in with a pan left), each with
    its thumbnail (160 x 120 px at half size, 40 tracks); consecutive pairs of one frame; words
    and a path to be escaped."""

    def __init__(self, fps=25.0, thumbnails=True):
        self.fps = fps
        plan = [((0, 5), ["static"], _rates(zoom=1.0)),
                ((5, 15), ["pan-right", "zoom-in"], _rates(pan=0.5, zoom=1.01)),
                ((15, 18), [], {}),
                ((18, 30), ["dolly-in", "pan-left"], _rates(pan=-0.25, direction=[0, 0, 1])),
                ]  # fmt: skip
        self.segments, self.pairs, self.thumbnails = [], [], {}
        rng = np.random.default_rng(0)
        for k, ((a, b), prims, rates) in enumerate(plan):
            totals = {key: {"value": r["value"] * (b - a), "std": 0.1} for key, r in rates.items()
                      if key not in ("zoom", "translation_direction")}  # fmt: skip
            if "zoom" in rates:
                totals["zoom"] = {"value": rates["zoom"]["value"] ** (b - a), "std": 1e-4}
            self.segments.append({
                "frames": [a, b], "time_s": [a / fps, b / fps] if fps else None,
                "pairs": b - a, "primitives": prims, "rates": rates, "totals": totals,
                "words": f"phase {k} words" + (f" {NASTY}" if k == 1 else ""),
                "model": "rotation and zoom (p3g1f3s1c1, R4, T1)" if prims else None,
                "form": f"H{k + 1}" if prims else None, "case": "p3g1c1" if prims else None,
                "description": "a <form>", "thumbnail_frame": (a + b) // 2})  # fmt: skip
            self.pairs += [{"frames": [i, i + 1], "kind_of_pair": "consecutive",
                            "primitives": prims, "rates": rates, "status": "ok"}
                           for i in range(a, b)]  # fmt: skip
            self.pairs.append({"frames": [a, b], "kind_of_pair": "key", "primitives": prims,
                               "rates": rates, "status": "ok"})  # fmt: skip
            if thumbnails:
                x1 = rng.uniform(0, [160, 120], size=(40, 2))
                flow = np.array([-0.5 * k, 0.1]) + rng.normal(0, 0.05, (40, 2))
                if k == 0:
                    flow[0] = [5.0, 0.0]  # a walker: drawn shortened where the rest is still
                img = rng.integers(0, 255, (60, 80), dtype=np.uint8)
                self.thumbnails[(a + b) // 2] = (img, 0.5, x1, x1 + flow)

    def to_dict(self):
        return {"video": {"path": f"/videos/{NASTY}.mp4", "fps": self.fps, "size": [160, 120],
                          "frames_read": 31, "bad_frames": []},
                "focal": {"value_px": 200.0, "std_px": 2.0, "source": "estimated",
                          "at_frame": 0},
                "pairs": self.pairs, "segments": self.segments,
                "timing": {"wall_s": 1.0, "frames_per_s": 31.0}}  # fmt: skip


def _phase_rows(text: str) -> list[str]:
    table = text.split("<table class='phases'>")[1].split("</table>")[0]
    return table.split("<tr>")[2:]  # past the header


@pytest.mark.slow
def test_video_report_page(tmp_path):
    v = FakeVideo()
    page = video_report(tmp_path / "video", v)
    text = page.read_text()
    # the timeline, the cumulative plots and one thumbnail per phase, all embedded
    assert text.count("<img ") == text.count("data:image/png;base64,") == 2 + len(v.segments)
    assert "<h2>Timeline</h2>" in text and "Cumulative pan, tilt, roll and zoom" in text
    assert "http" not in text.split("<h2>Data</h2>")[0]  # self-contained
    # a table row per phase, with its primitives, its words and its totals
    rows = _phase_rows(text)
    assert len(rows) == len(v.segments)
    for row, s in zip(rows, v.segments):
        assert f"{s['frames'][0]}–{s['frames'][1]}" in row
        assert all(f">{p}</span>" in row for p in s["primitives"])
        assert s["words"].split(" <")[0] in row
    assert "+5.00" in rows[1] and "×1.1046" in rows[1]  # 10 pairs of 0.5 deg, 1.01 ** 10
    assert "no data" in rows[2] and "direction (x, y, z)" in rows[3]
    # a caption per thumbnail: the phase's frames, words and the flow's magnification
    captions = text.split("<figcaption>")[1:]
    assert len(captions) == len(v.segments)
    assert "frames 5–15" in captions[1] and "drawn ×" in captions[1]
    assert "1 longer drawn shortened (red)" in captions[0]  # the static phase's walker
    assert "shortened" not in captions[1]  # a pan: all its arrows alike
    # every text escaped: the words, the path, the form's description
    assert "<script>" not in text and "<form>" not in text
    assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt; &amp; co" in rows[1]
    assert "/videos/&lt;script&gt;" in text and "title='a &lt;form&gt;'" in text


@pytest.mark.slow
def test_video_report_without_fps_or_thumbnails(tmp_path):
    v = FakeVideo(fps=0.0, thumbnails=False)
    text = video_report(tmp_path / "video", v).read_text()
    assert text.count("<img ") == 2  # timeline and cumulative; no thumbnail to draw
    assert text.count("no thumbnail") == len(v.segments)
    assert "frame rate unknown" in text
    assert all("<td class='num'>—</td>" in row for row in _phase_rows(text))  # no times


def test_cumulative_series():
    v = FakeVideo()
    series, any_rate = _cumulative_series(v.to_dict()["pairs"])
    assert any_rate
    x, pan = series["pan_deg"]
    at = dict(zip(x, pan))
    assert at[0] == 0 and at[5] == 0 and at[15] == pytest.approx(5.0)
    assert np.isnan(pan[(x > 15) & (x < 18)]).all()  # no data: a gap in the line
    # after the gap the sum goes on from where it was (at 18, after the gap's NaN), to
    # 5 - 0.25 * 12
    assert np.isnan(pan[x == 18][0]) and pan[x == 18][1] == pytest.approx(5.0)
    assert pan[-1] == pytest.approx(2.0) and x[-1] == 30
    x, zoom = series["zoom"]
    assert dict(zip(x, zoom))[15] == pytest.approx(1.01**10)
    assert np.isnan(zoom[x > 15]).all()  # no zoom in the gap nor in the translation's rates
    assert _cumulative_series([]) == ({k: (pytest.approx([]),) * 2 for k in series}, False)


def test_magnification():
    # the median arrow drawn at about 3.5 % of the width, by 1, 2 or 5 times a power of ten
    flow = np.tile([[2.13, 0.0]], (5, 1))
    assert _magnification(flow, 640) == (10.0, pytest.approx(2.13))
    assert _magnification(flow / 10, 640)[0] == 100.0
    assert _magnification(flow * 100, 640)[0] == 1.0  # never shrunk
    assert _magnification(np.zeros((3, 2)), 640) == (1.0, 0.0)
    assert _magnification(flow / 1000, 640)[0] == 100.0  # noise is not blown up past 100
    # a few fast tracks (walkers in a static shot) are not drawn across the picture
    walkers = np.r_[np.full((90, 2), 0.01), np.full((10, 2), 3.0)]
    k, med = _magnification(walkers, 640)
    assert med == pytest.approx(0.01 * np.sqrt(2)) and k == 10.0  # 0.12 * 640 / (3 sqrt 2)


def test_pair_report_of_colour_images(tmp_path):
    """Images as ``cv2.imread`` gives them (3 channels) are drawn in grey: the matches' canvas
    had been one channel, and a colour image stopped the report with a broadcast error."""
    from motionforms.synthetic import scene

    sc = scene("p3g1f2b1B1c1T1t13R4u1Z3a2", np.random.default_rng(0), n=200)
    a = analyze(sc.x1, sc.x2, image_size=sc.image_size, seed=0, cases=False)
    colour = np.full((sc.image_size[1], sc.image_size[0], 3), 128, np.uint8)
    page = pair_report(tmp_path, a, colour, colour)
    assert page.read_text().count("data:image/png;base64,") == 3
