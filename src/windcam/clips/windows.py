"""Clip windows and frame sampling (SPEC §2, seed §4.2.2).

A clip starts every ``stride_s`` from the first frame and lasts ``clip_s``; it samples the
frames nearest (in presentation time) to ``n`` equally spaced instants
``start + k·clip_s/n``, k = 0..n−1. Its label time is ``t_mid = start + clip_s/2``.
A clip exists only if it ends within the video (``start + clip_s ≤ duration``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

__all__ = ["BINS_KMH", "ClipWindow", "ClipAssembler", "clip_windows", "sample_instants", "class_ids",
           "expected_clip_count"]

#: Upper edges of the classification bins (Table 4.1): 0–5, 5–10, …, 30–35, ≥ 35 km/h.
BINS_KMH = (5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0)


def sample_instants(start_s: float, *, clip_s: float = 2.7, n: int = 20) -> np.ndarray:
    """The ``n`` equally spaced sampling instants of a clip, seconds, shape (n,)."""
    return start_s + np.arange(n) * (clip_s / n)


def expected_clip_count(duration_s: float, *, clip_s: float = 2.7, stride_s: float = 1.0) -> int:
    """floor((duration − clip)/stride) + 1 clips fit (0 if the video is shorter than a clip)."""
    if duration_s + 1e-9 < clip_s:
        return 0
    return math.floor((duration_s - clip_s) / stride_s + 1e-9) + 1


def clip_windows(duration_s: float, *, clip_s: float = 2.7, stride_s: float = 1.0,
                 first_pts_s: float = 0.0) -> np.ndarray:
    """Clip start times (stream clock, s) of all clips that fit in ``duration_s``."""
    return first_pts_s + np.arange(expected_clip_count(duration_s, clip_s=clip_s, stride_s=stride_s)) * stride_s


def class_ids(wind_kmh: np.ndarray, bins: tuple[float, ...] = BINS_KMH) -> np.ndarray:
    """Bin index of each speed (0 for [0, 5), …, 7 for ≥ 35 with the default bins); −1 for NaN."""
    w = np.asarray(wind_kmh, float)
    out = np.digitize(w, np.asarray(bins), right=False)
    return np.where(np.isnan(w), -1, out)


@dataclass
class ClipWindow:
    """A clip being assembled: its timing, chosen frames and their images."""

    index: int
    start_s: float
    instants_s: np.ndarray
    frame_index: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    frame_pts_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    images: list[np.ndarray | None] = field(default_factory=list)

    def __post_init__(self) -> None:
        n = self.instants_s.size
        self.frame_index = np.full(n, -1, np.int64)
        self.frame_pts_s = np.full(n, np.nan)
        self.images = [None] * n
        self.pending = n  # slots still without a frame
        self.next_slot = 0  # instants are increasing: slots fill in order

    @property
    def complete(self) -> bool:
        return self.pending == 0

    def stack(self) -> np.ndarray:
        """The sampled images as one array (n, h, w)."""
        return np.stack(self.images)  # type: ignore[arg-type]


class ClipAssembler:
    """Streaming assembly of overlapping clips from frames seen once, in presentation order.

    Feed every decoded frame's timestamp with :meth:`push` (with a function that returns
    its processed image, called only if some clip samples that frame, and at most once);
    completed clips come out in order. Memory holds only the previous frame and the clips
    still open, never the video.
    """

    def __init__(self, *, clip_s: float = 2.7, stride_s: float = 1.0, n: int = 20) -> None:
        self.clip_s, self.stride_s, self.n = clip_s, stride_s, n
        self.first_pts: float | None = None
        self.next_clip = 0
        self.open: list[ClipWindow] = []
        self.prev: tuple[int, float, Callable[[], np.ndarray]] | None = None
        self._cache: dict[int, np.ndarray] = {}
        self.frames_seen = 0
        self.last_pts: float | None = None
        self._dts: list[float] = []

    def _image(self, index: int, get: Callable[[], np.ndarray]) -> np.ndarray:
        img = self._cache.get(index)
        if img is None:
            img = get()
            self._cache[index] = img
        return img

    def _assign(self, clip: ClipWindow, j: int, index: int, pts: float, get: Callable[[], np.ndarray]) -> None:
        clip.frame_index[j] = index
        clip.frame_pts_s[j] = pts
        clip.images[j] = self._image(index, get)
        clip.pending -= 1
        clip.next_slot = j + 1

    def push(self, pts_s: float, get_image: Callable[[], np.ndarray]) -> Iterator[ClipWindow]:
        """Add the next frame; yield the clips it completes."""
        index = self.frames_seen
        self.frames_seen += 1
        if self.first_pts is None:
            self.first_pts = pts_s
        if self.last_pts is not None:
            self._dts.append(pts_s - self.last_pts)
        self.last_pts = pts_s
        # open every clip that starts by now
        while self.first_pts + self.next_clip * self.stride_s <= pts_s + 1e-12:
            start = self.first_pts + self.next_clip * self.stride_s
            self.open.append(ClipWindow(self.next_clip, start, sample_instants(start, clip_s=self.clip_s, n=self.n)))
            self.next_clip += 1
        for clip in self.open:
            inst = clip.instants_s
            j = clip.next_slot
            while j < inst.size and inst[j] <= pts_s + 1e-12:
                t = float(inst[j])
                if self.prev is not None and (t - self.prev[1]) <= (pts_s - t):
                    self._assign(clip, j, *self.prev)  # the previous frame is nearer (ties: earlier)
                else:
                    self._assign(clip, j, index, pts_s, get_image)
                j += 1
        # a clip leaves once complete and the stream has reached its end, so every emitted
        # clip lies within the video however its duration is later estimated
        ends = lambda c: c.start_s + self.clip_s <= pts_s + 1e-12  # noqa: E731
        done = [c for c in self.open if c.complete and ends(c)]
        self.open = [c for c in self.open if not (c.complete and ends(c))]
        self.prev = (index, pts_s, get_image)
        # drop cached images no open clip can still use (only the previous frame may be reused)
        keep = {index}
        self._cache = {k: v for k, v in self._cache.items() if k in keep}
        yield from done

    def duration_s(self) -> float:
        """Video duration so far: last timestamp − first + one (median) frame interval."""
        if self.first_pts is None or self.last_pts is None:
            return 0.0
        frame = float(np.median(self._dts)) if self._dts else 0.0
        return self.last_pts - self.first_pts + frame

    def finish(self) -> Iterator[ClipWindow]:
        """At the end of the stream: complete the clips that fit in the video."""
        dur = self.duration_s()
        for clip in self.open:
            if clip.start_s - self.first_pts + self.clip_s > dur + 1e-9 or self.prev is None:  # type: ignore[operator]
                continue
            for j in range(clip.next_slot, clip.instants_s.size):
                self._assign(clip, j, *self.prev)
            yield clip
        self.open = []
