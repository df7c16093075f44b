"""Clip quality measures of the seed's filters (§4.2.3)."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

__all__ = ["blur_variance", "occluder_share", "occlusion_fraction"]


def blur_variance(image: np.ndarray) -> float:
    """Variance of the Laplacian (64-bit, 3×3 aperture) of a greyscale image; low = blurred.

    Parameters
    ----------
    image : ndarray, shape (h, w), uint8
        A greyscale image.

    Returns
    -------
    float
        The variance, grey levels²; it has no absolute scale, so compare images of one size
        and source.
    """
    return float(cv2.Laplacian(image, cv2.CV_64F).var())


def occlusion_fraction(frames: np.ndarray, *, delta: int = 20) -> float:
    """Largest share of pixels changing by more than ``delta`` grey levels from one frame to the next.

    Parameters
    ----------
    frames : ndarray, shape (n, h, w), uint8
        The clip's greyscale frames.
    delta : int, optional
        Change threshold, grey levels (a pixel changes when ``|a − b| > delta``). Default 20.

    Returns
    -------
    float
        The largest changed share over the n − 1 consecutive pairs, in [0, 1]; 0 when fewer
        than two frames.
    """
    if frames.shape[0] < 2:
        return 0.0
    worst = 0
    for a, b in zip(frames[:-1], frames[1:], strict=True):
        worst = max(worst, int(np.count_nonzero(cv2.absdiff(a, b) > delta)))
    return worst / float(frames[0].size)


def occluder_share(frames: np.ndarray, *, delta: int = 20, min_size_frac: float = 0.125) -> float:
    """Largest share of the frame covered by a *solid* region changing by more than ``delta`` grey levels.

    Change is taken between consecutive frames; the change mask is opened with a disc of
    ``min_size_frac`` of the shorter side, so that a passer-by or a car (one block of change)
    counts and a crown's own sway (change scattered over fine texture and thin edges, however
    vigorous) does not.

    Parameters
    ----------
    frames : ndarray, shape (n, h, w), uint8
        The clip's greyscale frames.
    delta : int, optional
        Change threshold, grey levels (a pixel changes when ``|a − b| > delta``). Default 20.
    min_size_frac : float, optional
        Diameter of the opening disc as a share of the frame's shorter side (at least 3 px):
        smaller blocks of change do not count. Default 0.125.

    Returns
    -------
    float
        The largest solid changed share over the n − 1 consecutive pairs, in [0, 1]; 0 when
        fewer than two frames.
    """
    if frames.shape[0] < 2:
        return 0.0
    k = max(3, int(round(min(frames.shape[1:3]) * min_size_frac)))
    disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))
    worst = 0
    for a, b in zip(frames[:-1], frames[1:], strict=True):
        solid = cv2.morphologyEx((cv2.absdiff(a, b) > delta).astype(np.uint8), cv2.MORPH_OPEN, disc)
        worst = max(worst, int(np.count_nonzero(solid)))
    return worst / float(frames[0].size)


#: A pair of frames is unchanged when fewer than this share of its pixels differ by more
#: than :data:`CHANGE_LEVEL` grey levels (measured: a looped still encoded by H.264 has 0 in
#: every pair; real calm footage, 0.23 and more — docs/reliability.md, case "frozen").
UNCHANGED_SHARE = 0.001
CHANGE_LEVEL = 2
#: The reason a frozen segment is not read.
FROZEN = ("frozen view (the frames do not change: a stuck camera or a frozen stream, or one sending fewer than "
          "2 frames/s)")


def unchanged_share(grey: Sequence[np.ndarray]) -> float:
    """The share of a segment's consecutive frame pairs that are unchanged (fewer than
    :data:`UNCHANGED_SHARE` of the pixels differ by more than :data:`CHANGE_LEVEL` grey
    levels, on every second pixel of every second row). A decoded frame sampled twice in a
    row (a source slower than the sampling) is one frame, not an unchanged pair.

    Parameters
    ----------
    grey : sequence of ndarray, shape (h, w), uint8
        The segment's luma frames, in order.

    Returns
    -------
    float
        In [0, 1]; 1 when every sampled frame is the same decoded frame, 0 for fewer than two frames.
    """
    frames = [g for k, g in enumerate(grey) if k == 0 or g is not grey[k - 1]]
    if len(frames) < 2:
        return 1.0 if len(grey) >= 2 else 0.0
    same = 0
    for a, b in zip(frames, frames[1:], strict=False):
        d = cv2.absdiff(a[::2, ::2], b[::2, ::2])
        same += int(np.count_nonzero(d > CHANGE_LEVEL) < UNCHANGED_SHARE * d.size)
    return same / (len(frames) - 1)


def view_problem(grey: Sequence[np.ndarray], *, dark_luma: float, min_contrast: float,
                 frozen_share: float = 1.01) -> str:
    """Why a segment's view cannot be read, or ``""``.

    Too dark (the median frame's mean luma below ``dark_luma``: night, a covered lens),
    without contrast (the median frame's luma standard deviation below ``min_contrast``: a
    blank or covered view, thick fog), or frozen (at least ``frozen_share`` of its
    consecutive frame pairs unchanged, :func:`unchanged_share`: a stuck camera, a frozen
    stream). A reason, never a wild number. The medians are taken over every
    ``len(grey) // 4``-th frame (every frame when there are fewer than eight).

    Parameters
    ----------
    grey : sequence of ndarray, shape (h, w), uint8
        The segment's luma frames (Y, 0–255); at least one.
    dark_luma : float
        Mean luma, grey levels, below which the view is too dark (the estimate passes
        :class:`~windcam.estimate.config.EstimateConfig`'s ``dark_luma``).
    min_contrast : float
        Luma standard deviation, grey levels, below which the view has no contrast
        (:class:`~windcam.estimate.config.EstimateConfig`'s ``min_contrast``).
    frozen_share : float, optional
        Share of unchanged frame pairs from which the view is frozen
        (:class:`~windcam.estimate.config.EstimateConfig`'s ``frozen_share``). Default
        above 1: never.

    Returns
    -------
    str
        A sentence naming the problem and the measured value; ``""`` when the view can be read.
    """
    picks = list(grey[:: max(1, len(grey) // 4)])
    if not picks:
        return "no frame to read"
    mean = float(np.median([float(g.mean()) for g in picks]))
    if mean < dark_luma:
        return f"view too dark to read (mean luma {mean:.0f} < {dark_luma:g}: night, or the lens covered)"
    spread = float(np.median([float(g.std()) for g in picks]))
    if spread < min_contrast:
        return (f"view without contrast (luma spread {spread:.1f} < {min_contrast:g}: a blank or covered view, "
                "thick fog)")
    if frozen_share <= 1 and len(grey) >= 2 and unchanged_share(grey) >= frozen_share:
        return FROZEN
    return ""
