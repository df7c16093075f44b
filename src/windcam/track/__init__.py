"""Tracking crowns across frames with SORT (seed §4.3.4; Bewley et al. 2016)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from windcam.track.sort import KalmanBoxTrack, Sort, associate

if TYPE_CHECKING:
    from windcam.track.config import SortConfig

__all__ = ["KalmanBoxTrack", "Sort", "associate", "track_file"]


def track_file(det_txt: str | Path, out: str | Path, *, cfg: SortConfig | None = None) -> int:
    """Run SORT over a MOT detections file; write the tracks as MOT text.

    Every frame from 1 to the last row's advances the tracker, those without a row too. The
    rows written are the reported tracks' posterior boxes with their ids, confidence 1 (as
    the reference SORT prints its tracks). Returns the rows written.

    Parameters
    ----------
    det_txt : str or Path
        MOT detections (:func:`~windcam.track.mot.read_mot`), e.g. the ``detections.txt`` of
        :func:`~windcam.detect.video.detect_video`.
    out : str or Path
        The tracks file, written atomically.
    cfg : SortConfig, optional
        ``max_age``, ``min_hits`` and ``iou_threshold``. Default:
        :class:`~windcam.track.config.SortConfig`'s, Bewley et al.'s defaults.

    Returns
    -------
    int
        The number of rows written.

    Raises
    ------
    TrackError
        The detections file is missing or malformed.
    ConfigError
        ``out`` is a folder or cannot be written.
    """
    from windcam.io import check_out_file, write_text_atomic
    from windcam.track.config import SortConfig
    from windcam.track.mot import format_rows, iter_frames, read_mot

    out = check_out_file(out, what="tracks")
    cfg = cfg or SortConfig()
    tracker = Sort(max_age=cfg.max_age, min_hits=cfg.min_hits, iou_threshold=cfg.iou_threshold)
    lines: list[str] = []
    for frame, xyxy, conf in iter_frames(read_mot(det_txt)):
        boxes, ids, _ = tracker.step(xyxy, conf)
        lines.extend(format_rows(frame, boxes, ids))
    write_text_atomic(out, "\n".join(lines) + ("\n" if lines else ""))
    return len(lines)
