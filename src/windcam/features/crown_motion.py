"""Scale-free motion statistics of one crown's clip: what a gradient-boosted reader reads.

From a crown's luma crops over one segment (the estimate's :func:`~windcam.estimate.run.tree_crops`)
this computes dense optical flow (OpenCV's Farnebäck) between consecutive sampled frames at
a fixed working size, and summarises it in units that do not depend on the crown's size in
pixels or on the frame rate: displacements are shares of the crop's side, per second.

- **amount**: quantiles of the flow magnitude over pixels and frame pairs;
- **sway**: the crop's mean flow (the whole crown moving together), its speed, the spread
  of its integrated displacement, and its power below and above 1 Hz along its principal
  direction, with the frequency of the strongest;
- **flutter**: the flow left after the mean is removed (leaves and twigs moving on their own);
- **coherence**: how much each pair's flow field agrees with the next one's — a swaying
  crown's motion persists from one frame pair to the next, the flow of sensor noise and
  compression on a still view does not;
- **frame differences** against the spatial gradient (a normal-flow speed);
- **view**: sharpness, the noise level of the frames, the crown's size in px and its box's
  aspect (height over width: a conifer's crown is narrow, a broadleaf's round, and at one wind
  they sway differently).

Every intensity is taken over the crop's contrast (its luma standard deviation), so a clip
at another brightness or contrast gives the same statistics.

A still view with fresh sensor noise and compression gives near-zero amount, sway and
coherence, which is what lets a reader trained on still clips read it as calm.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["FEATURE_NAMES", "WORK_PX", "crown_motion_features"]

#: The side the crops are resized to before the flow, px (the flow's cost and its scale).
WORK_PX = 64

FEATURE_NAMES = (
    "mag_p50", "mag_p90", "mag_p99", "mag_pair_p90_max",
    "sway_speed_mean", "sway_speed_p90", "sway_disp_std", "sway_power_low", "sway_power_high", "sway_peak_hz",
    "flutter_p50", "flutter_p90",
    "coherence", "coherence_weighted",
    "diff_over_contrast", "diff_over_gradient", "gradient_over_contrast",
    "sharpness", "noise_over_contrast", "log_crown_px", "log_aspect",
)


def _flows(frames: np.ndarray) -> np.ndarray:
    """Farnebäck flow of each consecutive pair of (n, W, W) float32 frames: (n − 1, W, W, 2), px."""
    out = np.empty((len(frames) - 1, *frames.shape[1:], 2), np.float32)
    for k in range(len(frames) - 1):
        out[k] = cv2.calcOpticalFlowFarneback(frames[k], frames[k + 1], None, pyr_scale=0.5, levels=2, winsize=9,
                                              iterations=3, poly_n=5, poly_sigma=1.1, flags=0)
    return out


def _distinct(crops: np.ndarray) -> np.ndarray:
    """The crops without a frame repeated in a row (a source slower than the sampling)."""
    keep = [0] + [k for k in range(1, len(crops)) if not np.array_equal(crops[k], crops[k - 1])]
    return crops[keep] if len(keep) >= 2 else crops[:2]


def crown_motion_features(crops: np.ndarray, *, crown_wh_px: tuple[float, float], fps: float) -> np.ndarray:
    """The motion statistics of one crown's clip (:data:`FEATURE_NAMES`).

    Parameters
    ----------
    crops : ndarray, shape (n, S, S), uint8
        The crown's luma crops over one segment, n ≥ 2 (any square size S).
    crown_wh_px : tuple of 2 float
        The width and height of the crown's box in the frame, px.
    fps : float
        The rate of the sampled frames, frames/s (:attr:`~windcam.clips.spec.ClipSpec.sample_hz`).

    Returns
    -------
    ndarray, shape (len(FEATURE_NAMES),), float64
        Displacements in shares of the crop's side per second; frequencies in Hz.
    """
    crops = np.asarray(crops)
    w_px, h_px = (float(v) for v in crown_wh_px)
    if crops.ndim != 3 or len(crops) < 2:
        raise ValueError(f"crops must be (n >= 2, S, S) luma frames, got shape {crops.shape}")
    small = np.stack([cv2.resize(c, (WORK_PX, WORK_PX), interpolation=cv2.INTER_AREA) for c in crops])
    small = _distinct(small).astype(np.float32)
    c = max(float(small.std(axis=(1, 2)).mean()), 1e-3)  # grey levels: every intensity feature is over it
    # the flow sees the clip at one brightness and contrast (Farnebäck's fit is not invariant to them)
    flow = _flows((small - small.mean()) * (40.0 / c) + 128.0) * (fps / WORK_PX)  # share of the side per second
    mag = np.hypot(flow[..., 0], flow[..., 1])
    pair_p90 = np.percentile(mag.reshape(len(mag), -1), 90, axis=1)
    mean = flow.mean(axis=(1, 2))  # (pairs, 2): the crown moving as one
    sway_speed = np.hypot(mean[:, 0], mean[:, 1])
    disp = np.cumsum(mean, axis=0) / fps
    residual = np.hypot(*(flow - mean[:, None, None, :]).transpose(3, 0, 1, 2))
    # sway spectrum of the mean flow along its principal direction (a mirrored clip, or a crown
    # swaying up and down, gives the same)
    centred = mean - mean.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    x = centred @ vt[0]
    power = np.abs(np.fft.rfft(x)) ** 2 / max(len(x), 1)
    freqs = np.fft.rfftfreq(len(x), d=1.0 / fps)
    low, high = power[(freqs > 0) & (freqs < 1.0)].sum(), power[freqs >= 1.0].sum()
    peak = float(freqs[1:][np.argmax(power[1:])]) if len(power) > 1 else 0.0
    # coherence of consecutive flow fields: cosine of the flow vectors, pixel by pixel
    if len(flow) >= 2:
        a, b = flow[:-1], flow[1:]
        dot = (a * b).sum(-1)
        norm = np.hypot(a[..., 0], a[..., 1]) * np.hypot(b[..., 0], b[..., 1])
        cos = dot / np.maximum(norm, 1e-9)
        coherence = float(cos.mean())
        coherence_w = float((cos * norm).sum() / max(norm.sum(), 1e-12))
    else:
        coherence = coherence_w = 0.0
    diffs = np.abs(np.diff(small, axis=0))
    gx = np.abs(np.diff(small, axis=2)).mean()
    gy = np.abs(np.diff(small, axis=1)).mean()
    gradient = float(gx + gy) / 2
    # noise: the frame difference's spread in its calmest quarter of pixels (sensor noise, compression)
    noise = float(np.percentile(diffs.reshape(len(diffs), -1), 25, axis=1).mean())
    lap = cv2.Laplacian(small[0], cv2.CV_32F)
    return np.array([
        np.percentile(mag, 50), np.percentile(mag, 90), np.percentile(mag, 99), pair_p90.max(),
        sway_speed.mean(), np.percentile(sway_speed, 90), float(np.hypot(*disp.std(axis=0))), low, high, peak,
        np.percentile(residual, 50), np.percentile(residual, 90),
        coherence, coherence_w,
        float(diffs.mean()) / c, float(diffs.mean()) / max(gradient, 1e-6), gradient / c,
        float(lap.var()) / c**2, noise / c, float(np.log(max(min(w_px, h_px), 1.0))),
        float(np.log(max(h_px, 1.0) / max(w_px, 1.0))),
    ], np.float64)
