"""The watch's clock: a stream's sender clock (RTCP) is taken from the first segment that
ends after the sender's first report, however late that report comes."""

from __future__ import annotations

import queue
import threading

import av
import numpy as np
import pandas as pd

from windcam.clips.spec import ClipSpec
from windcam.watch import WatchConfig
from windcam.watch.run import RTCP, _segments
from windcam.watch.sources import Run


def _frames(n: int, fps: float):
    rng = np.random.default_rng(3)
    for i in range(n):
        yield i / fps, av.VideoFrame.from_ndarray(rng.integers(0, 255, (48, 64, 3), dtype=np.uint8), format="bgr24")


SPEC = ClipSpec(out_size=32, stride_s=2.7)  # disjoint segments, as the shipped models' estimate cuts them


def _segment_times(realtime, seconds: float = 9.0, fps: float = 10.0) -> tuple[list[pd.Timestamp], list[str]]:
    spec = SPEC
    run = Run("rtsp://sender/trees", _frames(int(seconds * fps), fps), realtime=realtime)
    out: queue.Queue = queue.Queue()
    clocks: list[str] = []
    _segments(iter([run]), spec, WatchConfig(), None, out, threading.Event(), threading.Semaphore(1000), clocks,
              False)
    items = []
    while (item := out.get_nowait()) is not None:
        if not isinstance(item, Exception) and item.seg is not None:
            items.append(item.t0)
    return items, clocks


def test_a_sender_report_after_the_first_segment_still_gives_the_sender_clock():
    sender_s = 1_700_000_000.0  # 2023-11-14T22:13:20Z: far from now, so the arrival clock cannot pass for it
    calls = []

    def realtime():  # the first report arrives while the second segment is decoded
        calls.append(1)
        return sender_s if len(calls) >= 2 else None

    t0, clocks = _segment_times(realtime)
    assert clocks == [RTCP]
    assert len(t0) >= 3
    assert abs((t0[0] - pd.Timestamp.now(tz="UTC")).total_seconds()) < 60  # before the report: arrival
    step = SPEC.stride_s
    for k, t in enumerate(t0[1:], start=1):  # from it on: the sender's wall clock of pts 0
        assert (t - pd.Timestamp(sender_s, unit="s", tz="UTC")).total_seconds() == np.round(k * step, 6)


def test_a_stream_without_reports_stays_on_the_arrival_clock():
    t0, clocks = _segment_times(lambda: None)
    assert clocks == ["arrival"] and all(abs((t - pd.Timestamp.now(tz="UTC")).total_seconds()) < 60 for t in t0)
