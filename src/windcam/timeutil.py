"""UTC instants as text: the one ISO-8601 ``Z`` formatter of the package.

Whole seconds are written ``2024-05-01T09:35:12Z``; fractions only where present, with
trailing zeros trimmed and nanoseconds exact (``…12.35Z``, ``…12.000000001Z``).
"""

from __future__ import annotations

import datetime as dt
import time

import numpy as np
import pandas as pd

__all__ = ["iso_utc", "iso_utc_array"]


def _join(whole: str, frac_ns: int) -> str:
    """``whole`` seconds text plus the fraction (trailing zeros trimmed) and ``Z``."""
    return whole + ("." + f"{frac_ns:09d}".rstrip("0") if frac_ns else "") + "Z"


def iso_utc_array(index: pd.DatetimeIndex) -> np.ndarray:
    """Every instant of a tz-aware (or naive = UTC) index as ISO-8601 UTC text, object array."""
    index = pd.DatetimeIndex(index)
    index = index.tz_localize("UTC") if index.tz is None else index.tz_convert("UTC")
    ns = index.as_unit("ns").asi8
    whole = index.strftime("%Y-%m-%dT%H:%M:%S").to_numpy(dtype=object)
    frac = ns % 1_000_000_000
    return np.array([_join(w, int(f)) for w, f in zip(whole, frac, strict=True)], dtype=object)


def iso_utc(when: int | np.integer | np.datetime64 | pd.Timestamp | dt.datetime) -> str:
    """One instant as ISO-8601 UTC text (see the module docstring).

    Parameters
    ----------
    when : int (ns since the epoch), numpy.datetime64, pandas.Timestamp or datetime
        Naive values are taken as UTC; aware ones are converted.
    """
    if isinstance(when, (int, np.integer)):
        ns = int(when)
    else:
        ts = pd.Timestamp(when)
        ns = (ts.tz_localize("UTC") if ts.tzinfo is None else ts.tz_convert("UTC")).as_unit("ns").value
    sec, frac = divmod(ns, 1_000_000_000)
    return _join(time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(sec)), frac)
