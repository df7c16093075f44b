"""The gradient-boosted motion reader: crown motion statistics → km/h, trained on 2 cores.

A reader of :mod:`windcam.features.crown_motion`'s statistics of one crown's clip,
fitted by scikit-learn's ``HistGradientBoostingRegressor`` (absolute error, early stopping)
and shipped, like every windcam model, as a safetensors file with its windcam header
(:mod:`windcam.models.checkpoint`): the fitted trees as padded arrays (no pickle is ever
written or read), predicted here with numpy. The header's ``input`` is
:data:`CROWN_MOTION`: :func:`windcam.models.inputs.reader_input` turns a crown's crops into
the statistics for it, as it turns them into the CNN's tensor for the CNN.

    reader = fit_gbm_reader(table, clip=spec, label_max_kmh=100)
    save_gbm_reader("motion-gbm.safetensors", reader)
    backend = GbmBackend("motion-gbm.safetensors")   # backend(features) -> raw km/h
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from windcam.errors import CheckpointError
from windcam.features.crown_motion import FEATURE_NAMES
from windcam.models.inputs import CROWN_MOTION

__all__ = ["CROWN_MOTION", "GBM_MODEL", "GbmBackend", "GbmReader", "MIN_EXPECTED_ERROR_KMH", "fit_gbm_reader",
           "gbm_arrays", "is_gbm_header", "out_of_fold", "predict_arrays", "prior_weights", "save_gbm_reader",
           "with_interval"]

#: The header's ``model`` of a gradient-boosted reader.
GBM_MODEL = "motion-gbm"
_FIELDS = ("feature", "threshold", "left", "right", "leaf", "value", "missing_left")


def is_gbm_header(header: dict[str, Any]) -> bool:
    """Whether a model header is a gradient-boosted reader's.

    Parameters
    ----------
    header : dict
        A windcam model header.

    Returns
    -------
    bool
    """
    return header.get("model") == GBM_MODEL


#: The least expected error a reading is given, km/h (no tree is weighed as exact).
MIN_EXPECTED_ERROR_KMH = 0.5


@dataclass(frozen=True)
class GbmReader:
    """A fitted reader: its header and its trees as arrays (:func:`gbm_arrays`), the
    reader's by their names, its expected error's prefixed ``err.``."""

    header: dict[str, Any]
    arrays: dict[str, np.ndarray]

    def predict(self, x: np.ndarray) -> np.ndarray:
        """Raw readings of crowns' statistics.

        Parameters
        ----------
        x : ndarray, shape (N, F), float
            One row of :data:`~windcam.features.crown_motion.FEATURE_NAMES` per crown.

        Returns
        -------
        ndarray, shape (N,), float64
            km/h, not clipped at 0.
        """
        return predict_arrays(self.arrays, x)

    def expected_error_kmh(self, x: np.ndarray, reading_kmh: np.ndarray) -> np.ndarray:
        """The expected absolute error of each reading, from its statistics and the reading.

        Parameters
        ----------
        x : ndarray, shape (N, F), float
            The crowns' statistics.
        reading_kmh : ndarray, shape (N,), float
            Their raw readings (:meth:`predict`), km/h.

        Returns
        -------
        ndarray, shape (N,), float64
            km/h, at least :data:`MIN_EXPECTED_ERROR_KMH`.
        """
        x = np.column_stack([np.asarray(x, np.float64), np.asarray(reading_kmh, np.float64).reshape(-1)])
        return np.maximum(predict_arrays(self._error_trees, x), MIN_EXPECTED_ERROR_KMH)

    @cached_property
    def _error_trees(self) -> dict[str, np.ndarray]:
        """The expected error's trees (the arrays prefixed ``err.``), split out once."""
        return {k[len("err."):]: v for k, v in self.arrays.items() if k.startswith("err.")}


def gbm_arrays(estimator: Any) -> dict[str, np.ndarray]:
    """A fitted ``HistGradientBoostingRegressor``'s trees as padded arrays.

    Parameters
    ----------
    estimator : HistGradientBoostingRegressor
        Fitted, on numerical features only.

    Returns
    -------
    dict of str to ndarray
        ``feature``, ``threshold``, ``left``, ``right``, ``leaf``, ``value`` and
        ``missing_left``, each shape (n_trees, max_nodes) (padding: leaves of value 0), and
        ``baseline``, shape (1,): the prediction before the first tree, km/h.
    """
    trees = [p[0].nodes for p in estimator._predictors]
    width = max(len(t) for t in trees)
    out: dict[str, np.ndarray] = {
        "feature": np.zeros((len(trees), width), np.int32), "threshold": np.zeros((len(trees), width)),
           "left": np.zeros((len(trees), width), np.int32), "right": np.zeros((len(trees), width), np.int32),
           "leaf": np.ones((len(trees), width), np.uint8), "value": np.zeros((len(trees), width)),
           "missing_left": np.zeros((len(trees), width), np.uint8)}
    for k, nodes in enumerate(trees):
        n = len(nodes)
        if nodes["is_categorical"].any():
            raise ValueError("a gradient-boosted reader reads numerical statistics only")
        out["feature"][k, :n] = nodes["feature_idx"]
        out["threshold"][k, :n] = nodes["num_threshold"]
        out["left"][k, :n] = nodes["left"]
        out["right"][k, :n] = nodes["right"]
        out["leaf"][k, :n] = nodes["is_leaf"]
        out["value"][k, :n] = nodes["value"]
        out["missing_left"][k, :n] = nodes["missing_go_to_left"]
    out["baseline"] = np.asarray(estimator._baseline_prediction, np.float64).reshape(1)
    return out


def predict_arrays(arrays: dict[str, np.ndarray], x: np.ndarray) -> np.ndarray:
    """The trees' sum for each row of ``x`` (what the fitted estimator's ``predict`` gives).

    Parameters
    ----------
    arrays : dict of str to ndarray
        :func:`gbm_arrays`' trees.
    x : ndarray, shape (N, F), float
        One row of statistics per crown; NaN follows each split's missing-value branch.

    Returns
    -------
    ndarray, shape (N,), float64
        Raw readings, km/h (not clipped at 0).
    """
    x = np.asarray(x, np.float64)
    feature, leaf = arrays["feature"], arrays["leaf"].astype(bool)
    trees = np.arange(feature.shape[0])[None, :]
    node = np.zeros((len(x), feature.shape[0]), np.int64)
    for _ in range(feature.shape[1]):
        at_leaf = leaf[trees, node]
        if at_leaf.all():
            break
        v = np.take_along_axis(x, feature[trees, node].astype(np.int64), axis=1)
        left = np.where(np.isnan(v), arrays["missing_left"][trees, node].astype(bool),
                        v <= arrays["threshold"][trees, node])
        step = np.where(left, arrays["left"][trees, node], arrays["right"][trees, node])
        node = np.where(at_leaf, node, step)
    return float(arrays["baseline"][0]) + arrays["value"][trees, node].sum(axis=1)


def _regressor(loss: str, seed: int) -> Any:
    from sklearn.ensemble import HistGradientBoostingRegressor

    return HistGradientBoostingRegressor(loss=loss, learning_rate=0.05, max_iter=800, max_leaf_nodes=31,
                                         min_samples_leaf=20, l2_regularization=1.0, early_stopping=True,
                                         validation_fraction=0.1, n_iter_no_change=40, random_state=seed)


def out_of_fold(x: np.ndarray, y_kmh: np.ndarray, groups: np.ndarray, *, folds: int = 4, seed: int = 0,
                sample_weight: np.ndarray | None = None) -> np.ndarray:
    """Each row's reading by a reader fitted without its group (its day): what a reader
    reads on days it never saw, from which its expected error is learnt.

    Parameters
    ----------
    x : ndarray, shape (N, F), float
        The statistics.
    y_kmh : ndarray, shape (N,), float
        The true winds, km/h.
    groups : ndarray, shape (N,)
        Each row's day (rows of one day share their winds and are never split).
    folds : int, optional
        Default 4.
    seed : int, optional
        Default 0.
    sample_weight : ndarray, shape (N,), optional
        Each row's weight in the fits (:func:`prior_weights`).

    Returns
    -------
    ndarray, shape (N,), float64
        Readings, km/h.
    """
    from sklearn.model_selection import GroupKFold

    n_groups = len(np.unique(groups))
    if n_groups < 2:
        raise ValueError(f"out-of-fold readings need rows of at least 2 days, got {n_groups}")
    out = np.full(len(x), np.nan)
    for train, held in GroupKFold(n_splits=min(folds, n_groups)).split(x, y_kmh, groups):
        w = None if sample_weight is None else sample_weight[train]
        out[held] = _regressor("absolute_error", seed).fit(x[train], y_kmh[train], sample_weight=w).predict(x[held])
    return out


def prior_weights(y_kmh: np.ndarray, *, above_kmh: float, weight: float) -> np.ndarray:
    """Row weights that give winds above ``above_kmh`` the weight ``weight`` (the rest 1).

    The weights are the prior over winds a reader assumes: where the statistics of a crown
    leave its wind ambiguous (a fresh breeze and a gale can sway a crown alike), an
    absolute-error fit reads the weighted median of the winds that look the same. Trained
    on as many storm days as ordinary ones, a reader reads ordinary days high; storm rows
    weighed down say that most days are not storms, while still teaching the reader what a
    storm looks like.

    Parameters
    ----------
    y_kmh : ndarray, shape (N,), float
        The rows' true winds, km/h.
    above_kmh : float
        Where the storm rows begin, km/h.
    weight : float
        Their weight, in (0, 1].

    Returns
    -------
    ndarray, shape (N,), float64
    """
    return np.where(np.asarray(y_kmh, np.float64) > above_kmh, float(weight), 1.0)


def fit_gbm_reader(x: np.ndarray, y_kmh: np.ndarray, *, groups: np.ndarray, clip: dict[str, Any],
                   label_max_kmh: float, seed: int = 0, sample_weight: np.ndarray | None = None,
                   info: dict[str, Any] | None = None) -> GbmReader:
    """Fit a reader on crowns' statistics and their true winds, and beside it the model of
    its expected error.

    The reader: absolute error, early stopping. Its expected error: a second fit, of the
    absolute error of the reader's out-of-fold readings (:func:`out_of_fold`, by day) on the
    statistics and the reading, which :func:`windcam.estimate.fusion.fuse` weighs trees by
    (``method="expected"``).

    Parameters
    ----------
    x : ndarray, shape (N, len(FEATURE_NAMES)), float
        Each crown's :func:`~windcam.features.crown_motion.crown_motion_features`.
    y_kmh : ndarray, shape (N,), float
        Each crown's own true wind over its clip, km/h.
    groups : ndarray, shape (N,)
        Each row's day (for the out-of-fold readings).
    clip : dict
        The :class:`~windcam.clips.spec.ClipSpec` the crowns were cut with (as a dict).
    label_max_kmh : float
        The strongest wind the training campaigns drew, km/h: above it a reading is a lower
        bound (:func:`windcam.models.shipped.lower_bound_kmh`).
    seed : int, optional
        The fits' random state (their early-stopping split). Default 0.
    sample_weight : ndarray, shape (N,), optional
        Each row's weight (:func:`prior_weights`); the expected error is fitted unweighted.
    info : dict, optional
        More provenance for the header (the training data, the recipe).

    Returns
    -------
    GbmReader
    """
    from windcam.models.checkpoint import package_versions

    x, y_kmh = np.asarray(x, np.float64), np.asarray(y_kmh, np.float64)
    if x.ndim != 2 or x.shape[1] != len(FEATURE_NAMES):
        raise ValueError(f"x must be (N, {len(FEATURE_NAMES)}) crown motion statistics, got shape {x.shape}")
    w = None if sample_weight is None else np.asarray(sample_weight, np.float64)
    oof = out_of_fold(x, y_kmh, np.asarray(groups), seed=seed, sample_weight=w)
    err = _regressor("squared_error", seed).fit(np.column_stack([x, oof]), np.abs(oof - y_kmh))
    gbm = _regressor("absolute_error", seed).fit(x, y_kmh, sample_weight=w)
    header = {"model": GBM_MODEL, "task": "regression", "input": CROWN_MOTION, "features": list(FEATURE_NAMES),
              "in_channels": len(FEATURE_NAMES), "clip": dict(clip), "norm": None, "uses_flow": False,
              "label_max_kmh": float(label_max_kmh), "iterations": int(gbm.n_iter_), "train_rows": int(len(x)),
              "out_of_fold_mae_kmh": round(float(np.mean(np.abs(oof - y_kmh))), 3),
              "versions": package_versions(), **(info or {})}
    arrays = {**gbm_arrays(gbm), **{f"err.{k}": v for k, v in gbm_arrays(err).items()}}
    return GbmReader(header, arrays)


def save_gbm_reader(path: str | Path, reader: GbmReader) -> Path:
    """Write a reader as a windcam safetensors file (atomically).

    Parameters
    ----------
    path : str or Path
        The ``.safetensors`` file.
    reader : GbmReader

    Returns
    -------
    Path
    """
    from windcam.models.checkpoint import save_checkpoint

    return save_checkpoint(path, reader.header, {f"gbm.{k}": v for k, v in reader.arrays.items()})


def with_interval(path: str | Path, interval: dict[str, Any]) -> Path:
    """Record a reader's calibrated interval in its file's header (rewritten atomically).

    Parameters
    ----------
    path : str or Path
        A reader's ``.safetensors`` file.
    interval : dict
        ``level`` (e.g. 0.9), ``q`` (:func:`windcam.estimate.fusion.conformal_q`) and what it
        was calibrated on (``segments``, ``campaigns``).

    Returns
    -------
    Path
    """
    from windcam.models.checkpoint import load_checkpoint, save_checkpoint

    ck = load_checkpoint(path)
    if not is_gbm_header(ck.header):
        raise CheckpointError(f"{path} is a {ck.header.get('model')!r} model: only a {GBM_MODEL} reader's interval "
                              "is calibrated")
    return save_checkpoint(path, {**ck.header, "interval": dict(interval)}, ck.tensors)


class GbmBackend:
    """A gradient-boosted reader opened for inference: ``backend(statistics) -> raw km/h``."""

    def __init__(self, path: str | Path) -> None:
        from windcam.models.checkpoint import load_checkpoint

        ck = load_checkpoint(path)
        if not is_gbm_header(ck.header):
            raise CheckpointError(f"{path} is a {ck.header.get('model')!r} model, not a {GBM_MODEL} reader")
        if list(ck.header.get("features", [])) != list(FEATURE_NAMES):
            raise CheckpointError(f"{path} reads other statistics than this windcam computes "
                                  f"({len(ck.header.get('features', []))} named, {len(FEATURE_NAMES)} here): "
                                  "refit it with this version")
        missing = [k for k in (*_FIELDS, "baseline") for k in (k, f"err.{k}") if f"gbm.{k}" not in ck.tensors]
        if missing:
            raise CheckpointError(f"{path}: a {GBM_MODEL} file without its {', '.join(missing)} arrays")
        self.header = ck.header
        self.reader = GbmReader(ck.header, {k[len("gbm."):]: v for k, v in ck.tensors.items()
                                            if k.startswith("gbm.")})

    def __call__(self, batch: np.ndarray) -> np.ndarray:
        return self.reader.predict(np.asarray(batch).reshape(len(batch), -1))

    def expected_error_kmh(self, batch: np.ndarray, reading_kmh: np.ndarray) -> np.ndarray:
        """:meth:`GbmReader.expected_error_kmh` of a batch of crowns.

        Parameters
        ----------
        batch : ndarray, shape (N, F), float
            The crowns' statistics.
        reading_kmh : ndarray, shape (N,), float
            Their raw readings, km/h.

        Returns
        -------
        ndarray, shape (N,), float64
            Expected absolute errors, km/h.
        """
        return self.reader.expected_error_kmh(np.asarray(batch).reshape(len(batch), -1), reading_kmh)
