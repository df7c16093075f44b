"""Wind classes of the seed's classifier (Table 4.1)."""

from __future__ import annotations

import numpy as np

__all__ = ["BINS_KMH", "bin_names", "class_ids", "n_classes"]

#: Upper edges of the classification bins (Table 4.1): 0–5, 5–10, …, 30–35, ≥ 35 km/h.
BINS_KMH = (5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0)


def n_classes(bins: tuple[float, ...] = BINS_KMH) -> int:
    """How many wind classes ``bins`` make: one per closed bin, plus the open top bin.

    Parameters
    ----------
    bins : tuple of float, optional
        Upper edges of the closed bins, km/h. Default :data:`BINS_KMH` (8 classes).

    Returns
    -------
    int
    """
    return len(bins) + 1


def class_ids(wind_kmh: np.ndarray, bins: tuple[float, ...] = BINS_KMH) -> np.ndarray:
    """Bin index of each wind speed (Table 4.1 classes).

    0 for [0, 5), …, 7 for ≥ 35 km/h with the default bins: a bin holds its lower edge, and
    speeds below the first edge (negative ones too) fall in bin 0.

    Parameters
    ----------
    wind_kmh : array_like of float, any shape
        Wind speeds, km/h; NaN where unknown.
    bins : tuple of float, optional
        Upper edges of the closed bins, km/h, increasing; the last bin is open above
        ``bins[-1]``. Default :data:`BINS_KMH`.

    Returns
    -------
    ndarray, same shape as ``wind_kmh``, int64
        Class ids in ``0 … len(bins)``; −1 where the speed is NaN.
    """
    w = np.asarray(wind_kmh, float)
    out = np.digitize(w, np.asarray(bins), right=False)
    return np.where(np.isnan(w), -1, out)


def bin_names(bins: tuple[float, ...] = BINS_KMH) -> list[str]:
    """Human names of the bins, e.g. ``['[0,5)', …, '>=35']`` (km/h).

    Parameters
    ----------
    bins : tuple of float, optional
        Upper edges of the closed bins, km/h, increasing. Default :data:`BINS_KMH`.

    Returns
    -------
    list of str, length ``len(bins) + 1``
        ``[a,b)`` for each closed bin (edges written with ``:g``), then ``>=e`` for the open
        top bin above the last edge ``e``; index ``i`` names class ``i`` of :func:`class_ids`.
    """
    return [f"[{a:g},{b:g})" for a, b in zip((0.0, *bins), bins, strict=False)] + [f">={bins[-1]:g}"]
