"""One video's segments through the estimate, without writing anything: the code path that
``windcam estimate``, the phase2 benchmark and every other reader of a video share, so
they find and cut crowns the same way.

:func:`open_crowns` decides where crowns come from (given boxes, a crown map gathered by a
first pass over the video, or per-segment SORT); :func:`iter_estimates` then reads every
segment with one or more motion models; :func:`iter_crown_clips` gives every crown of
every segment as the estimate cuts it (the per-tree clips of ``dataset build`` with
``crowns: detect``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from windcam.detect import open_detector
from windcam.detect.detections import Detections
from windcam.estimate.config import EstimateConfig
from windcam.estimate.crowns import CrownMap, given_crowns
from windcam.estimate.run import (
    EMPTY,
    TRY,
    MotionModel,
    SegmentEstimate,
    StageTimer,
    detect_segment,
    estimate_segment,
    estimate_tracks,
    readable_tracks,
    tree_crops,
)
from windcam.estimate.segments import Segment, TreeTrack, iter_segments, kept_tracks
from windcam.estimate.survey import LiveSurvey, Survey, survey_video

__all__ = ["CrownClip", "Crowns", "LiveCrowns", "iter_crown_clips", "iter_estimates", "open_crowns",
           "open_estimate_detector", "read_segment", "readable_map", "segment_crowns", "segment_map", "uses_crown_map"]


def uses_crown_map(cfg: EstimateConfig) -> bool:
    """Whether crowns come from a crown map (crown mode ``map`` and a camera that is not ``moving``).

    Parameters
    ----------
    cfg : EstimateConfig
        The estimate's settings.

    Returns
    -------
    bool
    """
    return cfg.crowns.mode == "map" and cfg.camera != "moving"


def open_estimate_detector(detector: str | Path, *, backend: str = "auto", cfg: EstimateConfig,
                           surveying: bool | None = None) -> Any:
    """The estimate's detector: down to the crown map's floor when a map is gathered, at the
    detector's confidence threshold otherwise.

    Parameters
    ----------
    detector : str or Path
        ``default``, ``vegetation``, or a detector file (:func:`~windcam.detect.open_detector`).
    backend : str, optional
        ``auto``, ``yolo``, ``onnx`` or ``vegetation``. Default ``"auto"``.
    cfg : EstimateConfig
        The estimate's settings.
    surveying : bool, optional
        Whether a crown map is gathered. Default :func:`uses_crown_map`.

    Returns
    -------
    Detector
    """
    surveying = uses_crown_map(cfg) if surveying is None else surveying
    det_cfg = cfg.detect
    if surveying:
        det_cfg = det_cfg.model_copy(update={"conf_threshold": min(cfg.crowns.floor, det_cfg.conf_threshold)})
    return open_detector(detector, backend=backend, cfg=det_cfg)  # type: ignore[arg-type]


@dataclass(frozen=True)
class Crowns:
    """Where one video's crowns come from: ``given`` (the user's, every segment), a
    ``survey`` (crown maps per window), or neither (per-segment SORT)."""

    given: CrownMap | None = None
    survey: Survey | None = None

    @property
    def route(self) -> str:
        return "given" if self.given is not None else ("map" if self.survey is not None else "sort")

    @property
    def maps(self) -> list[CrownMap]:
        return [self.given] if self.given is not None else (self.survey.maps if self.survey is not None else [])

    def map_of(self, segment: int) -> CrownMap | None:
        """The given crowns, or the map of the window that covers segment ``segment``.

        Parameters
        ----------
        segment : int
            A segment's index.

        Returns
        -------
        CrownMap or None
            None for per-segment SORT.
        """
        if self.given is not None:
            return self.given
        return self.survey.map_of(segment) if self.survey is not None else None


def open_crowns(video: str | Path, spec, detector: Any, cfg: EstimateConfig, *, given: str | Path | None = None,
                frame_wh: tuple[int, int], tick: Callable[[int], None] | None = None) -> Crowns:
    """The crowns of a video: the given ones, else a crown map surveyed with ``detector``
    when :func:`uses_crown_map`, else none (SORT).

    Parameters
    ----------
    video : str or Path
        The video file.
    spec : ClipSpec
        The segments' sampling (:func:`~windcam.estimate.segments.segment_spec`).
    detector : Detector
        Opened by :func:`open_estimate_detector`.
    cfg : EstimateConfig
        The estimate's settings.
    given : str or Path, optional
        The user's crowns (:func:`~windcam.estimate.crowns.given_crowns`).
    frame_wh : tuple of 2 int
        The frame's width and height, px.
    tick : callable, optional
        Called with the number of segments surveyed.

    Returns
    -------
    Crowns
    """
    if given is not None:
        return Crowns(given=given_crowns(given, frame_wh=frame_wh, cfg=cfg.crowns, nms_iou=cfg.detect.iou_threshold,
                                         conf_threshold=cfg.detect.conf_threshold, min_crown_px=cfg.min_crown_px))
    if uses_crown_map(cfg):
        return Crowns(survey=survey_video(video, spec, detector, cfg, tick=tick))
    return Crowns()


def iter_estimates(video: str | Path, detector: Any, models: dict[str, MotionModel], cfg: EstimateConfig, *,
                   crowns: Crowns, moving: dict[str, MotionModel] | None = None,
                   timer: StageTimer | None = None) -> Iterator[tuple[Segment, dict[str, SegmentEstimate]]]:
    """Every segment of a video with each model's estimate (same crowns, same windows): from
    the segment's crown map when the camera is fixed or its window is still, otherwise by
    SORT over its detections (the survey's where it has them).

    Parameters
    ----------
    video : str or Path
        The video file.
    detector : Detector
        Opened by :func:`open_estimate_detector`.
    models : dict of str to MotionModel
        The models to read every crown with, by name (all sampling alike).
    cfg : EstimateConfig
        The estimate's settings.
    crowns : Crowns
        From :func:`open_crowns`.
    moving : dict of str to MotionModel, optional
        Per model name, the twin for trees seen from a moving camera.
    timer : StageTimer, optional
        Accumulates the time of each stage.

    Yields
    ------
    segment : Segment
    estimates : dict of str to SegmentEstimate
        Per model name.
    """
    timer = timer or StageTimer()
    first = next(iter(models.values()))
    moving = moving or {}
    segments = iter_segments(video, first.spec)
    while True:
        with timer("decode"):
            seg = next(segments, None)
        if seg is None:
            return
        known = crowns.survey.detections.get(seg.index) if crowns.survey is not None else None
        yield seg, read_segment(seg, segment_map(crowns, seg.index, cfg), detector, models, cfg, moving=moving,
                                known=known, timer=timer)


def read_segment(seg: Segment, crown_map: CrownMap | None, detector: Any, models: dict[str, MotionModel],
                 cfg: EstimateConfig, *, moving: dict[str, MotionModel] | None = None,
                 known: list[Detections | None] | None = None,
                 timer: StageTimer | None = None) -> dict[str, SegmentEstimate]:
    """One segment's estimate by each model: from ``crown_map``'s crowns (a fixed camera's,
    see :func:`segment_map`), or by SORT over its detections (``known``: those already
    made, e.g. by a survey, per sampled frame) when there is no map; a view too dark or
    without contrast (:func:`~windcam.features.quality.view_problem`) is not read. The one
    reader ``estimate`` and ``watch`` share.

    Parameters
    ----------
    seg : Segment
        The segment.
    crown_map : CrownMap or None
        The crowns to read (:func:`segment_map`); None for SORT.
    detector : Detector
        For SORT's detections.
    models : dict of str to MotionModel
        The models, by name.
    cfg : EstimateConfig
        The estimate's settings.
    moving : dict of str to MotionModel, optional
        Per model name, the twin for trees seen from a moving camera.
    known : list of Detections or None, optional
        Detections already made on the sampled frames (None where not made).
    timer : StageTimer, optional
        Accumulates the time of each stage.

    Returns
    -------
    dict of str to SegmentEstimate
        Per model name; a segment not read has its ``reason``.
    """
    from windcam.features.quality import view_problem

    timer = timer or StageTimer()
    moving = moving or {}
    problem = view_problem(seg.grey, dark_luma=cfg.dark_luma, min_contrast=cfg.min_contrast,
                           frozen_share=cfg.frozen_share)
    if problem:
        return {key: SegmentEstimate(seg.index, seg.start_s, seg.start_s + model.spec.clip_s, EMPTY, reason=problem)
                for key, model in models.items()}
    if crown_map is not None:
        out = {}
        for key, model in models.items():
            est = estimate_tracks(seg, crown_map.tracks(len(seg.grey)), model.net, spec=model.spec, norm=model.norm,
                                  cfg=cfg, moving=moving.get(key), camera="fixed", timer=timer,
                                  max_occlusion=cfg.crowns.occlusion_frac, calibration=model.calibration)
            if not len(crown_map):
                est = replace(est, reason=f"no crown found in {cfg.crowns.min_share:.0%} of the frames of its "
                                          f"{cfg.crowns.window_s:g} s window; {TRY}")
            out[key] = est
        return out
    with timer("detect"):
        dets = sort_detections(detector, seg, known, cfg)
    return {key: estimate_segment(seg, dets, model.net, spec=model.spec, norm=model.norm, cfg=cfg,
                                  moving=moving.get(key), timer=timer, calibration=model.calibration)
            for key, model in models.items()}


def segment_map(crowns: Crowns, index: int, cfg: EstimateConfig) -> CrownMap | None:
    """The crown map segment ``index`` reads: the given crowns, or its window's map when the
    camera is fixed or the window is still.

    Parameters
    ----------
    crowns : Crowns
        The video's crowns.
    index : int
        The segment's index.
    cfg : EstimateConfig
        The estimate's settings.

    Returns
    -------
    CrownMap or None
        None when SORT tracks the segment.
    """
    return readable_map(crowns.map_of(index), cfg, given=crowns.given is not None)


def readable_map(m: CrownMap | None, cfg: EstimateConfig, *, given: bool = False) -> CrownMap | None:
    """A map when a segment is read from it (given crowns; a fixed camera; a still window).

    Parameters
    ----------
    m : CrownMap or None
        The window's map.
    cfg : EstimateConfig
        The estimate's settings.
    given : bool, optional
        Whether ``m`` holds the user's crowns. Default False.

    Returns
    -------
    CrownMap or None
        ``m``, or None where SORT tracks the segment.
    """
    return m if m is not None and (given or m.still or cfg.camera == "fixed") else None


def segment_crowns(seg: Segment, detector: Any, crowns: Crowns,
                   cfg: EstimateConfig) -> tuple[list[TreeTrack], list[str]]:
    """The crowns the estimate reads in one segment: the map's, or SORT's tracks kept through
    ``keep_share`` that stay in view.

    Parameters
    ----------
    seg : Segment
        The segment.
    detector : Detector
        For SORT's detections.
    crowns : Crowns
        The video's crowns.
    cfg : EstimateConfig
        The estimate's settings.

    Returns
    -------
    tracks : list of TreeTrack
    cameras : list of str
        Each track's camera, ``fixed`` or ``moving`` (``fixed`` for a map's).
    """
    m = segment_map(crowns, seg.index, cfg)
    if m is not None:
        tracks = m.tracks(len(seg.grey))
        return tracks, ["fixed"] * len(tracks)
    known = crowns.survey.detections.get(seg.index) if crowns.survey is not None else None
    dets = sort_detections(detector, seg, known, cfg)
    if not any(len(d) for d in dets):
        return [], []
    return readable_tracks(kept_tracks(dets, cfg.sort, keep_share=cfg.keep_share), seg.instants_s, seg.frame_wh,
                           cfg)


@dataclass(frozen=True)
class CrownClip:
    """One crown of one segment, cut as the estimate cuts it (:func:`~windcam.estimate.run.tree_crops`):
    luma crops ``frames`` (n, S, S) uint8, ``windows`` (n, 4) px, the crown's ``camera``
    and the share of its window a passer-by covers."""

    segment: Segment
    track: TreeTrack
    camera: str
    frames: np.ndarray
    windows: np.ndarray
    occluder_share: float


def iter_crown_clips(video: str | Path, detector: Any, spec: Any, cfg: EstimateConfig, *,
                     crowns: Crowns) -> Iterator[CrownClip]:
    """Every crown of every segment of a video that the estimate would read, cut as it cuts
    them (``windcam dataset build``'s per-crown route).

    Parameters
    ----------
    video : str or Path
        The video file.
    detector : Detector
        Opened by :func:`open_estimate_detector`.
    spec : ClipSpec
        The segments' sampling (:func:`~windcam.estimate.segments.segment_spec`).
    cfg : EstimateConfig
        The estimate's settings.
    crowns : Crowns
        From :func:`open_crowns`.

    Yields
    ------
    CrownClip
    """
    for seg in iter_segments(video, spec):
        tracks, cams = segment_crowns(seg, detector, crowns, cfg)
        for track, cam in zip(tracks, cams, strict=True):
            frames, windows, occ = tree_crops(seg, track, spec=spec, camera=cam, order=cfg.fit_order)
            yield CrownClip(seg, track, cam, frames, windows, occ)


def sort_detections(detector: Any, seg: Segment, known: list[Detections | None] | None,
                    cfg: EstimateConfig) -> list[Detections]:
    """A segment's detections at ``conf_threshold`` for SORT: the floor detections already
    made (``known``, per sampled frame, None where not made: a survey's), which hold the
    same boxes above the threshold as NMS never lets a weaker box suppress a stronger one,
    and the detector's on the other frames.

    Parameters
    ----------
    detector : Detector
        At the estimate's confidence threshold or below.
    seg : Segment
        The segment.
    known : list of Detections or None, or None
        Detections already made per sampled frame (None where not made); None: none made.
    cfg : EstimateConfig
        The estimate's settings.

    Returns
    -------
    list of Detections
        One per sampled frame, at or above the confidence threshold.
    """
    if known is None:
        return detect_segment(detector, seg, cfg.detect_every)
    missing = [k for k, d in enumerate(known) if d is None]
    found = dict(zip(missing, detector.detect([seg.bgr[k] for k in missing]) if missing else [], strict=True))
    thr = cfg.detect.conf_threshold
    frames = [known_k if known_k is not None else found[k] for k, known_k in enumerate(known)]
    return [d[d.confidence >= thr] for d in frames]


class LiveCrowns:
    """The crowns of a live source, segment by segment (``windcam watch``): the ``given``
    ones, or a crown map over the stream's last ``cfg.crowns.window_s``
    (:class:`~windcam.estimate.survey.LiveSurvey`), or none (SORT) for a moving camera or
    crown mode ``sort``."""

    def __init__(self, spec: Any, cfg: EstimateConfig, *, given: str | Path | None, detector: Any) -> None:
        self.cfg, self.detector, self.spec = cfg, detector, spec
        self._given_spec = given
        self.given: CrownMap | None = None
        self.survey = LiveSurvey(spec, cfg) if given is None and uses_crown_map(cfg) else None
        self.current: CrownMap | None = None
        self.changed = False

    @property
    def route(self) -> str:
        return "given" if self._given_spec is not None else ("map" if self.survey is not None else "sort")

    def reset(self) -> None:
        """A new run or view: the map starts again."""
        if self.survey is not None:
            self.survey = LiveSurvey(self.spec, self.cfg)

    def add(self, seg: Segment) -> tuple[CrownMap | None, list[Detections | None] | None]:
        """Take the stream's next segment.

        Parameters
        ----------
        seg : Segment
            The segment.

        Returns
        -------
        crown_map : CrownMap or None
            The map ``seg`` reads; None for SORT.
        detections : list of Detections or None, or None
            The detections made on its sampled frames, if any.
        """
        self.changed = False
        if self._given_spec is not None:
            if self.given is None or self.given.frame_wh != seg.frame_wh:
                self.given = given_crowns(self._given_spec, frame_wh=seg.frame_wh, cfg=self.cfg.crowns,
                                          nms_iou=self.cfg.detect.iou_threshold,
                                          conf_threshold=self.cfg.detect.conf_threshold,
                                          min_crown_px=self.cfg.min_crown_px)
                self.changed = True
            return self.given, None
        if self.survey is None:
            return None, None
        m, known = self.survey.add(seg, self.detector)
        self.changed = self.current is None or [c.xyxy for c in m.crowns] != [c.xyxy for c in self.current.crowns]
        self.current = m
        return readable_map(m, self.cfg), known

    def png(self, seg: Segment) -> bytes | None:
        """The current crowns drawn on a segment's first frame.

        Parameters
        ----------
        seg : Segment
            The segment.

        Returns
        -------
        bytes or None
            A PNG; None before any crown map.
        """
        from windcam.estimate.report import draw_crown_image

        m = self.given or self.current
        if m is None:
            return None
        return draw_crown_image(seg.bgr[0], [c.to_dict() for c in m.crowns], c_min=self.cfg.c_min)
