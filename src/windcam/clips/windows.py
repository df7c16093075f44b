"""Streaming clip assembly: overlapping clips from frames decoded once, in presentation order.

Timing rules live in :class:`~windcam.clips.spec.ClipSpec`; this module only hands each
window the frames nearest to its sampling instants.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from windcam.clips.spec import ClipSpec

__all__ = ["ClipAssembler", "ClipWindow"]

_EPS = 1e-12
#: Two frames this close (s) to being equally near an instant are a tie, which the earlier
#: takes: timestamps summed in floating point (10 fps: 0.1 + 0.1 + …) put exact midpoints
#: a rounding error to either side
_TIE_S = 1e-9
#: Frame intervals kept for the duration estimate (a bounded, recent window).
_INTERVALS_KEPT = 512


@dataclass(eq=False)
class ClipWindow:
    """A clip being assembled: its timing, chosen frames and their images.

    Attributes
    ----------
    index : int
        Position of the clip in the video (0 for the first window).
    start_s : float
        Start on the stream clock, s.
    instants_s : ndarray, shape (n,)
        Sampling instants, s.
    frame_index, frame_pts_s : ndarray, shape (n,)
        Decoded-frame number and timestamp chosen for each instant (−1 / NaN while open).
    images : list of ndarray or None
        The processed image of each chosen frame.
    pending : int
        Instants still without a frame.
    next_slot : int
        The next instant to fill (instants fill in order).
    """

    index: int
    start_s: float
    instants_s: np.ndarray
    frame_index: np.ndarray = field(init=False)
    frame_pts_s: np.ndarray = field(init=False)
    images: list[np.ndarray | None] = field(init=False)
    pending: int = field(init=False)
    next_slot: int = field(init=False, default=0)

    def __post_init__(self) -> None:
        n = self.instants_s.size
        self.frame_index = np.full(n, -1, np.int64)
        self.frame_pts_s = np.full(n, np.nan)
        self.images = [None] * n
        self.pending = n

    @property
    def complete(self) -> bool:
        return self.pending == 0

    def stack(self) -> np.ndarray:
        """The sampled images as one array (n, h, w).

        Call it on a complete window (:attr:`complete`): an open one still holds ``None`` images.

        Returns
        -------
        ndarray, shape (n, h, w)
            The images in instant order, in their own dtype: (n_frames, out_size, out_size) uint8
            from :func:`~windcam.clips.stream.iter_clips`.
        """
        return np.stack(self.images)  # type: ignore[arg-type]


_Frame = tuple[int, float, Callable[[], np.ndarray]]


class ClipAssembler:
    """Streaming assembly of the clips of a :class:`ClipSpec` from frames seen once.

    Feed every decoded frame's timestamp with :meth:`push` (with a function that returns
    its processed image, called only if some clip samples that frame, and at most once);
    completed clips come back in order. Memory holds only the previous frame, the clips
    still open and a bounded window of recent frame intervals, never the video.
    """

    def __init__(self, spec: ClipSpec | None = None) -> None:
        self.spec = spec or ClipSpec()
        self.first_pts: float | None = None
        self.last_pts: float | None = None
        self.next_clip = 0
        self.frames_seen = 0
        self.open: list[ClipWindow] = []
        self.prev: _Frame | None = None
        self._cache: dict[int, np.ndarray] = {}
        self._intervals: deque[float] = deque(maxlen=_INTERVALS_KEPT)

    def _image(self, index: int, get: Callable[[], np.ndarray]) -> np.ndarray:
        img = self._cache.get(index)
        if img is None:
            img = get()
            self._cache[index] = img
        return img

    def _assign(self, clip: ClipWindow, j: int, frame: _Frame) -> None:
        index, pts, get = frame
        clip.frame_index[j] = index
        clip.frame_pts_s[j] = pts
        clip.images[j] = self._image(index, get)
        clip.pending -= 1
        clip.next_slot = j + 1

    def _open_started(self, pts_s: float) -> None:
        """Open every clip that starts by ``pts_s``."""
        assert self.first_pts is not None
        while self.first_pts + self.next_clip * self.spec.stride_s <= pts_s + _EPS:
            start = self.first_pts + self.next_clip * self.spec.stride_s
            self.open.append(ClipWindow(self.next_clip, start, self.spec.sample_instants(start)))
            self.next_clip += 1

    def _fill(self, clip: ClipWindow, current: _Frame) -> None:
        """Give ``clip`` the nearest frame for every instant up to the current timestamp."""
        pts_s = current[1]
        inst = clip.instants_s
        j = clip.next_slot
        while j < inst.size and inst[j] <= pts_s + _EPS:
            t = float(inst[j])
            if self.prev is not None and (t - self.prev[1]) <= (pts_s - t) + _TIE_S:
                self._assign(clip, j, self.prev)  # the previous frame is nearer (ties: earlier)
            else:
                self._assign(clip, j, current)
            j += 1

    def push(self, pts_s: float, get_image: Callable[[], np.ndarray]) -> list[ClipWindow]:
        """Add the next frame; return the clips it completes (often none), in order.

        Parameters
        ----------
        pts_s : float
            The frame's presentation time on the stream clock, s; frames come in presentation
            order.
        get_image : callable ``() -> ndarray``
            Returns the frame's processed image (e.g. (h, w) uint8); called only if some clip
            samples this frame, and at most once.

        Returns
        -------
        list of ClipWindow
            The clips that are complete and end by ``pts_s``, in order of start; often empty.
        """
        current = (self.frames_seen, pts_s, get_image)
        self.frames_seen += 1
        if self.first_pts is None:
            self.first_pts = pts_s
        if self.last_pts is not None:
            self._intervals.append(pts_s - self.last_pts)
        self.last_pts = pts_s
        self._open_started(pts_s)
        for clip in self.open:
            self._fill(clip, current)
        # a clip leaves once complete and the stream has reached its end, so every emitted
        # clip lies within the video however its duration is later estimated
        done = [c for c in self.open if c.complete and c.start_s + self.spec.clip_s <= pts_s + _EPS]
        if done:
            self.open = [c for c in self.open if c not in done]
        self.prev = current
        # only the current frame may be reused (as the next frame's "previous")
        self._cache = {current[0]: self._cache[current[0]]} if current[0] in self._cache else {}
        return done

    def duration_s(self) -> float:
        """Video duration so far: last timestamp − first + one (median recent) frame interval.

        Returns
        -------
        float
            Duration, s; 0 before the first frame (and no interval is added after only one).
        """
        if self.first_pts is None or self.last_pts is None:
            return 0.0
        frame = float(np.median(self._intervals)) if self._intervals else 0.0
        return self.last_pts - self.first_pts + frame

    def finish(self) -> list[ClipWindow]:
        """At the end of the stream: complete and return the clips that fit in the video.

        An open clip fits when it ends within :meth:`duration_s`; its instants still without a
        frame take the last frame. Clips that do not fit are dropped, and no clip is left open.

        Returns
        -------
        list of ClipWindow
            The completed clips, in order of start; empty if no frame was pushed.
        """
        out: list[ClipWindow] = []
        if self.prev is None or self.first_pts is None:
            return out
        dur = self.duration_s()
        for clip in self.open:
            if clip.start_s - self.first_pts + self.spec.clip_s > dur + 1e-9:
                continue
            for j in range(clip.next_slot, clip.instants_s.size):
                self._assign(clip, j, self.prev)
            out.append(clip)
        self.open = []
        return out
