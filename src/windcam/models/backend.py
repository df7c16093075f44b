"""Inference backends: PyTorch, or ONNX Runtime for fast CPU inference without torch.

Both take a batch of model inputs (N, C, H, W) float32 (from
:func:`windcam.models.inputs.input_tensor`) and return the raw outputs: (N, classes) logits or
(N,) km/h. ``windcam export CHECKPOINT --onnx`` writes ``MODEL.onnx`` beside the
checkpoint, carrying the same windcam header in its metadata.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from windcam.errors import CheckpointError

__all__ = ["Backend", "OnnxBackend", "TorchBackend", "export_onnx", "open_backend", "wind_kmh"]

ONNX_META_KEY = "windcam"


def wind_kmh(raw: np.ndarray) -> np.ndarray:
    """A regression model's raw outputs as wind speeds, km/h.

    Clipped at 0, since a wind speed is never negative (a model extrapolating below its
    calmest training clips can output one). Count the clipped ones with ``raw < 0``.

    Parameters
    ----------
    raw : ndarray, shape (N,) or (N, 1)
        A regression backend's outputs, km/h.

    Returns
    -------
    ndarray, shape (N,), float64
        Wind speeds, km/h, ≥ 0.
    """
    return np.maximum(np.asarray(raw, np.float64).reshape(-1), 0.0)


class Backend(Protocol):
    header: dict[str, Any]

    def __call__(self, batch: np.ndarray) -> np.ndarray: ...


class TorchBackend:
    """A checkpoint's model in PyTorch (eval mode, no gradients)."""

    def __init__(self, checkpoint: str | Path, *, device: str = "cpu", threads: int | None = None) -> None:
        import torch

        from windcam.models.checkpoint import load_checkpoint

        ck = load_checkpoint(checkpoint)
        if threads:
            torch.set_num_threads(threads)
        self.header, self.device = ck.header, device
        self.model = ck.build_model().to(device)

    def __call__(self, batch: np.ndarray) -> np.ndarray:
        import torch

        with torch.inference_mode():
            return self.model(torch.from_numpy(np.ascontiguousarray(batch, np.float32)).to(self.device)).cpu().numpy()


class OnnxBackend:
    """An exported model in ONNX Runtime (CPU)."""

    def __init__(self, path: str | Path, *, threads: int | None = None) -> None:
        import onnxruntime as ort

        path = Path(path)
        if not path.is_file():
            raise CheckpointError(f"ONNX model {path} does not exist: export the checkpoint to ONNX first "
                                  "(windcam export)")
        opts = ort.SessionOptions()
        if threads:
            opts.intra_op_num_threads = threads
            opts.inter_op_num_threads = 1
        try:
            self.session = ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
        except Exception as exc:  # onnxruntime raises its own Fail/InvalidGraph types
            raise CheckpointError(f"{path} is not a loadable ONNX model: {str(exc).splitlines()[0]}") from None
        meta = self.session.get_modelmeta().custom_metadata_map
        if ONNX_META_KEY not in meta:
            raise CheckpointError(f"{path} is an ONNX model without a windcam header (export it with windcam)")
        self.header = json.loads(meta[ONNX_META_KEY])
        self.input = self.session.get_inputs()[0].name

    def __call__(self, batch: np.ndarray) -> np.ndarray:
        out = self.session.run(None, {self.input: np.ascontiguousarray(batch, np.float32)})[0]
        return out


def export_onnx(checkpoint: str | Path, out: str | Path | None = None, *, opset: int = 18) -> Path:
    """Export a checkpoint to ONNX (dynamic batch), with its header in the model metadata.

    The graph is traced at batch 1 and the header's clip size; the header is stored as
    JSON under the metadata key ``windcam``.

    Parameters
    ----------
    checkpoint : str or Path
        A windcam ``.safetensors`` checkpoint (:func:`~windcam.models.checkpoint.load_checkpoint`).
    out : str or Path, optional
        The ``.onnx`` file to write (atomically). Default: the checkpoint's path with the
        suffix ``.onnx``.
    opset : int, optional
        ONNX opset version. Default 18.

    Returns
    -------
    Path
        The ``.onnx`` file.

    Raises
    ------
    CheckpointError
        The checkpoint cannot be loaded.
    """
    import warnings

    import onnx
    import torch

    from windcam.models.checkpoint import load_checkpoint

    ck = load_checkpoint(checkpoint)
    model = ck.build_model()
    size = int(ck.header["clip"]["out_size"])
    dummy = torch.zeros(1, int(ck.header["in_channels"]), size, size)
    out = Path(out) if out is not None else Path(checkpoint).with_suffix(".onnx")
    from windcam.io import atomic_path

    with atomic_path(out) as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(model, (dummy,), str(tmp), input_names=["clip"], output_names=["output"],
                          dynamic_axes={"clip": {0: "batch"}, "output": {0: "batch"}}, opset_version=opset,
                          dynamo=False)
        proto = onnx.load(str(tmp))
        entry = proto.metadata_props.add()
        entry.key, entry.value = ONNX_META_KEY, json.dumps(ck.header, sort_keys=True)
        onnx.save(proto, str(tmp))
    return out


def _is_gbm_file(path: Path) -> bool:
    """Whether a safetensors file is a gradient-boosted reader (its header is read; nothing
    else, and nothing at all of a missing or foreign file, which the backend then refuses)."""
    from windcam.models.checkpoint import read_header
    from windcam.models.gbm import is_gbm_header

    try:
        return is_gbm_header(read_header(path))
    except CheckpointError:
        return False


def open_backend(path: str | Path, *, backend: str = "torch", threads: int | None = None,
                 device: str = "cpu") -> Backend:
    """An inference backend for a model file.

    ``backend="torch"``: a checkpoint; ``"onnx"``: its exported ``.onnx`` (the path may name
    either; for a ``.safetensors`` path the ``.onnx`` beside it is used). A gradient-boosted
    reader (:mod:`windcam.models.gbm`) is read with numpy whatever ``backend`` says. Either takes a
    batch (N, C, H, W) float32 and returns the raw outputs, (N, classes) logits or (N,) km/h.

    Parameters
    ----------
    path : str or Path
        The checkpoint, or its ``.onnx`` export.
    backend : {"torch", "onnx"}, optional
        PyTorch (default) or ONNX Runtime.
    threads : int, optional
        CPU threads for inference (torch's are set process-wide). Default: the library's own
        choice.
    device : str, optional
        Torch device, e.g. ``"cpu"`` (default) or ``"cuda"``; ignored for ``onnx``.

    Returns
    -------
    Backend
        A :class:`TorchBackend`, an :class:`OnnxBackend` or a
        :class:`~windcam.models.gbm.GbmBackend`, with the model's ``header``.

    Raises
    ------
    CheckpointError
        ``backend`` is neither, or the model file is missing, not loadable or without a
        windcam header.
    """
    path = Path(path)
    if path.suffix == ".safetensors" and _is_gbm_file(path):  # trees, read with numpy on any backend
        from windcam.models.gbm import GbmBackend

        return GbmBackend(path)
    if backend == "onnx":
        onnx_path = path if path.suffix == ".onnx" else path.with_suffix(".onnx")
        return OnnxBackend(onnx_path, threads=threads)
    if backend != "torch":
        raise CheckpointError(f"backend must be 'torch' or 'onnx', got {backend!r}", settings=("backend",))
    return TorchBackend(path, device=device, threads=threads)
