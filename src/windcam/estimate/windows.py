"""Crop windows for one tracked crown over a segment (the per-tree motion tensor's frame).

A fixed camera sees the crown in one place, so the window is held fixed: the median box
over the segment. A moving camera (a vehicle) carries the crown slowly across the frame;
a low-order polynomial fit of the box centre and size over the segment follows that
apparent motion and leaves the sway (seconds-scale, not captured by a quadratic over
2.7 s) in the crop. Either way the box is padded by ``margin`` of its size on every side
and clipped to the frame.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from windcam.features.transform import padded_boxes

__all__ = ["Camera", "crop_windows"]

Camera = Literal["fixed", "moving"]


def crop_windows(t_s: np.ndarray, xyxy: np.ndarray, instants_s: np.ndarray, *, frame_wh: tuple[int, int],
                 camera: Camera = "fixed", margin: float = 0.1, order: int = 2) -> np.ndarray:
    """Integer crop boxes (n_instants, 4) for a track seen at times ``t_s`` (k,) with boxes
    ``xyxy`` (k, 4), evaluated at ``instants_s`` (n,).

    Parameters
    ----------
    camera : {"fixed", "moving"}
        ``fixed``: one window, the median box; ``moving``: a polynomial of ``order`` (at
        most k − 1) in time for the centre and the size.
    margin : float
        Padding on each side, as a share of the box's width and height.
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
    else:
        deg = min(order, len(b) - 1)
        t0 = t.mean()
        c = np.stack([np.polyval(np.polyfit(t - t0, centre[:, k], deg), inst - t0) for k in (0, 1)], axis=1)
        s = np.stack([np.polyval(np.polyfit(t - t0, size[:, k], deg), inst - t0) for k in (0, 1)], axis=1)
        s = np.maximum(s, 2.0)
    return padded_boxes(c, s, margin, frame_wh)
