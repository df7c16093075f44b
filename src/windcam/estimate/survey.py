"""The estimate's first pass over a video: detections gathered for the crown maps.

Every ``survey_every``-th sampled frame of every segment (the motion model's own sampling)
is run through the detector down to the map's ``floor``; the video is cut into windows of
``window_s`` (and where the view changes, :func:`~windcam.estimate.crowns.view_cuts`), and
each window gets its :func:`~windcam.estimate.crowns.crown_map`. Only detections,
thumbnails and one frame per window (for the report) are kept, so memory does not grow
with the frames' size. The detections are kept too: a window whose crowns move (a moving
camera) is read by per-segment SORT, which reuses them on the frames they cover.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from windcam.clips.spec import ClipSpec
from windcam.detect.detections import Detections
from windcam.estimate.config import EstimateConfig
from windcam.estimate.crowns import CrownMap, carry_ids, crown_map, thumbnail, view_cuts, window_bounds
from windcam.estimate.segments import Segment, iter_segments

__all__ = ["LiveSurvey", "Survey", "survey_segment", "survey_video"]


@dataclass(frozen=True)
class Survey:
    """The first pass: one crown map per window (in order, covering every segment), the
    floor detections of each segment's surveyed frames (``None`` on the frames not
    surveyed), and the first surveyed frame (BGR) of each window."""

    maps: list[CrownMap]
    detections: dict[int, list[Detections | None]]
    first_frames: list[np.ndarray] = field(default_factory=list)

    def map_of(self, segment: int) -> CrownMap | None:
        """The crown map that covers segment number ``segment``.

        Parameters
        ----------
        segment : int
            A segment's index.

        Returns
        -------
        CrownMap or None
            None where no window covers it.
        """
        return next((m for m in self.maps if m.covers(segment)), None)


def survey_segment(seg: Segment, detector, every: int) -> tuple[list[Detections | None], list[np.ndarray]]:
    """Detections (down to the detector's floor) on every ``every``-th sampled frame of a
    segment, and those frames' thumbnails.

    Parameters
    ----------
    seg : Segment
        The segment.
    detector : Detector
        Opened at the survey's confidence floor.
    every : int
        Survey every ``every``-th sampled frame (≥ 1).

    Returns
    -------
    detections : list of Detections or None, length n_frames
        None on the frames not surveyed.
    thumbnails : list of ndarray
        The surveyed frames' thumbnails (:func:`~windcam.estimate.crowns.thumbnail`).
    """
    picks = list(range(0, len(seg.bgr), every))
    found = detector.detect([seg.bgr[k] for k in picks])
    per_frame: list[Detections | None] = [None] * len(seg.bgr)
    for k, d in zip(picks, found, strict=True):
        per_frame[k] = d
    return per_frame, [thumbnail(seg.grey[k]) for k in picks]


def survey_video(video: str | Path, spec: ClipSpec, detector, cfg: EstimateConfig,
                 tick: Callable[[int], None] | None = None) -> Survey:
    """Gather the crown maps of a video: the estimate's first pass.

    Parameters
    ----------
    video : str or Path
        The video file.
    spec : ClipSpec
        The segments' sampling (:func:`~windcam.estimate.segments.segment_spec`).
    detector : Detector
        Opened at ``cfg.crowns.floor``.
    cfg : EstimateConfig
        The estimate's settings (its ``crowns`` and ``detect`` sections).
    tick : callable, optional
        Called with the number of segments done after each one.

    Returns
    -------
    Survey
        No map for a video without a complete segment.
    """
    every = cfg.crowns.survey_every
    detections: dict[int, list[Detections | None]] = {}
    thumbs: list[np.ndarray] = []
    owner: list[int] = []  # segment of each surveyed frame
    first: dict[int, np.ndarray] = {}
    frame_wh = (0, 0)
    for seg in iter_segments(video, spec):
        per_frame, seg_thumbs = survey_segment(seg, detector, every)
        thumbs.extend(seg_thumbs)
        owner.extend([seg.index] * len(seg_thumbs))
        detections[seg.index] = per_frame
        first[seg.index] = seg.bgr[0]
        frame_wh = seg.frame_wh
        if tick is not None:
            tick(len(detections))
    if not detections:
        return Survey([], {})
    cuts = np.flatnonzero(view_cuts(thumbs, min_corr=cfg.crowns.cut_corr))
    cut_after = sorted({owner[c] for c in cuts})  # a cut inside a segment leaves it to the view before
    per_window = max(1, round(cfg.crowns.window_s / spec.clip_s))
    maps: list[CrownMap] = []
    previous, next_id = None, 1
    for lo, hi in window_bounds(len(detections), per_window=per_window, cut_after=cut_after):
        dets = [d for s in range(lo, hi + 1) for d in detections[s] if d is not None]
        m = crown_map(dets, frame_wh=frame_wh, cfg=cfg.crowns, nms_iou=cfg.detect.iou_threshold,
                      conf_threshold=cfg.detect.conf_threshold, first_segment=lo, last_segment=hi)
        m = carry_ids(previous, m, match_iou=cfg.crowns.match_iou, next_id=next_id)
        next_id = max([next_id - 1, *(c.crown_id for c in m.crowns)]) + 1
        maps.append(m)
        previous = m if len(m) else previous
    return Survey(maps, detections, [first[m.first_segment] for m in maps])


class LiveSurvey:
    """:func:`survey_video` for a stream, causally: after each segment, the crown map of the
    stream's last ``cfg.crowns.window_s`` (fewer segments at the start, or after a change of
    view), its crowns keeping their ids from map to map. Memory holds the detections of one
    window, never frames."""

    def __init__(self, spec: ClipSpec, cfg: EstimateConfig) -> None:
        self.cfg = cfg
        self.per_window = max(1, round(cfg.crowns.window_s / spec.clip_s))
        self._window: list[tuple[int, list[Detections | None]]] = []
        self._last_thumb: np.ndarray | None = None
        self._cut_after = False
        self._previous: CrownMap | None = None
        self._next_id = 1

    def add(self, seg: Segment, detector) -> tuple[CrownMap, list[Detections | None]]:
        """Survey one more segment of the stream.

        Parameters
        ----------
        seg : Segment
            The stream's next segment.
        detector : Detector
            Opened at the survey's confidence floor.

        Returns
        -------
        crown_map : CrownMap
            The map ``seg`` reads: of its window (the segments since the last change of
            view, at most ``per_window``, ``seg`` included).
        detections : list of Detections or None
            ``seg``'s detections per sampled frame (None where not surveyed).
        """
        per_frame, thumbs = survey_segment(seg, detector, self.cfg.crowns.survey_every)
        cuts = view_cuts([t for t in (self._last_thumb, *thumbs) if t is not None], min_corr=self.cfg.crowns.cut_corr)
        before = self._last_thumb is not None and bool(cuts[:1].any())
        if self._cut_after or before:  # a cut inside a segment leaves it to the view before (as survey_video)
            self._window = []
        self._cut_after = bool(cuts[1:].any()) if self._last_thumb is not None else bool(cuts.any())
        self._last_thumb = thumbs[-1] if thumbs else self._last_thumb
        self._window = [*self._window, (seg.index, per_frame)][-self.per_window:]
        dets = [d for _, frames in self._window for d in frames if d is not None]
        m = crown_map(dets, frame_wh=seg.frame_wh, cfg=self.cfg.crowns, nms_iou=self.cfg.detect.iou_threshold,
                      conf_threshold=self.cfg.detect.conf_threshold, first_segment=self._window[0][0],
                      last_segment=seg.index)
        m = carry_ids(self._previous, m, match_iou=self.cfg.crowns.match_iou, next_id=self._next_id)
        self._next_id = max([self._next_id - 1, *(c.crown_id for c in m.crowns)]) + 1
        self._previous = m if len(m) else self._previous
        return m, per_frame
