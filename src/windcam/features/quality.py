"""Clip quality measures of the seed's filters (§4.2.3)."""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["blur_variance", "occlusion_fraction"]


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
