"""The optical-flow channel (SPEC §3, seed §4.3.4): one map of how much a clip moves.

Farnebäck dense flow (``cv2.calcOpticalFlowFarneback``) between consecutive sampled
frames, magnitude √(u² + v²) per pixel, mean over the T − 1 pairs, normalised to [0, 1]:

- ``norm="fixed"`` (default): divided by a fixed cap, :attr:`FlowParams.cap_px`, in pixels
  per sampled-frame step at the clip's output size (224 px, 20 frames over 2.7 s:
  one step = 0.135 s), and clipped at 1. The absolute amount of motion — the wind
  signal — survives, so a calm clip stays dark and a stormy one bright.
- ``norm="minmax"``: per clip, (m − min) / (max − min): the seed's literal wording, kept
  for the ablation; it throws the overall amount of motion away.

With :attr:`FlowParams.max_step_px` set, a pixel's mean leaves out the pairs in which it
moves farther than that: content sweeping through the window faster than a crown sways
(a moving camera's background and the trees nearer or farther than the crown, seen through
a window that follows the crown); a pixel that moves farther in every pair reads 0.

Training, estimation and the classical baseline all call :func:`flow_magnitude`.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from typing import Literal

import cv2
import numpy as np
from pydantic import Field

from windcam.config import StageConfig

__all__ = ["FlowParams", "flow_magnitude", "pair_flow", "pair_flow_magnitude"]

FlowNorm = Literal["fixed", "minmax"]


class FlowParams(StageConfig):
    """Farnebäck parameters (the seed's values) and the normalisation of the channel."""

    pyr_scale: float = Field(0.5, gt=0, lt=1, description="Image scale between pyramid levels.")
    levels: int = Field(3, ge=1, le=10, description="Pyramid levels.")
    winsize: int = Field(15, ge=3, le=101, description="Averaging window, px.")
    iterations: int = Field(3, ge=1, le=50, description="Iterations per pyramid level.")
    poly_n: int = Field(5, ge=3, le=11, description="Pixel neighbourhood of the polynomial expansion (5 or 7).")
    poly_sigma: float = Field(1.2, gt=0, le=5, description="Gaussian σ of the polynomial expansion.")
    norm: FlowNorm = Field("fixed", description="'fixed': divide by cap_px and clip to 1 (keeps the amount of "
                                                "motion); 'minmax': per-clip min-max (the seed's wording).")
    cap_px: float = Field(4.0, gt=0, le=100,
                          description="Mean magnitude, px per sampled-frame step at the output size, that maps "
                                      "to 1 under norm='fixed'.")
    max_step_px: float | None = Field(None, gt=0, le=100,
                                      description="Pairs in which a pixel moves farther than this, px per "
                                                  "sampled-frame step at the output size, are left out of its "
                                                  "mean (content sweeping past); None keeps every pair.")
    threads: int = Field(2, ge=1, le=64, description="Frame pairs computed in parallel (OpenCV releases the GIL).")


def pair_flow(a: np.ndarray, b: np.ndarray, params: FlowParams | None = None) -> np.ndarray:
    """Farnebäck dense flow from greyscale frame ``a`` to ``b``.

    Parameters
    ----------
    a, b : ndarray, shape (H, W), uint8
        Two greyscale frames of one size (``a`` the earlier).
    params : FlowParams, optional
        Farnebäck parameters (the normalisation fields play no part here). Default:
        :class:`FlowParams`'s, the seed's values.

    Returns
    -------
    ndarray, shape (H, W, 2), float32
        ``(u, v)`` displacement of each pixel from ``a`` to ``b``, px; positive = right/down.
    """
    p = params or FlowParams()
    return cv2.calcOpticalFlowFarneback(a, b, None, p.pyr_scale, p.levels, p.winsize, p.iterations, p.poly_n,
                                        p.poly_sigma, 0)


def pair_flow_magnitude(a: np.ndarray, b: np.ndarray, params: FlowParams | None = None) -> np.ndarray:
    """Farnebäck flow magnitude from greyscale frame ``a`` to ``b``, px.

    The magnitude is computed by NumPy, one IEEE operation at a time: ``cv2.magnitude``
    rounds a pixel differently (by one ulp) in its SIMD and scalar paths, and which path a
    pixel takes depends on where its buffer lies in memory, so the same frames gave
    different channels from one call to the next.

    Parameters
    ----------
    a, b : ndarray, shape (H, W), uint8
        Two greyscale frames of one size (``a`` the earlier).
    params : FlowParams, optional
        Farnebäck parameters, as for :func:`pair_flow`. Default: :class:`FlowParams`'s.

    Returns
    -------
    ndarray, shape (H, W), float32
        √(u² + v²) per pixel, px: not normalised, and ``params.max_step_px`` not applied.
    """
    flow = pair_flow(a, b, params)
    u, v = flow[..., 0], flow[..., 1]
    return np.sqrt(u * u + v * v)


def _mean_magnitude(frames: np.ndarray, p: FlowParams) -> np.ndarray:
    pairs = range(frames.shape[0] - 1)
    if p.threads > 1 and frames.shape[0] > 2:
        prev = cv2.getNumThreads()
        cv2.setNumThreads(1)  # parallel over pairs, not inside each (less overhead on small images)
        try:
            with ThreadPoolExecutor(max_workers=p.threads) as pool:
                mags = list(pool.map(lambda i: pair_flow_magnitude(frames[i], frames[i + 1], p), pairs))
        finally:
            cv2.setNumThreads(prev)
    else:
        mags = [pair_flow_magnitude(frames[i], frames[i + 1], p) for i in pairs]
    total = np.zeros(frames.shape[1:], np.float32)
    if p.max_step_px is None:
        for m in mags:
            total += m
        return total / np.float32(len(mags))
    count = np.zeros(frames.shape[1:], np.float32)
    for m in mags:
        slow = m <= np.float32(p.max_step_px)
        total += np.where(slow, m, np.float32(0))
        count += slow
    return total / np.maximum(count, np.float32(1))


def flow_magnitude(frames: np.ndarray, params: FlowParams | None = None) -> np.ndarray:
    """The flow channel of one clip.

    Parameters
    ----------
    frames : ndarray, shape (T, H, W), uint8
        The clip's sampled greyscale frames, T ≥ 2.
    params : FlowParams, optional
        Farnebäck parameters and normalisation (default: the seed's values, ``norm="fixed"``).

    Returns
    -------
    ndarray, shape (H, W), float32, values in [0, 1]
        Mean flow magnitude over the T − 1 consecutive pairs (those within
        ``params.max_step_px`` when set), normalised by ``params.norm``.
    """
    frames = np.asarray(frames)
    if frames.ndim != 3 or frames.shape[0] < 2 or frames.dtype != np.uint8:
        raise ValueError(f"frames must be (T>=2, H, W) uint8, got shape {frames.shape} dtype {frames.dtype}")
    p = params or FlowParams()
    mean = _mean_magnitude(np.ascontiguousarray(frames), p)
    if p.norm == "fixed":
        return np.minimum(mean / np.float32(p.cap_px), np.float32(1.0))
    lo, hi = float(mean.min()), float(mean.max())
    if hi - lo <= 1e-12:
        return np.zeros_like(mean)
    return (mean - np.float32(lo)) / np.float32(hi - lo)
