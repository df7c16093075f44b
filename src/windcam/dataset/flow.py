"""The optical-flow channel of a built dataset, computed once at build time.

``flow/<split>/<clip>.npy`` holds each clip's flow map (:func:`windcam.features.flow.flow_magnitude`,
(H, W) float16, values in [0, 1]) and ``flow/flow.json`` the :class:`FlowParams` used and
the training split's mean and std of the map (the motion-CNN's z-score for that channel).
Computing it here rather than in the training loader is what keeps the loader faster than
the model (``benchmarks/bench_train.py`` measures both ways). The clips themselves are not
touched, so the dataset's digests stay the same.
"""

from __future__ import annotations

import json
import logging
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from windcam.errors import DatasetError
from windcam.features.flow import FlowParams, flow_magnitude
from windcam.io import atomic_path, write_json_atomic
from windcam.progress import Progress, ProgressUpdate

logger = logging.getLogger(__name__)

__all__ = ["FLOW_DIR", "add_flow", "flow_path", "read_flow_info"]

FLOW_DIR = "flow"


def flow_path(root: str | Path, split: str, filename: str) -> Path:
    """Where the flow map of clip ``filename`` (e.g. ``clip_20240101_120000.npy``) lives."""
    return Path(root) / FLOW_DIR / split / filename


def read_flow_info(root: str | Path) -> dict[str, Any] | None:
    """``flow/flow.json`` of a dataset (params and training mean/std), or None if absent."""
    path = Path(root) / FLOW_DIR / "flow.json"
    return json.loads(path.read_text()) if path.is_file() else None


def _params_of(stored: dict) -> FlowParams | None:
    """The parameters a ``flow.json`` stored, with today's defaults for fields it predates;
    None where they are not valid parameters now."""
    try:
        return FlowParams(**stored)
    except ValueError:  # pydantic's ValidationError: parameters of another version
        return None


def add_flow(root: str | Path, params: FlowParams | None = None, *, progress: Progress | None = None) -> dict:
    """Compute and store the flow channel of every clip of a built dataset.

    Clips whose map already exists with the same parameters are skipped (a rerun resumes).
    Returns the contents of ``flow/flow.json``.
    """
    root = Path(root)
    p = params or FlowParams()
    meta_path = root / "clips_metadata.csv"
    if not meta_path.is_file():
        raise DatasetError(f"{root} is not a finished dataset (no clips_metadata.csv)")
    meta = pd.read_csv(meta_path)
    info = read_flow_info(root)
    # parameters compared as models: a flow.json written before a FlowParams field existed holds its default
    same = info is not None and isinstance(info.get("params"), dict) and _params_of(info["params"]) == p
    total, sq, npix = 0.0, 0.0, 0
    for i, row in enumerate(meta.itertuples()):
        out = flow_path(root, row.split, row.filename)
        if same and out.is_file():
            m = np.load(out).astype(np.float32)
        else:
            frames = np.load(root / row.split / row.filename, mmap_mode="r")
            m = flow_magnitude(np.asarray(frames), p)
            out.parent.mkdir(parents=True, exist_ok=True)
            with atomic_path(out, fsync=False) as tmp, open(tmp, "wb") as f:
                np.save(f, m.astype(np.float16), allow_pickle=False)
            m = m.astype(np.float16).astype(np.float32)
        if row.split == "train":
            total += float(m.sum(dtype=np.float64))
            sq += float((m.astype(np.float64) ** 2).sum())
            npix += m.size
        if progress is not None:
            progress(ProgressUpdate("overall", i + 1, len(meta)))
    mean = total / npix if npix else float("nan")
    std = math.sqrt(max(sq / npix - mean * mean, 0.0)) if npix else float("nan")
    info = {"params": p.model_dump(mode="json"), "mean": mean, "std": std, "clips": len(meta),
            "units": "flow map in [0, 1] (FlowParams.norm)", "stats_split": "train", "dtype": "float16"}
    write_json_atomic(root / FLOW_DIR / "flow.json", info)
    logger.info("flow channel of %d clips in %s (train mean %.4f, std %.4f)", len(meta), root / FLOW_DIR, mean, std)
    return info
