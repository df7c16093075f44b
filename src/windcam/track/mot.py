"""MOT-challenge text files: ``frame,id,x,y,w,h,conf,-1,-1,-1`` (frames from 1, pixels)."""

from __future__ import annotations

import logging
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from windcam.errors import TrackError

__all__ = ["format_rows", "iter_frames", "read_mot"]

logger = logging.getLogger(__name__)


def read_mot(path: str | Path) -> np.ndarray:
    """The rows of a MOT file as float64 (n, ≥7) that hold a box; an empty file gives (0, 10).

    A row whose box is not finite or has no area (``w`` or ``h`` ≤ 0, NaN) or whose
    confidence is not finite is left out, and the count is logged as a warning naming the
    file: a tracker fed such boxes would write NaN or negative tracks."""
    path = Path(path)
    if not path.is_file():
        raise TrackError(f"detections file {path} does not exist")
    try:
        rows = np.loadtxt(path, delimiter=",", ndmin=2, dtype=np.float64)
    except ValueError as exc:
        raise TrackError(f"{path}: expected MOT rows 'frame,id,x,y,w,h,conf,...' ({exc})") from None
    if rows.size == 0:
        return np.zeros((0, 10))
    if rows.shape[1] < 7:
        raise TrackError(f"{path}: expected at least 7 columns (frame,id,x,y,w,h,conf), got {rows.shape[1]}")
    if np.any(rows[:, 0] < 1) or np.any(rows[:, 0] != np.round(rows[:, 0])):
        raise TrackError(f"{path}: frame numbers must be whole numbers from 1")
    box = rows[:, 2:7]
    ok = np.isfinite(box).all(axis=1) & (rows[:, 4] > 0) & (rows[:, 5] > 0)
    if not ok.all():
        first = int(np.flatnonzero(~ok)[0])
        logger.warning("%s: %d of %d rows left out: a box needs finite x, y, confidence and a width and height "
                       "above 0 (first: row %d, w %g, h %g)", path, int((~ok).sum()), len(rows), first + 1,
                       rows[first, 4], rows[first, 5])
    return rows[ok]


def iter_frames(rows: np.ndarray, last_frame: int | None = None) -> Iterator[tuple[int, np.ndarray, np.ndarray]]:
    """``(frame, xyxy (n, 4), conf (n,))`` for every frame from 1 to the last, empty where
    the file has no row."""
    frames = rows[:, 0].astype(int)
    last = int(frames.max()) if len(frames) else 0
    for f in range(1, max(last, last_frame or 0) + 1):
        sel = rows[frames == f]
        xyxy = sel[:, 2:6].copy()
        xyxy[:, 2:] += xyxy[:, :2]
        yield f, xyxy, sel[:, 6]


def format_rows(frame: int, xyxy: np.ndarray, ids: np.ndarray, confidence: np.ndarray | None = None) -> list[str]:
    """MOT rows of one frame, the one writer of the format: boxes ``%.2f``; each box's
    ``confidence`` (``%.4f``), or 1 as the reference SORT prints its tracks."""
    conf = [None] * len(ids) if confidence is None else confidence
    return [f"{frame},{int(i)},{x1:.2f},{y1:.2f},{x2 - x1:.2f},{y2 - y1:.2f},{1 if c is None else f'{c:.4f}'},-1,-1,-1"
            for (x1, y1, x2, y2), i, c in zip(xyxy, ids, conf, strict=True)]
