"""Live sources on loopback for the watch tests: Debian's ffmpeg (HTTP MPEG-TS with
``-listen 1``) and GStreamer's RTSP server (tests/watch/rtsp_server.py, system Python);
``.ci/run`` installs both when absent."""

from __future__ import annotations

import shutil
import socket
import subprocess
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
#: The crowns every parity test reads (the same crowns: the same numbers).
BOXES = "30,40,200,260;240,30,460,260"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _exe(name: str) -> str:
    exe = shutil.which(name)
    if exe is None:
        pytest.fail(f"Debian's {name} is needed for the watch tests: apt-get install -y {name}")
    return exe


@pytest.fixture(scope="session")
def phase2_ts(phase2_video, tmp_path_factory) -> Path:
    """The phase2 video's H.264 remuxed into MPEG-TS (the same frames)."""
    out = tmp_path_factory.mktemp("ts") / phase2_video.with_suffix(".ts").name
    subprocess.run([_exe("ffmpeg"), "-loglevel", "error", "-y", "-i", str(phase2_video), "-c", "copy", "-f", "mpegts",
                    str(out)], check=True, timeout=60)
    return out


@contextmanager
def http_ts(ts: Path, port: int, *, realtime: bool = True) -> Iterator[subprocess.Popen]:
    """``ffmpeg -listen 1`` serving ``ts`` once over HTTP at http://127.0.0.1:PORT/live.ts."""
    args = [_exe("ffmpeg"), "-loglevel", "error", *(["-re"] if realtime else []), "-i", str(ts), "-c", "copy",
            "-f", "mpegts", "-listen", "1", f"http://127.0.0.1:{port}/live.ts"]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        _wait_listening(port, proc)
        yield proc
    finally:
        proc.kill()
        proc.wait(timeout=10)


@contextmanager
def rtsp(video: Path, port: int) -> Iterator[str]:
    """GStreamer's RTSP server streaming ``video`` in real time; yields its URL."""
    python = "/usr/bin/python3"
    check = subprocess.run([python, "-c", "import gi; gi.require_version('GstRtspServer', '1.0')"],
                           capture_output=True, check=False)
    if check.returncode:
        pytest.fail("the RTSP tests need Debian's gir1.2-gst-rtsp-server-1.0, python3-gi and GStreamer's good, "
                    "bad and libav plugins (.ci/run installs them)")
    proc = subprocess.Popen([python, str(HERE / "rtsp_server.py"), str(video), str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None and proc.stdout.readline().strip() == "ready", proc.stderr.read()
        yield f"rtsp://127.0.0.1:{port}/trees"
    finally:
        proc.kill()
        proc.wait(timeout=10)


def _wait_listening(port: int, proc: subprocess.Popen, timeout_s: float = 20.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            pytest.fail(f"the server ended: {proc.stderr.read() if proc.stderr else ''}")
        with socket.socket() as s:
            # ffmpeg -listen takes one client: look at the port without connecting
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                return  # taken: ffmpeg listens
        time.sleep(0.05)
    pytest.fail(f"nothing listens on port {port}")


class Watching:
    """A watch running in a thread: its rows as they come, and a way to stop it."""

    def __init__(self, source: str, out: Path, **kwargs: object) -> None:
        from windcam.watch import watch

        self.rows: list[dict] = []
        self.stop = threading.Event()
        self.errors: list[BaseException] = []
        self.result = None

        def run() -> None:
            try:
                self.result = watch(source, out, stop=self.stop, on_row=self.rows.append, **kwargs)
            except BaseException as exc:  # the test reports it
                self.errors.append(exc)

        self.thread = threading.Thread(target=run, daemon=True)
        self.thread.start()

    def wait_rows(self, n: int, timeout_s: float = 60.0, *, where=lambda row: True) -> list[dict]:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and len([r for r in self.rows if where(r)]) < n:
            if self.errors:
                raise self.errors[0]
            if not self.thread.is_alive():
                break
            time.sleep(0.05)
        got = [r for r in self.rows if where(r)]
        assert len(got) >= n, (len(got), self.rows, self.errors)
        return got

    def close(self) -> None:
        self.stop.set()
        self.thread.join(timeout=30)
        assert not self.thread.is_alive(), "the watch did not stop"
        if self.errors:
            raise self.errors[0]


@contextmanager
def watching(source: str, out: Path, **kwargs: object) -> Iterator[Watching]:
    w = Watching(source, out, **kwargs)
    try:
        yield w
    finally:
        w.close()
