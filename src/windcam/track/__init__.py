"""Tracking crowns across frames with SORT (seed §4.3.4; Bewley et al. 2016)."""

from __future__ import annotations

from pathlib import Path

from windcam.track.sort import KalmanBoxTrack, Sort, associate

__all__ = ["KalmanBoxTrack", "Sort", "associate", "track_file"]


def track_file(det_txt: str | Path, out: str | Path, *, max_age: int = 1, min_hits: int = 3,
               iou_threshold: float = 0.3) -> int:
    """Run SORT over a MOT detections file; write the tracks as MOT text. Returns the rows written."""
    from windcam._io import write_text_atomic
    from windcam.track.mot import format_rows, iter_frames, read_mot

    tracker = Sort(max_age=max_age, min_hits=min_hits, iou_threshold=iou_threshold)
    lines: list[str] = []
    for frame, xyxy, conf in iter_frames(read_mot(det_txt)):
        boxes, ids, _ = tracker.step(xyxy, conf)
        lines.extend(format_rows(frame, boxes, ids))
    write_text_atomic(out, "\n".join(lines) + ("\n" if lines else ""))
    return len(lines)
