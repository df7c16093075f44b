"""Clips of a video, decoded once: the frames' luma cropped and resized, per :class:`ClipSpec`.

The dataset build and prediction both cut videos through :func:`iter_clips`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import av
import numpy as np

from windcam.clips.spec import ClipSpec
from windcam.clips.windows import ClipAssembler, ClipWindow
from windcam.features.transform import preprocess
from windcam.video.reader import iter_frames, luma

__all__ = ["iter_clips"]


def iter_clips(path: str | Path, spec: ClipSpec, box: tuple[int, int, int, int], *, threads: int = 0,
               assembler: ClipAssembler | None = None,
               on_frame: Callable[[int, float], None] | None = None) -> Iterator[ClipWindow]:
    """Every clip of ``spec`` in the video at ``path``, decoded once, in order.

    Each sampled frame's luma (:func:`~windcam.video.reader.luma`) is cropped to ``box``
    (source px) and resized to ``spec.out_size`` (:func:`~windcam.features.transform.preprocess`);
    only the frames some clip samples are processed.

    Parameters
    ----------
    path : str or Path
        The video file.
    spec : ClipSpec
        Clip length, stride and sampled frames, and ``out_size``, the output side, px.
    box : (x1, y1, x2, y2) of int
        Crop box in source pixels, inside the frame (e.g. from
        :func:`~windcam.features.transform.crop_box`).
    threads : int, optional
        Decoder threads; 0 (default) lets FFmpeg choose.
    assembler : ClipAssembler, optional
        The assembler to feed; its own spec then decides the clips' timing (``spec`` still
        gives the output size). Default: a new :class:`ClipAssembler` for ``spec``.
    on_frame : callable ``(n, pts_s) -> None``, optional
        Called after each decoded frame: ``n`` counts frames from 1, ``pts_s`` is the frame's
        presentation time, s (stream clock).

    Yields
    ------
    ClipWindow
        Each clip once complete, in order of start; :meth:`ClipWindow.stack` gives its frames,
        (n_frames, out_size, out_size) uint8.

    Raises
    ------
    VideoError
        The video cannot be opened or decoded.
    """
    asm = assembler or ClipAssembler(spec)

    def getter(frame: av.VideoFrame) -> Callable[[], np.ndarray]:
        return lambda: preprocess(luma(frame), box, spec.out_size)

    for n, (pts, frame) in enumerate(iter_frames(path, threads=threads, prefetch=16), start=1):
        yield from asm.push(pts, getter(frame))
        if on_frame is not None:
            on_frame(n, pts)
    yield from asm.finish()
