"""SORT: Simple Online and Realtime Tracking (Bewley et al., ICIP 2016).

A faithful re-implementation of the reference tracker: each track is a constant-velocity
Kalman filter on ``(u, v, s, r)`` (box centre, area, aspect ratio); every frame the
tracks are predicted, detections are assigned to them by IoU (:func:`associate`, the
Hungarian method where the match is not already one-to-one), matched tracks are updated,
unmatched detections start tracks, and tracks unseen for more than ``max_age`` frames end.
A track is reported on frames where it was matched, once it has ``min_hits`` consecutive
hits (or during the first ``min_hits`` frames). It reproduces the reference output on
MOT15 to two decimals (``tests/track``).

Example
-------
>>> import numpy as np
>>> from windcam.detect import Detections
>>> tracker = Sort()
>>> out = tracker.update(Detections([[10, 10, 50, 90]], [0.9]))
>>> out.track_id.tolist()
[1]
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from windcam.detect.boxes import iou_matrix
from windcam.detect.detections import Detections
from windcam.track.config import sort_default

__all__ = ["KalmanBoxTrack", "Sort", "associate", "xyxy_to_z", "z_to_xyxy"]


def xyxy_to_z(xyxy: np.ndarray) -> np.ndarray:
    """A box ``x1, y1, x2, y2`` as the measurement ``(u, v, s, r)``: centre, area, w / h.

    Parameters
    ----------
    xyxy : array_like, shape (4,)
        A box ``x1, y1, x2, y2``, px (any further values are ignored).

    Returns
    -------
    ndarray, shape (4,), float64
        Centre ``u, v`` (px), area ``s`` (px²) and aspect ratio ``r`` = w / h.
    """
    x1, y1, x2, y2 = np.asarray(xyxy, np.float64)[:4]
    w, h = x2 - x1, y2 - y1
    return np.array([x1 + w / 2, y1 + h / 2, w * h, w / h])


def z_to_xyxy(x: np.ndarray) -> np.ndarray:
    """The box of a state (or measurement) ``(u, v, s, r, …)``.

    Parameters
    ----------
    x : array_like, shape (≥ 4,)
        Centre ``u, v`` (px), area ``s`` (px²), aspect ratio ``r`` = w / h, then anything
        (the velocities of a state), ignored.

    Returns
    -------
    ndarray, shape (4,), float64
        The box ``x1, y1, x2, y2``, px; NaN where ``s · r`` is negative.
    """
    u, v, s, r = np.asarray(x, np.float64)[:4]
    w = np.sqrt(s * r)
    h = s / w
    return np.array([u - w / 2, v - h / 2, u + w / 2, v + h / 2])


def associate(dets_xyxy: np.ndarray, tracks_xyxy: np.ndarray, iou_threshold: float = sort_default("iou_threshold")
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Assign detections to predicted tracks by IoU.

    Parameters
    ----------
    dets_xyxy : ndarray, shape (n, 4)
    tracks_xyxy : ndarray, shape (m, 4)
        Predicted track boxes.
    iou_threshold : float
        Pairs with lower IoU are not matches.

    Returns
    -------
    matches : ndarray, shape (k, 2), int
        ``(detection index, track index)`` pairs.
    unmatched_dets, unmatched_tracks : ndarray of int
    """
    n, m = len(dets_xyxy), len(tracks_xyxy)
    if m == 0:
        return np.empty((0, 2), int), np.arange(n), np.empty(0, int)
    iou = iou_matrix(dets_xyxy, tracks_xyxy)
    if min(iou.shape) > 0:
        above = iou > iou_threshold
        if above.sum(axis=1).max() == 1 and above.sum(axis=0).max() == 1:
            pairs = np.stack(np.nonzero(above), axis=1)  # already one-to-one
        else:
            rows, cols = linear_sum_assignment(-iou)
            pairs = np.stack([rows, cols], axis=1)
    else:
        pairs = np.empty((0, 2), int)
    pairs = pairs.astype(int)
    good = iou[pairs[:, 0], pairs[:, 1]] >= iou_threshold if len(pairs) else np.zeros(0, bool)
    # the reference's order (it decides which new track gets which id): the unassigned, then
    # the assigned pairs whose IoU is too low
    unmatched_dets = [d for d in range(n) if d not in pairs[:, 0]] + list(pairs[~good, 0])
    unmatched_tracks = [t for t in range(m) if t not in pairs[:, 1]] + list(pairs[~good, 1])
    return pairs[good], np.array(unmatched_dets, int), np.array(unmatched_tracks, int)


#: Constant-velocity model on (u, v, s, r, u', v', s'); the aspect ratio r is constant.
_F = np.eye(7) + np.eye(7, k=4)
_H = np.eye(4, 7)


class KalmanBoxTrack:
    """One track: the Kalman filter and SORT's bookkeeping (hits, streak, age).

    The noise settings are the reference's: measurement noise 1 (centre) and 10 (area,
    aspect); initial covariance 10, and 10,000 on the unobserved velocities; process noise
    1, with 0.01 on the velocities and 1e-4 on the area's velocity.
    """

    def __init__(self, xyxy: np.ndarray, track_id: int) -> None:
        self.x = np.zeros(7)
        self.x[:4] = xyxy_to_z(xyxy)
        self.P = np.eye(7) * 10.0
        self.P[4:, 4:] *= 1000.0
        self.Q = np.eye(7)
        self.Q[4:, 4:] *= 0.01
        self.Q[-1, -1] *= 0.01
        self.R = np.eye(4)
        self.R[2:, 2:] *= 10.0
        self.id = track_id
        self.confidence = 1.0  # of the detection last matched
        self.time_since_update = 0
        self.hits = 0
        self.hit_streak = 0
        self.age = 0

    def predict(self) -> np.ndarray:
        """Advance one frame; the predicted box (4,).

        An area velocity that would make the area negative is zeroed first; a track unmatched on
        the previous frame loses its hit streak.

        Returns
        -------
        ndarray, shape (4,), float64
            The predicted box ``x1, y1, x2, y2``, px (not finite once the state's area or aspect
            has turned non-positive; :meth:`Sort.step` then drops the track).
        """
        if self.x[6] + self.x[2] <= 0:  # the area would turn negative
            self.x[6] = 0.0
        self.x = _F @ self.x
        self.P = _F @ self.P @ _F.T + self.Q
        self.age += 1
        if self.time_since_update > 0:
            self.hit_streak = 0
        self.time_since_update += 1
        return z_to_xyxy(self.x)

    def update(self, xyxy: np.ndarray) -> None:
        """Correct with a matched detection (Joseph-form covariance update).

        Parameters
        ----------
        xyxy : ndarray, shape (4,)
            The matched detection's box ``x1, y1, x2, y2``, px.
        """
        self.time_since_update = 0
        self.hits += 1
        self.hit_streak += 1
        y = xyxy_to_z(xyxy) - _H @ self.x
        S = _H @ self.P @ _H.T + self.R
        K = self.P @ _H.T @ np.linalg.inv(S)
        self.x = self.x + K @ y
        I_KH = np.eye(7) - K @ _H
        self.P = I_KH @ self.P @ I_KH.T + K @ self.R @ K.T

    @property
    def xyxy(self) -> np.ndarray:
        """The current (posterior) box (4,)."""
        return z_to_xyxy(self.x)


class Sort:
    """The SORT tracker; ids start at 1 for each instance.

    Parameters
    ----------
    max_age : int
        Frames a track survives without a match (defaults: :class:`~windcam.track.config.SortConfig`).
    min_hits : int
        Consecutive matches before a track is reported (all are reported during the first
        ``min_hits`` frames).
    iou_threshold : float
        Minimum IoU of a match.
    """

    def __init__(self, *, max_age: int = sort_default("max_age"), min_hits: int = sort_default("min_hits"),
                 iou_threshold: float = sort_default("iou_threshold")) -> None:
        self.max_age, self.min_hits, self.iou_threshold = max_age, min_hits, iou_threshold
        self.tracks: list[KalmanBoxTrack] = []
        self.frame_count = 0
        self._next_id = 1

    def update(self, dets: Detections) -> Detections:
        """Take one frame's detections; return the reported tracks.

        Call it on every frame, with no detections too (:meth:`Detections.empty`).

        Parameters
        ----------
        dets : Detections
            The frame's detections, px.

        Returns
        -------
        Detections
            The reported tracks, newest first: posterior boxes (float32), ``track_id`` (int64, from 1), and
            the confidence of the detection each was matched to on this frame.
        """
        boxes, ids, conf = self.step(dets.xyxy.astype(np.float64), dets.confidence)
        return Detections(boxes, conf, track_id=ids)

    def step(self, xyxy: np.ndarray, confidence: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`update` on plain float64 arrays.

        Parameters
        ----------
        xyxy : ndarray, shape (n, 4)
            The frame's detections ``x1, y1, x2, y2``, px (n may be 0).
        confidence : ndarray, shape (n,), optional
            Their confidences. Default: 1 each.

        Returns
        -------
        boxes : ndarray, shape (m, 4), float64
            Posterior boxes of the reported tracks, px, newest track first.
        ids : ndarray, shape (m,), int64
            Their ids, from 1.
        confidence : ndarray, shape (m,), float64
            The confidence of the detection each track was matched to on this frame.
        """
        xyxy = np.asarray(xyxy, np.float64).reshape(-1, 4)
        confidence = np.ones(len(xyxy)) if confidence is None else np.asarray(confidence, np.float64)
        self.frame_count += 1
        predicted = np.array([t.predict() for t in self.tracks]).reshape(-1, 4)
        finite = np.all(np.isfinite(predicted), axis=1)
        self.tracks = [t for t, ok in zip(self.tracks, finite, strict=True) if ok]
        predicted = predicted[finite]
        matches, new, _ = associate(xyxy, predicted, self.iou_threshold)
        for d, t in matches:
            self.tracks[t].update(xyxy[d])
            self.tracks[t].confidence = float(confidence[d])
        for d in new:
            track = KalmanBoxTrack(xyxy[d], self._next_id)
            track.confidence = float(confidence[d])
            self._next_id += 1
            self.tracks.append(track)
        shown = [t for t in reversed(self.tracks)  # the reference reports newest first
                 if t.time_since_update < 1 and (t.hit_streak >= self.min_hits or self.frame_count <= self.min_hits)]
        self.tracks = [t for t in self.tracks if t.time_since_update <= self.max_age]
        boxes = np.array([t.xyxy for t in shown]).reshape(-1, 4)
        return boxes, np.array([t.id for t in shown], int), np.array([t.confidence for t in shown])
