"""The classical optical-flow baseline: wind from how much the crown moves, no learning
beyond a monotone curve.

Feature: the mean of a clip's flow channel (:func:`windcam.features.flow.flow_magnitude`,
the same call as the motion-CNN's 21st channel, so the same crop and normalisation).
Model: an isotonic (non-decreasing) regression of km/h on that feature, fitted on the
training days' clips (:class:`sklearn.isotonic.IsotonicRegression`, clipped outside the
fitted range). :class:`FlowBaselineBackend` wraps it as a motion-model backend, so
``windcam.estimate`` runs it on exactly the trees and segments the CNN sees.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from windcam.errors import DatasetError

__all__ = ["FlowBaseline", "FlowBaselineBackend", "dataset_flow_features", "fit_flow_baseline"]


@dataclass(frozen=True)
class FlowBaseline:
    """A fitted monotone curve: ``feature_knots`` (k,) mean flow-map value → ``wind_knots_kmh`` (k,)."""

    feature_knots: np.ndarray
    wind_knots_kmh: np.ndarray

    def predict(self, feature: np.ndarray) -> np.ndarray:
        """km/h for mean flow-map values (any shape); flat beyond the fitted range."""
        return np.interp(np.asarray(feature, np.float64), self.feature_knots, self.wind_knots_kmh)

    def to_dict(self) -> dict[str, list[float]]:
        return {"feature_knots": self.feature_knots.tolist(), "wind_knots_kmh": self.wind_knots_kmh.tolist()}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> FlowBaseline:
        return cls(np.asarray(d["feature_knots"], np.float64), np.asarray(d["wind_knots_kmh"], np.float64))


def fit_flow_baseline(feature: np.ndarray, wind_kmh: np.ndarray) -> FlowBaseline:
    """Fit the isotonic curve on training clips: ``feature`` (n,) mean flow, ``wind_kmh`` (n,) labels."""
    from sklearn.isotonic import IsotonicRegression

    x, y = np.asarray(feature, np.float64), np.asarray(wind_kmh, np.float64)
    if x.size < 2:
        raise DatasetError(f"the flow baseline needs at least 2 training clips, got {x.size}")
    iso = IsotonicRegression(increasing=True, out_of_bounds="clip").fit(x, y)
    return FlowBaseline(np.asarray(iso.X_thresholds_, np.float64), np.asarray(iso.y_thresholds_, np.float64))


def dataset_flow_features(root: str | Path, split: str) -> pd.DataFrame:
    """One split's clips (``clips_metadata.csv`` rows) with ``flow_mean``, the mean of each
    clip's stored flow map (a dataset built with ``flow: true``)."""
    from windcam.dataset.flow import flow_path

    root = Path(root)
    from windcam.dataset.layout import read_clips_metadata

    meta = read_clips_metadata(root)
    meta = meta[meta["split"] == split].reset_index(drop=True)
    values = []
    for row in meta.itertuples():
        path = flow_path(root, split, row.filename)
        if not path.is_file():
            raise DatasetError(f"{path} is missing: the flow baseline needs the dataset's flow channel "
                               "(build with flow: true)")
        values.append(float(np.load(path).astype(np.float32).mean()))
    return meta.assign(flow_mean=np.asarray(values, np.float64))


class FlowBaselineBackend:
    """The baseline as a motion-model backend: (N, T + 1, S, S) z-scored inputs (flow last,
    as :func:`windcam.models.inputs.input_tensor` builds them with ``norm``) → (N,) km/h."""

    def __init__(self, baseline: FlowBaseline, *, norm: Any, header: dict[str, Any]) -> None:
        if norm.flow_mean is None:
            raise DatasetError("the flow baseline needs a normalisation with the flow channel")
        self.baseline, self.norm = baseline, norm
        self.header = {**header, "model": "flow-isotonic"}

    def __call__(self, batch: np.ndarray) -> np.ndarray:
        flow = np.asarray(batch, np.float64)[:, -1] * self.norm.flow_std + self.norm.flow_mean
        return self.baseline.predict(flow.mean(axis=(1, 2))).astype(np.float32)
