"""ECCC historical "bulk data" hourly CSV: every header variant, read into a WindSeries.

Variants (see ``tests/data/eccc/SOURCES.md``):

* **V1** (before Oct 2019): a metadata block (station name, coordinates, climate id,
  legend), then ``"Date/Time","Year",…,"Data Quality",…`` (25 columns);
* **V2** (Oct 2019 – Jan 2020): ``"Longitude (x)","Latitude (y)","Station Name",
  "Climate ID","Date/Time",…`` (28 columns);
* **V3** (2020 – early 2025): ``"Date/Time (LST)"`` and ``"Time (LST)"``, precipitation
  columns added (30 columns);
* **V4** (from Mar 2025): V3 plus a row ``"Flag"`` column after ``"Time (LST)"`` (31);

plus files re-saved by Excel (``1/1/2019 0:00``, ``12:00:00 AM``, nothing quoted) and
column subsets written by pandas. Times are Local Standard Time; they become UTC with the
station's fixed LST offset.
"""

from __future__ import annotations

import csv
import io
import logging
import os
from pathlib import Path

import numpy as np
import pandas as pd

from windcam.errors import StationDataError
from windcam.io import write_bytes_atomic
from windcam.weather.lst import resolve_lst_offset
from windcam.weather.series import StationInfo, WindSeries, reader_guard, sort_unique

logger = logging.getLogger(__name__)

__all__ = [
    "V4_COLUMNS",
    "decode_bytes",
    "parse_bulk_hourly_text",
    "read_bulk_hourly",
    "write_bulk_hourly_v4",
]

MISSING_FLAGS = frozenset({"M", "NA"})

V4_COLUMNS = (
    "Longitude (x)", "Latitude (y)", "Station Name", "Climate ID", "Date/Time (LST)", "Year",
    "Month", "Day", "Time (LST)", "Flag", "Temp (°C)", "Temp Flag", "Dew Point Temp (°C)",
    "Dew Point Temp Flag", "Rel Hum (%)", "Rel Hum Flag", "Precip. Amount (mm)",
    "Precip. Amount Flag", "Wind Dir (10s deg)", "Wind Dir Flag", "Wind Spd (km/h)",
    "Wind Spd Flag", "Visibility (km)", "Visibility Flag", "Stn Press (kPa)",
    "Stn Press Flag", "Hmdx", "Hmdx Flag", "Wind Chill", "Wind Chill Flag", "Weather",
)

_DATE_COLUMNS = ("Date/Time (LST)", "Date/Time")
_DATA_COLUMNS = {"Date/Time (LST)", "Date/Time", "Wind Spd (km/h)", "Wind Spd Flag",
                 "Wind Dir (10s deg)", "Wind Dir Flag", "Flag"}
_MISSING_LIST = sorted(MISSING_FLAGS)


def _numbers(values: np.ndarray) -> np.ndarray:
    """Strings to float64 (a writable copy); anything not a number becomes NaN."""
    return np.array(pd.to_numeric(values, errors="coerce"), dtype=float)


def decode_bytes(raw: bytes, *, source: str) -> str:
    """Decode a station file: UTF-8 (BOM optional), falling back to cp1252."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        pass
    try:
        text = raw.decode("cp1252")
    except UnicodeDecodeError as exc:
        raise StationDataError(
            f"{source}: not text in UTF-8 or cp1252 (byte {exc.object[exc.start]:#04x} at "
            f"offset {exc.start})"
        ) from None
    logger.info("%s: decoded as cp1252 (not UTF-8)", source)
    return text


def _float_or_none(value: str | None) -> float | None:
    try:
        out = float(value) if value not in (None, "") else None
    except ValueError:
        return None
    return out if out is not None and np.isfinite(out) else None


def _metadata_block(lines: list[str]) -> dict[str, str]:
    meta: dict[str, str] = {}
    for row in csv.reader(lines):
        if len(row) >= 2 and row[0].strip():
            meta[row[0].strip()] = row[1].strip()
    return meta


def _is_daily(columns: list[str], source: str) -> bool:
    return "Wind Spd (km/h)" not in columns and (
        "Spd of Max Gust (km/h)" in columns or "Max Temp (°C)" in columns
        or "_P1D" in os.path.basename(source)
    )


def _find_header(text: str, source: str) -> int:
    """Offset of the first line naming a Date/Time column (the table's header)."""
    pos = 0
    for _ in range(64):
        nl = text.find("\n", pos)
        if "Date/Time" in text[pos: nl if nl >= 0 else len(text)]:
            return pos
        if nl < 0:
            break
        pos = nl + 1
    raise StationDataError(
        f"{source}: not an ECCC bulk CSV: no 'Date/Time' or 'Date/Time (LST)' header "
        "line in the first 64 lines"
    )


def _check_columns(columns: list[str], source: str) -> str:
    """The date column's name, after rejecting daily files and tables without wind."""
    if _is_daily(columns, source):
        raise StationDataError(
            f"{source}: this is ECCC daily data (no 'Wind Spd (km/h)' column); wind labels "
            "need hourly data: download with timeframe=1 (e.g. `windcam weather fetch`)"
        )
    date_col = next((c for c in _DATE_COLUMNS if c in columns), None)
    if date_col is None or "Wind Spd (km/h)" not in columns:
        missing = ([] if date_col else ["Date/Time (LST)"]) + (
            [] if "Wind Spd (km/h)" in columns else ["Wind Spd (km/h)"])
        shown = ", ".join(columns[:12])[:200] + (", …" if len(columns) > 12 else "")
        raise StationDataError(f"{source}: missing column(s) {', '.join(missing)}; found {shown}")
    if len(set(columns)) != len(columns):
        raise StationDataError(f"{source}: duplicate column names in header {columns}")
    return date_col


def _read_table(body: str, columns: list[str], source: str) -> dict[str, np.ndarray]:
    """The data columns of the table as object arrays (stripped names)."""
    usecols = [c for c in columns if c in _DATA_COLUMNS]
    try:
        frame = pd.read_csv(io.StringIO(body), dtype=object, keep_default_na=False, usecols=usecols,
                            skip_blank_lines=True, engine="c")
    except (pd.errors.ParserError, ValueError, csv.Error, IndexError) as exc:
        raise StationDataError(f"{source}: malformed CSV table ({exc})") from None
    if frame.empty:
        raise StationDataError(f"{source}: the hourly table has no rows")
    return {str(c).strip(): frame[c].to_numpy(dtype=object) for c in frame.columns}


def _local_times(stamps_raw: np.ndarray, date_col: str, source: str) -> tuple[pd.DatetimeIndex, str]:
    """LST timestamps of the rows and the format they were written in."""
    stamps = np.char.strip(stamps_raw.astype(str))
    if (stamps == "").any():
        bad = int(np.flatnonzero(stamps == "")[0])
        raise StationDataError(f"{source}: row {bad + 1} of the table has no {date_col!r} value")
    fmt = "%m/%d/%Y %H:%M" if "/" in str(stamps[0]) else "%Y-%m-%d %H:%M"
    try:
        return pd.DatetimeIndex(pd.to_datetime(stamps, format=fmt)), fmt
    except (ValueError, OverflowError) as exc:
        raise StationDataError(f"{source}: cannot read {date_col!r} values as {fmt!r} ({exc})") from None


def _station_facts(body: str, columns: list[str], meta: dict[str, str]) -> dict[str, object]:
    """Name, climate id and coordinates: from the first data row (V2+) or the header block (V1)."""
    lines = body.split("\n", 2)
    first_row = dict(zip(columns, next(csv.reader([lines[1] if len(lines) > 1 else ""]), []), strict=False))

    def first_value(name: str) -> str | None:
        return first_row.get(name, "").strip() or None

    lat = _float_or_none(first_value("Latitude (y)") or meta.get("Latitude"))
    lon = _float_or_none(first_value("Longitude (x)") or meta.get("Longitude"))
    return {"name": first_value("Station Name") or meta.get("Station Name"),
            "climate_id": first_value("Climate ID") or meta.get("Climate Identifier"),
            "lat": lat if lat is not None and -90 <= lat <= 90 else None,
            "lon": lon if lon is not None and -180 <= lon <= 180 else None}


def _wind_columns(col: dict[str, np.ndarray], n: int, source: str) -> dict[str, np.ndarray]:
    """Speed (km/h), direction (degrees) and flag with ECCC's rules applied."""
    blank = np.full(n, "", dtype=object)
    raw_speed = col["Wind Spd (km/h)"]
    speed_flag = col.get("Wind Spd Flag", blank)
    speed = _numbers(raw_speed)
    unparsed = np.isnan(speed) & (raw_speed != "") & ~np.isin(raw_speed, _MISSING_LIST)
    if unparsed.any():
        logger.warning("%s: %d wind values are not numbers (first %r); taken as missing",
                       source, int(unparsed.sum()), raw_speed[unparsed][0])
    speed[np.isin(speed_flag, _MISSING_LIST)] = np.nan
    speed[~np.isfinite(speed) | (speed < 0)] = np.nan
    if "Wind Dir (10s deg)" in col:
        direction = _numbers(col["Wind Dir (10s deg)"]) * 10.0
        direction[np.isin(col.get("Wind Dir Flag", blank), _MISSING_LIST)] = np.nan
    else:
        direction = np.full(n, np.nan)
    direction[~((direction > 0) & (direction <= 360))] = np.nan
    direction[~(speed > 0)] = np.nan  # calm or missing: direction undefined
    flag = np.where(speed_flag == "", col["Flag"], speed_flag) if "Flag" in col else speed_flag
    return {"wind_kmh": speed, "gust_kmh": np.full(n, np.nan), "dir_deg": direction, "flag": flag}


def _variant(columns: list[str], meta: dict[str, str], date_col: str, fmt: str) -> str:
    if "Data Quality" in columns or meta:
        return "eccc-bulk-v1"
    if date_col == "Date/Time":
        return "eccc-bulk-v2-excel" if "/" in fmt else "eccc-bulk-v2"
    if "Flag" in columns:
        return "eccc-bulk-v4"
    return "eccc-bulk-v3" if "Station Name" in columns else "eccc-bulk-subset"


@reader_guard
def parse_bulk_hourly_text(text: str, *, source: str = "<text>",
                           lst_offset_h: float | None = None) -> WindSeries:
    """Parse the text of an ECCC bulk hourly CSV (any variant) into a :class:`WindSeries`.

    Parameters
    ----------
    text : str
        Decoded file contents.
    source : str
        File name used in messages and metadata.
    lst_offset_h : float, optional
        LST offset from UTC in hours; overrides the one derived from the coordinates and
        is required when the file has none.

    Raises
    ------
    StationDataError
        Not an hourly bulk file (daily files get a message of their own), unreadable
        dates, or no way to know the LST offset.
    """
    head_end = _find_header(text, source)
    meta = _metadata_block(text[:head_end].splitlines()) if head_end else {}
    nl = text.find("\n", head_end)
    columns = [c.strip() for c in next(csv.reader([text[head_end: nl if nl >= 0 else len(text)]]), [])]
    date_col = _check_columns(columns, source)
    body = text[head_end:]
    col = _read_table(body, columns, source)
    local, fmt = _local_times(col[date_col], date_col, source)
    facts = _station_facts(body, columns, meta)
    offset_h = resolve_lst_offset(lst_offset_h, facts["lat"], facts["lon"], source=source)  # type: ignore[arg-type]
    index = (local - pd.Timedelta(hours=offset_h)).tz_localize("UTC").as_unit("ns").rename("time_utc")
    data = sort_unique(pd.DataFrame(_wind_columns(col, len(index), source), index=index), source=source)
    variant = _variant(columns, meta, date_col, fmt)
    station = StationInfo(lst_offset_h=offset_h, source_format=variant, files=(source,), **facts)  # type: ignore[arg-type]
    logger.debug("%s: %s, %d rows, LST offset %+g h", source, variant, len(data), offset_h)
    return WindSeries(data=data, station=station, cadence=pd.Timedelta(hours=1))


def read_bulk_hourly(path: str | Path, *, lst_offset_h: float | None = None) -> WindSeries:
    """Read one ECCC bulk hourly CSV file (see :func:`parse_bulk_hourly_text`)."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise StationDataError(f"{path}: cannot read ({exc.strerror or exc})") from None
    return parse_bulk_hourly_text(decode_bytes(raw, source=str(path)), source=str(path),
                                  lst_offset_h=lst_offset_h)


def write_bulk_hourly_v4(series: WindSeries, path: str | Path) -> Path:
    """Write a series as an ECCC bulk hourly CSV in header variant V4 (atomically).

    Times are written in the station's LST (``series.station.lst_offset_h``); wind speed
    is rounded to whole km/h and direction to tens of degrees, as ECCC publishes them;
    missing speeds get flag ``M``. Other columns are left blank (``Weather`` = ``NA``).
    The file is UTF-8 with a BOM and CRLF line ends, every field quoted, like a download.
    """
    st = series.station
    if st.lst_offset_h is None:
        raise StationDataError("write_bulk_hourly_v4 needs station.lst_offset_h")
    local = series.time_utc.tz_convert(None) + pd.Timedelta(hours=st.lst_offset_h)
    w = series.wind_kmh
    d = series.data["dir_deg"].to_numpy(float)
    missing = np.isnan(w)
    speed = np.where(missing, "", np.char.mod("%d", np.rint(np.nan_to_num(w)).astype(int)))
    dir10 = np.rint(np.nan_to_num(d) / 10.0).astype(int)
    dir10[dir10 == 0] = 36
    direction = np.where(np.isnan(d) | (np.rint(np.nan_to_num(w)) == 0), "",
                         np.char.mod("%d", dir10))
    n = len(series)
    cols: dict[str, object] = {c: [""] * n for c in V4_COLUMNS}
    cols["Longitude (x)"] = [f"{st.lon:.2f}" if st.lon is not None else ""] * n
    cols["Latitude (y)"] = [f"{st.lat:.2f}" if st.lat is not None else ""] * n
    cols["Station Name"] = [st.name or ""] * n
    cols["Climate ID"] = [st.climate_id or ""] * n
    cols["Date/Time (LST)"] = local.strftime("%Y-%m-%d %H:%M")
    cols["Year"] = local.strftime("%Y")
    cols["Month"] = local.strftime("%m")
    cols["Day"] = local.strftime("%d")
    cols["Time (LST)"] = local.strftime("%H:%M")
    cols["Wind Dir (10s deg)"] = direction
    cols["Wind Spd (km/h)"] = speed
    cols["Wind Spd Flag"] = np.where(missing, "M", series.data["flag"].to_numpy(object))
    cols["Weather"] = ["NA"] * n
    frame = pd.DataFrame(cols, columns=list(V4_COLUMNS))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    body = frame.to_csv(index=False, quoting=csv.QUOTE_ALL, lineterminator="\r\n")
    return write_bytes_atomic(path, body.encode("utf-8-sig"))
