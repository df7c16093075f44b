"""The chronological train/val/test split by recording day (SPEC §2): the one function
that the dataset build and the simulator's YOLO export both use, so a detector is never
trained or validated on the days a wind model is tested on."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

__all__ = ["SPLITS", "split_days"]

SPLITS = ("train", "val", "test")


def _counts(n: int, split: tuple[float, float, float]) -> np.ndarray:
    values = np.asarray(split, float)
    if np.allclose(values, np.round(values)) and int(round(values.sum())) == n:
        return np.round(values).astype(int)
    raw = values / values.sum() * n
    counts = np.floor(raw).astype(int)
    for i in np.argsort(-(raw - counts), kind="stable")[: n - counts.sum()]:
        counts[i] += 1
    if n >= 3:  # val and test get at least one day when asked for
        for i in (1, 2):
            if counts[i] == 0 and values[i] > 0:
                counts[i] = 1
                counts[int(np.argmax(counts))] -= 1
    return counts


def split_days(days: Iterable[str], split: tuple[float, float, float] = (9, 2, 3)) -> dict[str, str]:
    """Assign recording days to train/val/test in chronological order.

    Parameters
    ----------
    days : iterable of str
        Recording days as ``YYYY-MM-DD`` (duplicates are fine; they are sorted).
    split : (train, val, test)
        Day counts when they add up to the number of days, else proportions (largest
        remainders; with three or more days, val and test get at least one day each when
        their share is positive).

    Returns
    -------
    dict
        Day → ``"train"``, ``"val"`` or ``"test"``; earlier days come first.
    """
    ordered = sorted(set(days))
    if not ordered:
        return {}
    out: dict[str, str] = {}
    k = 0
    for name, c in zip(SPLITS, _counts(len(ordered), split), strict=True):
        for d in ordered[k: k + c]:
            out[d] = name
        k += c
    return out
