"""Metrics of SPEC §4 with day-block bootstrap intervals.

Every metric is computed from sums that add over clips (a confusion matrix; Σ|e|, Σe²,
Σy, Σŷ, …). Summing them per *group* — a recording day, or a block of consecutive clips
when there are few days — makes the bootstrap exact and fast: a resample is a vector of
group counts, and its metric is a function of the weighted group sums. Point estimates
equal scikit-learn's and SciPy's (the tests compare them); only the block resampling is
written here.

A paired bootstrap of (model − baseline) uses the same resamples for both, so its
interval says whether the model beats the baseline on these days.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["REGIMES_KMH", "Interval", "block_groups", "bootstrap", "classification_report", "macro_f1",
           "paired_difference", "regression_report"]

#: Wind regimes of the per-regime MAE, km/h (SPEC §4): [0, 10), [10, 20), [20, 35), [35, ∞).
REGIMES_KMH = ((0.0, 10.0), (10.0, 20.0), (20.0, 35.0), (35.0, math.inf))


@dataclass(frozen=True)
class Interval:
    """A point estimate and its bootstrap 95 % interval."""

    value: float
    low: float
    high: float

    def to_dict(self) -> dict[str, float]:
        return {"value": self.value, "ci95_low": self.low, "ci95_high": self.high}


def block_groups(days: np.ndarray, *, min_days: int = 8, block: int | None = None) -> tuple[np.ndarray, str]:
    """Group index per clip: its recording day when there are at least ``min_days`` days,
    else blocks of ``block`` consecutive clips (default: n/20, at least 1)."""
    days = np.asarray(days)
    uniq, idx = np.unique(days, return_inverse=True)
    if uniq.size >= min_days:
        return idx, f"day ({uniq.size} days)"
    b = block or max(1, days.size // 20)
    n = math.ceil(days.size / b)
    if b == 1:
        return np.arange(days.size), f"single clips ({n} clip{'s' if n != 1 else ''})"
    return np.arange(days.size) // b, f"blocks of {b} consecutive clips ({n} blocks)"


def _group_sums(values: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """(n, k) per-clip values → (G, k) per-group sums."""
    n_groups = int(groups.max()) + 1
    out = np.zeros((n_groups, values.shape[1]))
    np.add.at(out, groups, values)
    return out


def bootstrap(values: np.ndarray, groups: np.ndarray, metrics: dict[str, Callable[[np.ndarray], float]], *,
              n_boot: int = 2000, seed: int = 0) -> dict[str, Interval]:
    """Percentile 95 % intervals of metrics of summed per-clip ``values`` (n, k), resampling
    whole groups with replacement. Each metric maps a (k,) vector of sums to a number."""
    sums = _group_sums(values, groups)
    total = sums.sum(axis=0)
    rng = np.random.default_rng(seed)
    g = sums.shape[0]
    weights = rng.multinomial(g, np.full(g, 1.0 / g), size=n_boot)  # (n_boot, G) group counts
    resampled = weights @ sums  # (n_boot, k)
    out = {}
    for name, fn in metrics.items():
        point = fn(total)
        draws = np.array([fn(r) for r in resampled])
        draws = draws[np.isfinite(draws)]
        lo, hi = (np.percentile(draws, [2.5, 97.5]) if draws.size else (math.nan, math.nan))
        out[name] = Interval(float(point), float(lo), float(hi))
    return out


# ------------------------------------------------------------------ classification
def _class_precision(cm: np.ndarray, c: int) -> float:
    return float(cm[c, c] / cm[:, c].sum()) if cm[:, c].sum() else 0.0


def _class_recall(cm: np.ndarray, c: int) -> float:
    return float(cm[c, c] / cm[c].sum()) if cm[c].sum() else math.nan


def _class_f1(cm: np.ndarray, c: int) -> float:
    denom = cm[:, c].sum() + cm[c].sum()
    return float(2 * cm[c, c] / denom) if denom else 0.0


def _of_sums(fn: Callable[[np.ndarray, int], float], k: int, c: int, s: np.ndarray) -> float:
    return fn(s[: k * k].reshape(k, k), c)


def _macro_f1(cm: np.ndarray) -> float:
    present = (cm.sum(axis=0) + cm.sum(axis=1)) > 0  # as sklearn with labels= all classes and zero_division=0
    return float(np.mean([_class_f1(cm, c) for c in range(cm.shape[0])])) if present.any() else math.nan


def macro_f1(y_true: np.ndarray, y_pred: np.ndarray, *, n_classes: int) -> float:
    """Macro F1 of class ids (n,) over all ``n_classes`` classes (a class neither true nor
    predicted scores 0), as :func:`classification_report` computes it."""
    from sklearn.metrics import confusion_matrix

    return _macro_f1(confusion_matrix(np.asarray(y_true, int), np.asarray(y_pred, int), labels=list(range(n_classes))))


#: Per-class metrics of a confusion matrix (rows true, columns predicted), as sklearn's
#: ``precision_recall_fscore_support(zero_division=0)``; their intervals in ``*_ci95``.
_CLASS_METRICS = {"precision": _class_precision, "recall": _class_recall, "f1": _class_f1}


def classification_report(y_true: np.ndarray, y_pred: np.ndarray, groups: np.ndarray, *, n_classes: int,
                          train_freq: np.ndarray, n_boot: int = 2000, seed: int = 0) -> dict[str, object]:
    """Accuracy, macro F1, per-class P/R/F1/support, confusion matrix, and the
    frequency-proportional random baseline (predicts class k with the training share of k:
    expected accuracy Σ_k p_train(k)·q(k)), with intervals and paired differences."""
    from sklearn.metrics import confusion_matrix, precision_recall_fscore_support

    y_true, y_pred = np.asarray(y_true, int), np.asarray(y_pred, int)
    k = n_classes
    labels = list(range(k))
    onehot = np.zeros((y_true.size, k * k))
    onehot[np.arange(y_true.size), y_true * k + y_pred] = 1
    base_hit = np.asarray(train_freq, float)[y_true]  # P(random guess = truth) per clip
    values = np.column_stack([onehot, base_hit, np.ones(y_true.size)])

    def acc(s: np.ndarray) -> float:
        return float(np.trace(s[: k * k].reshape(k, k)) / s[-1])

    def base(s: np.ndarray) -> float:
        return float(s[k * k] / s[-1])

    def f1(s: np.ndarray) -> float:
        return _macro_f1(s[: k * k].reshape(k, k))

    per_class = {f"{name}_{c}": functools.partial(_of_sums, fn, k, c)
                 for c in labels for name, fn in _CLASS_METRICS.items()}
    ci = bootstrap(values, groups, {"accuracy": acc, "macro_f1": f1, "random_baseline_accuracy": base,
                                    "accuracy_minus_baseline": lambda s: acc(s) - base(s), **per_class},
                   n_boot=n_boot, seed=seed)
    class_ci = {name: ci.pop(name) for name in per_class}
    p, r, f, support = precision_recall_fscore_support(y_true, y_pred, labels=labels, zero_division=0)
    cm = confusion_matrix(y_true, y_pred, labels=labels)
    with np.errstate(invalid="ignore", divide="ignore"):
        cm_norm = np.where(cm.sum(axis=1, keepdims=True) > 0, cm / cm.sum(axis=1, keepdims=True), 0.0)
    return {"n": int(y_true.size), **{name: iv.to_dict() for name, iv in ci.items()},
            "per_class": [{"class_id": c, "precision": float(p[c]), "recall": float(r[c]), "f1": float(f[c]),
                           "support": int(support[c]),
                           **{f"{name}_ci95": [class_ci[f"{name}_{c}"].low, class_ci[f"{name}_{c}"].high]
                              for name in _CLASS_METRICS}} for c in labels],
            "confusion_counts": cm.tolist(), "confusion_normalised": cm_norm.round(6).tolist(),
            "train_class_freq": [float(x) for x in train_freq]}


# ------------------------------------------------------------------ regression
_R = len(REGIMES_KMH)


def _reg_values(y: np.ndarray, p: np.ndarray, base: float, bins: tuple[float, ...]) -> np.ndarray:
    from windcam.clips import class_ids

    e = p - y
    pos = y > 0
    cols = [np.ones_like(y), np.abs(e), e**2, y, y**2, p, p**2, y * p,
            np.where(pos, np.abs(e) / np.where(pos, y, 1), 0.0), pos.astype(float),
            (class_ids(y, bins) == class_ids(p, bins)).astype(float), np.abs(base - y), (base - y) ** 2]
    for lo, hi in REGIMES_KMH:
        inr = ((y >= lo) & (y < hi)).astype(float)
        cols += [inr, inr * np.abs(e)]
    return np.column_stack(cols)


def _reg_metrics() -> dict[str, Callable[[np.ndarray], float]]:
    def safe(a: float, b: float) -> float:
        return a / b if b > 0 else math.nan

    def mae(s):
        return safe(s[1], s[0])

    def sst(s):
        return s[4] - s[3] ** 2 / s[0]

    def pearson(s):
        n = s[0]
        den = math.sqrt(max((n * s[4] - s[3] ** 2) * (n * s[6] - s[5] ** 2), 0.0))
        return safe(n * s[7] - s[3] * s[5], den)

    out: dict[str, Callable[[np.ndarray], float]] = {
        "mae_kmh": mae,
        "rmse_kmh": lambda s: math.sqrt(safe(s[2], s[0])),
        "r2": lambda s: 1 - safe(s[2], sst(s)),
        "mape_pct": lambda s: 100 * safe(s[8], s[9]),
        "pearson_r": pearson,
        "bin_accuracy": lambda s: safe(s[10], s[0]),
        "baseline_mae_kmh": lambda s: safe(s[11], s[0]),
        "baseline_rmse_kmh": lambda s: math.sqrt(safe(s[12], s[0])),
        "mae_minus_baseline_kmh": lambda s: safe(s[1], s[0]) - safe(s[11], s[0]),
        "mae_over_baseline": lambda s: safe(s[1], s[11]),
    }
    for i, (lo, hi) in enumerate(REGIMES_KMH):
        name = f"mae_{lo:g}_{hi:g}_kmh" if math.isfinite(hi) else f"mae_over_{lo:g}_kmh"
        out[name] = (lambda j: lambda s: safe(s[14 + 2 * j], s[13 + 2 * j]))(i)
    return out


def regression_report(y_true: np.ndarray, y_pred: np.ndarray, groups: np.ndarray, *, train_mean_kmh: float,
                      bins_kmh: tuple[float, ...], n_boot: int = 2000, seed: int = 0) -> dict[str, Any]:
    """MAE, RMSE, R², MAPE (true 0 ignored), Pearson r, bin accuracy, MAE per regime and
    the training-mean baseline, each with an interval; paired MAE difference and ratio."""
    y, p = np.asarray(y_true, float), np.asarray(y_pred, float)
    values = _reg_values(y, p, float(train_mean_kmh), bins_kmh)
    ci = bootstrap(values, groups, _reg_metrics(), n_boot=n_boot, seed=seed)
    counts = {f"n_{lo:g}_{hi:g}": int(((y >= lo) & (y < hi)).sum()) for lo, hi in REGIMES_KMH}
    return {"n": int(y.size), "train_mean_kmh": float(train_mean_kmh), **{k: v.to_dict() for k, v in ci.items()},
            "regime_counts": counts}


def paired_difference(loss_a: np.ndarray, loss_b: np.ndarray, groups: np.ndarray, *, n_boot: int = 2000,
                      seed: int = 0) -> dict[str, float]:
    """mean(loss_a) − mean(loss_b) over the same items (e.g. absolute errors of a model and a
    baseline on the same clips), with a 95 % interval resampling whole groups (paired)."""
    a, b = np.asarray(loss_a, float), np.asarray(loss_b, float)
    values = np.column_stack([a, b, np.ones_like(a)])
    return bootstrap(values, groups, {"diff": lambda s: (s[0] - s[1]) / s[2]}, n_boot=n_boot,
                     seed=seed)["diff"].to_dict()
