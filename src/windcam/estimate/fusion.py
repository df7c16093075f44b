"""Fusing the trees of one segment into one wind estimate (seed §4.3.4, Algorithm 4.1).

``weighted`` (default): the confidence-weighted mean Σ c_i v_i / Σ c_i; ``mean``: the
arithmetic mean; ``max``: the largest per-tree estimate (biased high, kept for the
ablation of Table 5.4).

The interval comes from the spread of the trees: with n ≥ 2 trees, the weighted mean ±
t(0.975, n_eff − 1) · s_w / √n_eff, where s_w is the weighted standard deviation of the
trees' estimates and n_eff = (Σ c)² / Σ c² their effective number (n_eff = n for equal
confidences); for ``max``, the same half-width around the maximum. One tree gives no
interval (NaN): a single crown's spread is unknown. The interval is not yet calibrated
against the station (a later issue).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

if TYPE_CHECKING:
    from windcam.estimate.config import EstimateConfig

__all__ = ["Fused", "Fusion", "crown_size_px", "fuse", "fused_trees", "unfused_reason"]

Fusion = Literal["weighted", "mean", "max"]


@dataclass(frozen=True)
class Fused:
    """One segment's estimate: ``wind_kmh`` and its interval ``lo_kmh``–``hi_kmh`` (NaN
    with fewer than two trees; ``lo_kmh`` never below 0), from ``n_trees`` trees."""

    wind_kmh: float
    lo_kmh: float
    hi_kmh: float
    n_trees: int


def fused_trees(confidence: np.ndarray, occluded: np.ndarray, *, c_min: float) -> np.ndarray:
    """Which trees of one segment the fusion reads.

    Those at ``c_min`` or above, less the occluded ones (something solid moving in front of
    them). A segment whose every tree is occluded has no estimate: read through, the
    simulator's such segments (a passer-by or a camera bump over the whole view) read 2–5×
    the station, and ``waving_trees.mp4``'s segment with a person walking in reads 75 km/h
    against 26–35 in the others.

    Parameters
    ----------
    confidence : ndarray, shape (n,), float
        Each tree's confidence in [0, 1].
    occluded : ndarray, shape (n,), bool
        Whether something solid covers the tree's window in this segment.
    c_min : float
        The lowest confidence read (:class:`~windcam.estimate.config.EstimateConfig`'s ``c_min``).

    Returns
    -------
    ndarray, shape (n,), bool
        True for the trees to fuse.
    """
    return (np.asarray(confidence) >= c_min) & ~np.asarray(occluded, dtype=bool)


def fuse(wind_kmh: np.ndarray, confidence: np.ndarray, *, method: Fusion = "weighted") -> Fused:
    """Fuse the trees' estimates of one segment into one (seed Algorithm 4.1).

    Parameters
    ----------
    wind_kmh : ndarray, shape (n,), float
        Per-tree estimates, km/h.
    confidence : ndarray, shape (n,), float
        Their confidences, each in (0, 1].
    method : {"weighted", "mean", "max"}, optional
        The fusion (module docstring). Default ``"weighted"``.

    Returns
    -------
    Fused
        The estimate, its interval (NaN with fewer than two trees) and the number of trees;
        all NaN and 0 trees for an empty input.

    Raises
    ------
    ValueError
        Where the lengths differ or a confidence is not positive.
    """
    v = np.asarray(wind_kmh, np.float64).reshape(-1)
    c = np.asarray(confidence, np.float64).reshape(-1)
    if len(v) != len(c):
        raise ValueError(f"{len(v)} estimates but {len(c)} confidences")
    if not len(v):
        return Fused(np.nan, np.nan, np.nan, 0)
    if np.any(c <= 0):
        raise ValueError("confidences must be positive")
    w = c if method == "weighted" else np.ones_like(c)
    centre = float(np.sum(w * v) / np.sum(w))
    value = float(v.max()) if method == "max" else centre
    if len(v) < 2:
        return Fused(value, np.nan, np.nan, 1)
    n_eff = np.sum(w) ** 2 / np.sum(w**2)
    sd = np.sqrt(np.sum(w * (v - centre) ** 2) / np.sum(w) * n_eff / max(n_eff - 1, 1e-9))
    from scipy import stats  # here: importing scipy.stats costs ~90 MB, and configs import this package

    half = float(stats.t.ppf(0.975, df=max(n_eff - 1, 1.0)) * sd / np.sqrt(n_eff))
    return Fused(value, max(value - half, 0.0), value + half, len(v))  # a wind speed is never below 0


def crown_size_px(xyxy: np.ndarray) -> float:
    """A crown's size as ``min_crown_px`` measures it: the smaller side of its median box, px.

    Parameters
    ----------
    xyxy : ndarray, shape (4,) or (k, 4)
        Its box, or its boxes over a segment, px.

    Returns
    -------
    float
    """
    box = np.median(np.asarray(xyxy, float).reshape(-1, 4), axis=0)
    return float(min(box[2] - box[0], box[3] - box[1]))


def unfused_reason(low: np.ndarray, occluded: np.ndarray, small: np.ndarray, *, cfg: EstimateConfig,
                   max_occlusion: float) -> str:
    """Why no tree of a segment entered the fusion, one cause per group of trees (each tree
    counted once, under its first cause: too small, occluded, below ``c_min``).

    Parameters
    ----------
    low, occluded, small : ndarray, shape (n,), bool
        Per tree: below ``c_min``; a passer-by covering its window; smaller than ``min_crown_px``.
    cfg : EstimateConfig
        The estimate's settings.
    max_occlusion : float
        The share of a window a passer-by may cover.

    Returns
    -------
    str
        E.g. ``"every tree occluded (…)"`` or ``"no tree to fuse: 2 below c_min 0.4, 1 occluded (…)"``.
    """
    small = np.asarray(small, bool)
    occluded = np.asarray(occluded, bool) & ~small
    low = np.asarray(low, bool) & ~small & ~occluded
    causes = [(int(small.sum()), f"smaller than the {cfg.min_crown_px:g} px the reader needs (min_crown_px)"),
              (int(occluded.sum()), f"occluded (a passer-by covering more than {max_occlusion:.0%} of its window)"),
              (int(low.sum()), f"below c_min {cfg.c_min}")]
    causes = [(n, text) for n, text in causes if n]
    if len(causes) == 1:
        return f"every tree {causes[0][1]}"
    return "no tree to fuse: " + ", ".join(f"{n} {text}" for n, text in causes)
