"""``windcam watch`` against real servers on loopback (ffmpeg, GStreamer's RTSP server), a
file being written and a folder receiving files: the same frames give the estimate's own
numbers, and the faults of the real world give reasons, not wild numbers."""

from __future__ import annotations

import contextlib
import json
import logging
import math
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

import numpy as np
import pandas as pd
import pytest
from tests.watch.conftest import BOXES, free_port, http_ts, rtsp, watching

from windcam.models.checkpoint import read_header
from windcam.models.shipped import resolve_motion_model
from windcam.watch import WatchConfig
from windcam.watch.run import BEHIND, LOST

#: The strongest wind the shipped default reader was trained on: above it a reading is a lower bound.
DEFAULT_TRAINED_TO_KMH = read_header(resolve_motion_model("default")[1])["label_max_kmh"]

FAST = WatchConfig(reconnect_min_s=0.2, reconnect_max_s=0.5, follow_idle_s=1.5, folder_poll_s=0.2,
                   folder_settle_s=0.3, open_timeout_s=5, read_timeout_s=3)


@pytest.fixture(scope="module")
def reference(phase2_video, tmp_path_factory):
    """`estimate` on the file with the parity crowns: segments.csv as a frame."""
    from windcam.estimate.video import estimate_video

    out = tmp_path_factory.mktemp("ref") / "e"
    estimate_video(phase2_video, out, crowns=BOXES, annotate=False)
    return pd.read_csv(out / "segments.csv")


def _same(rows: list[dict], reference: pd.DataFrame, *, times: bool = True) -> None:
    got = [r for r in rows if r["n_trees"] > 0][: len(reference)]
    assert len(got) == len(reference) == 2
    for row, (_, ref) in zip(got, reference.iterrows(), strict=True):
        assert row["wind_kmh"] == pytest.approx(ref["wind_kmh"], abs=2e-3)
        assert row["n_trees"] == ref["n_trees"]
        if times:
            assert row["t_start_utc"] == ref["t_start_utc"]


def test_a_folder_drop_reads_as_estimate_reads_the_file(phase2_video, reference, tmp_path):
    drop = tmp_path / "drop"
    drop.mkdir()
    with watching(str(drop), tmp_path / "w", crowns=BOXES, cfg=FAST) as w:
        time.sleep(0.5)
        shutil.copy(phase2_video, drop / phase2_video.name)
        rows = w.wait_rows(2)
    _same(rows, reference)  # the file's dated name gives the times
    on_disk = pd.read_csv(tmp_path / "w" / "segments.csv")
    assert on_disk["wind_kmh"].tolist() == pytest.approx([r["wind_kmh"] for r in rows], abs=1e-9)
    meta = json.loads((tmp_path / "w" / "watch.json").read_text())
    assert meta["clock"] == "file name" and meta["kind"] == "folder" and meta["crowns_route"] == "given"


def test_rtsp_stream_reads_as_estimate_reads_the_file(phase2_video, reference, tmp_path):
    """gst-rtsp-server streams the file's H.264 in real time: the same frames, the same
    numbers; the times come from the sender's wall clock (its RTCP reports) from the first
    segment that ends after its first report (the first comes 1.5–3 s into the stream)."""
    with rtsp(phase2_video, free_port()) as url, watching(url, tmp_path / "w", crowns=BOXES, cfg=FAST) as w:
        rows = w.wait_rows(2, timeout_s=60, where=lambda r: r["n_trees"] > 0)
    _same(rows, reference, times=False)
    assert json.loads((tmp_path / "w" / "watch.json").read_text())["clock"] == "stream (RTCP sender reports)"
    sent = pd.Timestamp(rows[0]["t_start_utc"])
    assert abs((pd.Timestamp.now(tz="UTC") - sent).total_seconds()) < 60


def test_http_mpegts_from_ffmpeg_listen(phase2_ts, reference, tmp_path):
    """ffmpeg -listen 1 serves the stream; --start-utc dates its first frame."""
    port = free_port()
    start = reference["t_start_utc"][0]
    with http_ts(phase2_ts, port), watching(f"http://127.0.0.1:{port}/live.ts", tmp_path / "w", crowns=BOXES,
                                            cfg=FAST, start_utc=start) as w:
        rows = w.wait_rows(2, where=lambda r: r["n_trees"] > 0)
    _same(rows, reference)
    assert json.loads((tmp_path / "w" / "watch.json").read_text())["clock"] == "start_utc"


def test_udp_mpegts_pushed_by_ffmpeg(phase2_ts, reference, tmp_path):
    """A camera pushing MPEG-TS over UDP to the watch's port (the watch listens)."""
    port = free_port()
    with watching(f"udp://127.0.0.1:{port}?timeout=3000000", tmp_path / "w", crowns=BOXES, cfg=FAST) as w:
        time.sleep(1.5)  # the watch opens the port first
        subprocess.run([shutil.which("ffmpeg") or "ffmpeg", "-loglevel", "error", "-re", "-i", str(phase2_ts), "-c",
                        "copy", "-f", "mpegts", f"udp://127.0.0.1:{port}?pkt_size=1316"], check=True, timeout=60)
        rows = w.wait_rows(2, where=lambda r: r["n_trees"] > 0)
    _same(rows, reference, times=False)


def test_a_file_still_being_written(phase2_ts, reference, tmp_path):
    """The file grows in chunks while the watch follows it; once it stops growing, the watch ends."""
    growing = tmp_path / "camera.ts"
    data = phase2_ts.read_bytes()
    growing.write_bytes(data[:50_000])

    def write() -> None:
        for k in range(50_000, len(data), 60_000):
            time.sleep(0.15)
            with growing.open("ab") as f:
                f.write(data[k:k + 60_000])

    writer = threading.Thread(target=write)
    writer.start()
    with watching(str(growing), tmp_path / "w", crowns=BOXES, cfg=FAST) as w:
        writer.join()
        w.thread.join(timeout=30)
        assert not w.thread.is_alive(), "the watch should end when the file stops growing"
    _same(w.rows, reference, times=False)


def test_a_lost_stream_is_reconnected_and_the_gap_logged(phase2_ts, tmp_path, caplog):
    """The server is killed mid-stream and started again 6 s later: the watch reconnects, the
    gap from the end of the last segment read to the new run's first frame is tiled by rows
    with the reason (no instant left out), and the return is logged."""
    port = free_port()
    with contextlib.ExitStack() as stack:
        server = stack.enter_context(http_ts(phase2_ts, port))
        w = stack.enter_context(watching(f"http://127.0.0.1:{port}/live.ts", tmp_path / "w", crowns=BOXES, cfg=FAST))
        w.wait_rows(1, where=lambda r: r["n_trees"] > 0)
        server.kill()
        time.sleep(6)
        with http_ts(phase2_ts, port), caplog.at_level(logging.WARNING, logger="windcam.watch.run"):
            lost = w.wait_rows(1, where=lambda r: r["reason"] == LOST)
            w.wait_rows(2, where=lambda r: r["n_trees"] > 0)
    assert 1 <= len(lost) <= 4
    t0 = [pd.Timestamp(r["t_start_utc"]) for r in w.rows]
    t1 = [pd.Timestamp(r["t_end_utc"]) for r in w.rows]
    assert t0 == sorted(t0)  # rows in time order, the gap between the two runs
    first_lost = w.rows.index(lost[0])
    assert t0[first_lost] == t1[first_lost - 1]  # the gap starts where the last segment ended
    after = first_lost + len(lost)
    assert t1[after - 1] == t0[after]  # and ends where the new run starts: no hole on either side
    assert all(a == b for a, b in zip(t1[first_lost:after - 1], t0[first_lost + 1:after], strict=True))
    assert any("the stream is back after" in r.getMessage() for r in caplog.records)
    assert w.result is not None and w.result.lost == len(lost)


def test_falling_behind_skips_whole_segments(phase2_ts, tmp_path, monkeypatch):
    """An estimate slower than the stream: segments that find the queue full are skipped,
    counted and written with the reason; none is delayed."""
    import windcam.estimate.pipeline as pipeline

    slow = pipeline.read_segment

    def read(*args, **kwargs):
        time.sleep(4.0)
        return slow(*args, **kwargs)

    monkeypatch.setattr(pipeline, "read_segment", read)
    port = free_port()
    cfg = FAST.model_copy(update={"queue_segments": 1})
    with http_ts(phase2_ts, port), watching(f"http://127.0.0.1:{port}/live.ts", tmp_path / "w", crowns=BOXES,
                                            cfg=cfg) as w:
        w.wait_rows(2, timeout_s=40)
    reasons = [r["reason"] for r in w.rows]
    assert BEHIND in reasons and any(r["n_trees"] > 0 for r in w.rows)


def test_every_n_reads_one_segment_in_n(phase2_video, tmp_path):
    drop = tmp_path / "drop"
    drop.mkdir()
    shutil.copy(phase2_video, drop / phase2_video.name)
    with watching(str(drop), tmp_path / "w", crowns=BOXES, cfg=FAST.model_copy(update={"every": 2})) as w:
        rows = w.wait_rows(2)
    assert rows[0]["n_trees"] > 0 and rows[1]["reason"] == "not read (one segment in 2)"


def _video(path, frames, fps=15):
    from windcam.video.writer import VideoWriter

    h, w = frames[0].shape[:2]
    with VideoWriter(path, width=w, height=h, fps=fps) as out:
        for f in frames:
            out.write(f, bgr=True)
    return path


def test_a_dark_view_and_a_change_of_size(phase2_video, tmp_path):
    """A night (black) stretch gives its reason; frames that change size mid-stream start the
    segments again (one row says so) and the new size is read."""
    rng = np.random.default_rng(34)
    dark = _video(tmp_path / "dark.mp4", [np.full((270, 480, 3), 3, np.uint8)] * 45)
    small = _video(tmp_path / "small.mp4", [rng.integers(60, 200, (136, 240, 3)).astype(np.uint8) for _ in range(45)])
    parts = []
    for k, src in enumerate((dark, small)):
        ts = tmp_path / f"{k}.ts"
        subprocess.run([shutil.which("ffmpeg") or "ffmpeg", "-loglevel", "error", "-y", "-i", str(src), "-c", "copy",
                        "-f", "mpegts", str(ts)], check=True, timeout=60)
        parts.append(ts.read_bytes())
    stream = tmp_path / "camera.ts"
    stream.write_bytes(b"".join(parts))  # one MPEG-TS whose frames change size
    with watching(str(stream), tmp_path / "w", crowns="10,10,230,130", cfg=FAST) as w:
        w.thread.join(timeout=60)
    reasons = [r["reason"] for r in w.rows]
    assert reasons[0].startswith("view too dark to read"), reasons
    assert any("changed size" in r for r in reasons) and w.rows[-1]["n_trees"] == 1, reasons


def test_a_second_watch_into_the_same_folder_is_refused(phase2_video, tmp_path):
    from windcam.errors import ConfigError
    from windcam.watch import watch

    drop = tmp_path / "drop"
    drop.mkdir()
    with watching(str(drop), tmp_path / "w", crowns=BOXES, cfg=FAST):
        deadline = time.monotonic() + 30
        while not (tmp_path / "w" / ".windcam.lock").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        with pytest.raises(ConfigError, match="another windcam run"):
            watch(str(drop), tmp_path / "w", crowns=BOXES, cfg=FAST)


def test_sigterm_ends_the_cli_with_every_line_whole(phase2_video, tmp_path):
    """The CLI: one JSON line per segment on stdout, the same rows in segments.csv; SIGTERM
    ends it with exit 143, and the CSV holds only whole lines."""
    drop = tmp_path / "drop"
    drop.mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "windcam.cli", "watch", str(drop), "--crowns", BOXES, "--out",
                             str(tmp_path / "w")], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not (tmp_path / "w" / ".windcam.lock").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        shutil.copy(phase2_video, drop / phase2_video.name)
        first = proc.stdout.readline()
        assert first, proc.stderr.read()
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 143 and "terminated" in err and "Traceback" not in err, err
    lines = [json.loads(line) for line in [first, *out.splitlines()] if line.strip()]
    text = (tmp_path / "w" / "segments.csv").read_text()
    assert text.endswith("\n")
    table = pd.read_csv(tmp_path / "w" / "segments.csv")
    assert len(table) == len(lines) >= 1
    assert table["t_start_utc"].tolist() == [r["t_start_utc"] for r in lines]
    assert all(math.isfinite(r["wind_kmh"]) for r in lines if r["n_trees"])


def test_the_live_page_in_chromium(phase2_video, tmp_path):
    """The page renders with no console errors, its plot grows as rows arrive, /latest.json is
    the last CSV row, and the page is read-only."""
    from tests.browser import _FLAGS, _exe, console_errors

    from windcam.watch.server import LiveServer

    servers = []
    drop = tmp_path / "drop"
    drop.mkdir()

    def page(state):
        assert state.meta["lower_bound_kmh"] == DEFAULT_TRAINED_TO_KMH  # the default reader was trained to it
        state.meta["lower_bound_kmh"] = -1.0  # as if every reading were above the model's range
        servers.append(LiveServer(("127.0.0.1", 0), state, tmp_path / "w" / "segments.csv"))

    def dom(url):
        proc = subprocess.run([_exe(), *_FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr",
                               "--v=0", "--virtual-time-budget=3000", "--dump-dom", url],
                              capture_output=True, text=True, timeout=120, check=False)
        return proc.stdout, proc.stderr

    try:
        with watching(str(drop), tmp_path / "w", crowns=BOXES, cfg=FAST, state_hook=page) as w:
            shutil.copy(phase2_video, drop / "20240601T120000Z.mp4")
            w.wait_rows(2)
            url = servers[0].url
            first, log = dom(url)
            shutil.copy(phase2_video, drop / "20240601T120100Z.mp4")
            w.wait_rows(4)
            second, log2 = dom(url)
            latest = json.loads(urllib.request.urlopen(url + "latest.json", timeout=10).read())
            with pytest.raises(urllib.error.HTTPError) as refused:
                urllib.request.urlopen(urllib.request.Request(url, data=b"x", method="POST"), timeout=10)
            png = urllib.request.urlopen(url + "crowns.png", timeout=10).read()
    finally:
        for s in servers:
            s.close()
    assert console_errors(log) == [] and console_errors(log2) == []
    assert 'data-points="2"' in first and 'data-points="4"' in second
    assert re.search(r'id="now"[^>]*>at least \d', second)  # a reading above the model's range is a lower bound
    last = pd.read_csv(tmp_path / "w" / "segments.csv").iloc[-1]
    assert latest["t_start_utc"] == last["t_start_utc"] and latest["wind_kmh"] == pytest.approx(last["wind_kmh"])
    assert refused.value.code == 405 and png[:8] == b"\x89PNG\r\n\x1a\n"
