"""Fine-tune YOLOv8 on a YOLO-format dataset with the seed's recipe (§4.3.3), offline."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from windcam.errors import DetectorError

logger = logging.getLogger(__name__)

__all__ = ["SEED_TRAIN_ARGS", "train_detector"]

#: The seed's detector training (§4.3.3): 100 epochs, batch 16, SGD with cosine-annealed lr
#: from 0.01, momentum 0.937, weight decay 5e-4; mosaic 0.5, HSV ±10 %, scale 0.5–1.5,
#: translate ±10 %, rotation ±5°, horizontal flip 0.5; 640 px.
SEED_TRAIN_ARGS: dict[str, Any] = {
    "epochs": 100, "batch": 16, "imgsz": 640, "optimizer": "SGD", "lr0": 0.01, "cos_lr": True,
    "momentum": 0.937, "weight_decay": 5e-4, "mosaic": 0.5, "hsv_h": 0.1, "hsv_s": 0.1, "hsv_v": 0.1,
    "scale": 0.5, "translate": 0.1, "degrees": 5.0, "fliplr": 0.5,
}

#: Settings that keep training offline and reproducible whatever the user overrides:
#: no AMP check (it downloads a model), a fixed seed.
_FORCED: dict[str, Any] = {"amp": False}


def train_detector(data_yaml: str | Path, out: str | Path, *, model: str | Path = "yolov8n.yaml",
                   threads: int | None = 2, device: str = "cpu", **overrides: Any) -> Path:
    """Train a YOLOv8 detector; return the path of its best weights (``OUT/weights/best.pt``).

    Parameters
    ----------
    data_yaml : path
        An Ultralytics dataset file (``windcam detector import`` or ``windcam sim --export-yolo``).
    out : path
        Run folder: weights, ``results.csv`` and Ultralytics' plots.
    model : path or str
        A ``.pt`` to fine-tune, or an architecture ``.yaml`` (``yolov8n.yaml`` …) to train from
        scratch. Never downloaded. Default ``"yolov8n.yaml"``.
    threads : int or None
        Torch CPU threads (Ultralytics would otherwise take ``cpu_count − 1``); None leaves
        torch's setting. Default 2.
    device : str
        Torch device for Ultralytics, e.g. ``"cpu"`` (default), ``"0"`` or ``"cuda:0"``; on the
        CPU data loading stays in the main process (no workers), elsewhere it takes 4 workers.
    **overrides
        Any Ultralytics training argument, replacing :data:`SEED_TRAIN_ARGS` (and the seed 0,
        deterministic run); AMP stays off whatever is given.

    Returns
    -------
    Path
        The best weights, ``OUT/weights/best.pt``.

    Raises
    ------
    DetectorError
        The dataset file is missing, ``model`` cannot be loaded, or training ends without
        best weights.
    """
    from windcam.detect.yolo import load_yolo

    data_yaml, out = Path(data_yaml), Path(out).resolve()
    if not data_yaml.is_file():
        raise DetectorError(f"detector dataset {data_yaml} does not exist (expected a data.yaml from "
                            "'windcam detector import' or the simulator's YOLO export)")
    yolo = load_yolo(model, threads=threads)
    args = {**SEED_TRAIN_ARGS, "seed": 0, "deterministic": True, "workers": 0 if device == "cpu" else 4,
            **overrides, **_FORCED}
    args.update(data=str(data_yaml.resolve()), project=str(out.parent), name=out.name, exist_ok=True,
                device=device, verbose=False)
    logger.info("training %s on %s for %s epochs at %s px", model, data_yaml, args["epochs"], args["imgsz"])
    yolo.train(**args)
    best = out / "weights" / "best.pt"
    if not best.is_file():
        raise DetectorError(f"detector training in {out} finished without {best}")
    return best
