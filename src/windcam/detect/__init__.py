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

from windcam.detect.config import FALLBACK_IMGSZ, DetectConfig, VegetationConfig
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

    def detect(self, frames: list[np.ndarray]) -> list[Detections]:
        """Find the crowns in each frame.

        Parameters
        ----------
        frames : list of ndarray, shape (H, W, 3), uint8
            BGR frames; their sizes may differ.

        Returns
        -------
        list of Detections
            One per frame, in order, with boxes in that frame's pixels.
        """
        ...


def resolve_weights(spec: str | Path, backend: Backend = "auto") -> tuple[str, Path | None]:
    """``(backend, path)`` for a detector name or file.

    ``default`` → the shipped model (``.onnx`` for ``onnx`` and ``auto``, ``.pt`` for
    ``yolo``); ``yolo`` / ``onnx`` → the shipped model through that backend;
    ``vegetation`` → no file; a path → its suffix picks the backend unless one is
    given.

    Parameters
    ----------
    spec : str or Path
        ``"default"``, ``"yolo"``, ``"onnx"``, ``"vegetation"``, or a ``.pt`` or ``.onnx`` file.
    backend : {"auto", "yolo", "onnx", "vegetation"}, optional
        The backend to use; ``"auto"`` (default) picks it from ``spec``; ``"vegetation"`` wins
        over any ``spec``. With ``"onnx"``, a ``.pt`` path stands for the ``.onnx`` beside it.

    Returns
    -------
    backend : str
        ``"yolo"``, ``"onnx"`` or ``"vegetation"``.
    path : Path or None
        The weights file (None for ``vegetation``). Only the shipped model and the ``.onnx``
        beside a ``.pt`` are checked to exist here; the detector checks any other path.

    Raises
    ------
    DetectorError
        The shipped model is missing from the installation, an ``auto`` path is neither
        ``.pt`` nor ``.onnx``, or no ``.onnx`` lies beside the ``.pt`` given for ``onnx``.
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
    """A ready detector for ``spec`` (see :func:`resolve_weights`).

    Parameters
    ----------
    spec : str or Path, optional
        ``"default"`` (the shipped YOLOv8n tree detector), ``"vegetation"`` (training-free),
        ``"yolo"``, ``"onnx"``, or a ``.pt`` or ``.onnx`` file. Default ``"default"``.
    backend : {"auto", "yolo", "onnx", "vegetation"}, optional
        As for :func:`resolve_weights`. Default ``"auto"``.
    cfg : DetectConfig, optional
        Thresholds, input size, batch, threads, device and the vegetation tuning. Default:
        :class:`DetectConfig`'s defaults.

    Returns
    -------
    Detector
        An :class:`~windcam.detect.onnx.OnnxDetector`, a :class:`~windcam.detect.yolo.YoloDetector`
        or a :class:`~windcam.detect.vegetation.VegetationDetector`.

    Raises
    ------
    DetectorError
        ``spec`` does not resolve, or its weights are missing or cannot be loaded.
    """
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
    """Export a YOLOv8 ``.pt`` to ONNX with dynamic batch and input size.

    The opset is chosen by Ultralytics, and no graph simplifier runs (it would need a
    download); the model is traced on the CPU at ``imgsz``.

    Parameters
    ----------
    weights : str or Path
        A ``.pt`` file, or ``"default"`` / ``"yolo"`` for the shipped model's ``.pt``.
    imgsz : int, optional
        Input size to trace at, px on the long side. Default: the training size recorded in
        the weights (else 640), which the ONNX detector then uses.
    out : str or Path, optional
        Where to move the ``.onnx``. Default: where Ultralytics writes it, beside the ``.pt``
        with the suffix ``.onnx`` — for the shipped model, whose files are never replaced,
        the current folder.

    Returns
    -------
    Path
        The ``.onnx`` file.

    Raises
    ------
    DetectorError
        The weights are missing or cannot be loaded.
    """
    import shutil
    import tempfile
    import warnings

    from windcam.detect.yolo import load_yolo

    kind, found = resolve_weights(weights, "yolo")
    path = Path(str(found))
    shipped = path.resolve().parent == DEFAULT_DETECTOR.parent
    with tempfile.TemporaryDirectory(prefix="windcam-export-") as tmp:
        if shipped:  # Ultralytics writes beside the .pt: export a copy, never over the package's own ONNX
            path = Path(shutil.copy2(path, Path(tmp) / path.name))
            out = Path(out) if out is not None else Path.cwd() / path.with_suffix(".onnx").name
        model = load_yolo(path)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)  # torch's note on the TorchScript exporter
            size = imgsz or int(model.overrides.get("imgsz") or FALLBACK_IMGSZ)
            produced = Path(model.export(format="onnx", dynamic=True, simplify=False, imgsz=size, device="cpu",
                                         verbose=False))
        if out is not None and Path(out) != produced:
            shutil.move(produced, out)
            produced = Path(out)
    return produced
