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


def view_problem(grey: Sequence[np.ndarray], *, dark_luma: float, min_contrast: float) -> str:
    """Why a segment's view cannot be read, or ``""``.

    Too dark (the median frame's mean luma below ``dark_luma``: night, a covered lens) or
    without contrast (the median frame's luma standard deviation below ``min_contrast``: a
    blank or covered view, thick fog). A reason, never a wild number. The medians are taken
    over every ``len(grey) // 4``-th frame (every frame when there are fewer than eight).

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
    return ""
