"""The model-input contract: how a clip becomes a model input, and what a class stands for.

:class:`Norm` (the z-score a model was trained with, stored in its header), :func:`input_tensor`
(the one place where a clip of uint8 frames becomes a model input, for training, evaluation,
prediction and the estimate alike: z-scored frames and, for models that take it, the flow
channel), :func:`reader_input` (what any reader reads of a crown's crops: that tensor, or the
crown's motion statistics for a gradient-boosted reader) and :func:`bin_centres_kmh` (the
speed a classifier's class stands for). Training and inference both read it from here; it
needs neither torch nor the training code.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from windcam.clips import BINS_KMH
from windcam.features.crown_motion import crown_motion_features
from windcam.features.flow import FlowParams, flow_magnitude

__all__ = ["CROWN_MOTION", "IDENTITY", "Norm", "bin_centres_kmh", "input_tensor", "reader_input"]


@dataclass(frozen=True)
class Norm:
    """z-score of the inputs: frames in [0, 1] units; flow map (None without flow)."""

    mean: float
    std: float
    flow_mean: float | None = None
    flow_std: float | None = None
    flow_params: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        """The normalisation as a JSON-ready dict, as a checkpoint header stores it.

        Returns
        -------
        dict
            ``mean``, ``std``, ``flow_mean``, ``flow_std`` and ``flow_params`` (None where unset).
        """
        return {"mean": self.mean, "std": self.std, "flow_mean": self.flow_mean, "flow_std": self.flow_std,
                "flow_params": self.flow_params}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Norm:
        """A :class:`Norm` from :meth:`to_dict`'s dict.

        Parameters
        ----------
        d : dict
            ``mean`` and ``std`` (required); ``flow_mean``, ``flow_std`` and ``flow_params``
            (optional, None when absent).

        Returns
        -------
        Norm
        """
        return cls(d["mean"], d["std"], d.get("flow_mean"), d.get("flow_std"), d.get("flow_params"))


def input_tensor(frames: np.ndarray, norm: Norm, flow_map: np.ndarray | None = None) -> np.ndarray:
    """One model input: (T, H, W) uint8 frames [+ (H, W) flow map in [0, 1]] → (C, H, W) float32
    z-scored, C = T or T + 1 (flow last).

    With flow in ``norm`` and no map given, the map is computed from the frames
    (:func:`~windcam.features.flow.flow_magnitude` with ``norm.flow_params``).

    Parameters
    ----------
    frames : ndarray, shape (T, H, W), uint8
        The clip's sampled greyscale frames.
    norm : Norm
        The model's z-score: frames as ``(frames / 255 − mean) / std``; the flow channel, when
        ``norm.flow_mean`` is set, as ``(map − flow_mean) / flow_std``.
    flow_map : ndarray, shape (H, W), float32, optional
        The clip's flow channel in [0, 1], if already computed; ignored without flow in ``norm``.

    Returns
    -------
    ndarray, shape (T, H, W) or (T + 1, H, W), float32
        The z-scored input, flow channel last.
    """
    x = (np.asarray(frames, np.float32) * np.float32(1 / 255.0) - np.float32(norm.mean)) / np.float32(norm.std)
    if norm.flow_mean is None:
        return x
    if flow_map is None:
        flow_map = flow_magnitude(np.ascontiguousarray(frames), FlowParams(**(norm.flow_params or {})))
    f = (np.asarray(flow_map, np.float32) - np.float32(norm.flow_mean)) / np.float32(norm.flow_std)
    return np.concatenate([x, f[None]], axis=0)


#: The header's ``input`` of a reader of crown motion statistics (:mod:`windcam.models.gbm`).
CROWN_MOTION = "crown-motion"
#: The normalisation of a reader that takes no z-scored frames (its header's ``norm`` is null).
IDENTITY = Norm(0.0, 1.0)


def reader_input(frames: np.ndarray, *, header: dict[str, Any], norm: Norm, crown_wh_px: tuple[float, float],
                 sample_hz: float) -> np.ndarray:
    """What the model with ``header`` reads of one crown's crops.

    A reader of crown motion statistics (header ``input``: :data:`CROWN_MOTION`) gets
    :func:`~windcam.features.crown_motion.crown_motion_features`; any other model the
    z-scored tensor of :func:`input_tensor`.

    Parameters
    ----------
    frames : ndarray, shape (T, S, S), uint8
        The crown's sampled luma crops.
    header : dict
        The model's header.
    norm : Norm
        Its normalisation (unused by a statistics reader).
    crown_wh_px : tuple of 2 float
        The crown's box width and height in the frame, px.
    sample_hz : float
        The rate of the sampled frames, frames/s.

    Returns
    -------
    ndarray, shape (F,) float64 or (C, S, S) float32
        The statistics, or the tensor.
    """
    if header.get("input") == CROWN_MOTION:
        return crown_motion_features(frames, crown_wh_px=crown_wh_px, fps=sample_hz)
    return input_tensor(frames, norm)


def bin_centres_kmh(bins: tuple[float, ...] = BINS_KMH) -> np.ndarray:
    """The speed a class stands for (its bin's middle; the open top bin: its edge + half a
    bin width), km/h: the classifier's MAE is computed from these.

    Parameters
    ----------
    bins : tuple of float, optional
        Upper edges of the closed bins, km/h, increasing (at least one). Default
        :data:`~windcam.clips.labels.BINS_KMH`.

    Returns
    -------
    ndarray, shape (len(bins) + 1,), float64
        The centre of each class, km/h; the top bin's uses the width of the last closed bin.
    """
    edges = np.asarray((0.0, *bins))
    centres = (edges[:-1] + edges[1:]) / 2
    return np.append(centres, edges[-1] + (edges[-1] - edges[-2]) / 2)
