"""``windcam watch``: a live source read segment by segment, for as long as it runs.

A decoding thread turns the source's runs (:mod:`windcam.watch.sources`) into segments
(the motion model's :class:`~windcam.clips.spec.ClipSpec`, as ``estimate`` cuts them) and
hands them to the caller's thread, which reads each one through the estimate's own code
(:func:`windcam.estimate.pipeline.read_segment`) and writes its row: durably to
``segments.csv`` (:class:`~windcam.watch.sink.SegmentLog`), to the ``on_row`` callback
(the CLI's JSON lines) and to the live page's state. When the estimate falls behind, a
segment that finds ``queue_segments`` others waiting is skipped with a row saying so;
nothing is ever silently delayed.
"""

from __future__ import annotations

import logging
import math
import queue
import threading
import time
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from windcam.estimate.run import NO_REASON, SegmentEstimate, StageTimer
from windcam.estimate.segments import Segment
from windcam.timeutil import iso_utc
from windcam.watch.config import WatchConfig
from windcam.watch.sink import SegmentLog
from windcam.watch.sources import Opened, Run, SourceSpec, classify_source, iter_runs

logger = logging.getLogger(__name__)

__all__ = ["LiveState", "WatchResult", "watch"]

#: Reasons a watch writes for segments it did not read.
BEHIND = "skipped: the estimate fell behind the stream"
LOST = "stream lost"
NOT_READ = "not read (one segment in"
RESIZED = "the frames changed size mid-segment; the segments start again"
#: The clock of a stream whose sender reports its wall clock (RTSP's RTCP sender reports).
RTCP = "stream (RTCP sender reports)"


@dataclass
class WatchResult:
    """Counts of one watch: rows written, and each row's one outcome — with an estimate,
    read without one (``no_estimate``, by reason in ``reasons``: a frozen or dark view, no
    crown, …), skipped (behind), not read by choice (``every``), lost (gaps) — so that
    ``rows == estimated + no_estimate + behind + not_read + lost``; and the latency from
    segment end to row, s."""

    rows: int = 0
    estimated: int = 0
    no_estimate: int = 0
    behind: int = 0
    not_read: int = 0
    lost: int = 0
    reasons: dict[str, int] = field(default_factory=dict)
    latency_s: list[float] = field(default_factory=list)

    def count(self, row: dict, reason: str) -> None:
        """Count one written row under its one outcome.

        Parameters
        ----------
        row : dict
            The row (its ``n_trees``).
        reason : str
            Why the decoding thread did not hand it over to be read, or ``""``.
        """
        self.rows += 1
        if row["n_trees"] > 0:
            self.estimated += 1
        elif reason == BEHIND:
            self.behind += 1
        elif reason == LOST:
            self.lost += 1
        elif reason.startswith(NOT_READ):
            self.not_read += 1
        else:
            self.no_estimate += 1
            why = row["reason"] or NO_REASON
            self.reasons[why] = self.reasons.get(why, 0) + 1


class LiveState:
    """What the live page shows, shared between the watch and the page's server thread."""

    def __init__(self, *, history: int, meta: dict) -> None:
        self._lock = threading.Lock()
        self.rows: deque[dict] = deque(maxlen=history)
        self.meta = meta
        self.result = WatchResult()
        self.crowns_png: bytes | None = None

    def add(self, row: dict) -> None:
        with self._lock:
            self.rows.append(row)

    def count(self, row: dict, reason: str) -> None:
        """:meth:`WatchResult.count`, under the page's lock."""
        with self._lock:
            self.result.count(row, reason)

    def snapshot(self) -> tuple[list[dict], dict, dict]:
        with self._lock:
            return list(self.rows), dict(self.meta), _summary(self.result)


@dataclass(frozen=True)
class _Item:
    """One thing the decoding thread hands over: a segment to read (``seg``), or a row to
    write without reading (``reason``), at UTC ``t0``; ``reset``: a new run or view starts."""

    t0: pd.Timestamp
    seg: Segment | None = None
    reason: str = ""
    reset: bool = False
    ready_wall: float = 0.0
    t1: pd.Timestamp | None = None  # the row's end, when not t0 + clip_s (the last row of a gap)


def _clock(run: Run, first_run: bool, start_utc: pd.Timestamp | None) -> tuple[pd.Timestamp, str]:
    """The UTC instant of a run's first frame and where it comes from."""
    if run.start_utc is not None:
        return pd.Timestamp(run.start_utc), "file name"
    if first_run and start_utc is not None:
        return start_utc, "start_utc"
    return pd.Timestamp.now(tz="UTC"), "arrival"


def _room(waiting: threading.Semaphore, live: bool, stop: threading.Event) -> bool:
    """Whether a segment may wait for the estimate: a live source's only when fewer than
    ``queue_segments`` wait already (else it is skipped); a file's always, once there is room
    (files wait on disk: reading them slower than real time delays, never loses)."""
    if live:
        return waiting.acquire(blocking=False)
    while not stop.is_set():
        if waiting.acquire(timeout=0.2):
            return True
    return False


def _segments(runs: Iterator[Run], spec, cfg: WatchConfig, start_utc: pd.Timestamp | None, out: queue.Queue,
              stop: threading.Event, waiting: threading.Semaphore, clocks: list[str], live: bool) -> None:
    """The decoding thread: every run's segments (or rows for those not read) onto ``out``."""
    from windcam.clips.windows import ClipAssembler
    from windcam.estimate.segments import frame_images, segment_of

    clip_s = spec.clip_s
    lost_since: pd.Timestamp | None = None
    count = 0
    first_run = True
    try:
        for run in runs:
            asm = ClipAssembler(spec)
            origin: pd.Timestamp | None = None
            last_end: pd.Timestamp | None = None
            size = None
            for pts, frame in run.frames:
                if stop.is_set():
                    return
                if origin is None:
                    origin, clock = _clock(run, first_run, start_utc)
                    clocks.append(clock)
                    first_run = False
                    if lost_since is not None:
                        _gap_rows(out, lost_since, origin, clip_s, run.name)
                        lost_since = None
                    out.put(_Item(origin, reset=True))
                if size is not None and (frame.width, frame.height) != size:
                    logger.warning("%s: the frames changed size from %dx%d to %dx%d; segments start again",
                                   run.name, *size, frame.width, frame.height)
                    t = origin + pd.Timedelta(seconds=pts - (asm.first_pts or pts))
                    out.put(_Item(t, reason=RESIZED))
                    out.put(_Item(t, reset=True))
                    asm = ClipAssembler(spec)
                    origin = t
                size = (frame.width, frame.height)
                for w in asm.push(pts, frame_images(frame)):
                    sender_s = run.realtime() if clocks[-1] == "arrival" else None
                    if sender_s is not None:
                        # the sender's wall clock (RTCP), from the first segment that ends after its first
                        # report; the segments before it keep their arrival times
                        origin = pd.Timestamp(sender_s + (asm.first_pts or 0.0), unit="s", tz="UTC")
                        clocks[-1] = RTCP
                        if w.index:
                            logger.info("%s: the sender's clock (RTCP) is known from segment %d on; the %d "
                                        "before it are on the arrival clock", run.name, w.index + 1, w.index)
                    t0 = origin + pd.Timedelta(seconds=round(w.start_s - (asm.first_pts or 0.0), 6))  # to 1 µs
                    last_end = t0 + pd.Timedelta(seconds=clip_s)
                    seg = segment_of(w, asm)
                    count += 1
                    if (count - 1) % cfg.every:
                        out.put(_Item(t0, reason=f"{NOT_READ} {cfg.every})"))
                    elif _room(waiting, live, stop):
                        out.put(_Item(t0, seg=seg, ready_wall=time.time()))
                    else:
                        out.put(_Item(t0, reason=BEHIND))
            if run.ended == "lost" and origin is not None:
                # the gap starts where the last whole segment ended (the frames after it, too few for a
                # segment, are lost with the stream)
                lost_since = last_end if last_end is not None and last_end >= origin else origin
    except BaseException as exc:  # handed to the reading thread
        out.put(exc)
    finally:
        out.put(None)


def _gap_rows(out: queue.Queue, since: pd.Timestamp, until: pd.Timestamp, clip_s: float, name: str) -> None:
    """The rows of a lost stream's gap: from the end of the last segment read to the new
    run's first frame, tiled by segments, the last one cut short, so that no instant is
    left out; and a line saying the stream is back."""
    gap = max(0.0, (until - since).total_seconds())  # a new run on another clock may start "earlier"
    n = math.ceil(gap / clip_s - 1e-9)
    for k in range(n):
        t0 = since + pd.Timedelta(seconds=k * clip_s)
        out.put(_Item(t0, reason=LOST, t1=min(t0 + pd.Timedelta(seconds=clip_s), until)))
    logger.warning("%s: the stream is back after %.1f s lost (%d segment row(s) 'stream lost')", name, gap, n)


def _row(t0: pd.Timestamp, clip_s: float, est: SegmentEstimate | None, reason: str = "",
         t1: pd.Timestamp | None = None) -> dict:
    t1 = t1 if t1 is not None else t0 + pd.Timedelta(seconds=clip_s)
    f = est.fused if est is not None else None

    def value(v: float | None) -> float:
        return round(float(v), 3) if v is not None and math.isfinite(v) else float("nan")

    return {"t_start_utc": iso_utc(t0), "t_end_utc": iso_utc(t1),
            "wind_kmh": value(f.wind_kmh if f else None), "lo_kmh": value(f.lo_kmh if f else None),
            "hi_kmh": value(f.hi_kmh if f else None), "n_trees": int(f.n_trees) if f else 0,
            "reason": est.reason if est is not None else reason}


def watch(source: str, out: str | Path, *, model: str | Path = "default", detector: str | Path = "default",
          detector_backend: str = "auto", backend: str = "auto", cfg: WatchConfig | None = None,
          crowns: str | Path | None = None, start_utc: str | None = None,
          on_row: Callable[[dict], None] | None = None, state_hook: Callable[[LiveState], None] | None = None,
          stop: threading.Event | None = None) -> WatchResult:
    """Read ``source`` (a stream URL, a device, a growing file or a folder of drops,
    :func:`~windcam.watch.sources.classify_source`) segment by segment until it ends or
    ``stop`` is set, writing each segment's row into ``out/segments.csv``.

    The motion model, detector, crowns (``crowns``: given boxes as for ``estimate``;
    otherwise a crown map gathered over the last ``estimate.crowns.window_s`` of the stream,
    refreshed each segment and where the view changes) and fusion are the estimate's.
    Times: a dated file name, ``start_utc`` (the first run's first frame), or the arrival
    clock, as ``watch.json`` says. ``state_hook`` receives the :class:`LiveState` the live
    page reads, before the first frame.
    """
    from windcam.estimate.crowns import check_crowns, given_crowns
    from windcam.estimate.pipeline import LiveCrowns, open_estimate_detector, uses_crown_map
    from windcam.estimate.run import check_fusion, open_motion_model
    from windcam.io import check_out_folder, folder_lock, write_json_atomic
    from windcam.models.shipped import lower_bound_kmh
    from windcam.video.names import start_or_none

    cfg = cfg or WatchConfig()
    # every check before anything is written: a failed start leaves no --out behind
    spec_src = classify_source(str(source))
    out = check_out_folder(out)
    start = start_or_none("stream", start_utc) if start_utc is not None else None
    if crowns is not None:
        check_crowns(crowns)
    main = open_motion_model(model, threads=cfg.estimate.threads, backend=backend)
    check_fusion(cfg.estimate, main)
    det = open_estimate_detector(detector, backend=detector_backend, cfg=cfg.estimate,
                                 surveying=crowns is None and uses_crown_map(cfg.estimate))
    opened = _probe(spec_src, cfg)
    try:
        if crowns is not None and opened.frame_wh is not None:
            given_crowns(crowns, frame_wh=opened.frame_wh, cfg=cfg.estimate.crowns,
                         nms_iou=cfg.estimate.detect.iou_threshold, conf_threshold=cfg.estimate.detect.conf_threshold,
                         min_crown_px=cfg.estimate.min_crown_px)
    except BaseException:
        opened.close()
        raise
    live = LiveCrowns(main.spec, cfg.estimate, given=crowns, detector=det)
    stop = stop or threading.Event()
    out.mkdir(parents=True, exist_ok=True)
    with folder_lock(out, "watch"):
        meta = {"source": str(source), "kind": spec_src.kind, "model": str(main.path), "detector": str(detector),
                "clip_s": main.spec.clip_s, "started_utc": iso_utc(pd.Timestamp.now(tz="UTC")), "clock": None,
                "crowns_route": live.route, "lower_bound_kmh": lower_bound_kmh(main.path, main.net.header)}
        state = LiveState(history=max(1, int(cfg.history_h * 3600 / main.spec.clip_s)), meta=meta)
        if state_hook is not None:
            state_hook(state)
        log = SegmentLog(out)
        try:
            _loop(spec_src, main, det, live, cfg, start, log, state, out, stop, on_row, write_json_atomic,
                  opened.container)
        finally:
            stop.set()
            opened.close()  # when the watch ends before its first run took it
            log.close()
            write_json_atomic(out / "watch.json", {**state.meta, **_summary(state.result)})
    return state.result


def _probe(spec_src: SourceSpec, cfg: WatchConfig) -> Opened:
    """The source opened once before the watch starts
    (:func:`~windcam.watch.sources.probe_source`); a stream that cannot be opened ends the
    watch at once unless ``retry_forever``."""
    from windcam.errors import VideoError
    from windcam.watch.sources import Opened, probe_source

    try:
        return probe_source(spec_src, open_timeout_s=cfg.open_timeout_s, read_timeout_s=cfg.read_timeout_s)
    except VideoError as exc:
        if not (spec_src.live and cfg.retry_forever):
            raise
        logger.warning("%s; trying again for as long as the watch runs (retry_forever)", exc)
        return Opened(None)


def _summary(result: WatchResult) -> dict:
    """The counts and the latency (segment decoded → row written, s) of a watch so far."""
    lat = sorted(result.latency_s)

    def quantile(q: float) -> float | None:
        return round(lat[min(len(lat) - 1, int(q * len(lat)))], 4) if lat else None

    return {"rows": result.rows, "estimated": result.estimated, "no_estimate": result.no_estimate,
            "behind": result.behind, "lost": result.lost, "not_read": result.not_read,
            "reasons": dict(result.reasons), "latency_s_median": quantile(0.5), "latency_s_p95": quantile(0.95)}


def _loop(spec_src: SourceSpec, main, det, live, cfg: WatchConfig, start, log: SegmentLog, state: LiveState,
          out: Path, stop: threading.Event, on_row, write_json, first: object = None) -> None:
    from windcam.estimate.pipeline import read_segment

    q: queue.Queue = queue.Queue()
    waiting = threading.Semaphore(cfg.queue_segments)
    clocks: list[str] = []
    runs = iter_runs(spec_src, stop=stop, open_timeout_s=cfg.open_timeout_s, read_timeout_s=cfg.read_timeout_s,
                     reconnect_min_s=cfg.reconnect_min_s, reconnect_max_s=cfg.reconnect_max_s,
                     follow_idle_s=cfg.follow_idle_s, poll_s=cfg.folder_poll_s, settle_s=cfg.folder_settle_s,
                     retry_forever=cfg.retry_forever, first=first)
    thread = threading.Thread(target=_segments, args=(runs, main.spec, cfg, start, q, stop, waiting, clocks,
                                                      spec_src.live),
                              name="watch:decode", daemon=True)
    thread.start()
    timer = StageTimer()
    result = state.result
    try:
        while True:
            try:
                item = q.get(timeout=0.5)
            except queue.Empty:
                continue
            if item is None:
                return
            if isinstance(item, BaseException):
                raise item
            if item.reset:
                live.reset()
                state.meta["clock"] = clocks[-1] if clocks else None
                write_json(out / "watch.json", state.meta)
                continue
            est = None
            state.meta["clock"] = clocks[-1] if clocks else None
            if item.seg is not None:
                try:
                    m, known = live.add(item.seg)
                    est = read_segment(item.seg, m, det, {"main": main}, cfg.estimate, known=known,
                                       timer=timer)["main"]
                finally:
                    waiting.release()
                if live.changed:
                    state.crowns_png = live.png(item.seg)
            row = _row(item.t0, main.spec.clip_s, est, item.reason, item.t1)
            log.append(row)
            state.count(row, item.reason)
            if item.seg is not None:
                result.latency_s.append(time.time() - item.ready_wall)
                if len(result.latency_s) > 10_000:
                    del result.latency_s[:5_000]
            state.add(row)
            if on_row is not None:
                on_row(row)
    finally:
        stop.set()
        thread.join(timeout=5)

