"""The annotated preview of ``windcam estimate`` (``annotated.mp4``, Fig. 4.7): each
segment's sampled frames with the trees' windows and the fused value, drawn and encoded
in a background thread so the encoder runs while the next segment is decoded and
estimated (OpenCV and x264 release the GIL)."""

from __future__ import annotations

import queue
import threading
from pathlib import Path

import cv2
import numpy as np

from windcam.detect.draw import GREEN_BGR, text_size
from windcam.estimate.run import SegmentEstimate
from windcam.estimate.segments import Segment

__all__ = ["PreviewWriter", "draw_segment_frame"]

#: the font scale whose banner is 28 px tall (the banner grows with the font beyond it)
SMALLEST_SCALE = text_size(0)[1]


def draw_segment_frame(seg: Segment, est: SegmentEstimate, k: int) -> np.ndarray:
    """A sampled frame of a segment with every tree's window, id, confidence and km/h (green
    when fused, grey when not) and the fused value in a banner.

    Parameters
    ----------
    seg : Segment
        The segment.
    est : SegmentEstimate
        Its estimate (windows per tree and sampled frame).
    k : int
        The sampled frame, 0 … n_frames − 1.

    Returns
    -------
    ndarray, shape (H, W, 3), uint8
        A BGR copy of the frame, drawn on.
    """
    img = seg.bgr[k].copy()
    h, w = img.shape[:2]
    thick, scale = text_size(h)
    for tree in est.trees:
        x1, y1, x2, y2 = (int(v) for v in est.windows[tree.track_id][k])
        colour = GREEN_BGR if tree.used else (160, 160, 160)
        cv2.rectangle(img, (x1, y1), (x2, y2), colour, thick)
        label = f"#{tree.track_id} {tree.confidence:.2f} {tree.wind_kmh:.1f} km/h"
        cv2.putText(img, label, (x1 + 2, max(y1 - 4, 12)), cv2.FONT_HERSHEY_SIMPLEX, scale, colour, thick,
                    cv2.LINE_AA)
    f = est.fused
    text = (f"{f.wind_kmh:.1f} km/h" + (f"  ({f.lo_kmh:.1f} - {f.hi_kmh:.1f})" if np.isfinite(f.lo_kmh) else "")
            + f"  {f.n_trees} trees") if f.n_trees else f"no estimate: {est.reason}"
    bar = int(28 * max(scale / SMALLEST_SCALE, 1))
    cv2.rectangle(img, (0, 0), (w, bar), (0, 0, 0), -1)
    cv2.putText(img, text, (8, int(bar * 0.72)), cv2.FONT_HERSHEY_SIMPLEX, scale * 1.2, (255, 255, 255), thick,
                cv2.LINE_AA)
    return img


class PreviewWriter:
    """``annotated.mp4`` at the sampled frame rate, written by one background thread.

    :meth:`put` queues a segment (blocking while ``depth`` segments wait); :meth:`close`
    drains the queue, finishes the file and re-raises an error of the thread; :meth:`abort`
    stops and deletes the partial file. The frame is cut to even sizes (yuv420p).
    """

    def __init__(self, path: str | Path, *, frame_wh: tuple[int, int], fps: float, threads: int = 1,
                 depth: int = 2) -> None:
        from windcam.video.writer import VideoWriter

        w, h = frame_wh[0] - frame_wh[0] % 2, frame_wh[1] - frame_wh[1] % 2
        self._writer = VideoWriter(path, width=w, height=h, fps=fps, preset="superfast",
                                   threads=threads)  # a preview: speed over size
        self._queue: queue.Queue[tuple[Segment, SegmentEstimate] | None] = queue.Queue(maxsize=depth)
        self._error: BaseException | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="windcam-preview", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        w = self._writer
        while (item := self._queue.get()) is not None:
            if self._error is not None or self._stop.is_set():
                continue
            seg, est = item
            try:
                for k in range(len(seg.bgr)):
                    w.write(np.ascontiguousarray(draw_segment_frame(seg, est, k)[: w.height, : w.width]), bgr=True)
            except BaseException as exc:  # handed to the caller in close()
                self._error = exc

    def put(self, seg: Segment, est: SegmentEstimate) -> None:
        """Queue a segment's frames (blocks while ``depth`` segments wait).

        Parameters
        ----------
        seg : Segment
            The segment.
        est : SegmentEstimate
            Its estimate.
        """
        if self._error is not None:
            self._raise()
        self._queue.put((seg, est))

    def _raise(self) -> None:
        self.abort()
        assert self._error is not None
        raise self._error

    def close(self) -> Path:
        """Drain the queue and finish the file; re-raise an error of the writing thread.

        Returns
        -------
        Path
            The finished ``annotated.mp4``.
        """
        self._queue.put(None)
        self._thread.join()
        if self._error is not None:
            self._writer.abort()
            raise self._error
        return self._writer.close()

    def abort(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()
        self._writer.abort()
