"""UTC instants as text: the one ISO-8601 ``Z`` formatter of the package.

Whole seconds are written ``2024-05-01T09:35:12Z``; fractions only where present, with
trailing zeros trimmed and nanoseconds exact (``…12.35Z``, ``…12.000000001Z``).
"""

from __future__ import annotations

import datetime as dt

import numpy as np
import pandas as pd

__all__ = ["iso_utc", "iso_utc_array"]


def iso_utc_array(index: pd.DatetimeIndex) -> np.ndarray:
    """Every instant of a tz-aware (or naive = UTC) index as ISO-8601 UTC text, object array."""
    index = pd.DatetimeIndex(index)
    index = index.tz_localize("UTC") if index.tz is None else index.tz_convert("UTC")
    ns = index.as_unit("ns").asi8
    whole = index.strftime("%Y-%m-%dT%H:%M:%S").to_numpy(dtype=object)
    frac = ns % 1_000_000_000
    out = np.array([w + "Z" for w in whole], dtype=object)
    sub = frac != 0
    if sub.any():
        out[sub] = [w + "." + f"{f:09d}".rstrip("0") + "Z" for w, f in zip(whole[sub], frac[sub], strict=True)]
    return out


def iso_utc(when: int | np.integer | np.datetime64 | pd.Timestamp | dt.datetime) -> str:
    """One instant as ISO-8601 UTC text (see the module docstring).

    Parameters
    ----------
    when : int (ns since the epoch), numpy.datetime64, pandas.Timestamp or datetime
        Naive values are taken as UTC; aware ones are converted.
    """
    ts = pd.Timestamp(int(when), tz="UTC") if isinstance(when, (int, np.integer)) else pd.Timestamp(when)
    return str(iso_utc_array(pd.DatetimeIndex([ts]))[0])
