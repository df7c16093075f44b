"""The plain CSV ``time_utc,wind_kmh[,gust_kmh,dir_deg[,flag]]`` for any other source.

It is also what ``windcam weather parse`` writes: columns exactly
``time_utc,wind_kmh,gust_kmh,dir_deg,flag``, ISO-8601 UTC with ``Z``, empty = missing,
floats in shortest round-trip form, so that reading it back is lossless.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pandas as pd

from windcam.errors import ConfigError, StationDataError
from windcam.io import write_text_atomic
from windcam.timeutil import iso_utc_array
from windcam.weather.series import COLUMNS, StationInfo, WindSeries, infer_cadence, reader_guard, sort_unique

__all__ = ["parse_plain_csv", "write_plain_csv"]


def write_plain_csv(series: WindSeries, path: str | Path) -> Path:
    """Write ``series`` as ``time_utc,wind_kmh,gust_kmh,dir_deg,flag`` (atomically)."""
    frame = series.data.copy()
    frame.insert(0, "time_utc", iso_utc_array(series.time_utc))
    body = frame.to_csv(index=False, columns=["time_utc", *COLUMNS], na_rep="", lineterminator="\n")
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"{path}: is a folder; give a file name for the CSV (out)", settings=("out",))
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_text_atomic(path, body)


@reader_guard
def parse_plain_csv(text: str, *, source: str = "<csv>") -> WindSeries:
    """Parse a plain UTC wind CSV; naive times are taken as UTC."""
    try:
        frame = pd.read_csv(io.StringIO(text), dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, ValueError, IndexError) as exc:
        raise StationDataError(f"{source}: malformed CSV ({exc})") from None
    frame.columns = [str(c).strip() for c in frame.columns]
    missing = [c for c in ("time_utc", "wind_kmh") if c not in frame.columns]
    if missing:
        raise StationDataError(
            f"{source}: plain wind CSV needs columns time_utc,wind_kmh[,gust_kmh,dir_deg]; "
            f"missing {', '.join(missing)} (found {', '.join(map(str, frame.columns[:8]))})"
        )
    try:
        times = pd.to_datetime(frame["time_utc"].str.strip(), utc=True, format="ISO8601")
    except (ValueError, TypeError, OverflowError) as exc:
        raise StationDataError(f"{source}: cannot read time_utc as ISO-8601 ({exc})") from None
    if times.isna().any():
        row = int(np.flatnonzero(times.isna().to_numpy())[0]) + 2
        raise StationDataError(f"{source}: line {row} has no time_utc")

    def numbers(col: str) -> np.ndarray:
        if col not in frame:
            return np.full(len(frame), np.nan)
        values = np.array(pd.to_numeric(frame[col].str.strip(), errors="coerce"), dtype=float)
        values[~np.isfinite(values)] = np.nan
        return values

    wind = numbers("wind_kmh")
    index = pd.DatetimeIndex(times, name="time_utc").as_unit("ns")
    data = pd.DataFrame(
        {"wind_kmh": wind, "gust_kmh": numbers("gust_kmh"), "dir_deg": numbers("dir_deg"),
         "flag": frame["flag"].to_numpy(dtype=object) if "flag" in frame
         else np.full(len(frame), "", dtype=object)},
        index=index,
    )
    data = sort_unique(data, source=source)
    station = StationInfo(source_format="plain-csv", files=(source,))
    return WindSeries(data=data, station=station,
                      cadence=infer_cadence(data.index, pd.Timedelta(hours=1)))
