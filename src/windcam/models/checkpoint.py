"""Safe, self-describing checkpoints: one safetensors file per model.

The file holds the weights (``model.*``) and, for the ``last`` checkpoint of a run, the
optimiser's tensors (``optim.*``); its safetensors metadata holds one JSON header under
the key ``windcam``: model name, input channels, task, bins, normalisation, the
:class:`~windcam.clips.ClipSpec`, flow parameters, training history, package versions
and the training data's digest (see :func:`make_header`).

Loading never unpickles. The first bytes are checked before anything is parsed: a
pickle, a zip (``torch.save``) or any other file is refused with a
:class:`~windcam.errors.CheckpointError` and never executed.
"""

from __future__ import annotations

import json
import platform
import struct
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from windcam import __version__
from windcam.errors import CheckpointError
from windcam.io import atomic_path

__all__ = ["FORMAT", "Checkpoint", "check_compatible", "header_digest", "load_checkpoint", "package_versions",
           "read_header", "save_checkpoint"]

FORMAT = "windcam-checkpoint/1"
_MAX_HEADER = 100 * 2**20


def package_versions() -> dict[str, str]:
    """Versions recorded in every checkpoint.

    Returns
    -------
    dict of str to str
        ``windcam`` and ``python``, and each of torch, numpy, opencv-python-headless,
        onnxruntime, safetensors and scikit-learn that is installed.
    """
    import importlib.metadata as md

    out = {"windcam": __version__, "python": platform.python_version()}
    for pkg in ("torch", "numpy", "opencv-python-headless", "onnxruntime", "safetensors", "scikit-learn"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            continue
    return out


@dataclass(frozen=True)
class Checkpoint:
    """A loaded checkpoint: its header and tensors (numpy arrays, by name)."""

    path: Path
    header: dict[str, Any]
    tensors: dict[str, np.ndarray]

    @property
    def model_state(self) -> dict[str, np.ndarray]:
        return {k[len("model."):]: v for k, v in self.tensors.items() if k.startswith("model.")}

    @property
    def optim_tensors(self) -> dict[str, np.ndarray]:
        return {k[len("optim."):]: v for k, v in self.tensors.items() if k.startswith("optim.")}

    def build_model(self) -> Any:
        """The model with its weights, in eval mode (needs torch).

        Returns
        -------
        torch.nn.Module
            The header's architecture (:func:`~windcam.models.build_model`) with the
            checkpoint's ``model.*`` weights loaded strictly, in eval mode, on the CPU.

        Raises
        ------
        CheckpointError
            The weights do not fit the architecture.
        """
        import torch

        from windcam.models import build_model

        h = self.header
        model = build_model(h["model"], in_channels=h["in_channels"], task=h["task"], bins_kmh=tuple(h["bins_kmh"]))
        state = {k: torch.from_numpy(np.ascontiguousarray(v)) for k, v in self.model_state.items()}
        try:
            model.load_state_dict(state, strict=True)
        except RuntimeError as exc:
            raise CheckpointError(f"{self.path}: weights do not fit {h['model']} "
                                  f"(in_channels {h['in_channels']}): {str(exc).splitlines()[0]}") from None
        return model.eval()


def header_digest(header: dict[str, Any]) -> str:
    """A model's identity, the same for its checkpoint and its ONNX export (which carry the
    same header): the sha256 of the header's canonical JSON, 16 hex digits.

    Parameters
    ----------
    header : dict
        A checkpoint header (keys sorted for the JSON; values JSON can't write are taken
        as their ``str``).

    Returns
    -------
    str
        The first 16 hex digits of the digest.
    """
    import hashlib
    import json

    return hashlib.sha256(json.dumps(header, sort_keys=True, default=str).encode()).hexdigest()[:16]


def save_checkpoint(path: str | Path, header: dict[str, Any], tensors: dict[str, Any]) -> Path:
    """Write ``tensors`` (name → torch tensor or numpy array) and ``header`` atomically.

    Parameters
    ----------
    path : str or Path
        The ``.safetensors`` file to write.
    header : dict
        The windcam header (``model``, ``in_channels``, ``task``, ``bins_kmh``, ``norm``,
        ``clip``, …, as training writes it); it is stored as JSON under the metadata key
        ``windcam``, with ``format`` set to :data:`FORMAT` (the format this function writes).
    tensors : dict of str to tensor or ndarray
        ``model.*`` weights and, for a run's ``last`` checkpoint, ``optim.*`` tensors; torch
        tensors are detached and copied to the CPU.

    Returns
    -------
    Path
        ``path``.
    """
    from safetensors.numpy import save_file

    arrays = {}
    for name, t in tensors.items():
        a = t.detach().cpu().numpy() if hasattr(t, "detach") else np.asarray(t)
        arrays[name] = np.ascontiguousarray(a)
    meta = {"windcam": json.dumps({**header, "format": FORMAT}, sort_keys=True)}  # this writer's format
    path = Path(path)
    with atomic_path(path) as tmp:
        save_file(arrays, str(tmp), metadata=meta)
    return path


def _sniff(path: Path) -> None:
    """Refuse anything that is not a safetensors file, before parsing it."""
    try:
        with open(path, "rb") as f:
            head = f.read(9)
            size = path.stat().st_size
    except OSError as exc:
        raise CheckpointError(f"cannot read checkpoint {path}: {exc.strerror}") from None
    if len(head) < 9 or head[8:9] != b"{":  # a safetensors file: 8-byte header length, then its JSON
        what = ("a pickle" if head[:1] == b"\x80" else "a zip archive (torch.save)" if head[:2] == b"PK"
                else "not a safetensors file")
        raise CheckpointError(f"{path} is {what}: windcam loads only its own safetensors checkpoints "
                              "(pickle files are refused without being read)")
    (n,) = struct.unpack("<Q", head[:8])
    if n > min(_MAX_HEADER, size - 8):
        raise CheckpointError(f"{path}: safetensors header length {n} does not fit the {size}-byte file")


def read_header(path: str | Path) -> dict[str, Any]:
    """A checkpoint's windcam header, without reading its tensors.

    Parameters
    ----------
    path : str or Path
        A ``.safetensors`` file written by :func:`save_checkpoint`.

    Returns
    -------
    dict

    Raises
    ------
    CheckpointError
        As :func:`load_checkpoint`.
    """
    return _open(Path(path), tensors=False)[0]


def _open(path: Path, *, tensors: bool) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    from safetensors import SafetensorError, safe_open
    from safetensors.numpy import load_file

    if not path.is_file():
        raise CheckpointError(f"checkpoint {path} does not exist")
    _sniff(path)
    try:
        with safe_open(str(path), framework="numpy") as f:
            meta = f.metadata() or {}
        arrays = load_file(str(path)) if tensors else {}
    except (SafetensorError, OSError, ValueError) as exc:
        raise CheckpointError(f"{path}: damaged safetensors file ({exc})") from None
    try:
        header = json.loads(meta["windcam"])
    except (KeyError, json.JSONDecodeError):
        raise CheckpointError(f"{path} is a safetensors file without a windcam header "
                              "(expected metadata key 'windcam')") from None
    if header.get("format") != FORMAT:
        raise CheckpointError(f"{path}: checkpoint format {header.get('format')!r}, expected {FORMAT!r}")
    return header, arrays


def load_checkpoint(path: str | Path) -> Checkpoint:
    """Read a windcam checkpoint without unpickling anything.

    Parameters
    ----------
    path : str or Path
        A ``.safetensors`` file written by :func:`save_checkpoint`.

    Returns
    -------
    Checkpoint
        Its header and its tensors as numpy arrays, by name.

    Raises
    ------
    CheckpointError
        The file is missing, a pickle/zip or other non-safetensors file, damaged, or has no
        windcam header.
    """
    path = Path(path)
    header, tensors = _open(path, tensors=True)
    return Checkpoint(path, header, tensors)


def check_compatible(header: dict[str, Any], *, in_channels: int, clip: dict[str, Any], where: str) -> None:
    """Raise :class:`CheckpointError` naming every difference between the checkpoint and
    the data (input channels, frames, output size, clip length).

    Parameters
    ----------
    header : dict
        The checkpoint's header.
    in_channels : int
        The data's input depth.
    clip : dict
        The data's :class:`~windcam.clips.spec.ClipSpec` as a dict; ``n_frames``,
        ``out_size`` and ``clip_s`` are compared.
    where : str
        What the data is, for the message (e.g. ``"the dataset"``).

    Raises
    ------
    CheckpointError
        Anything compared differs; the message lists every difference.
    """
    diffs = []
    if header["in_channels"] != in_channels:
        diffs.append(f"input channels {header['in_channels']} vs {in_channels}")
    for key in ("n_frames", "out_size", "clip_s"):
        a, b = header["clip"].get(key), clip.get(key)
        if a != b:
            diffs.append(f"clip.{key} {a} vs {b}")
    if diffs:
        raise CheckpointError(f"checkpoint and {where} differ: " + "; ".join(diffs) + " (checkpoint vs data)")
