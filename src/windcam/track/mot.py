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
    """The rows of a MOT file that hold a box.

    A row whose box is not finite or has no area (``w`` or ``h`` ≤ 0, NaN) or whose
    confidence is not finite is left out, and the count is logged as a warning naming the
    file: a tracker fed such boxes would write NaN or negative tracks.

    Parameters
    ----------
    path : str or Path
        A MOT-challenge text file: comma-separated ``frame,id,x,y,w,h,conf,…``.

    Returns
    -------
    ndarray, shape (n, k), float64, k ≥ 7
        The rows kept, in file order: ``frame`` (from 1), ``id``, box ``x, y, w, h`` (px),
        ``conf`` and any further columns; an empty file gives shape (0, 10).

    Raises
    ------
    TrackError
        The file is missing, not numeric CSV, has fewer than 7 columns, or a frame number is
        not a whole number from 1.
    """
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
    """``(frame, xyxy, conf)`` for every frame from 1 to the last, empty where the file has no row.

    Parameters
    ----------
    rows : ndarray, shape (n, k), k ≥ 7
        :func:`read_mot`'s rows.
    last_frame : int, optional
        Go on to this frame even past the last row (e.g. the video's frame count). Default:
        stop at the last row's frame.

    Yields
    ------
    frame : int
        The frame number: 1, 2, …
    xyxy : ndarray, shape (m, 4), float64
        The frame's boxes ``x1, y1, x2, y2``, px; (0, 4) where it has no row.
    conf : ndarray, shape (m,), float64
        Their confidences.
    """
    frames = rows[:, 0].astype(int)
    last = int(frames.max()) if len(frames) else 0
    for f in range(1, max(last, last_frame or 0) + 1):
        sel = rows[frames == f]
        xyxy = sel[:, 2:6].copy()
        xyxy[:, 2:] += xyxy[:, :2]
        yield f, xyxy, sel[:, 6]


def format_rows(frame: int, xyxy: np.ndarray, ids: np.ndarray, confidence: np.ndarray | None = None) -> list[str]:
    """MOT rows of one frame, the one writer of the format.

    Boxes are written ``%.2f``; each box's ``confidence`` (``%.4f``), or 1 as the reference
    SORT prints its tracks.

    Parameters
    ----------
    frame : int
        The frame number, from 1.
    xyxy : ndarray, shape (n, 4)
        Boxes ``x1, y1, x2, y2``, px (written as ``x, y, w, h``).
    ids : ndarray, shape (n,), int
        Track ids; −1 before tracking.
    confidence : ndarray, shape (n,), optional
        Per box; None writes 1 for every box.

    Returns
    -------
    list of str
        One ``frame,id,x,y,w,h,conf,-1,-1,-1`` row per box, without newline.
    """
    conf = [None] * len(ids) if confidence is None else confidence
    return [f"{frame},{int(i)},{x1:.2f},{y1:.2f},{x2 - x1:.2f},{y2 - y1:.2f},{1 if c is None else f'{c:.4f}'},-1,-1,-1"
            for (x1, y1, x2, y2), i, c in zip(xyxy, ids, conf, strict=True)]
