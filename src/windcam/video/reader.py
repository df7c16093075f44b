"""Reading videos with PyAV: stream order, real presentation timestamps, greyscale luma."""

from __future__ import annotations

import logging
import queue
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import av
import numpy as np

from windcam.errors import VideoError

logger = logging.getLogger(__name__)

__all__ = ["VideoInfo", "decode_container", "iter_frames", "luma", "no_video_stream", "probe"]


@dataclass(frozen=True)
class VideoInfo:
    """What the container says about a video's first video stream."""

    path: str
    width: int
    height: int
    fps: float  # average frame rate (informative: timing uses the timestamps)
    frames: int  # as declared (0 when unknown)
    duration_s: float  # as declared (NaN when unknown)
    codec: str


def _open(path: str | Path) -> av.container.InputContainer:
    try:
        return av.open(str(path))
    except (av.error.FFmpegError, OSError, ValueError) as exc:
        raise VideoError(f"{path}: cannot open video ({exc})") from None


def no_video_stream(c: av.container.InputContainer, name: str | Path) -> VideoError:
    """The error for a container without a video stream, saying what FFmpeg read it as
    (a corrupt file can probe as, e.g., LRC lyrics with one subtitle stream)."""
    kinds = [s.type for s in c.streams]
    found = ", ".join(f"{kinds.count(k)} {k} stream" + "s" * (kinds.count(k) > 1) for k in dict.fromkeys(kinds))
    found = found or "no streams"
    return VideoError(f"{name}: no video stream (read as {c.format.long_name or c.format.name}: {found})")


def probe(path: str | Path) -> VideoInfo:
    """Stream facts without decoding."""
    with _open(path) as c:
        if not c.streams.video:
            raise no_video_stream(c, path)
        if c.format.name == "image2" or c.format.name.endswith("_pipe"):
            raise VideoError(f"{path}: is a still image ({c.format.name}), not a video")
        s = c.streams.video[0]
        rate = s.average_rate or s.base_rate or 0
        dur = float(s.duration * s.time_base) if s.duration is not None and s.time_base else float("nan")
        if not np.isfinite(dur) and c.duration is not None:
            dur = c.duration / 1e6
        return VideoInfo(str(path), s.codec_context.width, s.codec_context.height, float(rate), int(s.frames or 0),
                         dur, s.codec_context.name)


def _is_8bit_yuv(fmt: av.VideoFormat) -> bool:
    """Planar/semi-planar YUV with 8-bit luma: its first plane is the greyscale image."""
    name = fmt.name
    if not name.startswith(("yuv", "yuvj", "nv12", "nv21", "gray")) or name.startswith(("yuyv", "uyvy")):
        return False
    comps = fmt.components
    return bool(comps) and comps[0].bits == 8 and comps[0].plane == 0 and not fmt.is_rgb


def luma(frame: av.VideoFrame) -> np.ndarray:
    """The greyscale image of a decoded frame, (h, w) uint8: its 8-bit luma (Y) plane.

    8-bit YUV (and ``gray``) frames give their Y plane without conversion (a view); any
    other format (9–16-bit YUV, RGB, packed YUV …) is first converted by FFmpeg to 8-bit
    ``yuv420p``, so every source gives the same kind of values (Y as coded, e.g. 16–235
    for TV-range video) whatever its bit depth.
    """
    if not _is_8bit_yuv(frame.format):
        try:
            frame = frame.reformat(format="yuv420p")
        except (ValueError, av.error.FFmpegError) as exc:
            raise VideoError(f"cannot convert a {frame.format.name} frame to greyscale ({exc})") from None
    plane = frame.planes[0]
    buf = np.frombuffer(memoryview(plane), np.uint8)
    return buf.reshape(plane.height, plane.line_size)[:, : plane.width]


def _put(q: queue.Queue[object], item: object, stop: threading.Event) -> bool:
    """Put ``item`` unless the consumer has stopped; never blocks for long."""
    while not stop.is_set():
        try:
            q.put(item, timeout=0.05)
            return True
        except queue.Full:
            continue
    return False


#: How long the consumer waits for the decode thread to notice it stopped.
_JOIN_TIMEOUT_S = 2.0


def iter_frames(path: str | Path, *, threads: int = 0, prefetch: int = 0) -> Iterator[tuple[float, av.VideoFrame]]:
    """Decode the first video stream once, in presentation order (see :func:`_decode`).

    With ``prefetch`` > 0 a background thread decodes up to that many frames ahead, so
    decoding (which releases the GIL) overlaps with the caller's processing. However the
    consumer stops — exhausted, an exception, KeyboardInterrupt, ``close()`` — the thread
    is told to stop and is joined within ~2 s; it never blocks on a full queue.
    """
    if prefetch <= 0:
        yield from _decode(path, threads=threads)
        return
    q: queue.Queue[object] = queue.Queue(maxsize=prefetch)
    stop = threading.Event()
    done = object()

    def worker() -> None:
        try:
            for item in _decode(path, threads=threads):
                if not _put(q, item, stop):
                    return
            _put(q, done, stop)
        except BaseException as exc:  # handed to the consumer
            _put(q, exc, stop)

    thread = threading.Thread(target=worker, name=f"decode:{Path(path).name}", daemon=True)
    thread.start()
    try:
        while True:
            item = q.get()
            if item is done:
                return
            if isinstance(item, BaseException):
                raise item
            yield item  # type: ignore[misc]
    finally:
        stop.set()
        thread.join(timeout=_JOIN_TIMEOUT_S)
        if thread.is_alive():  # stuck inside FFmpeg: it is a daemon and ends with the process
            logger.warning("%s: decode thread did not stop within %.0f s", path, _JOIN_TIMEOUT_S)


#: Leading frames without a timestamp given times by :func:`_leading_times` (more are dropped).
_MAX_LEADING = 8


def _leading_times(items: Iterator[tuple[int | None, av.VideoFrame]],
                   path: str | Path) -> Iterator[tuple[int | None, av.VideoFrame]]:
    """``(pts, frame)`` with the stream's first frames that lack a timestamp (an RTSP stream's
    keyframe before its clock is set) given one, extrapolated back from the spacing of the
    first two timestamps; a timestamp missing later stays None (the caller's error)."""
    items = iter(items)
    leading: list[av.VideoFrame] = []
    for pts, frame in items:
        if pts is not None:
            break
        leading.append(frame)
    else:
        return  # not one timestamp
    if not leading:
        yield pts, frame
        yield from items
        return
    second = next(items, None)
    step = second[0] - pts if second is not None and second[0] is not None else 0
    kept = leading[-_MAX_LEADING:] if step > 0 else []
    if len(kept) < len(leading):
        logger.info("%s: %d first frame(s) without a timestamp dropped", path, len(leading) - len(kept))
    for k, early in enumerate(kept):
        yield pts - (len(kept) - k) * step, early
    yield pts, frame
    if second is not None:
        yield second
    yield from items


def _decode(path: str | Path, *, threads: int = 0) -> Iterator[tuple[float, av.VideoFrame]]:
    """Decode the first video stream once, in presentation order.

    Yields
    ------
    (pts_s, frame)
        Presentation time in seconds (the stream's own clock) and the decoded frame.

    Raises
    ------
    VideoError
        The file cannot be opened or decoding fails (the message says at which frame).
    """
    yield from decode_container(_open(path), str(path), threads=threads)


def decode_container(c: av.container.InputContainer, name: str, *, threads: int = 0,
                     rebase_after_s: float | None = None) -> Iterator[tuple[float, av.VideoFrame]]:
    """:func:`_decode` of an opened container (a stream, a followed file), closed at the end;
    ``name`` is what messages call it. With ``rebase_after_s``, a timestamp that jumps back
    by more than that (a camera's encoder restarting its clock) continues the timeline one
    frame after the last instead of its frames being skipped as non-increasing."""
    path = name
    try:
        if not c.streams.video:
            raise no_video_stream(c, path)
        s = c.streams.video[0]
        s.thread_type = "AUTO"
        s.codec_context.thread_count = threads
        tb = s.time_base or Fraction(1, 90000)
        num, den = tb.numerator, tb.denominator
        n = skipped = 0
        last = None
        offset, step = 0.0, 1 / 30
        try:
            raw = ((frame.pts if frame.pts is not None else frame.dts, frame) for frame in c.decode(s))
            for pts, frame in _leading_times(raw, path):
                if pts is None:
                    raise VideoError(f"{path}: frame {n + skipped} has no timestamp (pts and dts missing)")
                t = pts * num / den + offset
                if rebase_after_s is not None and last is not None and t < last - rebase_after_s:
                    offset += last + step - t
                    logger.warning("%s: the timestamps restarted (%.3f s after %.3f s); the timeline continues",
                                   path, t, last)
                    t = last + step
                if last is not None and t <= last:
                    if not skipped:
                        logger.warning("%s: non-increasing timestamp at frame %d (%.6f s after %.6f s); such "
                                       "frames are skipped", path, n + skipped, t, last)
                    skipped += 1
                    continue
                step = t - last if last is not None and t > last else step
                last = t
                n += 1
                yield t, frame
        except av.error.FFmpegError as exc:
            raise VideoError(f"{path}: decoding failed after {n} frames ({exc})") from None
        if skipped:
            logger.warning("%s: %d frame(s) with non-increasing timestamps skipped", path, skipped)
        if n == 0:
            raise VideoError(f"{path}: no decodable frames")
    finally:
        c.close()
