"""Clips of a built dataset as model inputs: memory-mapped uint8 → [0, 1] → z-score.

The frames are z-scored with the dataset's ``stats.json`` (training split); the flow
channel, for models that take it, is read from ``flow/`` (:mod:`windcam.dataset.flow`) and
z-scored with ``flow/flow.json``, or computed at load time when asked (slower; measured in
``benchmarks/bench_train.py``). :func:`input_tensor` is the one place where a clip becomes
a model input, for training, evaluation and prediction alike.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from windcam.clips import ClipSpec, class_ids
from windcam.dataset.flow import flow_path, read_flow_info
from windcam.errors import DatasetError
from windcam.features.flow import FlowParams, flow_magnitude

__all__ = ["ClipDataset", "Norm", "dataset_clip_spec", "input_tensor", "read_norm"]


@dataclass(frozen=True)
class Norm:
    """z-score of the inputs: frames in [0, 1] units; flow map (None without flow)."""

    mean: float
    std: float
    flow_mean: float | None = None
    flow_std: float | None = None
    flow_params: dict[str, Any] | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"mean": self.mean, "std": self.std, "flow_mean": self.flow_mean, "flow_std": self.flow_std,
                "flow_params": self.flow_params}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Norm:
        return cls(d["mean"], d["std"], d.get("flow_mean"), d.get("flow_std"), d.get("flow_params"))


def read_norm(root: str | Path, *, flow: bool) -> Norm:
    """The normalisation of a dataset: ``stats.json`` and, with ``flow``, ``flow/flow.json``."""
    root = Path(root)
    try:
        stats = json.loads((root / "stats.json").read_text())
    except FileNotFoundError:
        raise DatasetError(f"{root} has no stats.json: not a built dataset") from None
    if not flow:
        return Norm(float(stats["mean"]), float(stats["std"]))
    info = read_flow_info(root)
    if info is None:
        raise DatasetError(f"{root} has no flow channel (flow/flow.json): run `windcam dataset flow {root}` "
                           "or build with `flow: true`")
    return Norm(float(stats["mean"]), float(stats["std"]), float(info["mean"]), float(info["std"]),
                info["params"])  # type: ignore[arg-type]


def dataset_clip_spec(root: str | Path) -> ClipSpec:
    """The :class:`ClipSpec` a dataset was built with (from its ``cfg.yaml``)."""
    import yaml

    from windcam.dataset import DatasetConfig

    path = Path(root) / "cfg.yaml"
    if not path.is_file():
        raise DatasetError(f"{root} has no cfg.yaml: not a built dataset")
    return DatasetConfig.model_validate(yaml.safe_load(path.read_text())).clip


def input_tensor(frames: np.ndarray, norm: Norm, flow_map: np.ndarray | None = None) -> np.ndarray:
    """One model input: (T, H, W) uint8 frames [+ (H, W) flow map in [0, 1]] → (C, H, W) float32
    z-scored, C = T or T + 1 (flow last). With flow in ``norm`` and no map given, the map is
    computed from the frames."""
    x = (np.asarray(frames, np.float32) * np.float32(1 / 255.0) - np.float32(norm.mean)) / np.float32(norm.std)
    if norm.flow_mean is None:
        return x
    if flow_map is None:
        flow_map = flow_magnitude(np.ascontiguousarray(frames), FlowParams(**(norm.flow_params or {})))
    f = (np.asarray(flow_map, np.float32) - np.float32(norm.flow_mean)) / np.float32(norm.flow_std)
    return np.concatenate([x, f[None]], axis=0)


class ClipDataset:
    """One split of a built dataset, indexable: ``ds[i]`` → (input (C, H, W) float32, target).

    Parameters
    ----------
    root : path
        The dataset folder.
    split : {"train", "val", "test"}
    norm : Norm
        Normalisation (the training run's; ``read_norm`` of the training dataset).
    task : {"classification", "regression"}
        Target: class id (int64) or wind, km/h (float32).
    bins_kmh : tuple of float
        Class edges (Table 4.1).
    flow_source : {"stored", "load"}
        Read the stored flow map or compute it from the frames at load time.
    limit : int, optional
        Only the first ``limit`` clips.
    """

    def __init__(self, root: str | Path, split: str, norm: Norm, *, task: str, bins_kmh: tuple[float, ...],
                 flow_source: str = "stored", limit: int | None = None) -> None:
        self.root = Path(root)
        meta = pd.read_csv(self.root / "clips_metadata.csv")
        self.meta = meta[meta["split"] == split].reset_index(drop=True)
        if limit is not None:
            self.meta = self.meta.iloc[:limit].reset_index(drop=True)
        if self.meta.empty:
            raise DatasetError(f"{self.root}: the {split!r} split holds no clips")
        self.split, self.norm, self.task, self.flow_source = split, norm, task, flow_source
        self.wind_kmh = self.meta["wind_kmh"].to_numpy(np.float32)
        self.class_id = class_ids(self.wind_kmh, bins_kmh).astype(np.int64)

    def __len__(self) -> int:
        return len(self.meta)

    def frames(self, i: int) -> np.ndarray:
        return np.load(self.root / self.split / self.meta.at[i, "filename"], mmap_mode="r")

    def __getitem__(self, i: int) -> tuple[np.ndarray, Any]:
        frames = self.frames(i)
        fmap = None
        if self.norm.flow_mean is not None and self.flow_source == "stored":
            fmap = np.load(flow_path(self.root, self.split, self.meta.at[i, "filename"]))
        x = input_tensor(frames, self.norm, fmap)
        y = self.class_id[i] if self.task == "classification" else self.wind_kmh[i]
        return x, y

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self[0][0].shape)
