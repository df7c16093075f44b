"""The estimate's edges: a video in; ``segments.csv``, ``trees.csv``, ``segments.json`` and
``annotated.mp4`` out.

``annotated.mp4`` shows the sampled frames (20 per 2.7 s segment, 7.4 frames/s): each
kept crown's crop window in green with its track id, confidence and km/h (grey when below
``c_min``), and the fused value in a banner (seed Fig. 4.7).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from windcam.errors import VideoError
from windcam.estimate.config import EstimateConfig
from windcam.estimate.pipeline import Crowns, iter_estimates, open_crowns, open_estimate_detector, uses_crown_map
from windcam.estimate.preview import PreviewWriter
from windcam.estimate.run import MotionModel, SegmentEstimate, StageTimer, check_fusion, open_motion_model
from windcam.io import json_safe, owned_folder, write_json_atomic, write_text_atomic
from windcam.progress import Progress, ProgressUpdate
from windcam.timeutil import iso_utc, iso_utc_array
from windcam.video.names import start_or_none
from windcam.video.reader import probe
from windcam.weather.series import WindSeries

logger = logging.getLogger(__name__)

__all__ = ["ESTIMATE_OUTPUTS", "EstimateResult", "estimate_video", "estimate_videos"]

#: Every file an estimate run writes into its folder: what ``overwrite`` replaces whole, and
#: what marks a folder as holding an earlier run.
ESTIMATE_OUTPUTS = ("segments.csv", "trees.csv", "segments.json", "crowns.json", "report.html", "series.png",
                    "crowns.png", "scatter.png", "annotated.mp4")


@dataclass(frozen=True)
class EstimateResult:
    """What ``estimate_video`` wrote, and its wall time per stage (s): decode, detect, track,
    crop, flow, cnn, write; with a station, the scores of ``segments.json`` (``metrics``)."""

    video: Path
    out: Path
    segments: pd.DataFrame
    trees: pd.DataFrame
    seconds: dict[str, float]
    metrics: dict | None = None


#: trees.csv's columns, in order (:func:`_rows` writes them).
TREE_COLUMNS = ("segment", "t_start_utc", "track_id", "x1", "y1", "x2", "y2", "confidence", "wind_kmh", "used",
                "camera", "frames_seen", "occluded", "occluder_share", "clipped", "small", "expected_error_kmh")


def _rows(est: SegmentEstimate, start, first_pts_s: float) -> tuple[dict, list[dict]]:
    """segments.csv's and trees.csv's rows of one segment; times count from the first frame."""
    a, b = est.start_s - first_pts_s, est.end_s - first_pts_s
    t0 = iso_utc_array(start + pd.to_timedelta([a], unit="s"))[0] if start is not None else ""
    t1 = iso_utc_array(start + pd.to_timedelta([b], unit="s"))[0] if start is not None else ""
    f = est.fused
    seg = {"segment": est.index, "t_start_utc": t0, "t_end_utc": t1, "t_start_s": round(a, 4),
           "wind_kmh": round(f.wind_kmh, 3), "lo_kmh": round(f.lo_kmh, 3), "hi_kmh": round(f.hi_kmh, 3),
           "n_trees": f.n_trees, "reason": est.reason}
    trees = [{"segment": est.index, "t_start_utc": t0, "track_id": t.track_id, "x1": t.window_xyxy[0],
              "y1": t.window_xyxy[1], "x2": t.window_xyxy[2], "y2": t.window_xyxy[3], "confidence": t.confidence,
              "wind_kmh": t.wind_kmh, "used": t.used, "camera": t.camera, "frames_seen": t.frames_seen,
              "occluded": t.occluded, "occluder_share": t.occluder_share, "clipped": t.clipped,
              "small": t.small, "expected_error_kmh": t.expected_error_kmh}
             for t in est.trees]
    return seg, trees


def estimate_video(video: str | Path, out: str | Path, *, model: str | Path = "default",
                   moving_model: str | Path | None = None,
                   detector: str | Path = "default", detector_backend: str = "auto", backend: str = "auto",
                   cfg: EstimateConfig | None = None, crowns: str | Path | None = None,
                   start_utc: str | None = None, annotate: bool = True, station: list[str] | None = None,
                   lst_offset_h: float | None = None, calibration: str | Path | None = None,
                   overwrite: bool = False, progress: Progress | None = None) -> EstimateResult:
    """Estimate the wind of every segment of ``video``; write the outputs into ``out``.

    ``model`` is a shipped motion model (``default``, ``default-grey``, ``default-moving``)
    or a file, run on ``backend`` (see :func:`windcam.models.shipped.resolve_motion_model`);
    ``moving_model`` (the same kinds), when given, reads the trees whose window follows a
    moving camera. ``crowns`` (boxes ``x1,y1,x2,y2[;…]``, a ``crowns.json`` or a
    ``detections.txt``, :func:`windcam.estimate.crowns.given_crowns`) are read in every
    segment as a fixed camera's; otherwise a still camera's crowns come from a crown map
    gathered over the video (``cfg.crowns``; :mod:`windcam.estimate.crowns`) and a moving
    camera's from per-segment SORT. ``calibration`` (a ``windcam calibrate`` file fitted to
    ``model``) maps each tree's reading to the site's station before fusion.

    ``out`` is owned by this run (:func:`windcam.io.owned_folder`): a second run into it
    at the same time is refused, and so is a folder holding an earlier run's outputs
    (:data:`ESTIMATE_OUTPUTS`) unless ``overwrite``; the outputs appear together at the end,
    and a failed run leaves none.

    Parameters
    ----------
    video : str or Path
        The video file.
    out : str or Path
        The output folder (``segments.csv``, ``trees.csv``, ``crowns.json``, ``estimate.json``,
        ``report.html``, plots, ``annotated.mp4``).
    model, moving_model : str or Path, optional
        The motion model (default ``"default"``) and the moving-camera twin (none by default).
    detector : str or Path, optional
        ``default``, ``vegetation`` or a detector file. Default ``"default"``.
    detector_backend, backend : str, optional
        The detector's and the motion model's backends. Default ``"auto"``.
    cfg : EstimateConfig, optional
        The estimate's settings. Default: :class:`~windcam.estimate.config.EstimateConfig`'s.
    crowns : str or Path, optional
        The user's crowns, read in every segment.
    start_utc : str, optional
        The video's UTC start (ISO 8601); else from its sidecar or name, if any.
    annotate : bool, optional
        Write ``annotated.mp4``. Default True.
    station : list of str, optional
        Station files to score the segments against.
    lst_offset_h : float, optional
        The station's Local Standard Time offset, h, where its files do not say.
    calibration : str or Path, optional
        A ``windcam calibrate`` file fitted to ``model``.
    overwrite : bool, optional
        Replace an earlier run's outputs in ``out``. Default False.
    progress : Progress, optional
        Called with each stage's progress.

    Returns
    -------
    EstimateResult
        What was written, with the run's summary.

    Raises
    ------
    VideoError, CheckpointError, DetectorError, StationDataError, ConfigError, CalibrationError
        One clear message each, before any output is written where it can be known then.
    """
    from windcam.io import check_out_folder

    cfg = cfg or EstimateConfig()
    video, out = Path(video), check_out_folder(out)
    info = probe(video)
    main = open_motion_model(model, threads=cfg.threads, backend=backend)
    check_fusion(cfg, main)
    moving = open_motion_model(moving_model, threads=cfg.threads, backend=backend) if moving_model else None
    if calibration is not None:
        from windcam.calibrate import load_calibration

        main = main.calibrated(load_calibration(calibration), calibration)
    if moving is not None:
        main.check_twin(moving)  # before any output is written
    spec = main.spec
    surveying = crowns is None and uses_crown_map(cfg)
    det = open_estimate_detector(detector, backend=detector_backend, cfg=cfg, surveying=surveying)
    start = start_or_none(video, start_utc)
    if start is None:
        logger.warning("%s: its UTC start is unknown (no time in its name, no start_utc given, no sidecar %s.json), "
                       "so segments.csv has no UTC times: each segment is placed by t_start_s, its seconds from the "
                       "first frame; give its start (start_utc) to date them", video, video.stem)
    total = spec.count(info.duration_s) if math.isfinite(info.duration_s) else None
    if total == 0:
        raise VideoError(f"{video} lasts {info.duration_s:.2f} s, shorter than one {spec.clip_s} s segment")
    series = _check_station(video, station, start, info.duration_s, lst_offset_h) if station else None  # before
    # the first frame is decoded
    timer = StageTimer()
    with owned_folder(out, outputs=ESTIMATE_OUTPUTS, overwrite=overwrite, command="estimate") as stage:
        segments, trees, metrics = _estimate_into(stage, video, main=main, moving=moving, det=det, cfg=cfg,
                                                  crowns=crowns, annotate=annotate, start=start, total=total,
                                                  info=info, station=series,
                                                  detector=detector, timer=timer, progress=progress)
    logger.info("stage seconds: %s", {k: round(v, 2) for k, v in timer.seconds.items()})
    return EstimateResult(video, out, segments, trees, dict(timer.seconds), metrics)


def _estimate_into(out: Path, video: Path, *, main: MotionModel, moving: MotionModel | None, det,
                   cfg: EstimateConfig, crowns: str | Path | None, annotate: bool, start, total: int | None, info,
                   station: WindSeries | None, detector: str | Path, timer: StageTimer,
                   progress: Progress | None) -> tuple[pd.DataFrame, pd.DataFrame, dict | None]:
    """Both passes over ``video`` (crowns, then segments) and every output written into ``out``
    (the run's staging folder): the segment and tree tables and the station's scores."""
    spec = main.spec
    with timer("survey"):
        found = open_crowns(video, spec, det, cfg, given=crowns, frame_wh=(info.width, info.height),
                            tick=lambda k: progress and progress(ProgressUpdate("crown map", k, total)))
    seg_rows, tree_rows, first_frame = _read_segments(video, out, main=main, moving=moving, det=det, cfg=cfg,
                                                      crowns=found, annotate=annotate, start=start, total=total,
                                                      frame_wh=(info.width, info.height), timer=timer,
                                                      progress=progress)
    segments = pd.DataFrame(seg_rows)
    trees = pd.DataFrame(tree_rows, columns=list(TREE_COLUMNS))
    metrics = None
    columns = ["t_start_utc", "t_end_utc", "wind_kmh", "lo_kmh", "hi_kmh", "n_trees", "reason"]
    if start is None:  # no UTC times: the seconds from the first frame place each segment
        columns.insert(2, "t_start_s")
    if station is not None:
        segments, metrics = _with_station(segments, station, start, spec.clip_s)
        columns.append("station_wind_kmh")
    write_text_atomic(out / "segments.csv", segments[columns].to_csv(index=False, lineterminator="\n"))
    write_text_atomic(out / "trees.csv", trees.to_csv(index=False, lineterminator="\n"))
    crown_doc = _crown_doc(video, found, spec.clip_s, (info.width, info.height))
    write_json_atomic(out / "crowns.json", crown_doc)
    meta = _meta(video, main, moving, detector, cfg, spec, trees, crown_doc, segments, start)
    by_segment: dict[int, list[dict]] = {}
    for t in tree_rows:
        by_segment.setdefault(t["segment"], []).append(t)
    write_json_atomic(out / "segments.json", json_safe({
        **meta, "metrics": metrics,
        "segments": [{**r, "trees": by_segment.get(r["segment"], [])} for r in segments.to_dict("records")]}))
    with timer("write"):
        survey = found.survey
        frame = survey.first_frames[crown_doc["window"]] if survey is not None and survey.first_frames else \
            first_frame
        _report(out, meta, segments, trees, metrics, crown_doc, frame)
    return segments, trees, metrics


def _read_segments(video: Path, out: Path, *, main: MotionModel, moving: MotionModel | None, det,
                   cfg: EstimateConfig, crowns: Crowns, annotate: bool, start, total: int | None,
                   frame_wh: tuple[int, int], timer: StageTimer,
                   progress: Progress | None) -> tuple[list[dict], list[dict], np.ndarray | None]:
    """The second pass (:func:`~windcam.estimate.pipeline.iter_estimates`): rows of
    ``segments.csv`` and ``trees.csv``, the preview, and the first frame."""
    spec = main.spec
    writer = None
    if annotate:
        writer = PreviewWriter(out / "annotated.mp4", frame_wh=frame_wh, fps=spec.sample_hz,
                               threads=cfg.threads)
    seg_rows: list[dict] = []
    tree_rows: list[dict] = []
    first_frame = None
    try:
        for seg, ests in iter_estimates(video, det, {"main": main}, cfg, crowns=crowns,
                                        moving={"main": moving} if moving is not None else None, timer=timer):
            est = ests["main"]
            if first_frame is None:
                first_frame = seg.bgr[0]
            row, trees = _rows(est, start, seg.first_pts_s)
            seg_rows.append(row)
            tree_rows.extend(trees)
            if writer is not None:
                with timer("write"):  # waits only while the preview thread is two segments behind
                    writer.put(seg, est)
            if progress is not None:
                progress(ProgressUpdate("overall", len(seg_rows), total))
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    if not seg_rows:
        if writer is not None:
            writer.abort()
        raise VideoError(f"{video} holds no complete {spec.clip_s} s segment")
    if writer is not None:
        with timer("write"):
            writer.close()
    return seg_rows + _missing_rows(video, seg_rows, total, spec.clip_s, start), tree_rows, first_frame


def _missing_rows(video: Path, seg_rows: list[dict], total: int | None, clip_s: float, start) -> list[dict]:
    """Rows for the segments the container promises (``total``, from its duration) that the
    stream never delivered — a truncated or damaged file — each with that reason, and a
    warning; none when the video held all of them."""
    if total is None or len(seg_rows) >= total:
        return []
    ends_s = seg_rows[-1]["t_start_s"] + clip_s
    logger.warning("%s: the video ends after %.1f s, but its container promises %d segments of %g s: %d were never "
                   "decoded (a truncated or damaged file?)", video, ends_s, total, clip_s, total - len(seg_rows))
    reason = f"not in the file: the video ends after {ends_s:.1f} s (truncated or damaged)"
    rows = []
    for k in range(len(seg_rows), total):
        a = seg_rows[-1]["t_start_s"] + (k - len(seg_rows) + 1) * clip_s
        when = start + pd.to_timedelta([a, a + clip_s], unit="s") if start is not None else None
        rows.append({"segment": seg_rows[-1]["segment"] + k - len(seg_rows) + 1,
                     "t_start_utc": iso_utc_array(when)[0] if when is not None else "",
                     "t_end_utc": iso_utc_array(when)[1] if when is not None else "", "t_start_s": round(a, 4),
                     "wind_kmh": np.nan, "lo_kmh": np.nan, "hi_kmh": np.nan, "n_trees": 0, "reason": reason})
    return rows


def _crown_doc(video: Path, crowns: Crowns, clip_s: float, frame_wh: tuple[int, int]) -> dict:
    """``crowns.json``: the crowns read (given, or the first still window's map) and every
    window's map; ``route`` says how crowns were found (given, map, sort)."""
    maps, route = crowns.maps, crowns.route
    shown = next((k for k, m in enumerate(maps) if m.still and len(m)), 0)
    return {"video": str(video), "frame_wh": list(frame_wh), "route": route, "window": shown,
            "crowns": [c.to_dict() for c in maps[shown].crowns] if maps else [],
            "windows": [m.to_dict(clip_s) for m in maps]}


def _meta(video: Path, main: MotionModel, moving: MotionModel | None, detector: str | Path, cfg: EstimateConfig,
          spec, trees: pd.DataFrame, crown_doc: dict, segments: pd.DataFrame, start: pd.Timestamp | None) -> dict:
    from windcam.models.shipped import is_shipped, lower_bound_kmh

    moving_path = moving.path if moving is not None else None
    from windcam.models.checkpoint import header_digest

    cal = main.calibration
    meta = {"video": str(video), "model": str(main.path), "model_id": header_digest(main.net.header),
            "calibration": cal and {"fit_days": len(cal.info.get("fit_days", [])),
                                    "first_day": (cal.info.get("fit_days") or [None])[0],
                                    "last_day": (cal.info.get("fit_days") or [None])[-1],
                                    "path": cal.info.get("path"), "kind": cal.kind},
            "moving_model": moving_path and str(moving_path),
            "detector": str(detector), "fusion": cfg.fusion,
            "interval_calibrated": main.interval_q is not None and cfg.fusion != "max",
            "interval": main.net.header.get("interval"),
            "c_min": cfg.c_min, "keep_share": cfg.keep_share, "clip_s": spec.clip_s, "n_frames": spec.n_frames,
            "crowns_route": crown_doc["route"], "crowns": len(crown_doc["crowns"]),
            "crown_min_share": cfg.crowns.min_share, "crown_window_s": cfg.crowns.window_s,
            "moving_share": moving_share(trees),
            "clipped_trees": int((trees["clipped"] & trees["used"]).sum()) if len(trees) else 0,
            "shipped_model": is_shipped(main.path), "lower_bound_kmh": lower_bound_kmh(main.path, main.net.header),
            "trained_to_kmh": main.net.header.get("label_max_kmh"),
            "start_utc": iso_utc(start) if start is not None else None}
    bound = meta["lower_bound_kmh"]
    wind = segments["wind_kmh"].to_numpy(float) if len(segments) else np.zeros(0)
    meta["segments_above_lower_bound"] = int(np.sum(wind > bound)) if bound is not None else 0
    if meta["segments_above_lower_bound"]:
        logger.warning("%s: %d segment(s) read above %.0f km/h, the strongest wind its motion model can read "
                       "(docs/notes/storms.md), so read these as 'at least'", video,
                       meta["segments_above_lower_bound"], bound)
    if meta["moving_share"] > 0 and meta["shipped_model"] and moving_path is None:
        logger.warning("%s: %.0f%% of the trees read were seen from a moving camera; the shipped motion model "
                       "reads those far too high; --moving-model default-moving reads them (docs/results.md, "
                       "'The vehicle')", video,
                       100 * meta["moving_share"])
    if meta["clipped_trees"]:
        logger.warning("%s: %d fused tree reading(s) below 0 km/h read as 0 (calm below the model's calmest "
                       "training clips; trees.csv: clipped)", video, meta["clipped_trees"])
    return meta


def estimate_videos(videos: list[str | Path], out: str | Path, *, workers: int | None = None,
                    scheduler: str | None = None, progress: Progress | None = None,
                    **kwargs: Any) -> list[EstimateResult]:
    """:func:`estimate_video` on each video: one video writes into ``out``, several into
    ``out/<video stem>``; with ``workers`` (a local Dask cluster) or ``scheduler`` (an
    address) one task per video.

    Parameters
    ----------
    videos : list of str or Path
        The video files (distinct file names).
    out : str or Path
        The output folder.
    workers : int, optional
        Run on a local Dask cluster of this many workers.
    scheduler : str, optional
        Run on the Dask scheduler at this address.
    progress : Progress, optional
        Gets each finished video (and, in this process, each segment).
    **kwargs
        :func:`estimate_video`'s keyword arguments.

    Returns
    -------
    list of EstimateResult
        In the order of ``videos``.
    """
    from windcam._dask import dask_client
    from windcam.errors import WindcamError
    from windcam.io import check_out_folder

    out = check_out_folder(out)
    paths = [Path(v) for v in videos]
    targets = [out] if len(paths) == 1 else [out / p.stem for p in paths]
    if len({t.name for t in targets}) < len(targets):
        raise VideoError(f"several videos share a file name ({', '.join(sorted(p.name for p in paths))}); "
                         "each needs its own output folder: run them separately")
    with dask_client(workers, scheduler, error=WindcamError, what="estimate", tasks=len(paths)) as client:
        if client is None:
            return [estimate_video(p, t, progress=progress, **kwargs) for p, t in zip(paths, targets, strict=True)]
        from dask.distributed import as_completed

        futures = [client.submit(estimate_video, str(p), str(t), pure=False, **kwargs)  # type: ignore[attr-defined]
                   for p, t in zip(paths, targets, strict=True)]
        for done, fut in enumerate(as_completed(futures), 1):
            fut.result()  # a failed video raises here, as soon as it fails
            if progress is not None:
                progress(ProgressUpdate("videos", done, len(futures)))
        return [f.result() for f in futures]


def moving_share(trees: pd.DataFrame) -> float:
    """Share of the trees read whose window followed a moving camera.

    Parameters
    ----------
    trees : DataFrame
        ``trees.csv``'s rows (its ``camera`` column).

    Returns
    -------
    float
        In [0, 1]; 0 for no tree.
    """
    return float((trees["camera"] == "moving").mean()) if len(trees) else 0.0


def _check_station(video: Path, station: list[str], start: pd.Timestamp | None, duration_s: float,
                   lst_offset_h: float | None) -> WindSeries:
    """The station files read, once their winds are found to overlap the video's span (or one
    clear error)."""
    from windcam.errors import StationDataError
    from windcam.timeutil import iso_utc
    from windcam.weather.readers import read_station_files

    if start is None:
        raise VideoError(f"{video}: labels from a station need the video's start time (start_utc, or a dated "
                         "file name)", settings=("start_utc",))
    series = read_station_files(station, lst_offset_h=lst_offset_h)
    valid = series.time_utc[~np.isnan(series.wind_kmh)]
    end = start + pd.Timedelta(seconds=duration_s if math.isfinite(duration_s) else 0.0)
    if len(valid) == 0 or valid[-1] < start - pd.Timedelta(hours=1) or valid[0] > end + pd.Timedelta(hours=1):
        span = f"{iso_utc(valid[0])} to {iso_utc(valid[-1])}" if len(valid) else "no wind at all"
        raise StationDataError(f"the station files ({', '.join(map(str, station))}) hold {span}; {video} runs "
                               f"{iso_utc(start)} to {iso_utc(end)}")
    return series


def _with_station(segments: pd.DataFrame, series: WindSeries, start: pd.Timestamp | None,
                  clip_s: float) -> tuple[pd.DataFrame, dict]:
    """Station labels at each segment's middle, and the fused estimates scored against them."""
    from windcam.clips.labels import BINS_KMH
    from windcam.evaluate.station import score_against_station

    score = score_against_station(start, segments["t_start_s"].to_numpy() + clip_s / 2,
                                  segments["wind_kmh"].to_numpy(), series, lst_offset_h=None,
                                  bins_kmh=BINS_KMH, span="any segment with an estimate")
    segments = segments.assign(station_wind_kmh=np.round(score.label_kmh, 3))
    return segments, {"segments": int(score.ok.sum()), "resampling": score.resampling,
                      "regression": score.regression,
                      "baseline_note": "baseline = the station's own mean over these segments"}


def _report(out: Path, meta: dict, segments: pd.DataFrame, trees: pd.DataFrame, metrics: dict | None,
            crown_doc: dict, frame: np.ndarray | None) -> None:
    from windcam.estimate.report import draw_crown_map, interval_label, plot_series, render_estimate_report
    from windcam.evaluate.plots import plot_scatter

    figures = [plot_series(segments.assign(clip_s=meta["clip_s"]), trees, out / "series.png",
                           title=f"{Path(meta['video']).name}: fused wind per segment", interval=interval_label(meta))]
    if frame is not None and crown_doc["crowns"]:
        figures.insert(0, draw_crown_map(frame, crown_doc["crowns"], out / "crowns.png",
                                                  c_min=meta["c_min"]))
    if metrics is not None:
        ok = np.isfinite(segments["station_wind_kmh"]) & np.isfinite(segments["wind_kmh"])
        figures.append(plot_scatter(segments.loc[ok, "station_wind_kmh"].to_numpy(),
                                    segments.loc[ok, "wind_kmh"].to_numpy(), out / "scatter.png",
                                    title="fused estimate vs station"))
    write_text_atomic(out / "report.html", render_estimate_report(meta, segments, figures, metrics))
