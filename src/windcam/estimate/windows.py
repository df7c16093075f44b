"""Crop windows for one tracked crown over a segment (the per-tree motion tensor's frame).

A fixed camera sees the crown in one place, so the window is held fixed: the median box
over the segment. A moving camera (a vehicle) carries the crown slowly across the frame;
a low-order polynomial fit of the box centre and size over the segment follows that
apparent motion and leaves the sway (seconds-scale, not captured by a quadratic over
2.7 s) in the crop. Boxes that touch the frame's edge are left out of that fit (when
enough others remain): a crown entering or leaving the frame is cut by the edge, so its
box's centre and size are not the crown's. Either way the box is padded by ``margin`` of
its size on every side.

The moving window is a sub-pixel path (:func:`window_path`) cropped with
:func:`windcam.features.transform.warp_crop`: it keeps its size where it runs past the
frame (the edge pixels repeat) instead of being clipped, so the crown does not slide or
shrink in the crop; a moving crown whose window centre leaves the frame within the
segment is not read (:func:`centre_in_view`). The fixed window is the integer box that
:func:`crop_windows` clips to the frame, as the tripod training crops are.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from windcam.features.transform import padded_boxes

__all__ = ["Camera", "centre_in_view", "crop_windows", "inside_frame", "window_path"]

Camera = Literal["fixed", "moving"]


def inside_frame(xyxy: np.ndarray, frame_wh: tuple[int, int], *, tol_px: float = 1.0) -> np.ndarray:
    """(k,) bool: the box keeps more than ``tol_px`` from every edge of the frame."""
    b = np.asarray(xyxy, np.float64).reshape(-1, 4)
    w, h = frame_wh
    return (b[:, 0] > tol_px) & (b[:, 1] > tol_px) & (b[:, 2] < w - tol_px) & (b[:, 3] < h - tol_px)


def centre_in_view(centre: np.ndarray, frame_wh: tuple[int, int]) -> bool:
    """Whether a window path's centre (n, 2) px stays inside the frame at every instant, so
    that at least half of the window shows the frame (a moving crown that leaves the view
    within the segment does not)."""
    c = np.asarray(centre, np.float64).reshape(-1, 2)
    w, h = frame_wh
    return bool(((c[:, 0] >= 0) & (c[:, 0] <= w) & (c[:, 1] >= 0) & (c[:, 1] <= h)).all())


def window_path(t_s: np.ndarray, xyxy: np.ndarray, instants_s: np.ndarray, *, frame_wh: tuple[int, int],
                camera: Camera = "fixed", order: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """The crown's box centre (n, 2) and size (n, 2), px, at ``instants_s`` (n,), for a
    track seen at times ``t_s`` (k,) with boxes ``xyxy`` (k, 4); unpadded, unclipped.

    ``fixed``: the median centre and size; ``moving``: polynomials of ``order`` (at most
    k' − 1) in time, fitted on the k' boxes clear of the frame's edge when at least
    ``order`` + 1 are (on all k boxes otherwise).
    """
    t = np.asarray(t_s, np.float64)
    b = np.asarray(xyxy, np.float64).reshape(-1, 4)
    inst = np.asarray(instants_s, np.float64)
    if len(b) == 0:
        raise ValueError("a track needs at least one box")
    centre = (b[:, :2] + b[:, 2:]) / 2
    size = b[:, 2:] - b[:, :2]
    if camera == "fixed" or len(b) < 2:
        c = np.repeat(np.median(centre, axis=0)[None], len(inst), axis=0)
        s = np.repeat(np.median(size, axis=0)[None], len(inst), axis=0)
        return c, s
    clear = inside_frame(b, frame_wh)
    if clear.sum() >= order + 1:
        t, centre, size = t[clear], centre[clear], size[clear]
    deg = min(order, len(t) - 1)
    t0 = t.mean()
    c = np.stack([np.polyval(np.polyfit(t - t0, centre[:, k], deg), inst - t0) for k in (0, 1)], axis=1)
    s = np.stack([np.polyval(np.polyfit(t - t0, size[:, k], deg), inst - t0) for k in (0, 1)], axis=1)
    return c, np.maximum(s, 2.0)


def crop_windows(t_s: np.ndarray, xyxy: np.ndarray, instants_s: np.ndarray, *, frame_wh: tuple[int, int],
                 camera: Camera = "fixed", margin: float = 0.1, order: int = 2) -> np.ndarray:
    """Integer crop boxes (n_instants, 4), clipped to the frame, for a track seen at times
    ``t_s`` (k,) with boxes ``xyxy`` (k, 4), evaluated at ``instants_s`` (n,): the
    :func:`window_path` padded by ``margin`` of the box's width and height on each side.
    The fixed camera's crop; for a moving one it is the window as drawn and reported."""
    c, s = window_path(t_s, xyxy, instants_s, frame_wh=frame_wh, camera=camera, order=order)
    return padded_boxes(c, s, margin, frame_wh)
