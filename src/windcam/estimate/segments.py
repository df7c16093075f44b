"""A video as disjoint segments of sampled frames, and the crowns tracked through each.

Sampling belongs to :class:`~windcam.clips.ClipSpec` (the motion model's own: 2.7 s, 20
frames); segments are its clips with the stride set to the clip length, so they do not
overlap. Each sampled frame is kept in colour (for the detector) and as the decoder's luma
plane (for the motion model, exactly as in training).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import av
import numpy as np

from windcam.clips.spec import ClipSpec
from windcam.clips.windows import ClipAssembler
from windcam.detect.detections import Detections
from windcam.track.config import SortConfig
from windcam.track.sort import Sort
from windcam.video.reader import iter_frames, luma

__all__ = ["Segment", "TreeTrack", "frame_images", "iter_segments", "kept_tracks", "segment_of", "segment_spec",
           "track_segment"]


@dataclass(frozen=True)
class Segment:
    """One segment: its place on the stream clock (``start_s``, the video's own timestamps,
    whose first frame is at ``first_pts_s``) and its sampled frames."""

    index: int
    start_s: float
    instants_s: np.ndarray
    bgr: list[np.ndarray]
    grey: list[np.ndarray]
    first_pts_s: float = 0.0

    @property
    def offset_s(self) -> float:
        """Seconds from the video's first frame to the segment's start (what a UTC start
        time in the file name counts from)."""
        return self.start_s - self.first_pts_s

    @property
    def frame_wh(self) -> tuple[int, int]:
        h, w = self.grey[0].shape
        return w, h


@dataclass(frozen=True)
class TreeTrack:
    """One crown tracked through a segment: the sampled frames it was reported on (k,),
    its boxes there (k, 4) and the confidences of the detections it was matched to (k,)."""

    track_id: int
    frames: np.ndarray
    xyxy: np.ndarray
    confidence: np.ndarray

    @property
    def mean_confidence(self) -> float:
        return float(self.confidence.mean())


def segment_spec(spec: ClipSpec) -> ClipSpec:
    """The model's clip spec with disjoint windows.

    Parameters
    ----------
    spec : ClipSpec
        The motion model's sampling.

    Returns
    -------
    ClipSpec
        The same with ``stride_s`` set to ``clip_s``.
    """
    return spec.model_copy(update={"stride_s": spec.clip_s})


def frame_images(frame: av.VideoFrame):  # -> Callable[[], tuple[np.ndarray, np.ndarray]]
    """What a segment keeps of a sampled frame, made only if some segment samples it
    (:meth:`~windcam.clips.windows.ClipAssembler.push`): its BGR image and its luma.

    Parameters
    ----------
    frame : av.VideoFrame
        A decoded frame.

    Returns
    -------
    callable
        A function of no argument returning ``(bgr, luma)``: ndarray (H, W, 3) and (H, W), uint8.
    """
    return lambda: (frame.to_ndarray(format="bgr24"), luma(frame))


def segment_of(window, asm: ClipAssembler) -> Segment:
    """The :class:`Segment` of a completed window of ``asm``.

    Parameters
    ----------
    window : ClipWindow
        A window ``asm`` completed, its images made by :func:`frame_images`.
    asm : ClipAssembler
        The assembler that made it (it holds the stream's first timestamp).

    Returns
    -------
    Segment
    """
    return Segment(window.index, window.start_s, window.instants_s, [im[0] for im in window.images],
                   [im[1] for im in window.images], float(asm.first_pts or 0.0))


def iter_segments(video: str | Path, spec: ClipSpec, *, threads: int = 0) -> Iterator[Segment]:
    """Every complete segment of ``video``, in order.

    Parameters
    ----------
    video : str or Path
        The video file.
    spec : ClipSpec
        The segments' sampling (as from :func:`segment_spec`).
    threads : int, optional
        Decoder threads (0: FFmpeg's choice). Default 0.

    Yields
    ------
    Segment
    """
    asm = ClipAssembler(spec)
    for pts, frame in iter_frames(video, threads=threads, prefetch=8):
        for w in asm.push(pts, frame_images(frame)):
            yield segment_of(w, asm)
    for w in asm.finish():
        yield segment_of(w, asm)


def track_segment(dets: list[Detections], cfg: SortConfig | None = None) -> list[TreeTrack]:
    """SORT over a segment's sampled frames (a fresh tracker per segment).

    Parameters
    ----------
    dets : list of Detections
        One per sampled frame, in order.
    cfg : SortConfig, optional
        SORT's settings. Default: :class:`~windcam.track.config.SortConfig`'s.

    Returns
    -------
    list of TreeTrack
        Every track SORT reports, with the frames it was reported on.
    """
    cfg = cfg or SortConfig()
    tracker = Sort(max_age=cfg.max_age, min_hits=cfg.min_hits, iou_threshold=cfg.iou_threshold)
    seen: dict[int, tuple[list[int], list[np.ndarray], list[float]]] = {}
    for k, d in enumerate(dets):
        out = tracker.update(d)
        ids = out.track_id if out.track_id is not None else np.zeros(0, np.int64)
        for box, conf, tid in zip(out.xyxy, out.confidence, ids, strict=True):
            frames, boxes, confs = seen.setdefault(int(tid), ([], [], []))
            frames.append(k)
            boxes.append(box)
            confs.append(float(conf))
    return [TreeTrack(tid, np.array(f), np.array(b, np.float64), np.array(c)) for tid, (f, b, c) in seen.items()]


def kept_tracks(dets: list[Detections], cfg: SortConfig | None = None, *, keep_share: float) -> list[TreeTrack]:
    """The tracks of :func:`track_segment` reported on at least ``keep_share`` of the
    segment's sampled frames.

    Parameters
    ----------
    dets : list of Detections
        One per sampled frame, in order.
    cfg : SortConfig, optional
        SORT's settings. Default: :class:`~windcam.track.config.SortConfig`'s.
    keep_share : float
        Share of the frames a track must be reported on, in [0, 1]
        (:class:`~windcam.estimate.config.EstimateConfig`'s ``track_share``).

    Returns
    -------
    list of TreeTrack
    """
    return [t for t in track_segment(dets, cfg) if len(t.frames) >= keep_share * len(dets)]
