"""The one wind series every station source becomes.

A :class:`WindSeries` is a UTC-indexed table with columns ``wind_kmh``, ``gust_kmh``,
``dir_deg`` (float, NaN where undefined) and ``flag`` (str, ``""`` when none), plus the
station it came from and its cadence. Missing observations stay in the table as NaN rows,
so row counts match the source files; interpolation skips them.
"""

from __future__ import annotations

import csv
import dataclasses
import functools
import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from windcam.errors import StationDataError
from windcam.timeutil import iso_utc

logger = logging.getLogger(__name__)

__all__ = [
    "COLUMNS",
    "StationInfo",
    "WindSeries",
    "IMPLAUSIBLE",
    "MAX_WIND_KMH",
    "concat_series",
    "exclude_implausible",
    "infer_cadence",
    "reader_guard",
    "sort_unique",
]

#: Columns of :attr:`WindSeries.data`, in order.
COLUMNS = ("wind_kmh", "gust_kmh", "dir_deg", "flag")

#: The highest wind speed a station can have measured, km/h: the world record gust, 113 m/s
#: (408 km/h, Barrow Island, 1996; WMO). Speeds and gusts above it, or below 0, are not wind.
MAX_WIND_KMH = 408.0

#: The ``flag`` of a row whose value(s) :func:`exclude_implausible` set to NaN.
IMPLAUSIBLE = "implausible"


@dataclass(frozen=True)
class StationInfo:
    """Where a series was measured.

    Attributes
    ----------
    name : str or None
        Station name as the source spells it.
    climate_id : str or None
        The 7-character MSC climate identifier.
    station_id : str or None
        The climate.weather.gc.ca ``stationID``.
    lat, lon : float or None
        Coordinates in decimal degrees (WGS84).
    lst_offset_h : float or None
        The fixed offset of Local Standard Time from UTC, in hours (e.g. -8 for PST);
        None for sources whose times are already UTC.
    source_format : str
        Which reader produced the series (e.g. ``"eccc-bulk-v4"``, ``"swob-xml"``).
    files : tuple of str
        The files read.
    """

    name: str | None = None
    climate_id: str | None = None
    station_id: str | None = None
    lat: float | None = None
    lon: float | None = None
    lst_offset_h: float | None = None
    source_format: str = "unknown"
    files: tuple[str, ...] = ()


def _empty_frame() -> pd.DataFrame:
    index = pd.DatetimeIndex([], tz="UTC", name="time_utc")
    return pd.DataFrame(
        {"wind_kmh": np.array([], float), "gust_kmh": np.array([], float),
         "dir_deg": np.array([], float), "flag": np.array([], object)},
        index=index,
    )


@dataclass(frozen=True)
class WindSeries:
    """A UTC-indexed wind series from one station.

    Attributes
    ----------
    data : pandas.DataFrame
        Index ``time_utc`` (tz-aware UTC, sorted, unique, nanosecond resolution);
        columns ``wind_kmh``, ``gust_kmh``, ``dir_deg`` (float64, km/h and degrees
        from north; NaN = missing or undefined) and ``flag`` (str).
    station : StationInfo
        Station metadata.
    cadence : pandas.Timedelta
        Nominal spacing of observations (1 h for ECCC hourly files).
    """

    data: pd.DataFrame = field(default_factory=_empty_frame)
    station: StationInfo = field(default_factory=StationInfo)
    cadence: pd.Timedelta = pd.Timedelta(hours=1)

    def __post_init__(self) -> None:
        idx = self.data.index
        if not isinstance(idx, pd.DatetimeIndex) or idx.tz is None:
            raise StationDataError("WindSeries index must be a tz-aware DatetimeIndex in UTC")
        if list(self.data.columns) != list(COLUMNS):
            raise StationDataError(
                f"WindSeries columns must be {list(COLUMNS)}, got {list(self.data.columns)}"
            )
        if not idx.is_monotonic_increasing or idx.has_duplicates:
            raise StationDataError("WindSeries index must be sorted and unique")

    # ------------------------------------------------------------------ basic facts
    def __len__(self) -> int:
        return len(self.data)

    @property
    def time_utc(self) -> pd.DatetimeIndex:
        """Observation instants (UTC)."""
        return self.data.index

    @property
    def wind_kmh(self) -> np.ndarray:
        """Mean wind speed, km/h, shape (n,)."""
        return self.data["wind_kmh"].to_numpy(dtype=float)

    @property
    def n_missing(self) -> int:
        """Rows whose wind speed is missing (NaN)."""
        return int(np.isnan(self.wind_kmh).sum())

    @property
    def n_valid(self) -> int:
        """Rows with a wind speed."""
        return len(self) - self.n_missing

    @property
    def n_calm(self) -> int:
        """Rows with a wind speed of exactly 0 km/h."""
        return int((self.wind_kmh == 0).sum())

    @property
    def n_implausible(self) -> int:
        """Rows with a physically implausible value, excluded (:func:`exclude_implausible`)."""
        return int((self.data["flag"] == IMPLAUSIBLE).sum())

    @property
    def n_estimated(self) -> int:
        """Rows flagged ``E`` (estimated)."""
        return int((self.data["flag"] == "E").sum())

    def max_gap(self, max_gap: pd.Timedelta | str | None = None) -> pd.Timedelta:
        """The longest gap interpolation bridges: ``max_gap`` if given, else 2 × :attr:`cadence` (SPEC §1)."""
        return pd.Timedelta(max_gap) if max_gap is not None else 2 * self.cadence

    @property
    def n_expected(self) -> int:
        """Rows a complete record at :attr:`cadence` would have from the first to the last row."""
        if len(self) == 0:
            return 0
        span = int(self.time_utc[-1].value - self.time_utc[0].value)
        return max(span // max(int(self.cadence.value), 1) + 1, len(self))

    def gaps(self, max_gap: pd.Timedelta | str | None = None) -> pd.DataFrame:
        """Spans between consecutive valid observations longer than ``max_gap`` (default
        2 × :attr:`cadence`): the stretches :meth:`at` does not interpolate across.

        Returns
        -------
        pandas.DataFrame
            Columns ``start_utc``, ``end_utc`` (the valid observations either side) and
            ``duration_s``, one row per gap, in time order.
        """
        gap = self.max_gap(max_gap)
        t, _ = self._valid("wind_kmh")
        span = np.diff(t)
        k = np.flatnonzero(span > gap.value)
        return pd.DataFrame({"start_utc": pd.to_datetime(t[k], utc=True), "end_utc": pd.to_datetime(t[k + 1], utc=True),
                             "duration_s": span[k] / 1e9})

    def summary(self, *, max_gap: pd.Timedelta | str | None = None) -> dict[str, object]:
        """Facts a user checks first: station, UTC range, cadence, counts, gaps, mean and max.

        ``missing`` counts rows without a speed plus rows absent from the record (against
        :attr:`cadence` over the whole span); ``gaps`` counts spans longer than ``max_gap``
        (default 2 × cadence) that labels cannot bridge.
        """
        w = self.wind_kmh
        valid = w[~np.isnan(w)]
        n = len(self)
        first = iso_utc(self.time_utc[0]) if n else None
        last = iso_utc(self.time_utc[-1]) if n else None
        expected = self.n_expected
        missing = expected - int(valid.size)
        gaps = self.gaps(max_gap)
        gap = self.max_gap(max_gap)
        return {
            "station": self.station.name,
            "climate_id": self.station.climate_id,
            "lat": self.station.lat,
            "lon": self.station.lon,
            "lst_offset_h": self.station.lst_offset_h,
            "source_format": self.station.source_format,
            "files": list(self.station.files),
            "first_utc": first,
            "last_utc": last,
            "cadence_s": self.cadence.total_seconds(),
            "rows": n,
            "expected_rows": expected,
            "absent_rows": expected - n,
            "valid": int(valid.size),
            "missing": missing,
            "missing_pct": 100.0 * missing / expected if expected else 0.0,
            "max_gap_s": gap.total_seconds(),
            "gaps": len(gaps),
            "longest_gap_s": float(gaps["duration_s"].max()) if len(gaps) else 0.0,
            "gap_list": [[iso_utc(a), iso_utc(b)] for a, b in zip(gaps["start_utc"][:10], gaps["end_utc"][:10],
                                                                   strict=True)],
            "calm": self.n_calm,
            "calm_pct": 100.0 * self.n_calm / valid.size if valid.size else 0.0,
            "estimated": self.n_estimated,
            "implausible": self.n_implausible,
            "mean_wind_kmh": float(valid.mean()) if valid.size else None,
            "max_wind_kmh": float(valid.max()) if valid.size else None,
        }

    # ------------------------------------------------------------------ interpolation
    def at(self, times: object, *, column: str = "wind_kmh",
           max_gap: pd.Timedelta | str | None = None) -> np.ndarray:
        """Linear interpolation of ``column`` at UTC instants.

        Parameters
        ----------
        times : array-like of datetime64 / Timestamps / ISO strings, shape (m,)
            Query instants; naive values are taken as UTC.
        column : str
            ``"wind_kmh"`` (default) or ``"gust_kmh"``.
        max_gap : Timedelta or str, optional
            Longest span between two valid observations across which to interpolate;
            default 2 × :attr:`cadence`.

        Returns
        -------
        numpy.ndarray of float64, shape (m,)
            Interpolated values; NaN outside the series' valid range or inside a gap
            longer than ``max_gap``. Exact (no rounding of the instants: integer
            nanosecond arithmetic) at the observation instants themselves.
        """
        if column not in ("wind_kmh", "gust_kmh"):
            raise ValueError(f"column must be 'wind_kmh' or 'gust_kmh', got {column!r}")
        gap = self.max_gap(max_gap)
        q = _as_utc_ns(times)
        t, v = self._valid(column)
        out = np.full(q.shape, np.nan)
        if t.size == 0:
            return out
        i = np.searchsorted(t, q, side="right") - 1
        exact = (i >= 0) & (t[np.clip(i, 0, None)] == q)
        out[exact] = v[i[exact]]
        inside = (i >= 0) & (i < t.size - 1) & ~exact
        j = i[inside]
        span = t[j + 1] - t[j]
        within = span <= gap.value
        frac = (q[inside] - t[j]) / span
        res = v[j] + frac * (v[j + 1] - v[j])
        res[~within] = np.nan
        out[inside] = res
        return out

    def _valid(self, column: str) -> tuple[np.ndarray, np.ndarray]:
        """(instants as int64 ns, values) of the non-missing observations of ``column`` (cached)."""
        cache = self.__dict__.setdefault("_valid_cache", {})
        if column not in cache:
            values = self.data[column].to_numpy(dtype=float)
            ok = ~np.isnan(values)
            cache[column] = (self.time_utc.as_unit("ns").asi8[ok], values[ok])
        return cache[column]

    # ------------------------------------------------------------------ aggregates
    def resample(self, rule: str = "10min") -> pd.DataFrame:
        """Block means of wind and gust (and max gust) over ``rule`` bins (left-closed)."""
        frame = self.data[["wind_kmh", "gust_kmh"]]
        out = frame.resample(rule).mean()
        out["gust_max_kmh"] = frame["gust_kmh"].resample(rule).max()
        out["n"] = frame["wind_kmh"].resample(rule).count()
        return out

    def rolling(self, window: str = "10min") -> pd.Series:
        """Trailing time-based rolling mean of wind speed (km/h) over ``window``."""
        return self.data["wind_kmh"].rolling(window, min_periods=1).mean()

    def with_station(self, **changes: Any) -> WindSeries:
        """A copy with station metadata fields replaced."""
        return dataclasses.replace(self, station=dataclasses.replace(self.station, **changes))


def _as_utc_ns(times: object) -> np.ndarray:
    """Instants as int64 nanoseconds since the epoch (UTC); naive values are UTC."""
    if isinstance(times, np.ndarray) and times.dtype == np.dtype("datetime64[ns]"):
        return times.view(np.int64)
    if isinstance(times, (str, pd.Timestamp)):
        times = [times]
    arr = np.asarray(times)
    if arr.dtype.kind in "OU" and arr.size and isinstance(arr.flat[0], str):
        idx = pd.to_datetime(arr, utc=True, format="ISO8601")
    else:
        idx = pd.to_datetime(times, utc=True)
    return pd.DatetimeIndex(idx).as_unit("ns").asi8


def reader_guard(fn: Callable[..., WindSeries]) -> Callable[..., WindSeries]:
    """Make a reader raise only :class:`StationDataError`, whatever bytes it is fed.

    Readers check what they expect and say so; this catches what slips past — a parser
    library's own complaint about input nobody imagined (``ValueError``, ``KeyError``,
    ``IndexError``, ``OverflowError``, ``UnicodeError``, ``csv.Error``, deep nesting) — and
    names the source. Programming errors (``TypeError``, ``AttributeError``) and
    ``MemoryError`` are not data errors and propagate as they are.
    """

    @functools.wraps(fn)
    def wrapper(*args: object, **kwargs: object) -> WindSeries:
        try:
            return fn(*args, **kwargs)
        except StationDataError:
            raise
        except (ValueError, KeyError, IndexError, OverflowError, RecursionError, UnicodeError, csv.Error) as exc:
            source = kwargs.get("source", "<input>")
            logger.debug("reader %s failed on %s", fn.__name__, source, exc_info=True)
            raise StationDataError(
                f"{source}: unreadable station data ({type(exc).__name__}: {exc})"
            ) from None

    return wrapper


def infer_cadence(index: pd.DatetimeIndex, default: pd.Timedelta) -> pd.Timedelta:
    """Median spacing of ``index``, or ``default`` with fewer than two instants."""
    if len(index) < 2:
        return default
    diffs = np.diff(index.as_unit("ns").asi8)
    return pd.Timedelta(int(np.median(diffs)), unit="ns")


def sort_unique(frame: pd.DataFrame, *, source: str) -> pd.DataFrame:
    """Sort by time; drop rows repeated exactly; rows that differ at one instant are an error."""
    if not frame.index.is_monotonic_increasing:
        frame = frame.sort_index(kind="stable")
    if not frame.index.has_duplicates:
        return frame
    distinct = frame[frame.index.duplicated(keep=False)].reset_index().drop_duplicates()
    clash = distinct["time_utc"][distinct["time_utc"].duplicated()]
    if len(clash):
        first = iso_utc(clash.iloc[0])
        raise StationDataError(
            f"{source}: {len(clash)} instant(s) with different values, first at {first}"
        )
    return frame[~frame.index.duplicated(keep="first")]


def exclude_implausible(series: WindSeries) -> WindSeries:
    """``series`` with each physically implausible value set to NaN and its row flagged
    :data:`IMPLAUSIBLE`: a speed or gust below 0 or above :data:`MAX_WIND_KMH`, a direction
    outside 0–360°. The count is logged as a warning naming the files; ``weather show``
    reports it."""
    data = series.data
    bad = {"wind_kmh": ~data["wind_kmh"].between(0.0, MAX_WIND_KMH) & data["wind_kmh"].notna(),
           "gust_kmh": ~data["gust_kmh"].between(0.0, MAX_WIND_KMH) & data["gust_kmh"].notna(),
           "dir_deg": ~data["dir_deg"].between(0.0, 360.0) & data["dir_deg"].notna()}
    rows = bad["wind_kmh"] | bad["gust_kmh"] | bad["dir_deg"]
    if not rows.any():
        return series
    data = data.copy()
    for column, mask in bad.items():
        data.loc[mask, column] = np.nan
    data.loc[rows, "flag"] = IMPLAUSIBLE
    first = data.index[rows.to_numpy()][0]
    logger.warning("%s: %d rows hold physically implausible values (speeds outside 0-%g km/h, directions outside "
                   "0-360 degrees; first at %s), excluded", ", ".join(series.station.files) or "station data",
                   int(rows.sum()), MAX_WIND_KMH, iso_utc(first))
    return dataclasses.replace(series, data=data)


def concat_series(parts: Sequence[WindSeries]) -> WindSeries:
    """Join several series of one station into one (sorted, duplicates removed).

    Raises
    ------
    StationDataError
        The parts come from different stations, or they overlap with different values.
    """
    if not parts:
        raise StationDataError("no station series to combine")
    if len(parts) == 1:
        return parts[0]
    ids = {p.station.climate_id for p in parts if p.station.climate_id}
    if len(ids) > 1:
        files = ", ".join(f for p in parts for f in p.station.files)
        raise StationDataError(
            f"files from different stations ({', '.join(sorted(ids))}) cannot be combined: {files}"
        )
    files = ", ".join(f for p in parts for f in p.station.files)
    frame = sort_unique(pd.concat([p.data for p in parts]), source=files)
    first = parts[0].station
    station = dataclasses.replace(first, files=tuple(f for p in parts for f in p.station.files))
    cadence = infer_cadence(frame.index, parts[0].cadence)
    return WindSeries(data=frame, station=station, cadence=cadence)
