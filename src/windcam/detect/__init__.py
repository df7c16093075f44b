"""Tree-crown detection (seed §4.3.2–4.3.3, SPEC §5).

:class:`Detections` holds one frame's boxes; every detector has
``detect(frames) -> list[Detections]``. Backends: ``yolo`` (Ultralytics on a ``.pt``),
``onnx`` (an exported model on ONNX Runtime, no torch) and ``vegetation`` (training-free).
:func:`open_detector` turns a name or path into one: ``default`` is the shipped YOLOv8n
tree detector (trained on simulator scenes, see ``docs/models.md``), ``vegetation`` the
training-free one, anything else a ``.pt`` or ``.onnx`` file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal, Protocol

import numpy as np

from windcam.detect.config import DetectConfig, VegetationConfig
from windcam.detect.detections import Detections
from windcam.errors import DetectorError

__all__ = ["DEFAULT_DETECTOR", "DetectConfig", "Detections", "Detector", "VegetationConfig", "export_detector",
           "open_detector", "resolve_weights"]

#: The shipped detector's files (package assets), without suffix.
DEFAULT_DETECTOR = Path(__file__).resolve().parent.parent / "assets" / "detector" / "tree-yolov8n"

Backend = Literal["auto", "yolo", "onnx", "vegetation"]


class Detector(Protocol):
    """Anything that finds crowns: (H, W, 3) uint8 BGR frames in, one Detections each out."""

    name: str

    def detect(self, frames: list[np.ndarray]) -> list[Detections]: ...


def resolve_weights(spec: str | Path, backend: Backend = "auto") -> tuple[str, Path | None]:
    """``(backend, path)`` for a detector name or file.

    ``default`` → the shipped model (``.onnx`` for ``onnx`` and ``auto``, ``.pt`` for
    ``yolo``); ``yolo`` / ``onnx`` → the shipped model through that backend;
    ``vegetation`` → no file; a path → its suffix picks the backend unless one is
    given.
    """
    text = str(spec)
    if text == "vegetation" or backend == "vegetation":
        return "vegetation", None
    if text in ("yolo", "onnx"):  # the shipped model through that backend
        text, backend = "default", text  # type: ignore[assignment]
    if text == "default":
        chosen = "yolo" if backend == "yolo" else "onnx"
        path = DEFAULT_DETECTOR.with_suffix(".pt" if chosen == "yolo" else ".onnx")
        if not path.is_file():
            raise DetectorError(f"the shipped detector {path} is missing from this installation")
        return chosen, path
    path = Path(text)
    if backend == "auto":
        if path.suffix == ".onnx":
            return "onnx", path
        if path.suffix == ".pt":
            return "yolo", path
        raise DetectorError(f"detector {text!r}: expected 'default', 'vegetation', a .pt or an .onnx file")
    if backend == "onnx" and path.suffix == ".pt":
        onnx = path.with_suffix(".onnx")
        if not onnx.is_file():
            raise DetectorError(f"ONNX model {onnx} does not exist (backend); export {path} to ONNX first "
                                "with windcam detector export", settings=("backend",))
        return "onnx", onnx
    return backend, path


def open_detector(spec: str | Path = "default", *, backend: Backend = "auto",
                  cfg: DetectConfig | None = None) -> Detector:
    """A ready detector for ``spec`` (see :func:`resolve_weights`)."""
    kind, path = resolve_weights(spec, backend)
    if kind == "vegetation":
        from windcam.detect.vegetation import VegetationDetector

        return VegetationDetector(cfg)
    if kind == "onnx":
        from windcam.detect.onnx import OnnxDetector

        return OnnxDetector(path, cfg)  # type: ignore[arg-type]
    from windcam.detect.yolo import YoloDetector

    return YoloDetector(path, cfg)  # type: ignore[arg-type]


def export_detector(weights: str | Path, *, imgsz: int | None = None, out: str | Path | None = None) -> Path:
    """Export a YOLOv8 ``.pt`` to ONNX with dynamic batch and input size (opset chosen by
    Ultralytics, no graph simplifier: it would need a download), traced at ``imgsz``
    (default: the training size, which the ONNX detector then uses). Returns the ``.onnx``."""
    import warnings

    from windcam.detect.yolo import load_yolo

    kind, path = resolve_weights(weights, "yolo")
    model = load_yolo(path)  # type: ignore[arg-type]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # torch's note on the TorchScript exporter
        size = imgsz or int(model.overrides.get("imgsz") or 640)
        produced = Path(model.export(format="onnx", dynamic=True, simplify=False, imgsz=size, device="cpu",
                                     verbose=False))
    if out is not None and Path(out) != produced:
        produced.replace(out)
        produced = Path(out)
    return produced
