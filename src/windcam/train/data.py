"""Clips of a built dataset as model inputs: memory-mapped uint8 → [0, 1] → z-score.

The frames are z-scored with the dataset's ``stats.json`` (training split); the flow
channel, for models that take it, is read from ``flow/`` (:mod:`windcam.dataset.flow`) and
z-scored with ``flow/flow.json``, or computed at load time when asked (slower; measured in
``benchmarks/bench_train.py``), through :func:`windcam.models.inputs.input_tensor`, the one
place where a clip becomes a model input (re-exported here with :class:`Norm`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from windcam.clips import ClipSpec, class_ids
from windcam.dataset.flow import flow_path, read_flow_info
from windcam.errors import DatasetError
from windcam.models.inputs import Norm, input_tensor

if TYPE_CHECKING:
    from windcam.dataset import DatasetConfig

__all__ = ["ClipDataset", "Norm", "dataset_clip_spec", "input_tensor", "read_norm"]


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
                info["params"])


def dataset_config(root: str | Path) -> DatasetConfig:
    """The :class:`~windcam.dataset.DatasetConfig` a dataset was built with (its ``cfg.yaml``):
    its clips' sampling and its wind classes' edges."""
    import yaml

    from windcam.dataset import DatasetConfig

    path = Path(root) / "cfg.yaml"
    if not path.is_file():
        raise DatasetError(f"{root} has no cfg.yaml: not a built dataset")
    return DatasetConfig.model_validate(yaml.safe_load(path.read_text()))


def dataset_clip_spec(root: str | Path) -> ClipSpec:
    """The :class:`ClipSpec` a dataset was built with (from its ``cfg.yaml``)."""
    return dataset_config(root).clip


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
        from windcam.dataset.layout import read_clips_metadata

        self.meta = read_clips_metadata(self.root, split=split, check_files=True)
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
