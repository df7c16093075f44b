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
    """Every clip of ``spec`` in the video at ``path``, in order, each frame cropped to ``box``
    (source px) and resized to ``spec.out_size``. ``on_frame(n, pts_s)`` is called after
    each decoded frame (n counts from 1)."""
    asm = assembler or ClipAssembler(spec)

    def getter(frame: av.VideoFrame) -> Callable[[], np.ndarray]:
        return lambda: preprocess(luma(frame), box, spec.out_size)

    for n, (pts, frame) in enumerate(iter_frames(path, threads=threads, prefetch=16), start=1):
        yield from asm.push(pts, getter(frame))
        if on_frame is not None:
            on_frame(n, pts)
    yield from asm.finish()
