"""Model registry (timm-style): ``create_model(name, **kw)``, ``list_models()``.

======================  ===========  ==========================================================
name                    in_channels  what
======================  ===========  ==========================================================
``phase1-cnn``          20           Table 4.3: 8 logits (classification) or 1 value (regression)
``motion-cnn``          21           §4.3.4: 20 grey frames + flow channel → 1 value, km/h
``motion-cnn-grey``     20           the motion-cnn without its flow channel (ablation, Table 5.4)
======================  ===========  ==========================================================

Needs the ``[train]`` extra (torch). Checkpoints: :mod:`windcam.models.checkpoint`.
"""

from __future__ import annotations

import difflib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["ModelEntry", "build_model", "create_model", "list_models", "model_entry", "parameter_count"]


@dataclass(frozen=True)
class ModelEntry:
    """A registered architecture: its builder, default input depth, tasks and whether its
    last input channel is the optical-flow map."""

    name: str
    builder: Callable[..., Any]
    in_channels: int
    tasks: tuple[str, ...]
    uses_flow: bool
    summary: str


def _phase1(**kw: Any) -> Any:
    from windcam.clips.labels import n_classes
    from windcam.models.cnn import Phase1CNN

    kw.setdefault("n_classes", n_classes())
    return Phase1CNN(**kw)


def _motion(**kw: Any) -> Any:
    from windcam.models.cnn import MotionCNN

    return MotionCNN(**kw)


def _registry() -> dict[str, ModelEntry]:
    """The entries; their input depth is the clip's frame count (:class:`~windcam.clips.spec.ClipSpec`)
    plus the flow channel where there is one, their classes the wind bins' (Table 4.1)."""
    from windcam.clips.labels import n_classes
    from windcam.clips.spec import ClipSpec

    frames, classes = ClipSpec().n_frames, n_classes()
    return {
        "phase1-cnn": ModelEntry("phase1-cnn", _phase1, frames, ("classification", "regression"), False,
                                 f"Table 4.3: {frames} grey frames -> {classes} wind classes or km/h"),
        "motion-cnn": ModelEntry("motion-cnn", _motion, frames + 1, ("regression",), True,
                                 f"§4.3.4: {frames} grey frames + optical-flow magnitude -> km/h"),
        "motion-cnn-grey": ModelEntry("motion-cnn-grey", _motion, frames, ("regression",), False,
                                      "motion-cnn without the flow channel (grey-only ablation, Table 5.4)"),
    }


_REGISTRY: dict[str, ModelEntry] = _registry()


def list_models() -> list[str]:
    """Registered model names, sorted.

    Returns
    -------
    list of str
        E.g. ``["motion-cnn", "motion-cnn-grey", "phase1-cnn"]``.
    """
    return sorted(_REGISTRY)


def model_entry(name: str) -> ModelEntry:
    """The registry entry of ``name``; ``ValueError`` naming the closest match otherwise.

    Parameters
    ----------
    name : str
        A registered model name (:func:`list_models`).

    Returns
    -------
    ModelEntry
        Its builder, default input depth, tasks and whether it takes the flow channel.

    Raises
    ------
    ValueError
        ``name`` is not registered; the message lists the known names and the closest one.
    """
    try:
        return _REGISTRY[name]
    except KeyError:
        close = difflib.get_close_matches(name, list(_REGISTRY), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ValueError(f"unknown model {name!r} (known: {', '.join(list_models())}){hint}") from None


def create_model(name: str, **kw: Any) -> Any:
    """Build a registered model (a ``torch.nn.Module``); keywords go to its constructor.

    Parameters
    ----------
    name : str
        A registered model name (:func:`list_models`).
    **kw
        Constructor keywords: ``in_channels`` (default: the entry's), ``task``, and for
        ``phase1-cnn`` ``n_classes``.

    Returns
    -------
    torch.nn.Module
        The new model, untrained, in training mode.

    Raises
    ------
    ValueError
        ``name`` is not registered, or the model does not support ``task``.
    """
    entry = model_entry(name)
    kw.setdefault("in_channels", entry.in_channels)
    return entry.builder(**kw)


def build_model(name: str, *, in_channels: int, task: str, bins_kmh: tuple[float, ...]) -> Any:
    """The model a checkpoint header (or a training run) describes.

    A classifier gets one class per bin of ``bins_kmh`` (edges) plus the open top bin.

    Parameters
    ----------
    name : str
        A registered model name.
    in_channels : int
        Input depth: the sampled frames, plus 1 with the flow channel.
    task : {"classification", "regression"}
        What the model outputs.
    bins_kmh : tuple of float
        Upper edges of the wind classes, km/h (:data:`~windcam.clips.labels.BINS_KMH`); used
        only by a model that can classify.

    Returns
    -------
    torch.nn.Module
        The new model, untrained, in training mode.
    """
    from windcam.clips.labels import n_classes

    kw: dict[str, Any] = {"in_channels": in_channels, "task": task}
    if "classification" in model_entry(name).tasks:
        kw["n_classes"] = n_classes(bins_kmh)
    return create_model(name, **kw)


def parameter_count(model: Any) -> int:
    """Trainable parameters of a module.

    Parameters
    ----------
    model : torch.nn.Module
        Any module.

    Returns
    -------
    int
        Elements of the parameters that require gradients.
    """
    return int(sum(p.numel() for p in model.parameters() if p.requires_grad))
