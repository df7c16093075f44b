"""Fusing the trees of one segment into one wind estimate (seed §4.3.4, Algorithm 4.1).

``expected``: each reading weighed by its expected error σ_i (the reader's own model of it,
:meth:`windcam.models.gbm.GbmReader.expected_error_kmh`, learnt on simulated days from the
crown's size, its view and its motion), Σ v_i / σ_i² / Σ 1 / σ_i²; ``weighted`` (the seed's):
the confidence-weighted mean Σ c_i v_i / Σ c_i; ``mean``: the arithmetic mean; ``max``: the
largest per-tree estimate (biased high, kept for the ablation of Table 5.4).

**The interval.** With a reader that models its error and whose intervals were calibrated
(``interval_q``: split-conformal on held-out simulated days, stored in its header, for the
default ``weighted`` fusion), the segment's interval is the estimate ± q · σ_seg, with
σ_seg = :func:`segment_error_kmh`: it contains the station's wind in the calibrated share of
segments (90 %) on days like the calibration's. Otherwise it comes from the spread of the trees: with n ≥ 2 trees, the
weighted mean ± t(0.975, n_eff − 1) · s_w / √n_eff, where s_w is the weighted standard
deviation of the trees' estimates and n_eff = (Σ w)² / Σ w² their effective number; for
``max``, the same half-width around the maximum. One tree gives no spread interval (NaN).
The spread measures how much the trees disagree, not the error they share: it is not a
calibrated interval.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

if TYPE_CHECKING:
    from windcam.estimate.config import EstimateConfig

__all__ = ["NO_EXPECTED", "Fused", "Fusion", "conformal_q", "crown_size_px", "fuse", "fused_trees",
           "modelled", "segment_error_kmh", "unfused_reason"]

Fusion = Literal["expected", "weighted", "mean", "max"]

#: Why ``expected`` cannot be asked of a reader without expected errors.
NO_EXPECTED = ("the fusion 'expected' (fusion) needs a reader that models its error (the shipped default does; "
               "a CNN does not): use 'weighted' with this model")


def modelled(error_kmh: np.ndarray | None) -> bool:
    """Whether a segment's trees each have an expected error (their reader models it).

    Parameters
    ----------
    error_kmh : ndarray, shape (n,), float, or None
        The trees' expected errors, km/h (NaN where not modelled).

    Returns
    -------
    bool
    """
    e = np.asarray(error_kmh if error_kmh is not None else [], np.float64).reshape(-1)
    return bool(len(e)) and bool(np.all(np.isfinite(e) & (e > 0)))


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


def segment_error_kmh(error_kmh: np.ndarray) -> float:
    """The expected error of a segment's ``expected`` fusion, km/h: the root mean square of
    its trees' expected errors σ_i, weighted as the fusion weighs them (1 / σ_i²).

    The trees of one segment share much of their error (one wind, one camera, one
    station), so it does not shrink as √n with the number of trees; the conformal ``q``
    scales it to the interval.

    Parameters
    ----------
    error_kmh : ndarray, shape (n,), float
        The fused trees' expected errors, km/h, each > 0.

    Returns
    -------
    float
    """
    e = np.asarray(error_kmh, np.float64).reshape(-1)
    w = 1.0 / e**2
    return float(np.sqrt(np.sum(w * e**2) / np.sum(w)))


def conformal_q(scores: np.ndarray, *, level: float) -> float:
    """The split-conformal multiple of the expected error: the ⌈(n + 1) · level⌉-th smallest
    of the calibration segments' scores |fused − station| / :func:`segment_error_kmh`, so
    that on days like theirs the interval ± q · σ_seg contains the station's wind in at
    least ``level`` of segments.

    Parameters
    ----------
    scores : ndarray, shape (n,), float
        The calibration segments' scores (NaN ignored).
    level : float
        The coverage, in (0, 1), e.g. 0.9.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        Too few scores for the level (fewer than 1 / (1 − level) − 1).
    """
    s = np.sort(np.asarray(scores, np.float64)[np.isfinite(scores)])
    k = int(np.ceil((len(s) + 1) * level))
    if not 0 < level < 1 or k > len(s):
        raise ValueError(f"{len(s)} calibration scores cannot calibrate a {level:.0%} interval")
    return float(s[k - 1])


def fuse(wind_kmh: np.ndarray, confidence: np.ndarray, *, method: str = "weighted",
         error_kmh: np.ndarray | None = None, interval_q: float | None = None) -> Fused:
    """Fuse the trees' estimates of one segment into one (seed Algorithm 4.1).

    Parameters
    ----------
    wind_kmh : ndarray, shape (n,), float
        Per-tree estimates, km/h.
    confidence : ndarray, shape (n,), float
        Their confidences, each in (0, 1].
    method : {"weighted", "expected", "mean", "max"}, optional
        The fusion (module docstring). Default ``"weighted"``.
    error_kmh : ndarray, shape (n,), float, optional
        Each estimate's expected error, km/h (> 0); needed by ``expected``.
    interval_q : float, optional
        The calibrated multiple of :func:`segment_error_kmh` that is the interval's
        half-width, where every tree has an expected error (not for ``max``); otherwise the
        interval is the trees' spread.

    Returns
    -------
    Fused
        The estimate, its interval (NaN with fewer than two trees, unless calibrated) and
        the number of trees; all NaN and 0 trees for an empty input.

    Raises
    ------
    ValueError
        Where the lengths differ, a confidence is not positive, or ``expected`` lacks
        positive expected errors.
    """
    v = np.asarray(wind_kmh, np.float64).reshape(-1)
    c = np.asarray(confidence, np.float64).reshape(-1)
    if len(v) != len(c):
        raise ValueError(f"{len(v)} estimates but {len(c)} confidences")
    if not len(v):
        return Fused(np.nan, np.nan, np.nan, 0)
    if np.any(c <= 0):
        raise ValueError("confidences must be positive")
    e = np.asarray(error_kmh if error_kmh is not None else np.full(len(v), np.nan), np.float64).reshape(-1)
    if len(e) != len(v):
        raise ValueError(f"{len(v)} estimates but {len(e)} expected errors")
    if method == "expected":
        if not modelled(e):
            raise ValueError("the expected fusion needs each estimate's expected error (error_kmh), each > 0")
        w = 1.0 / e**2
    else:
        w = c if method == "weighted" else np.ones_like(c)
    centre = float(np.sum(w * v) / np.sum(w))
    value = float(v.max()) if method == "max" else centre
    if interval_q is not None and method != "max" and modelled(e):
        half = float(interval_q) * segment_error_kmh(e)
        return Fused(value, max(value - half, 0.0), value + half, len(v))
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
