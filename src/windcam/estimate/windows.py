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
    """Whether each box keeps clear of the frame's edges.

    Parameters
    ----------
    xyxy : ndarray, shape (k, 4), float
        Boxes ``x1, y1, x2, y2``, px.
    frame_wh : tuple of 2 int
        The frame's width and height, px.
    tol_px : float, optional
        How far inside every edge a box must stay, px. Default 1.

    Returns
    -------
    ndarray, shape (k,), bool
        True where the box is more than ``tol_px`` from every edge.
    """
    b = np.asarray(xyxy, np.float64).reshape(-1, 4)
    w, h = frame_wh
    return (b[:, 0] > tol_px) & (b[:, 1] > tol_px) & (b[:, 2] < w - tol_px) & (b[:, 3] < h - tol_px)


def centre_in_view(centre: np.ndarray, frame_wh: tuple[int, int]) -> bool:
    """Whether a window path's centre stays inside the frame at every instant, so that at
    least half of the window shows the frame (a moving crown that leaves the view within
    the segment does not).

    Parameters
    ----------
    centre : ndarray, shape (n, 2), float
        The window's centre ``x, y`` at each instant, px.
    frame_wh : tuple of 2 int
        The frame's width and height, px.

    Returns
    -------
    bool
    """
    c = np.asarray(centre, np.float64).reshape(-1, 2)
    w, h = frame_wh
    return bool(((c[:, 0] >= 0) & (c[:, 0] <= w) & (c[:, 1] >= 0) & (c[:, 1] <= h)).all())


def window_path(t_s: np.ndarray, xyxy: np.ndarray, instants_s: np.ndarray, *, frame_wh: tuple[int, int],
                camera: Camera = "fixed", order: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """The crown's box centre and size at ``instants_s``; unpadded, unclipped.

    ``fixed``: the median centre and size; ``moving``: polynomials of ``order`` (at most
    k' − 1) in time, fitted on the k' boxes clear of the frame's edge when at least
    ``order`` + 1 are (on all k boxes otherwise).

    Parameters
    ----------
    t_s : ndarray, shape (k,), float
        When the track was seen, s.
    xyxy : ndarray, shape (k, 4), float
        Its boxes at those times, px.
    instants_s : ndarray, shape (n,), float
        Where to evaluate the path, s (the clip's sampled instants).
    frame_wh : tuple of 2 int
        The frame's width and height, px.
    camera : {"fixed", "moving"}, optional
        Default ``"fixed"``.
    order : int, optional
        Polynomial order of the moving camera's fit. Default 2.

    Returns
    -------
    centre : ndarray, shape (n, 2), float64
        Box centre ``x, y``, px.
    size : ndarray, shape (n, 2), float64
        Box width and height, px (at least 2).

    Raises
    ------
    ValueError
        Where the track has no box.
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
    """Integer crop boxes, clipped to the frame: the :func:`window_path` padded by
    ``margin`` of the box's width and height on each side. The fixed camera's crop; for a
    moving one it is the window as drawn and reported.

    Parameters
    ----------
    t_s : ndarray, shape (k,), float
        When the track was seen, s.
    xyxy : ndarray, shape (k, 4), float
        Its boxes at those times, px.
    instants_s : ndarray, shape (n,), float
        Where to evaluate the window, s.
    frame_wh : tuple of 2 int
        The frame's width and height, px.
    camera : {"fixed", "moving"}, optional
        Default ``"fixed"``.
    margin : float, optional
        Padding on each side as a share of the box's width and height. Default 0.1.
    order : int, optional
        Polynomial order of the moving camera's fit. Default 2.

    Returns
    -------
    ndarray, shape (n, 4), int
        Crop boxes ``x1, y1, x2, y2``, px.
    """
    c, s = window_path(t_s, xyxy, instants_s, frame_wh=frame_wh, camera=camera, order=order)
    return padded_boxes(c, s, margin, frame_wh)
