"""report.html as a person sees it: headless Chromium loads it without console errors and
every image decodes (Debian's chromium; .ci/run installs it when absent)."""

import re
import shutil
import subprocess

import pytest

CHECK = """<script>
window.addEventListener('load', () => {
  const imgs = [...document.images];
  const bad = imgs.filter(i => !(i.complete && i.naturalWidth > 0));
  document.body.setAttribute('data-check', `images=${imgs.length} broken=${bad.length}`);
});
</script>"""


def chromium_dom(html_path, tmp_path):
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.fail("Debian's chromium is needed for the report tests: apt-get install -y chromium")
    page = tmp_path / "page.html"
    page.write_text(html_path.read_text().replace("</body>", CHECK + "</body>"))
    proc = subprocess.run([exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                           "--disable-background-networking", "--disable-component-update", "--disable-sync",
                           f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr", "--v=0",
                           "--virtual-time-budget=5000", "--dump-dom", page.as_uri()],
                          capture_output=True, text=True, timeout=120, check=False)
    return proc.stdout, proc.stderr


def test_estimate_report_renders_in_chromium(tiny_motion_model, phase2_video, tmp_path):
    from windcam.estimate.video import estimate_video

    out = tmp_path / "e"
    station = sorted((phase2_video.parent.parent / "station").glob("en_climate_hourly_*.csv"))
    estimate_video(phase2_video, out, model=tiny_motion_model, detector="vegetation", backend="torch",
                   station=[str(s) for s in station])
    dom, log = chromium_dom(out / "report.html", tmp_path)
    m = re.search(r'data-check="images=(\d+) broken=(\d+)"', dom)
    assert m is not None, log[-2000:]
    assert int(m[1]) == 2 and int(m[2]) == 0  # the series and the scatter plot
    console_errors = [ln for ln in log.splitlines() if "CONSOLE" in ln and ("Error" in ln or "Uncaught" in ln)]
    assert console_errors == []
    assert "Against the station" in dom
