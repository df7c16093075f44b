"""`ClipSpec`: the one owner of how a video is cut into clips (SPEC §2, seed §4.2.2).

A clip starts every ``stride_s`` from the first frame and lasts ``clip_s``; it samples the
frames nearest (in presentation time) to ``n_frames`` equally spaced instants
``start + k·clip_s/n_frames``, k = 0..n−1, cropped to ``crop_xyxy`` (default: a
``crop_size`` box centred in the frame) and resized to ``out_size``². Its label time is
``t_mid = start + clip_s/2``. A clip exists only if it ends within the video
(``start + clip_s ≤ duration``).

The dataset build, the simulator's window truth and floor, training and estimation all
enumerate windows through a :class:`ClipSpec`; every checkpoint embeds the one it was
trained with.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field, model_validator

from windcam.config import StageConfig

__all__ = ["ClipSpec"]

_EPS = 1e-9


class ClipSpec(StageConfig):
    """Clip length, stride, sampled frames, crop and output size (``clip:`` in a YAML)."""

    clip_s: float = Field(2.7, gt=0, le=60, description="Clip length, s (seed §4.2.2: 2.7).")
    stride_s: float = Field(1.0, gt=0, le=600,
                            description="Clip stride, s: 1.0 overlapping (Phase 1); = clip_s for disjoint "
                                        "Phase 2 segments.")
    n_frames: int = Field(20, ge=2, le=256, description="Equally spaced frames sampled per clip (seed: 20).")
    crop_xyxy: tuple[int, int, int, int] | None = Field(
        None, description="Crop box x1,y1,x2,y2 in source pixels (must lie inside the frame); default: a "
                          "crop_size box centred in the frame.")
    crop_size: tuple[int, int] = Field((1280, 720), description="Width, height of the default centred crop, px "
                                                                "(seed: 1280x720).")
    out_size: int = Field(224, ge=16, le=1024, description="Output frame size (square), px (seed: 224).")
    crop_margin: float = Field(0.1, ge=0, le=1, description="A crown's crop: its box padded by this share of its "
                                                            "size on each side (the estimate's per-tree window, "
                                                            "and the simulator's per-video crop).")

    @model_validator(mode="after")
    def _box(self) -> ClipSpec:
        if self.crop_xyxy is not None:
            x1, y1, x2, y2 = self.crop_xyxy
            if min(x1, y1) < 0 or x2 - x1 < 2 or y2 - y1 < 2:
                raise ValueError(f"crop_xyxy must be x1,y1,x2,y2 with 0 <= x1 < x2 and 0 <= y1 < y2 "
                                 f"(at least 2 px each way), got {list(self.crop_xyxy)}")
        if min(self.crop_size) < 2:
            raise ValueError(f"crop_size must be at least 2x2 px, got {list(self.crop_size)}")
        return self

    # ------------------------------------------------------------------ timing
    @property
    def t_mid_offset_s(self) -> float:
        """Label time relative to the clip start, s (``clip_s / 2``; 1.35 s by default)."""
        return self.clip_s / 2.0

    @property
    def sample_hz(self) -> float:
        """Rate of the sampled frames, frames/s (``n_frames / clip_s``; 7.4 by default)."""
        return self.n_frames / self.clip_s

    def sample_offsets_s(self) -> np.ndarray:
        """Sampling instants relative to the clip start.

        Returns
        -------
        ndarray, shape (n_frames,), float64
            ``k · clip_s / n_frames`` for k = 0 … n_frames − 1, s.
        """
        return np.arange(self.n_frames) * (self.clip_s / self.n_frames)

    def same_sampling(self, other: ClipSpec) -> bool:
        """Whether ``other`` cuts the same clips at the same instants (length, stride, frames).

        Crop and output size are not compared.

        Parameters
        ----------
        other : ClipSpec
            The spec to compare with (e.g. the one a checkpoint was trained with).

        Returns
        -------
        bool
            True when ``clip_s``, ``stride_s`` and ``n_frames`` are all equal (exactly).
        """
        return (self.clip_s, self.stride_s, self.n_frames) == (other.clip_s, other.stride_s, other.n_frames)

    def sample_instants(self, start_s: float) -> np.ndarray:
        """Sampling instants of a clip starting at ``start_s``.

        Parameters
        ----------
        start_s : float
            The clip's start on the stream clock, s.

        Returns
        -------
        ndarray, shape (n_frames,), float64
            ``start_s`` + :meth:`sample_offsets_s`, s (stream clock).
        """
        return start_s + self.sample_offsets_s()

    def count(self, duration_s: float) -> int:
        """How many clips fit in a video: floor((duration − clip_s)/stride_s) + 1.

        0 if the video is shorter than a clip. Both the comparison and the floor allow a
        rounding error of 1e-9 s.

        Parameters
        ----------
        duration_s : float
            The video's duration, s.

        Returns
        -------
        int
            Number of clips, ≥ 0.
        """
        if duration_s + _EPS < self.clip_s:
            return 0
        return math.floor((duration_s - self.clip_s) / self.stride_s + _EPS) + 1

    def window_starts(self, duration_s: float, *, first_pts_s: float = 0.0) -> np.ndarray:
        """Start times of every clip that fits in ``duration_s``.

        Parameters
        ----------
        duration_s : float
            The video's duration, s.
        first_pts_s : float, optional
            Timestamp of the video's first frame on the stream clock, s; the first clip starts
            there. Default 0.

        Returns
        -------
        ndarray, shape (count,), float64
            ``first_pts_s + k · stride_s``, s (stream clock), for k = 0 … :meth:`count` − 1.
        """
        return first_pts_s + np.arange(self.count(duration_s)) * self.stride_s

    def frame_ranges(self, n_frames: int, fps: float) -> np.ndarray:
        """For a constant-rate video: per window the frame range [a, b) it spans.

        Frame k is shown at k / fps; a window starting at s covers the frames with
        s ≤ k/fps < s + clip_s (rounded to the nearest frame boundary). Windows start at the
        first frame (time 0), every ``stride_s``, as :meth:`window_starts` gives them.

        Parameters
        ----------
        n_frames : int
            Frames in the video (its duration is ``n_frames / fps``); not the frames sampled per
            clip, the field of the same name.
        fps : float
            Frame rate, frames/s.

        Returns
        -------
        ndarray, shape (count, 2), int64
            Per window its first frame ``a`` and one past its last ``b`` (``b ≤ n_frames``);
            shape (0, 2) when no clip fits.
        """
        starts = self.window_starts(n_frames / fps)
        a = np.rint(starts * fps).astype(np.int64)
        b = np.minimum(np.rint((starts + self.clip_s) * fps).astype(np.int64), n_frames)
        return np.stack([a, b], axis=1) if starts.size else np.zeros((0, 2), np.int64)
