"""Crop and resize: the fixed crop box of the seed (§4.2.2) and the 224×224 greyscale frame."""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["crop_box", "padded_boxes", "preprocess", "warp_crop"]


def crop_box(frame_w: int, frame_h: int, *, crop_xyxy: tuple[int, int, int, int] | None = None,
             size: tuple[int, int]) -> tuple[int, int, int, int]:
    """The crop box in source pixels.

    Parameters
    ----------
    frame_w, frame_h : int
        Source frame size, pixels.
    crop_xyxy : (x1, y1, x2, y2), optional
        An explicit box; it must lie inside the frame (it is never clamped silently).
    size : (width, height)
        Size of the centred box when no ``crop_xyxy`` is given (:class:`~windcam.clips.spec.ClipSpec`'s
        ``crop_size``, the seed's); a frame smaller than that is used whole.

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


def preprocess(grey: np.ndarray, box: tuple[int, int, int, int], out_size: int) -> np.ndarray:
    """Crop ``grey`` to ``box`` and resize it bilinearly to a square.

    Parameters
    ----------
    grey : ndarray, shape (h, w), uint8
        A greyscale (luma) frame.
    box : (x1, y1, x2, y2) of int
        Crop box in source pixels, inside the frame (:func:`crop_box`).
    out_size : int
        Side of the output, px (:class:`~windcam.clips.spec.ClipSpec`'s ``out_size``).

    Returns
    -------
    ndarray, shape (out_size, out_size), uint8
        The cropped, resized frame.
    """
    x1, y1, x2, y2 = box
    return cv2.resize(grey[y1:y2, x1:x2], (out_size, out_size), interpolation=cv2.INTER_LINEAR)


def padded_boxes(centre: np.ndarray, size: np.ndarray, margin: float, frame_wh: tuple[int, int]) -> np.ndarray:
    """Integer boxes around ``centre`` of ``size``, padded by ``margin`` of the size on each side.

    Each box is clipped to the frame and keeps at least 2 px each way.

    Parameters
    ----------
    centre : ndarray, shape (n, 2), float
        Box centres ``(x, y)``, px.
    size : ndarray, shape (n, 2), float
        Box sizes ``(w, h)``, px.
    margin : float
        Padding on each side, as a share of the size (e.g.
        :class:`~windcam.clips.spec.ClipSpec`'s ``crop_margin``).
    frame_wh : (int, int)
        Frame width and height, px.

    Returns
    -------
    ndarray, shape (n, 4), int64
        Boxes ``x1, y1, x2, y2``, px (``x2``, ``y2`` exclusive), with 0 ≤ x1 ≤ W − 2 and
        x1 + 2 ≤ x2 ≤ W (likewise for y).
    """
    c = np.asarray(centre, np.float64).reshape(-1, 2)
    half = np.asarray(size, np.float64).reshape(-1, 2) * (0.5 + margin)
    w, h = frame_wh
    x1 = np.clip(np.floor(c[:, 0] - half[:, 0]), 0, w - 2)
    y1 = np.clip(np.floor(c[:, 1] - half[:, 1]), 0, h - 2)
    x2 = np.clip(np.ceil(c[:, 0] + half[:, 0]), x1 + 2, w)
    y2 = np.clip(np.ceil(c[:, 1] + half[:, 1]), y1 + 2, h)
    return np.stack([x1, y1, x2, y2], axis=1).astype(int)


def warp_crop(image: np.ndarray, centre: tuple[float, float], half: tuple[float, float], out_size: int) -> np.ndarray:
    """A window of ``image`` around ``centre``, sub-pixel, resized bilinearly to a square.

    Where the window runs past the frame the edge pixels repeat (it is never clipped).
    Pixel centres map to pixel centres, so a window of the whole frame matches
    :func:`preprocess` of it (to rounding).

    Parameters
    ----------
    image : ndarray, shape (h, w) or (h, w, c), uint8
        The frame.
    centre : (float, float)
        Window centre ``(x, y)``, px (sub-pixel).
    half : (float, float)
        Half width and half height of the window, px (> 0).
    out_size : int
        Side of the output, px.

    Returns
    -------
    ndarray, shape (out_size, out_size) or (out_size, out_size, c), uint8
        The window, in ``image``'s dtype.
    """
    sx, sy = out_size / (2.0 * half[0]), out_size / (2.0 * half[1])
    x0, y0 = centre[0] - half[0], centre[1] - half[1]
    m = np.array([[sx, 0.0, 0.5 * sx - 0.5 - x0 * sx], [0.0, sy, 0.5 * sy - 0.5 - y0 * sy]])
    return cv2.warpAffine(image, m, (out_size, out_size), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
