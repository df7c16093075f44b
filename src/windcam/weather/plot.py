"""A picture of a wind series: speed (and gust) against UTC time."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from windcam.io import check_image_path, save_figure_atomic
from windcam.weather.series import WindSeries

__all__ = ["plot_series"]


def _broken_at_gaps(series: WindSeries, max_gap: pd.Timedelta | str | None) -> tuple[pd.DatetimeIndex, np.ndarray]:
    """Times (naive UTC) and speeds with a NaN inserted inside every gap longer than
    ``max_gap``, so the plotted line breaks there instead of bridging it."""
    t = series.time_utc
    w = series.wind_kmh
    gaps = series.gaps(max_gap)
    if len(gaps):
        mids = gaps["start_utc"] + (gaps["end_utc"] - gaps["start_utc"]) / 2
        t = t.append(pd.DatetimeIndex(mids))
        w = np.concatenate([w, np.full(len(gaps), np.nan)])
        order = np.argsort(t.asi8, kind="stable")
        t, w = t[order], w[order]
    return t.tz_convert(None), w


def plot_series(series: WindSeries, path: str | Path, *, max_gap: pd.Timedelta | str | None = None) -> Path:
    """Write a PNG of wind speed over time, with missing hours marked and the line broken
    across gaps longer than ``max_gap`` (default 2 × cadence), atomically."""
    from windcam.io import pyplot

    plt = pyplot()

    path = check_image_path(path)
    fig, ax = plt.subplots(figsize=(10, 3.2), dpi=110)
    tb, wb = _broken_at_gaps(series, max_gap)
    ax.plot(tb, wb, lw=0.9, color="tab:blue", label="wind (km/h)")
    t = series.time_utc.tz_convert(None)
    w = series.wind_kmh
    g = series.data["gust_kmh"].to_numpy(float)
    if np.isfinite(g).any():
        ax.plot(t, g, lw=0.6, color="tab:orange", label="gust (km/h)")
    miss = np.isnan(w)
    if miss.any():
        ax.plot(t[miss], np.zeros(int(miss.sum())), "|", color="tab:red", ms=8,
                label=f"missing ({int(miss.sum())})")
    st = series.station
    ax.set_title(f"{st.name or 'station'} {st.climate_id or ''} — {len(series)} rows, UTC", fontsize=10)
    ax.set_ylabel("km/h")
    ax.set_xlabel("time (UTC)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.autofmt_xdate()
    fig.tight_layout()
    return save_figure_atomic(fig, path)
