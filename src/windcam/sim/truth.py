"""The simulator's truth tables: reading and writing them, and the true wind per clip window.

A truth table (``truth/<video stem>.csv.gz`` of a ``windcam sim`` run) holds one row per
frame and visible tree: the wind at that tree, its box and how much of it is in view. This
module is what evaluation and inspection read them with; it needs none of the renderer.
"""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pandas as pd

from windcam.clips import ClipSpec
from windcam.io import write_bytes_atomic

__all__ = ["read_truth", "window_truth", "write_truth"]


def window_truth(truth: pd.DataFrame, fps: float, n_frames: int, *, clip: ClipSpec | None = None,
                 min_visible: float = 0.5) -> pd.DataFrame:
    """True mean local wind per window of ``clip`` (over the frames the window spans and the
    trees at least ``min_visible`` in view), km/h.

    Returns
    -------
    pandas.DataFrame
        ``start_s``, ``mid_s`` (window start and label time, s from the first frame) and
        ``true_wind_kmh`` (NaN where no tree is in view), one row per window.
    """
    clip = clip or ClipSpec()
    usable = truth[truth["visible_frac"] >= min_visible]
    values = usable.groupby("frame")["wind_kmh"].mean().reindex(np.arange(n_frames)).to_numpy()
    ranges = clip.frame_ranges(n_frames, fps)
    means = [float(np.nanmean(values[a:b])) if np.isfinite(values[a:b]).any() else np.nan for a, b in ranges]
    starts = clip.window_starts(n_frames / fps)
    return pd.DataFrame({"start_s": starts, "mid_s": starts + clip.t_mid_offset_s,
                         "true_wind_kmh": np.asarray(means, float)})


def write_truth(path: str | Path, truth: pd.DataFrame) -> Path:
    """Write a truth table as gzip-compressed CSV (deterministic bytes: no time or name in
    the gzip header; floats in shortest round-trip form), atomically."""
    text = truth.to_csv(index=False, lineterminator="\n")
    return write_bytes_atomic(path, gzip.compress(text.encode("utf-8"), compresslevel=6, mtime=0))


def read_truth(path: str | Path) -> pd.DataFrame:
    """Read a truth table written by :func:`write_truth` (``time_utc`` as UTC timestamps)."""
    table = pd.read_csv(path, compression="gzip")
    if "time_utc" in table.columns:
        table["time_utc"] = pd.to_datetime(table["time_utc"], utc=True, format="ISO8601")
    return table
