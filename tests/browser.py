"""Headless Chromium for the HTML report tests (Debian's chromium; .ci/run installs it when
absent): the DOM after load with an image check, and a screenshot."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

CHECK = """<script>
window.addEventListener('load', () => {
  const imgs = [...document.images];
  const bad = imgs.filter(i => !(i.complete && i.naturalWidth > 0));
  document.body.setAttribute('data-check', `images=${imgs.length} broken=${bad.length}`);
});
</script>"""

_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
          "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def _exe() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.fail("Debian's chromium is needed for the report tests: apt-get install -y chromium")
    return exe


def chromium_dom(html_path: Path, tmp_path: Path) -> tuple[str, str]:
    """(DOM after load, Chromium's log); the body carries ``data-check="images=N broken=M"``."""
    page = tmp_path / "page.html"
    page.write_text(html_path.read_text().replace("</body>", CHECK + "</body>"))
    proc = subprocess.run([_exe(), *_FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr",
                           "--v=0", "--virtual-time-budget=5000", "--dump-dom", page.as_uri()],
                          capture_output=True, text=True, timeout=120, check=False)
    return proc.stdout, proc.stderr


def chromium_screenshot(html_path: Path, tmp_path: Path, *, size: tuple[int, int] = (1200, 2400)) -> Path:
    """A PNG screenshot of the page as a person's browser would draw it."""
    shot = tmp_path / "screenshot.png"
    subprocess.run([_exe(), *_FLAGS, f"--user-data-dir={tmp_path / 'profile-shot'}", "--hide-scrollbars",
                    f"--window-size={size[0]},{size[1]}", "--virtual-time-budget=5000",
                    f"--screenshot={shot}", html_path.resolve().as_uri()],
                   capture_output=True, text=True, timeout=120, check=False)
    if not shot.is_file():
        pytest.fail(f"chromium wrote no screenshot of {html_path}")
    return shot


def console_errors(log: str) -> list[str]:
    return [ln for ln in log.splitlines() if "CONSOLE" in ln and ("Error" in ln or "Uncaught" in ln)]
