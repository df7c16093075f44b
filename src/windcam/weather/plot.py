"""A picture of a wind series: speed (and gust) against UTC time."""

from __future__ import annotations

import os
from pathlib import Path

from windcam.weather.series import WindSeries

__all__ = ["plot_series"]


def plot_series(series: WindSeries, path: str | Path) -> Path:
    """Write a PNG of wind speed over time, with missing hours marked (atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(10, 3.2), dpi=110)
    t = series.time_utc.tz_convert(None)
    w = series.wind_kmh
    ax.plot(t, w, lw=0.9, color="tab:blue", label="wind (km/h)")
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
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
    fig.savefig(tmp)
    plt.close(fig)
    os.replace(tmp, path)
    return path
