"""A YOLOv8 detector exported to ONNX, run by ONNX Runtime (the ``onnx`` backend).

windcam's own letterbox and NMS (:mod:`windcam.detect.boxes`), batched; no torch import.
Export with ``windcam detector export WEIGHTS --onnx`` (dynamic axes, so a 16:9 frame runs
at 384×640 rather than 640×640).
"""

from __future__ import annotations

import logging
from pathlib import Path

import cv2
import numpy as np

from windcam.detect.boxes import Letterbox, batches_by_size, letterbox, nms, rect_shape
from windcam.detect.config import FALLBACK_IMGSZ, DetectConfig
from windcam.detect.detections import Detections
from windcam.errors import DetectorError

logger = logging.getLogger(__name__)

__all__ = ["OnnxDetector", "decode_yolov8"]


def decode_yolov8(raw: np.ndarray, *, conf_threshold: float, iou_threshold: float,
                  max_det: int) -> tuple[np.ndarray, np.ndarray]:
    """Boxes and scores of one image from a YOLOv8 head.

    Parameters
    ----------
    raw : ndarray, shape (4 + classes, anchors)
        ``cx, cy, w, h`` in input pixels, then per-class scores (already sigmoid).

    Returns
    -------
    xyxy : ndarray, shape (n, 4), float32, input pixels
    scores : ndarray, shape (n,), float32
    """
    scores = raw[4:].max(axis=0)
    keep = scores > conf_threshold
    cxcywh, scores = raw[:4, keep].T, scores[keep]
    xyxy = np.concatenate([cxcywh[:, :2] - cxcywh[:, 2:] / 2, cxcywh[:, :2] + cxcywh[:, 2:] / 2], axis=1)
    idx = nms(xyxy, scores, iou_threshold=iou_threshold, score_threshold=conf_threshold, max_det=max_det)
    return xyxy[idx].astype(np.float32), scores[idx].astype(np.float32)


def _exported_imgsz(session) -> int | None:
    """The ``imgsz`` Ultralytics wrote into the model's metadata (e.g. ``'[320, 320]'``)."""
    text = session.get_modelmeta().custom_metadata_map.get("imgsz", "")
    numbers = [int(v) for v in text.strip("[]() ").split(",") if v.strip().isdigit()]
    return max(numbers) if numbers else None


class OnnxDetector:
    """Detect crowns with an exported YOLOv8 ONNX model on ONNX Runtime (CPU).

    Parameters
    ----------
    path : path
        The ``.onnx`` file (from ``windcam detector export``).
    cfg : DetectConfig
        Thresholds, input size, batch and threads.
    """

    name = "onnx"

    def __init__(self, path: str | Path, cfg: DetectConfig | None = None) -> None:
        import onnxruntime as ort

        self.cfg = cfg or DetectConfig()
        self.path = Path(path)
        if not self.path.is_file():
            raise DetectorError(f"ONNX detector {self.path} does not exist (export one with "
                                "'windcam detector export')")
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = self.cfg.threads
        opts.inter_op_num_threads = 1
        # idle workers sleep instead of spinning: with decoding (and anything else) sharing the
        # cores, spinning costs more than it saves (measured: 39 vs 54 ms/frame, 2 threads)
        opts.add_session_config_entry("session.intra_op.allow_spinning", "0")
        try:
            self.session = ort.InferenceSession(str(self.path), opts, providers=["CPUExecutionProvider"])
        except Exception as exc:  # onnxruntime raises its own untyped errors
            raise DetectorError(f"ONNX detector {self.path} cannot be loaded: {exc}") from None
        inp = self.session.get_inputs()[0]
        self.input_name = inp.name
        dims = inp.shape[2:]
        #: a model exported without dynamic axes only takes its fixed square input
        self.fixed_hw = (int(dims[0]), int(dims[1])) if all(isinstance(d, int) for d in dims) else None
        self.dynamic_batch = not isinstance(inp.shape[0], int)
        #: the input size: as configured, else the size the model was exported at (its training size)
        self.imgsz = int(self.cfg.imgsz or _exported_imgsz(self.session) or FALLBACK_IMGSZ)

    def input_shape(self, height: int, width: int) -> tuple[int, int]:
        """Network input (h, w) for a frame of ``height`` × ``width``.

        A model exported without dynamic axes takes only its fixed input; otherwise
        :func:`~windcam.detect.boxes.rect_shape` at :attr:`imgsz`, with ``cfg.rect``.

        Parameters
        ----------
        height, width : int
            The frame's size, px.

        Returns
        -------
        (int, int)
            Input height and width, px.
        """
        if self.fixed_hw is not None:
            return self.fixed_hw
        return rect_shape(height, width, self.imgsz, rect=self.cfg.rect)

    def detect(self, frames: list[np.ndarray]) -> list[Detections]:
        """Boxes per frame; ``frames`` are (H, W, 3) uint8 BGR.

        Consecutive frames of one size run as one network call of up to ``cfg.batch`` frames (one
        frame per call for a model without a dynamic batch axis), letterboxed to
        :meth:`input_shape`; boxes are decoded by :func:`decode_yolov8` (windcam's NMS).

        Parameters
        ----------
        frames : list of ndarray, shape (H, W, 3), uint8
            BGR frames; their sizes may differ.

        Returns
        -------
        list of Detections
            One per frame, in order: boxes in that frame's pixels, confidence above ``cfg.conf_threshold``, at most
            ``cfg.max_det`` boxes; no track ids.
        """
        out: list[Detections] = []
        for batch in batches_by_size(frames, self.cfg.batch if self.dynamic_batch else 1):
            out.extend(self._detect_batch(batch))
        return out

    def _detect_batch(self, frames: list[np.ndarray]) -> list[Detections]:
        """One network call on frames of one size."""
        h0, w0 = frames[0].shape[:2]
        shape = self.input_shape(h0, w0)
        boxed: list[tuple[np.ndarray, Letterbox]] = [letterbox(f, shape) for f in frames]
        # BGR -> RGB, [0, 1], NCHW in one pass
        batch = cv2.dnn.blobFromImages([img for img, _ in boxed], 1 / 255.0, swapRB=True)
        raw = self.session.run(None, {self.input_name: batch})[0]
        c = self.cfg
        result = []
        for (_, lb), r in zip(boxed, raw, strict=True):
            xyxy, conf = decode_yolov8(r, conf_threshold=c.conf_threshold, iou_threshold=c.iou_threshold,
                                       max_det=c.max_det)
            result.append(Detections(lb.to_frame(xyxy, h0, w0), conf))
        return result
