"""Streaming H.264 MP4 writer (PyAV/libx264), atomic: frames go to a temporary file that is
renamed into place only when the file is complete."""

from __future__ import annotations

from collections.abc import Mapping
from fractions import Fraction
from pathlib import Path
from types import TracebackType

import av
import cv2
import numpy as np

from windcam.errors import VideoError
from windcam.io import commit_temp, temp_path_for

__all__ = ["VideoWriter"]


class VideoWriter:
    """Write RGB frames (uint8, shape (h, w, 3)) to an H.264/yuv420p MP4.

    Parameters
    ----------
    path : str or Path
        Final file name; written to a hidden temporary file beside it and renamed on
        :meth:`close` (:meth:`abort`, or an exception inside ``with``, deletes it).
    width, height : int
        Frame size in pixels (even numbers, as yuv420p needs).
    fps : float
        Frame rate; presentation timestamps are ``frame_index / fps`` exactly.
    crf : int
        x264 constant rate factor (lower = better quality).
    preset : str
        x264 speed preset.
    threads : int
        Encoder threads (1 keeps it on one core; x264's output is deterministic either way).
    x264_options : mapping, optional
        Further libx264 options, e.g. ``{"deblock": "0:0"}`` (turns the loop filter on
        even for the ``ultrafast`` preset, which disables it).
    """

    def __init__(self, path: str | Path, *, width: int, height: int, fps: float, crf: int = 20,
                 preset: str = "veryfast", threads: int = 1, x264_options: Mapping[str, str] | None = None) -> None:
        if width % 2 or height % 2:
            raise VideoError(f"{path}: frame size {width}x{height} must be even for yuv420p")
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._tmp = temp_path_for(self.path)
        self.width, self.height = width, height
        rate = Fraction(fps).limit_denominator(1001)
        self._container = av.open(str(self._tmp), mode="w", format="mp4")
        self._container.metadata["comment"] = "windcam"
        stream = self._container.add_stream("libx264", rate=rate)
        stream.width, stream.height, stream.pix_fmt = width, height, "yuv420p"
        stream.options = {"crf": str(crf), "preset": preset, **dict(x264_options or {})}
        stream.codec_context.thread_count = threads
        stream.codec_context.time_base = 1 / rate
        self._stream = stream
        self._rate = rate
        self.frames = 0

    def write(self, rgb: np.ndarray, *, bgr: bool = False) -> None:
        """Append one RGB frame (BGR with ``bgr=True``, as OpenCV draws)."""
        if rgb.shape != (self.height, self.width, 3):
            raise VideoError(f"{self.path}: frame shape {rgb.shape}, expected {(self.height, self.width, 3)}")
        yuv = np.asarray(cv2.cvtColor(rgb, cv2.COLOR_BGR2YUV_I420 if bgr else cv2.COLOR_RGB2YUV_I420), np.uint8)
        frame = av.VideoFrame.from_ndarray(yuv, format="yuv420p")
        frame.pts = self.frames
        frame.time_base = 1 / self._rate
        for packet in self._stream.encode(frame):
            self._container.mux(packet)
        self.frames += 1

    def close(self) -> Path:
        """Flush, close and move the file into place (on failure the partial file is removed)."""
        try:
            for packet in self._stream.encode():
                self._container.mux(packet)
            self._container.close()
            return commit_temp(self._tmp, self.path)
        except BaseException:
            self._tmp.unlink(missing_ok=True)
            raise

    def abort(self) -> None:
        """Close and delete the partial file."""
        try:
            self._container.close()
        finally:
            self._tmp.unlink(missing_ok=True)

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
