"""Wind classes of the seed's classifier (Table 4.1)."""

from __future__ import annotations

import numpy as np

__all__ = ["BINS_KMH", "bin_names", "class_ids"]

#: Upper edges of the classification bins (Table 4.1): 0–5, 5–10, …, 30–35, ≥ 35 km/h.
BINS_KMH = (5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0)


def class_ids(wind_kmh: np.ndarray, bins: tuple[float, ...] = BINS_KMH) -> np.ndarray:
    """Bin index of each speed (0 for [0, 5), …, 7 for ≥ 35 with the default bins); −1 for NaN."""
    w = np.asarray(wind_kmh, float)
    out = np.digitize(w, np.asarray(bins), right=False)
    return np.where(np.isnan(w), -1, out)


def bin_names(bins: tuple[float, ...] = BINS_KMH) -> list[str]:
    """Human names of the bins, e.g. ``['[0,5)', …, '>=35']`` (km/h)."""
    return [f"[{a:g},{b:g})" for a, b in zip((0.0, *bins), bins, strict=False)] + [f">={bins[-1]:g}"]
