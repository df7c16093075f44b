"""report.html as a person sees it: headless Chromium loads it without console errors and
every image decodes (Debian's chromium; .ci/run installs it when absent)."""

import re

from tests.browser import chromium_dom, console_errors


def test_estimate_report_renders_in_chromium(tiny_motion_model, phase2_video, tmp_path):
    from windcam.estimate.video import estimate_video

    out = tmp_path / "e"
    station = sorted((phase2_video.parent.parent / "station").glob("en_climate_hourly_*.csv"))
    estimate_video(phase2_video, out, model=tiny_motion_model, detector="vegetation", backend="torch",
                   station=[str(s) for s in station])
    dom, log = chromium_dom(out / "report.html", tmp_path)
    m = re.search(r'data-check="images=(\d+) broken=(\d+)"', dom)
    assert m is not None, log[-2000:]
    assert int(m[1]) == 3 and int(m[2]) == 0  # the crown map, the series and the scatter plot
    assert console_errors(log) == []
    assert "Against the station" in dom and "crown map gathered over the video" in dom
