"""Clip quality measures of the seed's filters (§4.2.3)."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

__all__ = ["blur_variance", "occluder_share", "occlusion_fraction"]


def blur_variance(image: np.ndarray) -> float:
    """Variance of the Laplacian (64-bit, 3×3 aperture) of a greyscale image; low = blurred."""
    return float(cv2.Laplacian(image, cv2.CV_64F).var())


def occlusion_fraction(frames: np.ndarray, *, delta: int = 20) -> float:
    """Largest share of pixels changing by more than ``delta`` grey levels between
    consecutive frames of a clip (frames: (n, h, w) uint8)."""
    if frames.shape[0] < 2:
        return 0.0
    worst = 0
    for a, b in zip(frames[:-1], frames[1:], strict=True):
        worst = max(worst, int(np.count_nonzero(cv2.absdiff(a, b) > delta)))
    return worst / float(frames[0].size)


def occluder_share(frames: np.ndarray, *, delta: int = 20, min_size_frac: float = 0.125) -> float:
    """Largest share of the frame covered by a *solid* region changing by more than
    ``delta`` grey levels between consecutive frames (frames: (n, h, w) uint8): the change
    mask opened with a disc of ``min_size_frac`` of the shorter side, so that a passer-by or
    a car (one block of change) counts and a crown's own sway (change scattered over fine
    texture and thin edges, however vigorous) does not. 0 when fewer than two frames."""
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
    """Why a segment's view cannot be read (its luma frames ``grey``), or ``""``: too dark
    (the median frame's mean luma below ``dark_luma``: night, a covered lens) or without
    contrast (the median frame's luma standard deviation below ``min_contrast``: a blank
    or covered view, thick fog). A reason, never a wild number."""
    picks = list(grey[:: max(1, len(grey) // 4)])
    mean = float(np.median([float(g.mean()) for g in picks]))
    if mean < dark_luma:
        return f"view too dark to read (mean luma {mean:.0f} < {dark_luma:g}: night, or the lens covered)"
    spread = float(np.median([float(g.std()) for g in picks]))
    if spread < min_contrast:
        return (f"view without contrast (luma spread {spread:.1f} < {min_contrast:g}: a blank or covered view, "
                "thick fog)")
    return ""
