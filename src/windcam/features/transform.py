"""Crop and resize: the fixed crop box of the seed (§4.2.2) and the 224×224 greyscale frame."""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["crop_box", "padded_boxes", "preprocess", "warp_crop"]


def crop_box(frame_w: int, frame_h: int, *, crop_xyxy: tuple[int, int, int, int] | None = None,
             size: tuple[int, int] = (1280, 720)) -> tuple[int, int, int, int]:
    """The crop box in source pixels.

    Parameters
    ----------
    frame_w, frame_h : int
        Source frame size, pixels.
    crop_xyxy : (x1, y1, x2, y2), optional
        An explicit box; it must lie inside the frame (it is never clamped silently).
    size : (width, height)
        Size of the default centred box (1280×720, as in the seed); a frame smaller than
        that is used whole.

    Returns
    -------
    (x1, y1, x2, y2) : ints with 0 ≤ x1 < x2 ≤ frame_w, 0 ≤ y1 < y2 ≤ frame_h

    Raises
    ------
    ValueError
        The explicit box is not inside the frame.
    """
    if crop_xyxy is None:
        w, h = min(size[0], frame_w), min(size[1], frame_h)
        x1, y1 = (frame_w - w) // 2, (frame_h - h) // 2
        return x1, y1, x1 + w, y1 + h
    x1, y1, x2, y2 = (int(v) for v in crop_xyxy)
    if not (0 <= x1 < x2 <= frame_w and 0 <= y1 < y2 <= frame_h):
        raise ValueError(f"crop_xyxy {[x1, y1, x2, y2]} is not inside the {frame_w}x{frame_h} frame "
                         f"(need 0 <= x1 < x2 <= {frame_w}, 0 <= y1 < y2 <= {frame_h})")
    return x1, y1, x2, y2


def preprocess(grey: np.ndarray, box: tuple[int, int, int, int], out_size: int = 224) -> np.ndarray:
    """Crop ``grey`` (h, w) uint8 to ``box`` and resize bilinearly to (out_size, out_size) uint8."""
    x1, y1, x2, y2 = box
    return cv2.resize(grey[y1:y2, x1:x2], (out_size, out_size), interpolation=cv2.INTER_LINEAR)


def padded_boxes(centre: np.ndarray, size: np.ndarray, margin: float, frame_wh: tuple[int, int]) -> np.ndarray:
    """Integer boxes (n, 4) around ``centre`` (n, 2) of ``size`` (n, 2) px, padded by
    ``margin`` of the size on each side, clipped to the frame (at least 2 px each way)."""
    c = np.asarray(centre, np.float64).reshape(-1, 2)
    half = np.asarray(size, np.float64).reshape(-1, 2) * (0.5 + margin)
    w, h = frame_wh
    x1 = np.clip(np.floor(c[:, 0] - half[:, 0]), 0, w - 2)
    y1 = np.clip(np.floor(c[:, 1] - half[:, 1]), 0, h - 2)
    x2 = np.clip(np.ceil(c[:, 0] + half[:, 0]), x1 + 2, w)
    y2 = np.clip(np.ceil(c[:, 1] + half[:, 1]), y1 + 2, h)
    return np.stack([x1, y1, x2, y2], axis=1).astype(int)


def warp_crop(image: np.ndarray, centre: tuple[float, float], half: tuple[float, float], out_size: int) -> np.ndarray:
    """The window of half-size ``half`` (px) around ``centre`` (x, y, px) of ``image``
    ((h, w) or (h, w, c) uint8), sub-pixel, resized bilinearly to (out_size, out_size);
    where the window runs past the frame the edge pixels repeat (it is never clipped).
    Pixel centres map to pixel centres, so a window of the whole frame matches
    :func:`preprocess` of it (to rounding)."""
    sx, sy = out_size / (2.0 * half[0]), out_size / (2.0 * half[1])
    x0, y0 = centre[0] - half[0], centre[1] - half[1]
    m = np.array([[sx, 0.0, 0.5 * sx - 0.5 - x0 * sx], [0.0, sy, 0.5 * sy - 0.5 - y0 * sy]])
    return cv2.warpAffine(image, m, (out_size, out_size), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
