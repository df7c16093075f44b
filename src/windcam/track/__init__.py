"""Tracking crowns across frames with SORT (seed §4.3.4; Bewley et al. 2016)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from windcam.track.sort import KalmanBoxTrack, Sort, associate

if TYPE_CHECKING:
    from windcam.track.config import SortConfig

__all__ = ["KalmanBoxTrack", "Sort", "associate", "track_file"]


def track_file(det_txt: str | Path, out: str | Path, *, cfg: SortConfig | None = None) -> int:
    """Run SORT (``cfg``: :class:`~windcam.estimate.config.SortConfig`, Bewley et al.'s
    defaults) over a MOT detections file; write the tracks as MOT text. Returns the rows written."""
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
