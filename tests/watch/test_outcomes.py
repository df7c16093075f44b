"""What a watch says about every segment (issue #44): each row has one outcome and the
counts add up; a lost stream's gap leaves no hole; a server that refuses the address ends
the watch; the live page draws unread segments as gaps, with its unit."""

from __future__ import annotations

import queue
import re
import subprocess
import time

import pandas as pd
import pytest
from tests.conftest import Reply

from windcam.errors import VideoError
from windcam.watch import WatchConfig
from windcam.watch.run import BEHIND, LOST, NOT_READ, LiveState, WatchResult, _gap_rows

FAST = WatchConfig(reconnect_min_s=0.2, reconnect_max_s=0.5, open_timeout_s=5, read_timeout_s=3)


def test_every_row_is_counted_once_and_the_counts_add_up():
    r = WatchResult()
    rows = [({"n_trees": 3, "reason": ""}, ""), ({"n_trees": 0, "reason": "frozen view"}, ""),
            ({"n_trees": 0, "reason": "frozen view"}, ""), ({"n_trees": 0, "reason": "every tree occluded"}, ""),
            ({"n_trees": 0, "reason": BEHIND}, BEHIND), ({"n_trees": 0, "reason": LOST}, LOST),
            ({"n_trees": 0, "reason": f"{NOT_READ} 3)"}, f"{NOT_READ} 3)"), ({"n_trees": 0, "reason": ""}, "")]
    for row, reason in rows:
        r.count(row, reason)
    assert (r.rows, r.estimated, r.no_estimate, r.behind, r.lost, r.not_read) == (8, 1, 4, 1, 1, 1)
    assert r.rows == r.estimated + r.no_estimate + r.behind + r.lost + r.not_read
    assert r.reasons == {"frozen view": 2, "every tree occluded": 1, "not read, no reason recorded": 1}


def test_a_gap_is_tiled_from_the_last_segment_to_the_new_run():
    out: queue.Queue = queue.Queue()
    since = pd.Timestamp("2024-06-01T12:00:02.7Z")
    until = since + pd.Timedelta(seconds=6.0)  # 2 whole segments and 0.6 s
    _gap_rows(out, since, until, 2.7, "cam")
    items = [out.get_nowait() for _ in range(out.qsize())]
    assert [i.reason for i in items] == [LOST] * 3
    ends = [i.t1 for i in items]
    assert items[0].t0 == since and ends[-1] == until
    assert all(a.t1 == b.t0 for a, b in zip(items, items[1:], strict=False))  # no hole, no overlap


def test_an_http_404_at_start_ends_at_once_and_leaves_nothing(http_server, tmp_path):
    from windcam.watch import watch

    http_server.script("/cam.ts", Reply(404))
    t0 = time.perf_counter()
    with pytest.raises(VideoError, match="404 Not Found"):
        watch(f"{http_server.url}/cam.ts", tmp_path / "w", cfg=FAST)
    assert time.perf_counter() - t0 < 5 and not (tmp_path / "w").exists()


def test_a_server_that_refuses_after_a_drop_ends_the_watch(http_server, phase2_ts, tmp_path):
    """The stream is read once, ends, and the server then answers 404: a wrong address does
    not start working, so the watch ends with the error (--retry-forever would keep trying)."""
    from windcam.watch import watch

    http_server.script("/cam.ts", Reply(200, phase2_ts.read_bytes()), Reply(404))
    rows: list[dict] = []
    with pytest.raises(VideoError, match=r"the server refuses it .*404.*not retried"):
        watch(f"{http_server.url}/cam.ts", tmp_path / "w", cfg=FAST, crowns="30,40,200,260", on_row=rows.append)
    assert any(r["n_trees"] > 0 for r in rows)
    doc = pd.read_json(tmp_path / "w" / "watch.json", typ="series")
    assert doc["rows"] == doc["estimated"] + doc["no_estimate"] + doc["behind"] + doc["lost"] + doc["not_read"]


def test_the_live_page_shows_unread_segments_as_gaps_with_its_unit(tmp_path):
    from tests.browser import _FLAGS, _exe, console_errors

    from windcam.watch.server import LiveServer

    state = LiveState(history=100, meta={"source": "cam", "clock": "arrival", "crowns_route": "map"})
    t = pd.date_range("2024-06-01T12:00:00Z", periods=6, freq="2700ms")
    winds = [10.0, 12.0, None, None, 11.0, 13.0]
    for ti, w in zip(t, winds, strict=True):
        row = {"t_start_utc": ti.isoformat().replace("+00:00", "Z"), "t_end_utc": "", "wind_kmh": w,
               "lo_kmh": None, "hi_kmh": None, "n_trees": 1 if w else 0, "reason": "" if w else "frozen view"}
        state.add(row)
        state.count(row, "")
    server = LiveServer(("127.0.0.1", 0), None, tmp_path / "segments.csv")
    try:
        server.attach(state)
        proc = subprocess.run([_exe(), *_FLAGS, f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr",
                               "--v=0", "--virtual-time-budget=3000", "--dump-dom", server.url],
                              capture_output=True, text=True, timeout=120, check=False)
    finally:
        server.close()
    dom = proc.stdout
    assert console_errors(proc.stderr) == []
    assert 'data-points="4"' in dom and 'data-runs="2"' in dom  # two runs of readings, the frozen pair between
    assert dom.count("<polyline") == 2 and ">km/h</text>" in dom
    assert re.search(r'id="no_estimate"[^>]*>2<', dom) and "frozen view: 2" in dom


def test_the_live_page_says_it_is_starting_before_the_watch_attaches(tmp_path):
    import urllib.error
    import urllib.request

    from windcam.watch.server import LiveServer

    server = LiveServer(("127.0.0.1", 0), None, tmp_path / "segments.csv")
    try:
        with pytest.raises(urllib.error.HTTPError) as early:
            urllib.request.urlopen(server.url + "segments.json", timeout=10)
    finally:
        server.close()
    assert early.value.code == 503


def test_a_feed_that_freezes_halfway_is_counted_frozen(tmp_path):
    """A camera file that hangs after 4 s: its later segments are rows 'frozen view', and
    watch.json counts them among the outcomes, which add up."""
    import numpy as np

    from windcam.features.quality import FROZEN
    from windcam.video.writer import VideoWriter
    from windcam.watch import watch

    rng = np.random.default_rng(44)
    base = rng.integers(40, 220, (96, 200, 3)).astype(np.uint8)
    path = tmp_path / "20240601T120000Z.mp4"
    with VideoWriter(path, width=160, height=96, fps=10) as w:
        frames = [np.ascontiguousarray(base[:, 3 * (k % 4): 3 * (k % 4) + 160]) for k in range(40)]
        for f in frames + [frames[-1]] * 70:
            w.write(f)
    result = watch(str(path), tmp_path / "w", crowns="10,10,150,90",
                   cfg=WatchConfig(follow_idle_s=0.5, folder_poll_s=0.1))
    rows = pd.read_csv(tmp_path / "w" / "segments.csv").fillna({"reason": ""})
    assert rows["reason"].tolist() == ["", "", FROZEN, FROZEN]
    assert (result.rows, result.estimated, result.no_estimate, result.reasons) == (4, 2, 2, {FROZEN: 2})
