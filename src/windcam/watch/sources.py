"""Where a watch's frames come from, all opened by PyAV: a stream URL (RTSP, HTTP(S),
UDP / TCP MPEG-TS, SRT), a V4L2 device, a file still being written, or a folder that
receives new files. Each source is a sequence of *runs* — one connection, one file — whose
frames carry the run's own timestamps; between runs lies a gap (a dropped stream, a pause
between files) the watch logs as segments with a reason."""

from __future__ import annotations

import io
import logging
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import av

from windcam.errors import VideoError
from windcam.video.reader import decode_container

logger = logging.getLogger(__name__)

__all__ = ["PERMANENT", "Opened", "Run", "SourceSpec", "classify_source", "iter_runs", "probe_source"]

_SCHEMES = ("rtsp://", "rtsps://", "rtmp://", "http://", "https://", "udp://", "tcp://", "srt://", "rtp://")
#: File types a folder drop is read as (videos).
VIDEO_SUFFIXES = (".mp4", ".mkv", ".mov", ".avi", ".ts", ".m2ts", ".mts", ".webm", ".mjpeg", ".mjpg", ".h264",
                  ".h265", ".flv")


#: A live source's timestamp that jumps back by more than this, s, restarted its clock: the
#: timeline continues (:func:`~windcam.video.reader.decode_container`).
REBASE_S = 1.0


@dataclass(frozen=True)
class SourceSpec:
    """A watch source: ``kind`` (stream, device, file, folder) and what to open."""

    kind: str
    target: str

    @property
    def live(self) -> bool:
        """A stream or a device: lost runs are reopened, for as long as the watch runs."""
        return self.kind in ("stream", "device")


def classify_source(source: str) -> SourceSpec:
    """What ``source`` names (:class:`~windcam.errors.VideoError` when it names nothing)."""
    if source.lower().startswith(_SCHEMES):
        return SourceSpec("stream", source)
    path = Path(source)
    if source.startswith("/dev/video") or (path.exists() and path.is_char_device()):
        return SourceSpec("device", source)
    if path.is_dir():
        return SourceSpec("folder", source)
    if path.is_file():
        return SourceSpec("file", source)
    raise VideoError(f"{source}: not a stream URL ({', '.join(s.rstrip(':/') for s in _SCHEMES[:6])}, …), a "
                     "device, a file or a folder")


@dataclass
class Run:
    """One continuous run of frames: ``frames`` yields ``(pts_s, frame)`` on the run's own
    clock; ``name`` says what it is (a URL, a file); ``start_utc`` is its wall-clock start
    when the source knows it (a dated file name), else None (the arrival clock is used)."""

    name: str
    frames: Iterator[tuple[float, av.VideoFrame]]
    start_utc: object = None
    ended: str = ""  # why the run ended, once it has: "" (the end of a file), "lost" (a stream dropped)
    realtime: Callable[[], float | None] = lambda: None  # Unix time of pts 0 when the stream says (RTCP)


def iter_runs(spec: SourceSpec, *, stop: threading.Event, open_timeout_s: float, read_timeout_s: float,
              reconnect_min_s: float, reconnect_max_s: float, follow_idle_s: float, poll_s: float,
              settle_s: float, sleep: Callable[[float], bool] | None = None,
              retry_forever: bool = False, first: Any = None) -> Iterator[Run]:
    """The runs of ``spec`` until ``stop`` is set (or, for a followed file, until it stops
    growing for ``follow_idle_s``; or, for a stream, until its server refuses it with an
    HTTP 4xx, unless ``retry_forever``); a stream's first run reads ``first``, the container
    :func:`probe_source` opened, when given."""
    wait = sleep or (lambda s: stop.wait(s))
    if spec.live:
        yield from _stream_runs(spec, stop, wait, open_timeout_s, read_timeout_s, reconnect_min_s, reconnect_max_s,
                                retry_forever, first)
    elif spec.kind == "file":
        yield Run(spec.target, _follow_frames(Path(spec.target), stop, follow_idle_s, poll_s))
    else:
        yield from _folder_runs(Path(spec.target), stop, wait, poll_s, settle_s)


#: FFmpeg's errors for an HTTP 4xx answer: the address is wrong or refused, and asking
#: again will not change that (``watch`` ends, unless ``retry_forever``).
PERMANENT = tuple(getattr(av.error, name) for name in ("HTTPBadRequestError", "HTTPUnauthorizedError",
                                                         "HTTPForbiddenError", "HTTPNotFoundError",
                                                         "HTTPOtherClientError") if hasattr(av.error, name))


@dataclass
class Opened:
    """A source opened once before a watch starts (:func:`probe_source`): its frame size
    (None where not known yet: a folder, or a stream that says only once decoding) and, for
    a stream or device, the open container its first run reads (not opened twice: a server
    may take one client)."""

    frame_wh: tuple[int, int] | None
    container: Any = None

    def close(self) -> None:
        if self.container is not None:
            self.container.close()
            self.container = None


def _frame_size(c: av.container.InputContainer) -> tuple[int, int] | None:
    """A container's first video stream's width and height, px (None where not known before decoding)."""
    ctx = c.streams.video[0].codec_context
    return (int(ctx.width), int(ctx.height)) if ctx.width and ctx.height else None


def probe_source(spec: SourceSpec, *, open_timeout_s: float, read_timeout_s: float) -> Opened:
    """Open a watch's source once, before anything is written: a stream or device that
    cannot be opened, an empty or unreadable file, or one without a video stream is a
    :class:`~windcam.errors.VideoError` at once. A folder gives the frame size of the first
    video already in it, if any (nothing is kept open).

    Parameters
    ----------
    spec : SourceSpec
        The source.
    open_timeout_s, read_timeout_s : float
        As for the watch (:class:`~windcam.watch.config.WatchConfig`).

    Returns
    -------
    Opened

    Raises
    ------
    VideoError
    """
    from windcam.video.reader import no_video_stream

    if spec.kind == "folder":  # the frame size of a video already there, if any: crowns are checked against it
        present = sorted(p for p in Path(spec.target).iterdir() if p.suffix.lower() in VIDEO_SUFFIXES
                         and not p.name.startswith("."))
        for path in present[:1]:
            try:
                with av.open(str(path)) as c:
                    if c.streams.video:
                        return Opened(_frame_size(c))
            except (av.error.FFmpegError, OSError, ValueError):
                pass  # a file that cannot be read is skipped with a warning when its turn comes
        return Opened(None)
    if spec.kind == "file" and Path(spec.target).stat().st_size == 0:
        raise VideoError(f"{spec.target}: the file is empty; start the watch once the recorder has written to it")
    try:
        c = (_open_stream(spec, open_timeout_s, read_timeout_s) if spec.live else
             av.open(spec.target, options={"skip_estimate_duration_from_pts": "1"}))
    except (av.error.FFmpegError, OSError, ValueError) as exc:
        hint = ("; check the address and that the camera serves it, or keep trying (retry_forever)" if spec.live
                else "")
        raise VideoError(f"{spec.target}: cannot open ({exc}){hint}", settings=("retry_forever",)) from None
    if not c.streams.video:
        error = no_video_stream(c, spec.target)
        c.close()
        raise error
    opened = Opened(_frame_size(c), c)
    if not spec.live:
        opened.close()  # a file is followed through its own reader
    return opened


def _open_stream(spec: SourceSpec, open_timeout_s: float, read_timeout_s: float) -> av.container.InputContainer:
    options = {"rtsp_transport": "tcp"} if spec.target.lower().startswith("rtsp") else {}
    fmt = "v4l2" if spec.kind == "device" else None
    return av.open(spec.target, format=fmt, options=options, timeout=(open_timeout_s, read_timeout_s))


def _stream_runs(spec: SourceSpec, stop: threading.Event, wait: Callable[[float], bool], open_timeout_s: float,
                 read_timeout_s: float, backoff_min_s: float, backoff_max_s: float,
                 retry_forever: bool = False, first: Any = None) -> Iterator[Run]:
    """A stream's or device's runs (the first from ``first``, a container already open): a
    dropped one is reopened with backoff for as long as the watch runs; an HTTP 4xx answer
    (:data:`PERMANENT`) ends the watch with a :class:`~windcam.errors.VideoError` unless
    ``retry_forever``."""
    backoff = backoff_min_s
    while not stop.is_set():
        try:
            container, first = (first, None) if first is not None else (_open_stream(spec, open_timeout_s,
                                                                                     read_timeout_s), None)
        except (av.error.FFmpegError, OSError) as exc:
            if isinstance(exc, PERMANENT) and not retry_forever:
                raise VideoError(f"{spec.target}: the server refuses it ({exc}); not retried: a wrong address "
                                 "does not start working; or keep trying (retry_forever)",
                                 settings=("retry_forever",)) from None
            logger.warning("%s: cannot open (%s); trying again in %.0f s", spec.target, exc, backoff)
            if wait(backoff):
                return
            backoff = min(backoff * 2, backoff_max_s)
            continue
        run = Run(spec.target, iter(()), realtime=_realtime(container))
        got = {"frames": 0}

        def frames(c=container, r=run, got=got) -> Iterator[tuple[float, av.VideoFrame]]:
            try:
                for item in decode_container(c, spec.target, rebase_after_s=REBASE_S):
                    got["frames"] += 1
                    yield item
                    if stop.is_set():
                        return
            except VideoError as exc:
                logger.warning("%s: stream lost (%s)", spec.target, exc)
            r.ended = "lost"

        run.frames = frames()
        yield run
        if got["frames"]:
            backoff = backoff_min_s
        if stop.is_set():
            return
        logger.warning("%s: stream ended; reconnecting in %.0f s", spec.target, backoff)
        if wait(backoff):
            return
        backoff = min(backoff * 2, backoff_max_s)


def _realtime(container: av.container.InputContainer) -> Callable[[], float | None]:
    """When the stream was captured: FFmpeg's ``start_time_realtime`` (the Unix time, µs,
    of pts 0), which an RTSP stream gets from the sender's RTCP reports (NTP), else None."""

    def when() -> float | None:
        value = getattr(container, "start_time_realtime", None)
        return value / 1e6 if value else None

    return when


class _GrowingFile(io.RawIOBase):
    """A file read as it is written: at its end, ``read`` waits for more bytes, and reports
    the end once the file has not grown for ``idle_s`` (or ``stop`` is set)."""

    def __init__(self, path: Path, stop: threading.Event, idle_s: float, poll_s: float) -> None:
        self._f = path.open("rb")
        self._stop, self._idle_s, self._poll_s = stop, idle_s, poll_s
        self._ended = False

    def readable(self) -> bool:
        return True

    def seekable(self) -> bool:  # a finished MP4 keeps its index at the end: FFmpeg seeks there
        return True

    def seek(self, offset: int, whence: int = io.SEEK_SET) -> int:
        return self._f.seek(offset, whence)

    def tell(self) -> int:
        return self._f.tell()

    def readinto(self, buffer: Any) -> int:
        idle_since = time.monotonic()
        while True:
            n = self._f.readinto(buffer)
            if n:
                return n
            if self._ended or self._stop.is_set() or time.monotonic() - idle_since >= self._idle_s:
                self._ended = True  # FFmpeg asks again at the end: the answer stays "the end"
                return 0
            self._stop.wait(self._poll_s)

    def close(self) -> None:
        self._f.close()
        super().close()


def _follow_frames(path: Path, stop: threading.Event, idle_s: float,
                   poll_s: float) -> Iterator[tuple[float, av.VideoFrame]]:
    raw = _GrowingFile(path, stop, idle_s, min(poll_s, 0.2))
    try:
        try:
            container = av.open(io.BufferedReader(raw), mode="r", options={"skip_estimate_duration_from_pts": "1"})
        except (av.error.FFmpegError, OSError) as exc:
            raise VideoError(f"{path}: cannot follow it as a stream ({exc}); a file still being written must be a "
                             "streamable container (MPEG-TS, Matroska, fragmented MP4, MJPEG)") from None
        yield from decode_container(container, str(path), rebase_after_s=REBASE_S)
    finally:
        raw.close()


def _folder_runs(folder: Path, stop: threading.Event, wait: Callable[[float], bool], poll_s: float,
                 settle_s: float) -> Iterator[Run]:
    """Each video file that appears in ``folder`` (and those already there, in name order),
    once its size has held for ``settle_s``."""
    from windcam.video.names import start_or_none

    done: set[str] = set()
    sizes: dict[str, tuple[int, float]] = {}
    while not stop.is_set():
        ready = []
        now = time.monotonic()
        for path in sorted(folder.iterdir()):
            if path.name in done or path.name.startswith(".") or path.suffix.lower() not in VIDEO_SUFFIXES:
                continue
            try:
                size = path.stat().st_size
            except OSError:
                continue
            seen = sizes.get(path.name)
            if seen is None or seen[0] != size:
                sizes[path.name] = (size, now)
            elif now - seen[1] >= settle_s:
                ready.append(path)
        for path in ready:
            done.add(path.name)
            sizes.pop(path.name, None)
            yield Run(str(path), decode_file(path), start_utc=start_or_none(path))
            if stop.is_set():
                return
        if not ready and wait(poll_s):
            return


def decode_file(path: Path) -> Iterator[tuple[float, av.VideoFrame]]:
    """A dropped file's frames; a file that cannot be read is logged and skipped."""
    try:
        container = av.open(str(path))
    except (av.error.FFmpegError, OSError) as exc:
        logger.warning("%s: cannot open (%s); skipped", path, exc)
        return
    try:
        yield from decode_container(container, str(path))
    except VideoError as exc:
        logger.warning("%s", exc)

