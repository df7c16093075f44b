"""Score a detector on a YOLO-format dataset split (``windcam detector eval``)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from windcam.detect import Backend, DetectConfig, open_detector
from windcam.detect.dataset import read_split
from windcam.detect.metrics import detection_metrics
from windcam.errors import DetectorError
from windcam.progress import Progress, ProgressUpdate

__all__ = ["EVAL_CONF", "evaluate_detector"]

#: Boxes down to this confidence are scored, so the precision-recall curve is complete;
#: precision and recall are reported at the config's ``conf_threshold``.
EVAL_CONF = 0.001


def evaluate_detector(weights: str | Path, data_yaml: str | Path, *, split: str = "val", backend: Backend = "auto",
                      cfg: DetectConfig | None = None, progress: Progress | None = None) -> dict[str, object]:
    """mAP@50, mAP@50-95, precision and recall of a detector on one split of ``data_yaml``.

    The detector runs with its confidence threshold lowered to :data:`EVAL_CONF`, so the
    precision-recall curve is complete; precision and recall are reported at
    ``cfg.conf_threshold`` (:func:`~windcam.detect.metrics.detection_metrics`).

    Parameters
    ----------
    weights : str or Path
        The detector: a name or a file, as for :func:`~windcam.detect.open_detector`.
    data_yaml : str or Path
        An Ultralytics dataset file (:func:`~windcam.detect.dataset.read_split`).
    split : str, optional
        The split scored. Default ``"val"``.
    backend : {"auto", "yolo", "onnx", "vegetation"}, optional
        As for :func:`~windcam.detect.open_detector`. Default ``"auto"``.
    cfg : DetectConfig, optional
        The detector's settings; its ``conf_threshold`` is the operating point reported, its
        ``batch`` the images per call. Default: :class:`~windcam.detect.config.DetectConfig`'s.
    progress : Progress, optional
        Called after each batch with the images scored so far and their total.

    Returns
    -------
    dict
        :func:`~windcam.detect.metrics.detection_metrics`' ``map50``, ``map50_95``,
        ``precision``, ``recall``, ``frames``, ``boxes`` and ``predictions``, plus ``detector``
        (``weights`` as text), ``backend``, ``split``, ``data``, ``imgsz`` (the input size, px;
        None for the vegetation detector) and ``conf_threshold``.

    Raises
    ------
    DetectorError
        The detector or the dataset cannot be read, or an image cannot be decoded.
    """
    cfg = cfg or DetectConfig()
    detector = open_detector(weights, backend=backend, cfg=cfg.model_copy(update={"conf_threshold": EVAL_CONF}))
    items = read_split(data_yaml, split)
    preds, truths = [], []
    for i in range(0, len(items), cfg.batch):
        chunk = items[i:i + cfg.batch]
        images: list[np.ndarray] = []
        for it in chunk:
            img = cv2.imread(str(it.image))
            if img is None:
                raise DetectorError(f"image {it.image} cannot be decoded")
            images.append(img)
            truths.append(it.boxes(img.shape[1], img.shape[0]))
        preds.extend(detector.detect(images))
        if progress:
            progress(ProgressUpdate("overall", min(i + cfg.batch, len(items)), len(items)))
    metrics = detection_metrics(preds, truths, conf_threshold=cfg.conf_threshold)
    return {**metrics, "detector": str(weights), "backend": detector.name, "split": split,
            "data": str(data_yaml), "imgsz": getattr(detector, "imgsz", None), "conf_threshold": cfg.conf_threshold}
