"""HTML reports: self-contained pages with plots; rendered by headless Chromium if present."""

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from motionforms.analysis import analyze_images
from motionforms.io import read_image
from motionforms.report import pair_report, video_report

DATA = Path(__file__).resolve().parents[2] / "shared" / "realdata" / "opencv_samples"
pytestmark = pytest.mark.skipif(not DATA.exists(), reason="shared/realdata is not beside the repo")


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


@pytest.mark.slow
def test_pair_report(tmp_path):
    a_path, b_path = DATA / "graffiti_H13" / "graf1.png", DATA / "graffiti_H13" / "graf3.png"
    a = analyze_images(a_path, b_path)
    page = pair_report(tmp_path / "pair", a, read_image(a_path), read_image(b_path))
    text = page.read_text()
    assert text.count("data:image/png;base64,") == 3  # matches, evidence, model
    assert a.selected.form in text and "http" not in text.split("<pre>")[0]  # self-contained
    _render(page, tmp_path / "pair.png")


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
