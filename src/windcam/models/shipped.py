"""The motion models shipped with windcam (package assets, see ``docs/models.md``).

``default`` is the shipped ``motion-cnn`` (20 grey frames + flow channel → km/h), trained
on simulator single-tree clips only, as the seed trained its motion model on Phase 1 data
(§4.3.5); ``default-grey`` is its 20-channel twin without the flow channel, for the
ablation of Table 5.4; ``default-moving`` is a ``motion-cnn`` that has also seen crowns
from simulated drives, cut as ``windcam estimate`` meets them, for the trees seen from a
moving camera (``windcam estimate --moving-model default-moving``; opt-in). Each ships as
a ``.safetensors`` checkpoint (PyTorch) and its ``.onnx`` export (ONNX Runtime, no torch
needed).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from windcam.errors import CheckpointError

__all__ = ["MOTION_ASSETS", "SHIPPED_LOWER_BOUND_KMH", "SHIPPED_MOTION", "SHIPPED_TREES", "is_shipped",
           "lower_bound_kmh", "resolve_motion_model"]

#: Folder of the shipped motion models.
MOTION_ASSETS = Path(__file__).resolve().parent.parent / "assets" / "motion"
#: Shipped name → file stem in :data:`MOTION_ASSETS`.
SHIPPED_MOTION = {"default": "motion-gbm", "default-cnn": "motion-cnn", "default-grey": "motion-cnn-grey",
                  "default-moving": "motion-cnn-moving"}

#: Above this reading, km/h, a shipped motion model's reading is a lower bound. They were
#: trained on simulated days of 2-50 km/h mean wind (station labels up to 63 km/h); on
#: simulated storm days of 45-100 km/h `default` reads 30-55 km/h (median 43) whatever the
#: wind, while on held-out ordinary days 6 % of its readings exceed 40, all of them of winds
#: of 20-41 km/h (docs/notes/storms.md).
SHIPPED_LOWER_BOUND_KMH = 40.0

#: The shipped readers that are trees (one ``.safetensors`` file, no ONNX export).
SHIPPED_TREES = frozenset({"motion-gbm"})

ModelBackend = Literal["auto", "torch", "onnx"]


def is_shipped(path: str | Path | None) -> bool:
    """Whether the model file ``path`` is one of the shipped ones (under :data:`MOTION_ASSETS`).

    Parameters
    ----------
    path : str or Path or None
        A motion model file, as :func:`resolve_motion_model` returns it (None: a model not
        read from a file).

    Returns
    -------
    bool
    """
    return path is not None and Path(str(path)).resolve().parent == MOTION_ASSETS


def lower_bound_kmh(path: str | Path | None, header: dict[str, Any] | None = None) -> float | None:
    """The reading above which a motion model reads a lower bound, km/h.

    A model whose header records the strongest wind it was trained on (``label_max_kmh``, as
    a gradient-boosted reader's does) reads a lower bound above it; a shipped CNN above
    :data:`SHIPPED_LOWER_BOUND_KMH`; your own CNN makes no claim.

    Parameters
    ----------
    path : str or Path or None
        A motion model file.
    header : dict, optional
        Its header.

    Returns
    -------
    float or None
    """
    if header and header.get("label_max_kmh") is not None:
        return float(header["label_max_kmh"])
    return SHIPPED_LOWER_BOUND_KMH if is_shipped(path) else None


def resolve_motion_model(spec: str | Path, backend: ModelBackend = "auto") -> tuple[str, Path]:
    """``(backend, path)`` for a motion model name or file.

    A shipped name (``default``, ``default-grey``, ``default-moving``) or a path; ``auto`` picks ONNX Runtime
    for an ``.onnx`` path and for shipped models (faster on CPU, no torch), PyTorch for a
    checkpoint.

    Parameters
    ----------
    spec : str or Path
        A shipped name (:data:`SHIPPED_MOTION`) or a model file (``.safetensors`` or ``.onnx``).
    backend : {"auto", "torch", "onnx"}, optional
        The backend to use. Default ``"auto"``.

    Returns
    -------
    backend : str
        ``"torch"`` or ``"onnx"``; ``"numpy"`` for a shipped gradient-boosted reader
        (:data:`SHIPPED_TREES`, read by :class:`~windcam.models.gbm.GbmBackend` on any backend).
    path : Path
        The shipped model's ``.safetensors`` or ``.onnx`` file; a path given is returned as
        it is, unchecked.

    Raises
    ------
    CheckpointError
        A shipped model is missing from the installation, or ``backend`` is not one of the
        three.
    """
    text = str(spec)
    if text in SHIPPED_MOTION and SHIPPED_MOTION[text] in SHIPPED_TREES:
        path = (MOTION_ASSETS / SHIPPED_MOTION[text]).with_suffix(".safetensors")
        if not path.is_file():
            raise CheckpointError(f"the shipped motion model {path} is missing from this installation")
        return "numpy", path
    if text in SHIPPED_MOTION:
        stem = MOTION_ASSETS / SHIPPED_MOTION[text]
        chosen = "torch" if backend == "torch" else "onnx"
        path = stem.with_suffix(".safetensors" if chosen == "torch" else ".onnx")
        if not path.is_file():
            raise CheckpointError(f"the shipped motion model {path} is missing from this installation")
        return chosen, path
    path = Path(text)
    if backend == "auto":
        return ("onnx" if path.suffix == ".onnx" else "torch"), path
    if backend not in ("torch", "onnx"):
        raise CheckpointError(f"model backend must be auto, torch or onnx, got {backend!r}", settings=("backend",))
    return backend, path
