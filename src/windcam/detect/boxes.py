"""Box geometry shared by the detectors and the tracker: IoU, letterbox, NMS.

Pure functions over arrays; no torch on this path (the ONNX detector uses it in processes
that never import torch).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["Letterbox", "batches_by_size", "int_xyxy", "iou_matrix", "letterbox", "nms", "rect_shape"]

#: Grey used by Ultralytics to pad letterboxed inputs (so both backends see the same pixels).
PAD_VALUE = 114


def int_xyxy(values: object) -> tuple[int, int, int, int]:
    """A box ``x1, y1, x2, y2`` as four whole pixel numbers, each cut by :func:`int`.

    Parameters
    ----------
    values : sequence of 4 numbers, or ndarray, shape (4,)
        The box in pixels.

    Returns
    -------
    tuple of 4 int

    Raises
    ------
    ValueError
        Where ``values`` does not hold exactly four numbers.
    """
    x1, y1, x2, y2 = (int(v) for v in np.asarray(values, dtype=np.float64).reshape(-1))
    return x1, y1, x2, y2


def iou_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Intersection over union of every box in ``a`` with every box in ``b``.

    Parameters
    ----------
    a, b : ndarray, shape (n, 4) and (m, 4)
        Boxes ``x1, y1, x2, y2`` in pixels.

    Returns
    -------
    ndarray, shape (n, m), float64
        IoU in [0, 1]; 0 where a union is empty.
    """
    a = np.asarray(a, np.float64).reshape(-1, 4)
    b = np.asarray(b, np.float64).reshape(-1, 4)
    lt = np.maximum(a[:, None, :2], b[None, :, :2])
    rb = np.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = np.prod(np.clip(rb - lt, 0, None), axis=2)
    area_a = np.prod(a[:, 2:] - a[:, :2], axis=1)
    area_b = np.prod(b[:, 2:] - b[:, :2], axis=1)
    union = area_a[:, None] + area_b[None, :] - inter
    return np.divide(inter, union, out=np.zeros_like(inter), where=union > 0)


def rect_shape(height: int, width: int, imgsz: int, *, stride: int = 32, rect: bool = True) -> tuple[int, int]:
    """Network input ``(height, width)`` for a frame.

    ``imgsz`` on the long side, the short side scaled to keep the aspect, both padded up to
    a multiple of ``stride`` (``rect``), or a square ``imgsz``.

    Parameters
    ----------
    height, width : int
        Frame size, px.
    imgsz : int
        Network input size on the long side, px.
    stride : int, optional
        The network's stride, px: each side is rounded up to a multiple of it. Default 32.
    rect : bool, optional
        A rectangular input (True, default) or the square ``imgsz × imgsz``.

    Returns
    -------
    (int, int)
        Input height and width, px.
    """
    if not rect:
        return imgsz, imgsz
    r = min(imgsz / height, imgsz / width)
    h, w = round(height * r), round(width * r)
    return int(np.ceil(h / stride) * stride), int(np.ceil(w / stride) * stride)


@dataclass(frozen=True)
class Letterbox:
    """How a frame was fitted into the network input: ``input = frame * gain + (pad_x, pad_y)``."""

    gain: float
    pad_x: float
    pad_y: float

    def to_frame(self, xyxy: np.ndarray, height: int, width: int) -> np.ndarray:
        """Boxes in input pixels → boxes in frame pixels, clipped to the frame.

        Parameters
        ----------
        xyxy : ndarray, shape (n, 4)
            Boxes ``x1, y1, x2, y2`` in pixels of the letterboxed network input.
        height, width : int
            The frame's size, px.

        Returns
        -------
        ndarray, shape (n, 4), float32
            The boxes in frame pixels, x in [0, width], y in [0, height] (a new array).
        """
        out = np.asarray(xyxy, np.float32).copy()
        out[:, [0, 2]] = (out[:, [0, 2]] - self.pad_x) / self.gain
        out[:, [1, 3]] = (out[:, [1, 3]] - self.pad_y) / self.gain
        out[:, [0, 2]] = out[:, [0, 2]].clip(0, width)
        out[:, [1, 3]] = out[:, [1, 3]].clip(0, height)
        return out


def letterbox(frame: np.ndarray, shape: tuple[int, int]) -> tuple[np.ndarray, Letterbox]:
    """Resize ``frame`` to fit ``shape`` keeping its aspect, and pad the rest evenly with grey.

    As Ultralytics does: bilinear resize, centred padding with grey 114 (:data:`PAD_VALUE`),
    so both backends see the same pixels.

    Parameters
    ----------
    frame : ndarray, shape (H, W, 3), uint8
        A BGR frame.
    shape : (int, int)
        Network input ``(h, w)``, px (:func:`rect_shape`).

    Returns
    -------
    image : ndarray, shape (h, w, 3), uint8
        The letterboxed frame.
    letterbox : Letterbox
        Its gain and padding, px, to map boxes back with :meth:`Letterbox.to_frame`.
    """
    h0, w0 = frame.shape[:2]
    gain = min(shape[0] / h0, shape[1] / w0)
    w1, h1 = round(w0 * gain), round(h0 * gain)
    dw, dh = (shape[1] - w1) / 2, (shape[0] - h1) / 2
    img = frame if (w1, h1) == (w0, h0) else cv2.resize(frame, (w1, h1), interpolation=cv2.INTER_LINEAR)
    top, bottom = round(dh - 0.1), round(dh + 0.1)
    left, right = round(dw - 0.1), round(dw + 0.1)
    img = cv2.copyMakeBorder(img, top, bottom, left, right, cv2.BORDER_CONSTANT, value=(PAD_VALUE,) * 3)
    return img, Letterbox(gain=gain, pad_x=float(left), pad_y=float(top))


def nms(xyxy: np.ndarray, scores: np.ndarray, *, iou_threshold: float, score_threshold: float,
        max_det: int | None = None) -> np.ndarray:
    """Indices of the boxes kept by greedy non-maximum suppression, best first.

    Boxes below ``score_threshold`` are dropped first; a box is suppressed when its IoU with
    a kept, higher-scoring box exceeds ``iou_threshold``. OpenCV's ``NMSBoxes`` does the work.

    Parameters
    ----------
    xyxy : ndarray, shape (n, 4)
        Boxes ``x1, y1, x2, y2``, px.
    scores : ndarray, shape (n,)
        Their confidences.
    iou_threshold : float
        IoU above which the lower-scoring of two boxes is suppressed.
    score_threshold : float
        Boxes scoring at or below this are dropped (OpenCV keeps ``score > score_threshold``).
    max_det : int, optional
        Most boxes kept (None: no cap); the detectors pass
        :class:`~windcam.detect.config.DetectConfig`'s ``max_det``.

    Returns
    -------
    ndarray, shape (k,), int64
        Indices into ``xyxy``, by decreasing score, k ≤ ``max_det`` where given.
    """
    xyxy = np.asarray(xyxy, np.float64).reshape(-1, 4)
    scores = np.asarray(scores, np.float64).reshape(-1)
    if not len(scores):
        return np.zeros(0, np.int64)
    xywh = np.concatenate([xyxy[:, :2], xyxy[:, 2:] - xyxy[:, :2]], axis=1)
    keep = cv2.dnn.NMSBoxes(xywh.tolist(), scores.tolist(), score_threshold, iou_threshold, top_k=max_det or 0)
    order = np.asarray(keep, np.int64).reshape(-1)
    return order[np.argsort(-scores[order], kind="stable")][:max_det]  # [:None] keeps all


def batches_by_size(frames: list[np.ndarray], size: int) -> list[list[np.ndarray]]:
    """Consecutive runs of same-sized frames, at most ``size`` each.

    One network input shape per batch (Ultralytics would letterbox a mixed batch to a
    square, so a frame's boxes would depend on its neighbours). The frames keep their order.

    Parameters
    ----------
    frames : list of ndarray
        Frames, e.g. (H, W, 3) uint8; frames of one ``shape`` may share a batch.
    size : int
        Most frames per batch (≥ 1).

    Returns
    -------
    list of list of ndarray
        The frames themselves (not copies), in order, cut into batches.
    """
    out: list[list[np.ndarray]] = []
    for f in frames:
        if out and len(out[-1]) < size and out[-1][0].shape == f.shape:
            out[-1].append(f)
        else:
            out.append([f])
    return out
