"""Draw detections on frames: green boxes with their confidence (seed Fig. 5.7)."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from windcam.detect.detections import Detections

__all__ = ["GREEN_BGR", "draw_detections", "text_size"]

GREEN_BGR = (60, 220, 60)


def text_size(frame_h: int) -> tuple[int, float]:
    """Line width and font scale for drawing on a frame, growing with its height (the same
    on ``detector run``'s and ``estimate``'s annotated videos).

    Parameters
    ----------
    frame_h : int
        The frame's height, px.

    Returns
    -------
    thickness : int
        Line width, px (≥ 1).
    font_scale : float
        OpenCV's Hershey font scale (≥ 0.35, legible on a 120-row frame).
    """
    return max(1, round(frame_h / 360)), max(0.35, frame_h / 1080 * 0.8)


def draw_detections(frame: np.ndarray, dets: Detections, *, labels: Sequence[str] | None = None,
                    colour: tuple[int, int, int] = GREEN_BGR) -> np.ndarray:
    """A copy of ``frame`` with each box and its label.

    Line width and font size follow the frame's height; each label is written in black on a
    filled box of ``colour`` at the box's top-left corner, kept inside the frame.

    Parameters
    ----------
    frame : ndarray, shape (H, W, 3), uint8
        A BGR frame (left unchanged).
    dets : Detections
        Boxes in the frame's pixels.
    labels : sequence of str, optional
        One label per box. Default: the confidence (two decimals), after ``#id`` when the
        boxes carry track ids.
    colour : (int, int, int), optional
        Box colour, BGR. Default :data:`GREEN_BGR`.

    Returns
    -------
    ndarray, shape (H, W, 3), uint8
        The annotated copy, BGR.
    """
    out = frame.copy()
    thick, scale = text_size(frame.shape[0])
    for i, (x1, y1, x2, y2) in enumerate(np.round(dets.xyxy).astype(int)):
        cv2.rectangle(out, (x1, y1), (x2, y2), colour, thick)
        if labels is not None:
            text = labels[i]
        else:
            text = f"{dets.confidence[i]:.2f}"
            if dets.track_id is not None:
                text = f"#{dets.track_id[i]} {text}"
        (tw, th), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, thick)
        ty = max(y1, th + base + 2)
        cv2.rectangle(out, (x1, ty - th - base - 2), (x1 + tw + 4, ty), colour, -1)
        cv2.putText(out, text, (x1 + 2, ty - base), cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), thick, cv2.LINE_AA)
    return out
