"""``windcam estimate``: wind per segment from every tree in view (Algorithm 4.1).

Per disjoint segment (the motion model's ClipSpec: 2.7 s, 20 sampled frames): detect
crowns on the sampled frames, track them with SORT, keep tracks seen in ``keep_share`` of
the frames, cut each kept crown's window (fixed, or following a moving camera), build the
motion model's input exactly as in training (luma crop, resize, flow channel, z-score),
estimate per tree, drop trees below ``c_min`` and fuse the rest.
"""

from __future__ import annotations

import contextlib
import logging
import time
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from windcam.clips.spec import ClipSpec
from windcam.detect.boxes import int_xyxy
from windcam.detect.detections import Detections
from windcam.errors import CheckpointError, ConfigError
from windcam.estimate.config import EstimateConfig
from windcam.estimate.fusion import NO_EXPECTED, Fused, crown_size_px, fuse, fused_trees, modelled, unfused_reason
from windcam.estimate.segments import Segment, TreeTrack, kept_tracks, segment_spec
from windcam.estimate.windows import centre_in_view, window_path
from windcam.features.quality import occluder_share
from windcam.features.transform import padded_boxes, preprocess, warp_crop
from windcam.models.backend import wind_kmh
from windcam.models.inputs import IDENTITY, Norm, reader_input

logger = logging.getLogger(__name__)

__all__ = ["MotionModel", "SegmentEstimate", "StageTimer", "TreeEstimate", "detect_segment", "estimate_segment",
           "check_fusion", "estimate_tracks", "open_motion_model", "readable_tracks", "tree_crops",
           "tree_frames", "tree_input"]


@dataclass(frozen=True)
class MotionModel:
    """A motion-model backend with the normalisation and the segment spec of its header,
    the file it came from (None when built in memory) and the site calibration applied to
    its readings (:mod:`windcam.calibrate`; None: none)."""

    net: Any
    norm: Norm
    spec: ClipSpec
    path: Path | None = None
    calibration: Any = None

    def calibrated(self, calibration: Any, source: str | Path) -> MotionModel:
        """This model with a site calibration applied to its readings, once it is checked to
        be this model's (:func:`windcam.models.checkpoint.header_digest`).

        Parameters
        ----------
        calibration : Calibration
            A fitted :class:`~windcam.calibrate.Calibration`.
        source : str or Path
            Where it was read from (named in the error).

        Returns
        -------
        MotionModel

        Raises
        ------
        CalibrationError
            Where it was fitted to another model's readings.
        """
        from windcam.errors import CalibrationError
        from windcam.models.checkpoint import header_digest

        mine = header_digest(self.net.header)
        if calibration.model_id != mine:
            raise CalibrationError(f"{source} was fitted to the readings of another motion model "
                                   f"({calibration.info.get('model', '?')}, id {calibration.model_id}); this "
                                   f"estimate reads {self.path} (id {mine}): fit a calibration for it")
        return replace(self, calibration=calibration)

    @classmethod
    def of(cls, net: Any, path: Path | None = None) -> MotionModel:
        """A model from an opened backend, with its header's normalisation and segment spec.

        Parameters
        ----------
        net : Backend
            An opened model (:func:`~windcam.models.backend.open_backend`).
        path : Path, optional
            The file it came from.

        Returns
        -------
        MotionModel
        """
        norm = Norm.from_dict(net.header["norm"]) if net.header.get("norm") else IDENTITY
        return cls(net, norm, segment_spec(ClipSpec(**net.header["clip"])), path)

    @property
    def interval_q(self) -> float | None:
        """The calibrated multiple of a segment's expected error that is its interval's
        half-width (:func:`windcam.estimate.fusion.fuse`; None: not calibrated)."""
        q = (getattr(self.net, "header", {}).get("interval") or {}).get("q")
        return None if q is None else float(q)

    def check_twin(self, moving: MotionModel) -> None:
        """Check that a moving-camera twin cuts the segments this model cuts (its crop and
        size may differ).

        Parameters
        ----------
        moving : MotionModel
            The twin.

        Raises
        ------
        CheckpointError
            Where it samples the segment differently.
        """
        if not self.spec.same_sampling(moving.spec):
            raise CheckpointError(f"{moving.path} samples {moving.spec.n_frames} frames over {moving.spec.clip_s} "
                                  f"s, {self.path} {self.spec.n_frames} over {self.spec.clip_s} s; the "
                                  "moving-camera model must read the same segments")


def open_motion_model(spec: str | Path, *, threads: int, backend: str = "auto") -> MotionModel:
    """Open a motion model for the estimate.

    Parameters
    ----------
    spec : str or Path
        A shipped name (``default``, ``default-grey``, ``default-moving``) or a regression
        checkpoint / ONNX file (:func:`windcam.models.shipped.resolve_motion_model`).
    threads : int
        Inference threads.
    backend : {"auto", "torch", "onnx"}, optional
        Default ``"auto"``.

    Returns
    -------
    MotionModel

    Raises
    ------
    CheckpointError
        Where it is not a regression model.
    """
    from windcam.models.backend import open_backend
    from windcam.models.shipped import resolve_motion_model

    chosen, path = resolve_motion_model(spec, backend)  # type: ignore[arg-type]
    net = open_backend(path, backend=chosen, threads=threads)
    check_motion_model(net.header, path)
    return MotionModel.of(net, path)


@dataclass(frozen=True)
class TreeEstimate:
    """One tree in one segment: its track, crop window (median, px), mean detection
    confidence, estimate (km/h), whether it entered the fusion, and the camera model used."""

    track_id: int
    window_xyxy: tuple[int, int, int, int]
    confidence: float
    wind_kmh: float
    used: bool
    camera: str
    frames_seen: int
    occluded: bool = False  # a passer-by covered its window in this segment (left out of the fusion)
    occluder_share: float = 0.0  # the largest share of its window a passer-by covered (features.quality)
    clipped: bool = False  # the model's output was below 0 km/h and is read as 0
    small: bool = False  # its crown is smaller than min_crown_px (read, left out of the fusion)
    expected_error_kmh: float = float("nan")  # the reader's expected error of this reading (NaN: not modelled)


@dataclass(frozen=True)
class SegmentEstimate:
    """One segment's result; ``reason`` says why there is no estimate (empty when there is one)."""

    index: int
    start_s: float
    end_s: float
    fused: Fused
    trees: list[TreeEstimate] = field(default_factory=list)
    reason: str = ""
    windows: dict[int, np.ndarray] = field(default_factory=dict)  # track id → (n, 4) per sampled frame
    detections: list[Detections] = field(default_factory=list)


def detect_segment(detector: Any, seg: Segment, every: int = 1) -> list[Detections]:
    """Detections on each sampled frame (on every ``every``-th one, reused in between).

    Parameters
    ----------
    detector : Detector
        An opened detector.
    seg : Segment
        The segment.
    every : int, optional
        Detect on every ``every``-th sampled frame. Default 1.

    Returns
    -------
    list of Detections
        One per sampled frame.
    """
    if every <= 1:
        return detector.detect(seg.bgr)
    found = detector.detect(seg.bgr[::every])
    return [found[k // every] for k in range(len(seg.bgr))]


def _camera(track: TreeTrack, cfg: EstimateConfig) -> str:
    if cfg.camera != "auto":
        return cfg.camera
    centre = (track.xyxy[:, :2] + track.xyxy[:, 2:]) / 2
    width = float(np.median(track.xyxy[:, 2] - track.xyxy[:, 0]))
    drift = float(np.linalg.norm(centre[-1] - centre[0]))
    return "moving" if drift > cfg.drift_frac * max(width, 1.0) else "fixed"


def readable_tracks(tracks: list[TreeTrack], instants_s: np.ndarray, frame_wh: tuple[int, int],
                    cfg: EstimateConfig) -> tuple[list[TreeTrack], list[str]]:
    """The kept tracks a motion model reads: all but the moving-camera crowns whose window
    centre leaves the frame within the segment (:func:`windcam.estimate.windows.centre_in_view`).

    Parameters
    ----------
    tracks : list of TreeTrack
        The segment's kept tracks.
    instants_s : ndarray, shape (n,), float
        The segment's sampled instants, s.
    frame_wh : tuple of 2 int
        The frame's width and height, px.
    cfg : EstimateConfig
        The estimate's settings (``camera``, ``drift_frac``, ``fit_order``).

    Returns
    -------
    tracks : list of TreeTrack
    cameras : list of str
        Each track's camera, ``fixed`` or ``moving``.
    """
    out, cams = [], []
    for t in tracks:
        cam = _camera(t, cfg)
        if cam == "moving":
            centre, _ = window_path(instants_s[t.frames], t.xyxy, instants_s, frame_wh=frame_wh, camera="moving",
                                    order=cfg.fit_order)
            if not centre_in_view(centre, frame_wh):
                continue
        out.append(t)
        cams.append(cam)
    return out, cams


class StageTimer:
    """Wall time per pipeline stage, s (``with timer("detect"): …``)."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    @contextlib.contextmanager
    def __call__(self, stage: str) -> Iterator[None]:
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[stage] = self.seconds.get(stage, 0.0) + time.perf_counter() - t0


def tree_frames(grey: list[np.ndarray], t_s: np.ndarray, xyxy: np.ndarray, instants_s: np.ndarray, *,
                spec: ClipSpec, camera: str, order: int) -> tuple[np.ndarray, np.ndarray]:
    """One tree's crops of a segment's frames: the fixed camera's clipped box (as the tripod
    training crops), the moving camera's sub-pixel path that keeps its size past the frame's
    edge (see :mod:`windcam.estimate.windows`).

    Parameters
    ----------
    grey : list of ndarray, each shape (H, W) or (H, W, c), uint8
        The sampled frames, luma or colour, taken at ``instants_s``.
    t_s : ndarray, shape (k,), float
        When the track was seen, s.
    xyxy : ndarray, shape (k, 4), float
        Its boxes then, px.
    instants_s : ndarray, shape (n,), float
        The frames' instants, s.
    spec : ClipSpec
        The model's crop margin and output size S.
    camera : {"fixed", "moving"}
        How the window follows the crown.
    order : int
        Polynomial order of the moving camera's fit.

    Returns
    -------
    crops : ndarray, shape (n, S, S) or (n, S, S, c), uint8
    windows : ndarray, shape (n, 4), int
        The integer windows, px.
    """
    wh = (grey[0].shape[1], grey[0].shape[0])
    centre, size = window_path(t_s, xyxy, instants_s, frame_wh=wh, camera=camera, order=order)  # type: ignore[arg-type]
    windows = padded_boxes(centre, size, spec.crop_margin, wh)
    if camera != "moving":
        return np.stack([preprocess(g, tuple(w), spec.out_size) for g, w in zip(grey, windows, strict=True)]), windows
    half = size * (0.5 + spec.crop_margin)
    return np.stack([warp_crop(g, tuple(c), tuple(h), spec.out_size)
                     for g, c, h in zip(grey, centre, half, strict=True)]), windows


def tree_crops(seg: Segment, track: TreeTrack, *, spec: ClipSpec, camera: str,
               order: int) -> tuple[np.ndarray, np.ndarray, float]:
    """One tree's luma crops in a segment: what the estimate reads and what ``dataset build``
    with ``crowns: detect`` stores.

    Parameters
    ----------
    seg : Segment
        The segment.
    track : TreeTrack
        The crown.
    spec : ClipSpec
        The model's crop margin and output size S.
    camera : {"fixed", "moving"}
        How the window follows the crown.
    order : int
        Polynomial order of the moving camera's fit.

    Returns
    -------
    crops : ndarray, shape (n, S, S), uint8
    windows : ndarray, shape (n, 4), int
        The crown's box padded by ``spec.crop_margin`` (as the training crops were), px.
    occluder_share : float
        The share of the window a passer-by covers (:func:`windcam.features.quality.occluder_share`).
    """
    frames, windows = tree_frames(seg.grey, seg.instants_s[track.frames], track.xyxy, seg.instants_s,
                                  spec=spec, camera=camera, order=order)
    return frames, windows, occluder_share(frames if frames.ndim == 3 else frames[..., 0])


def tree_input(seg: Segment, track: TreeTrack, *, model: MotionModel, camera: str, order: int,
               timer: StageTimer | None = None) -> tuple[np.ndarray, np.ndarray, float]:
    """What ``model`` reads of one tree (:func:`windcam.models.inputs.reader_input` of its
    :func:`tree_crops`).

    Parameters
    ----------
    seg : Segment
        The segment.
    track : TreeTrack
        The crown.
    model : MotionModel
        The reader: its crop margin, output size S, normalisation and input.
    camera : {"fixed", "moving"}
        How the window follows the crown.
    order : int
        Polynomial order of the moving camera's fit.
    timer : StageTimer, optional
        Accumulates the ``crop`` and ``flow`` stages.

    Returns
    -------
    input : ndarray, shape (C, S, S) float32 or (F,) float64
        z-scored frames, the flow channel last where the model has one; a statistics
        reader's statistics.
    windows : ndarray, shape (n, 4), int
    occluder_share : float
    """
    timer = timer or StageTimer()
    with timer("crop"):
        frames, windows, occ = tree_crops(seg, track, spec=model.spec, camera=camera, order=order)
    box_wh = np.median(track.xyxy[:, 2:] - track.xyxy[:, :2], axis=0)
    with timer("flow"):  # the flow channel and the z-score (or the motion statistics), exactly as in training
        x = reader_input(frames, header=getattr(model.net, "header", {}), norm=model.norm,
                         crown_wh_px=(float(box_wh[0]), float(box_wh[1])), sample_hz=model.spec.sample_hz)
    return x, windows, occ


def estimate_segment(seg: Segment, dets: list[Detections], model: Any, *, spec: ClipSpec, norm: Norm,
                     cfg: EstimateConfig, moving: MotionModel | None = None,
                     timer: StageTimer | None = None, calibration: Any = None) -> SegmentEstimate:
    """Fuse the trees of one segment tracked by SORT (detections given, one per sampled
    frame); ``moving``, when given, reads the trees whose window follows a moving camera
    (with its own crop margin, size and norm; it must sample the segment as ``spec`` does,
    see :meth:`MotionModel.check_twin`, which callers run once).

    Parameters
    ----------
    seg : Segment
        The segment.
    dets : list of Detections
        One per sampled frame.
    model : Backend
        The motion model's backend.
    spec : ClipSpec
        Its sampling, crop and size.
    norm : Norm
        Its normalisation.
    cfg : EstimateConfig
        The estimate's settings.
    moving : MotionModel, optional
        The twin for trees seen from a moving camera.
    timer : StageTimer, optional
        Accumulates the time of each stage.
    calibration : Calibration, optional
        The site's map of the model's readings to its station.

    Returns
    -------
    SegmentEstimate
        With its ``reason`` where no crown is tracked through the segment.
    """
    timer = timer or StageTimer()
    end = seg.start_s + spec.clip_s
    if not any(len(d) for d in dets):
        return SegmentEstimate(seg.index, seg.start_s, end, EMPTY, reason=NO_CROWN, detections=dets)
    with timer("track"):
        tracks = kept_tracks(dets, cfg.sort, keep_share=cfg.keep_share)
    if not tracks:
        return SegmentEstimate(seg.index, seg.start_s, end, EMPTY, detections=dets,
                               reason=f"no crown tracked through {cfg.keep_share:.0%} of the segment; {TRY}")
    est = estimate_tracks(seg, tracks, model, spec=spec, norm=norm, cfg=cfg, moving=moving, timer=timer,
                          calibration=calibration)
    return replace(est, detections=dets)


#: What a user can try when a segment has no crown to read.
TRY = "try --crowns x1,y1,x2,y2 or the other --detector (default / vegetation)"
NO_CROWN = f"no tree detected; {TRY}"
EMPTY = Fused(np.nan, np.nan, np.nan, 0)  # no estimate
#: How a summary counts a segment without an estimate whose row gives no reason.
NO_REASON = "not read, no reason recorded"


def estimate_tracks(seg: Segment, tracks: list[TreeTrack], model: Any, *, spec: ClipSpec, norm: Norm,
                    cfg: EstimateConfig, moving: MotionModel | None = None, camera: str | None = None,
                    timer: StageTimer | None = None, max_occlusion: float = 1.0,
                    calibration: Any = None) -> SegmentEstimate:
    """Fuse the given crown tracks of one segment (from SORT or a crown map). ``camera``
    forces every track's camera (a crown map's crowns are ``fixed``); by default
    ``cfg.camera`` decides per track. A tree whose window a passer-by covers by more than
    ``max_occlusion`` (a crown map's crowns: ``cfg.crowns.occlusion_frac``) is read but
    left out of the fusion, as a SORT track would have broken there
    (:func:`~windcam.estimate.fusion.fused_trees`). ``calibration`` (a
    :class:`~windcam.calibrate.Calibration`) maps the model's readings to the site's station
    before fusion (not the moving-camera twin's).

    Parameters
    ----------
    seg : Segment
        The segment.
    tracks : list of TreeTrack
        The crowns to read.
    model : Backend
        The motion model's backend.
    spec : ClipSpec
        Its sampling, crop and size.
    norm : Norm
        Its normalisation.
    cfg : EstimateConfig
        The estimate's settings.
    moving : MotionModel, optional
        The twin for trees seen from a moving camera.
    timer : StageTimer, optional
        Accumulates the time of each stage.
    calibration : Calibration, optional
        The site's map of the model's readings to its station.
    camera : {"fixed", "moving"}, optional
        Every track's camera; by default ``cfg.camera`` decides per track.
    max_occlusion : float, optional
        The largest share of a window a passer-by may cover for the tree to be fused. Default 1.

    Returns
    -------
    SegmentEstimate
    """
    timer = timer or StageTimer()
    end = seg.start_s + spec.clip_s
    if not tracks:
        return SegmentEstimate(seg.index, seg.start_s, end, EMPTY, reason=NO_CROWN)
    if camera is None:
        tracks, cams = readable_tracks(tracks, seg.instants_s, seg.frame_wh, cfg)
    else:
        cams = [camera] * len(tracks)
    if not tracks:
        return SegmentEstimate(seg.index, seg.start_s, end, EMPTY,
                               reason="every tracked crown leaves the view within the segment")
    main = MotionModel(model, norm, spec)
    readers = (main, moving or main)
    twin = np.array([moving is not None and c == "moving" for c in cams])
    inputs, windows, shares = [], {}, []
    for t, cam, by_twin in zip(tracks, cams, twin, strict=True):
        reader = readers[int(by_twin)]
        x, windows[t.track_id], occ = tree_input(seg, t, model=reader, camera=cam, order=cfg.fit_order,
                                                 timer=timer)
        inputs.append(x)
        shares.append(occ)
    with timer("cnn"):
        raw = _read(readers, twin, inputs, batch=cfg.batch)
        errors = _expected_errors(readers, twin, inputs, raw)
    clipped = raw < 0  # a model's output below 0 reads as calm (models.backend.wind_kmh), and is counted
    winds = wind_kmh(raw)
    if calibration is not None:  # the site's map, on the trees the main model read
        winds = np.where(twin, winds, calibration(winds))
    conf = np.array([t.mean_confidence for t in tracks])
    occluded = np.asarray(shares) > max_occlusion
    small = np.array([crown_size_px(t.xyxy) < cfg.min_crown_px for t in tracks])
    used = fused_trees(conf, occluded | small, c_min=cfg.c_min)
    trees = [TreeEstimate(t.track_id, int_xyxy(np.median(windows[t.track_id], axis=0)),
                          round(float(c), 4), round(float(v), 3), bool(u), cam, len(t.frames), bool(o),
                          round(float(s), 4), bool(k), bool(sm), round(float(e), 3))
             for t, c, v, u, cam, o, s, k, sm, e in zip(tracks, conf, winds, used, cams, occluded, shares, clipped,
                                                        small, errors, strict=True)]
    if not used.any():
        why = unfused_reason(conf < cfg.c_min, occluded, small, cfg=cfg, max_occlusion=max_occlusion)
        return SegmentEstimate(seg.index, seg.start_s, end, EMPTY, trees, windows=windows, reason=why)
    method = "weighted" if cfg.fusion == "expected" and not modelled(errors[used]) else cfg.fusion  # a twin's trees
    fused = fuse(winds[used], conf[used], method=method, error_kmh=errors[used], interval_q=main.interval_q)
    return SegmentEstimate(seg.index, seg.start_s, end, fused, trees, windows=windows)


def check_fusion(cfg: EstimateConfig, model: MotionModel) -> None:
    """Refuse, before anything is read, a fusion the reader cannot give.

    Parameters
    ----------
    cfg : EstimateConfig
        The estimate's settings (``fusion``).
    model : MotionModel
        The reader.

    Raises
    ------
    ConfigError
        ``expected`` asked of a reader that does not model its error.
    """
    if cfg.fusion == "expected" and not hasattr(model.net, "expected_error_kmh"):
        raise ConfigError(f"{model.path}: {NO_EXPECTED}", settings=("fusion",))


def _expected_errors(readers: tuple[MotionModel, MotionModel], twin: np.ndarray, inputs: list[np.ndarray],
                     raw: np.ndarray) -> np.ndarray:
    """Each reading's expected error, km/h, by the reader that read it (NaN where it does not model it)."""
    out = np.full(len(inputs), np.nan)
    for reader, mask in zip(readers, (~twin, twin), strict=True):
        idx = np.flatnonzero(mask)
        if len(idx) and hasattr(reader.net, "expected_error_kmh"):
            out[idx] = reader.net.expected_error_kmh(np.stack([inputs[j] for j in idx]), raw[idx])
    return out


def _read(readers: tuple[MotionModel, MotionModel], twin: np.ndarray, inputs: list[np.ndarray], *,
          batch: int) -> np.ndarray:
    """Raw outputs (n,) of each tree's input: the twin's trees by ``readers[1]``, the rest by
    ``readers[0]``, one batched run per reader (all trees in one when there is no twin)."""
    out = np.full(len(inputs), np.nan)
    for reader, mask in zip(readers, (~twin, twin), strict=True):
        idx = np.flatnonzero(mask)
        for i in range(0, len(idx), batch):
            part = idx[i:i + batch]
            out[part] = np.asarray(reader.net(np.stack([inputs[j] for j in part]))).reshape(-1)
    return out


def check_motion_model(header: dict[str, Any], path: str | Path) -> None:
    """Check that a model suits the estimate: a regression model (km/h) on luma clips.

    Parameters
    ----------
    header : dict
        The model's header.
    path : str or Path
        Its file (named in the error).

    Raises
    ------
    CheckpointError
        Where its task is not regression.
    """
    if header.get("task") != "regression":
        raise CheckpointError(f"{path}: estimate needs a regression model (km/h), this one is "
                              f"{header.get('task')!r}; train motion-cnn with task: regression")
