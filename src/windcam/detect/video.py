"""Detection at the edges: frames for annotation out of videos, and a detector run over a
video (MOT-format detections plus an annotated MP4)."""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from windcam.detect.detections import Detections
from windcam.detect.draw import draw_detections
from windcam.errors import VideoError
from windcam.io import write_json_atomic, write_text_atomic
from windcam.progress import Progress, ProgressUpdate
from windcam.video.reader import iter_frames, probe

logger = logging.getLogger(__name__)

__all__ = ["DetectionRun", "detect_video", "frame_name", "mot_lines", "sample_frames", "sample_times"]


def frame_name(time_utc: pd.Timestamp, video: Path) -> str:
    """``20240315T110138.250Z_cam1``: the frame's UTC time, then its video's name.

    Parameters
    ----------
    time_utc : pandas.Timestamp
        The frame's time, UTC (its clock fields are written as they are); milliseconds are
        truncated.
    video : Path
        The source video; its stem ends the name.

    Returns
    -------
    str
        ``YYYYMMDDTHHMMSS.mmmZ_<video stem>``, without suffix.
    """
    return f"{time_utc.strftime('%Y%m%dT%H%M%S')}.{time_utc.microsecond // 1000:03d}Z_{video.stem}"


def sample_times(durations_s: list[float], *, every_s: float, max_frames: int | None) -> list[list[float]]:
    """Per video, the offsets (s) of the frames to take.

    Every ``every_s`` seconds from the first frame; then, if that is more than ``max_frames``
    in all, that many spread evenly over all of them (so every video contributes in
    proportion to its length).

    Parameters
    ----------
    durations_s : list of float
        Per video, the time of its last frame after its first, s.
    every_s : float
        Spacing of the offsets, s (> 0).
    max_frames : int or None
        Most frames over all videos; None: no limit.

    Returns
    -------
    list of list of float
        Per video (in order), increasing offsets from its first frame, s; a list may be empty.
    """
    per_video = [list(np.arange(0.0, max(d, 0.0) + 1e-9, every_s)) for d in durations_s]
    flat = [(i, t) for i, ts in enumerate(per_video) for t in ts]
    if max_frames is not None and len(flat) > max_frames:
        pick = np.unique(np.linspace(0, len(flat) - 1, max_frames).round().astype(int))
        flat = [flat[k] for k in pick]
        per_video = [[t for j, t in flat if j == i] for i in range(len(durations_s))]
    return per_video


def sample_frames(videos: list[Path], out: Path, *, starts_utc: list[pd.Timestamp], every_s: float = 5.0,
                  max_frames: int | None = None, size: tuple[int, int] | None = None,
                  progress: Progress | None = None) -> list[Path]:
    """Write frames for annotation.

    Each frame is a JPEG (quality 95) named by its UTC time (:func:`frame_name`), bicubic
    resized to ``size`` = (width, height), with a JSON sidecar (``time_utc``, ``video``,
    ``pts_s``). The frames are the ones nearest the offsets of :func:`sample_times`. Returns
    the JPEG paths.

    Parameters
    ----------
    videos : list of Path
        The source videos.
    out : Path
        Output folder (created if need be).
    starts_utc : list of pandas.Timestamp
        Per video, the UTC time of its first frame.
    every_s : float, optional
        One frame every this many seconds of each video. Default 5.
    max_frames : int, optional
        Most frames in all, spread over every video in proportion to its length. Default: no
        limit.
    size : (int, int), optional
        Output width and height, px. Default: each frame's own size.
    progress : Progress, optional
        Called after each frame written, with the count and the total planned.

    Returns
    -------
    list of Path
        The JPEG files written, video by video.

    Raises
    ------
    VideoError
        A video cannot be probed or decoded, or a frame cannot be encoded.
    """
    out.mkdir(parents=True, exist_ok=True)
    infos = [probe(v) for v in videos]
    # the last frame starts one frame interval before the container's duration
    lengths = [max(i.duration_s - 1 / i.fps, 0.0) if np.isfinite(i.duration_s) and i.fps > 0 else 0.0
               for i in infos]
    plan = sample_times(lengths, every_s=every_s, max_frames=max_frames)
    written: list[Path] = []
    total = sum(len(p) for p in plan)
    for video, info, start, wanted in zip(videos, infos, starts_utc, plan, strict=True):
        if not wanted:
            continue
        queue = list(wanted)
        half_frame = 0.5 / info.fps if info.fps > 0 else 0.0
        first_pts = None
        for pts, frame in iter_frames(video):
            first_pts = pts if first_pts is None else first_pts
            t = pts - first_pts  # from the first frame, as the wanted times are
            if not queue:
                break
            if t + half_frame < queue[0]:  # the frame nearest each wanted time
                continue
            queue.pop(0)
            img: np.ndarray = frame.to_ndarray(format="bgr24")
            if size is not None and (img.shape[1], img.shape[0]) != size:
                img = cv2.resize(img, size, interpolation=cv2.INTER_CUBIC)
            when = start + pd.Timedelta(seconds=float(t))
            stem = frame_name(when, video)
            path = out / f"{stem}.jpg"
            ok, data = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, 95])
            if not ok:
                raise VideoError(f"{video}: frame at {t:.3f} s could not be encoded")
            tmp = path.with_name(f".{path.name}.tmp")
            tmp.write_bytes(data.tobytes())
            tmp.replace(path)
            write_json_atomic(out / f"{stem}.json", {"time_utc": when.isoformat().replace("+00:00", "Z"),
                                                     "video": str(video), "pts_s": round(float(t), 6)})
            written.append(path)
            if progress:
                progress(ProgressUpdate("overall", len(written), total))
    return written


def mot_lines(frame_index: int, dets: Detections) -> list[str]:
    """MOT-challenge rows ``frame,id,x,y,w,h,conf,-1,-1,-1`` of one frame's detections.

    Frames count from 1; the id is −1 before tracking (:func:`windcam.track.mot.format_rows`).

    Parameters
    ----------
    frame_index : int
        The frame's number, from 1.
    dets : Detections
        The frame's boxes, px.

    Returns
    -------
    list of str
        One row per box (no newline): box ``x, y, w, h`` in px with two decimals, confidence
        with four.
    """
    from windcam.track.mot import format_rows

    ids = dets.track_id if dets.track_id is not None else np.full(len(dets), -1)
    return format_rows(frame_index, dets.xyxy, ids, dets.confidence)


@dataclass(frozen=True)
class DetectionRun:
    """What :func:`detect_video` wrote and found."""

    detections_txt: Path
    annotated_mp4: Path | None
    frames: int
    frames_with_detections: int
    boxes: int


def detect_video(detector, video: Path, out: Path, *, every: int = 1, annotate: bool = True,
                 batch: int, progress: Progress | None = None) -> DetectionRun:
    """Run ``detector`` on every ``every``-th frame of ``video``; write ``detections.txt``
    (MOT format, frame numbers counting decoded frames from 1) and ``annotated.mp4``.

    ``summary.json`` (the counts and the detector's name) is written too.

    Parameters
    ----------
    detector : Detector
        Anything with ``detect(frames) -> list[Detections]`` (:func:`~windcam.detect.open_detector`).
    video : Path
        The video file.
    out : Path
        Output folder (checked before any work, then created).
    every : int, optional
        Take frames 1, 1 + every, 1 + 2·every, … Default 1: every frame.
    annotate : bool, optional
        Also write ``annotated.mp4``: the frames taken with their boxes drawn
        (:func:`~windcam.detect.draw.draw_detections`), at ``fps / every``, cut to an even width
        and height. Default True.
    batch : int
        Frames per ``detector.detect`` call (:class:`~windcam.detect.config.DetectConfig`'s ``batch``).
    progress : Progress, optional
        Called after each full batch with the frames decoded so far and the video's frame
        count (None when unknown).

    Returns
    -------
    DetectionRun
        The files written (``annotated_mp4`` None without ``annotate``), the frames taken,
        those with at least one box, and the boxes.

    Raises
    ------
    VideoError
        The video cannot be probed or decoded.
    ConfigError
        ``out`` is a file or cannot be written.
    """
    from windcam.io import check_out_folder
    from windcam.video.writer import VideoWriter

    check_out_folder(out)
    info = probe(video)
    out.mkdir(parents=True, exist_ok=True)
    lines: list[str] = []
    n = with_boxes = boxes = 0
    writer = None
    if annotate:
        w, h = info.width - info.width % 2, info.height - info.height % 2
        writer = VideoWriter(out / "annotated.mp4", width=w, height=h, fps=info.fps / every)
    pending: list[tuple[int, np.ndarray]] = []

    def flush() -> None:
        nonlocal with_boxes, boxes
        found = detector.detect([f for _, f in pending])
        for (k, frame), dets in zip(pending, found, strict=True):
            lines.extend(mot_lines(k, dets))
            with_boxes += bool(len(dets))
            boxes += len(dets)
            if writer is not None:
                rgb = draw_detections(frame, dets)[: writer.height, : writer.width, ::-1]
                writer.write(np.ascontiguousarray(rgb))
        pending.clear()

    try:
        for k, (_, frame) in enumerate(iter_frames(video, prefetch=4), 1):
            if (k - 1) % every:
                continue
            pending.append((k, frame.to_ndarray(format="bgr24")))
            n += 1
            if len(pending) >= batch:
                flush()
                if progress:
                    progress(ProgressUpdate("overall", k, info.frames or None))
        if pending:
            flush()
        if progress:  # the last, partial batch too: the bar ends full
            progress(ProgressUpdate("overall", info.frames or n * every, info.frames or None))
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
    mp4 = writer.close() if writer is not None else None
    txt = write_text_atomic(out / "detections.txt", "\n".join(lines) + ("\n" if lines else ""))
    summary = {"video": str(video), "frames": n, "frames_with_detections": with_boxes, "boxes": boxes,
               "detector": getattr(detector, "name", type(detector).__name__)}
    write_json_atomic(out / "summary.json", summary)
    logger.info("%s", json.dumps(summary))
    return DetectionRun(txt, mp4, n, with_boxes, boxes)
