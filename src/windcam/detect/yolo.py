"""Ultralytics YOLOv8 on a ``.pt`` file (the ``yolo`` backend), kept offline."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from windcam.detect.boxes import batches_by_size
from windcam.detect.config import FALLBACK_IMGSZ, DetectConfig
from windcam.detect.detections import Detections
from windcam.errors import DetectorError

logger = logging.getLogger(__name__)

__all__ = ["YoloDetector", "load_yolo"]


def load_yolo(weights: str | Path, *, threads: int | None = None):  # -> ultralytics.YOLO
    """An Ultralytics model from a local ``.pt`` (weights) or ``.yaml`` (architecture only).

    Never downloads: a name that is not an existing file is refused (Ultralytics would
    fetch ``yolov8n.pt`` from the hub), except the architecture names Ultralytics ships
    inside its package (``yolov8n.yaml`` …), which need no network.

    Parameters
    ----------
    weights : str or Path
        A ``.pt`` file, or a ``.yaml`` / ``.yml`` architecture (a file, or a name Ultralytics ships).
    threads : int, optional
        Torch CPU threads, set process-wide (Ultralytics would pick ``cpu_count − 1``).
        Default: torch's setting is left as it is.

    Returns
    -------
    ultralytics.YOLO
        The model, task ``detect``.

    Raises
    ------
    DetectorError
        The suffix is neither ``.pt`` nor ``.yaml`` / ``.yml``, the ``.pt`` does not exist, or
        Ultralytics cannot load the file.
    """
    from windcam._offline import ultralytics_offline

    ultralytics_offline()
    path = Path(weights)
    if path.suffix not in (".pt", ".yaml", ".yml"):
        raise DetectorError(f"detector weights {path}: expected a .pt file (or a .yaml architecture)")
    if path.suffix == ".pt" and not path.is_file():
        raise DetectorError(f"detector weights {path} do not exist (windcam never downloads weights; give a "
                            "local .pt, 'default' for the shipped detector, or 'vegetation')")
    import torch
    from ultralytics import YOLO

    if threads:
        torch.set_num_threads(threads)  # Ultralytics would pick cpu_count - 1
    try:
        return YOLO(str(path), task="detect")
    except (FileNotFoundError, RuntimeError, KeyError, ValueError) as exc:
        raise DetectorError(f"detector weights {path} cannot be loaded: {exc}") from None


class YoloDetector:
    """Detect crowns with Ultralytics' own pre- and post-processing.

    Parameters
    ----------
    weights : path
        A YOLOv8 ``.pt`` file trained on the class ``tree``.
    cfg : DetectConfig
        Thresholds, input size, batch, threads and device.
    """

    name = "yolo"

    def __init__(self, weights: str | Path, cfg: DetectConfig | None = None) -> None:
        self.cfg = cfg or DetectConfig()
        self.weights = Path(weights)
        self.model = load_yolo(self.weights, threads=self.cfg.threads)
        self.device = _device(self.cfg.device)
        #: the input size: as configured, else the model's training size
        self.imgsz = int(self.cfg.imgsz or self.model.overrides.get("imgsz") or FALLBACK_IMGSZ)

    def detect(self, frames: list[np.ndarray]) -> list[Detections]:
        """Boxes per frame; ``frames`` are (H, W, 3) uint8 BGR.

        Consecutive frames of one size run as one Ultralytics call of up to ``cfg.batch`` frames,
        with Ultralytics' own letterbox and NMS at :attr:`imgsz`.

        Parameters
        ----------
        frames : list of ndarray, shape (H, W, 3), uint8
            BGR frames; their sizes may differ.

        Returns
        -------
        list of Detections
            One per frame, in order: boxes in that frame's pixels, confidence above
            ``cfg.conf_threshold`` (Ultralytics' filter), at most ``cfg.max_det`` boxes; no
            track ids.
        """
        out: list[Detections] = []
        c = self.cfg
        for batch in batches_by_size(frames, c.batch):
            results = self.model.predict(batch, imgsz=self.imgsz, conf=c.conf_threshold, iou=c.iou_threshold,
                                         max_det=c.max_det, rect=c.rect, device=self.device, verbose=False,
                                         half=False)
            for r in results:
                boxes = r.boxes
                out.append(Detections(boxes.xyxy.cpu().numpy(), boxes.conf.cpu().numpy()))
        return out


def _device(device: str) -> str:
    if device != "auto":
        return device
    import torch

    return "cuda:0" if torch.cuda.is_available() else "cpu"
