"""MSC GeoMet and SWOB sources, whose times are already UTC.

* ``climate-hourly`` items from the GeoMet OGC API, as GeoJSON (``FeatureCollection``
  of features with ``UTC_DATE``, ``WIND_SPEED`` km/h, ``WIND_DIRECTION`` in tens of
  degrees, ``WIND_SPEED_FLAG``…) or as the CSV the API writes with the same columns;
* SWOB-ML XML observations and ``swob-realtime`` GeoJSON features: the wind is the
  10-minute mean ``avg_wnd_spd_10m_pst10mts`` when present, else the 2-minute, else the
  1-minute mean; gust from ``max_wnd_gst_spd_10m_pst10mts``; ``MSNG`` means missing.
"""

from __future__ import annotations

import io
import logging
import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from windcam.errors import StationDataError
from windcam.weather.eccc import MISSING_FLAGS
from windcam.weather.series import StationInfo, WindSeries, infer_cadence, reader_guard, sort_unique

logger = logging.getLogger(__name__)

__all__ = ["SWOB_SPEED_KEYS", "parse_geojson", "parse_geomet_csv", "parse_swob_xml"]

#: SWOB wind-speed elements, most preferred first, with their averaging period.
SWOB_SPEED_KEYS = (
    ("avg_wnd_spd_10m_pst10mts", "avg_wnd_dir_10m_pst10mts", pd.Timedelta(minutes=10)),
    ("avg_wnd_spd_10m_pst2mts", "avg_wnd_dir_10m_pst2mts", pd.Timedelta(minutes=2)),
    ("avg_wnd_spd_10m_pst1mt", "avg_wnd_dir_10m_pst1mt", pd.Timedelta(minutes=1)),
)
SWOB_GUST_KEY = "max_wnd_gst_spd_10m_pst10mts"


def _num(value: Any) -> float:
    """A JSON number or numeric text as float; NaN for missing, flagged or out-of-range values."""
    if value is None or isinstance(value, bool):
        return np.nan
    if isinstance(value, (int, float)):  # JSON integers are unbounded: beyond int64, np.isfinite refuses them
        try:
            out = float(value)
        except OverflowError:  # beyond any float
            return np.nan
        return out if math.isfinite(out) else np.nan
    text = str(value).strip()
    if text in ("", "MSNG") or text in MISSING_FLAGS:
        return np.nan
    try:
        out = float(text)
    except ValueError:
        return np.nan
    return out if np.isfinite(out) else np.nan


def _utc(value: Any, *, source: str) -> pd.Timestamp:
    try:
        ts = pd.Timestamp(str(value))
    except (ValueError, TypeError, OverflowError):
        raise StationDataError(f"{source}: cannot read time {value!r} as an ISO-8601 instant") from None
    if ts is pd.NaT or not isinstance(ts, pd.Timestamp):
        raise StationDataError(f"{source}: missing observation time")
    return ts.tz_localize("UTC") if ts.tzinfo is None else ts.tz_convert("UTC")


def _swob_record(values: Mapping[str, Any]) -> tuple[float, float, float]:
    """(speed, gust, direction) from SWOB element values: the longest mean available."""
    speed = direction = np.nan
    for key, dir_key, _ in SWOB_SPEED_KEYS:
        if key in values and not np.isnan(_num(values[key])):
            speed = _num(values[key])
            direction = _num(values.get(dir_key))
            break
    gust = _num(values.get(SWOB_GUST_KEY))
    if not speed > 0 or not 0 < direction <= 360:
        direction = np.nan
    if speed < 0:
        speed = np.nan
    return speed, gust, direction


def _series(rows: list[tuple[pd.Timestamp, float, float, float, str]], station: StationInfo,
            default_cadence: pd.Timedelta, *, source: str) -> WindSeries:
    if not rows:
        raise StationDataError(f"{source}: no observations found")
    index = pd.DatetimeIndex([r[0] for r in rows], name="time_utc").as_unit("ns")
    data = pd.DataFrame(
        {"wind_kmh": np.array([r[1] for r in rows], float),
         "gust_kmh": np.array([r[2] for r in rows], float),
         "dir_deg": np.array([r[3] for r in rows], float),
         "flag": np.array([r[4] for r in rows], dtype=object)},
        index=index,
    )
    data = sort_unique(data, source=source)
    cadence = infer_cadence(data.index, default_cadence)
    return WindSeries(data=data, station=station, cadence=cadence)


def _swob_cadence(source: str) -> pd.Timedelta:
    return pd.Timedelta(minutes=1) if "minute" in source.lower() else pd.Timedelta(hours=1)


@reader_guard
def parse_swob_xml(text: str | bytes, *, source: str = "<swob>") -> WindSeries:
    """Parse a SWOB-ML XML document (one or more observations)."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise StationDataError(f"{source}: not well-formed XML ({exc})") from None
    rows = []
    info: dict[str, str] = {}
    for obs in root.iter():
        if not obs.tag.endswith("}Observation") and obs.tag != "Observation":
            continue
        values: dict[str, str] = {}
        for el in obs.iter():
            if el.tag.endswith("element") and "name" in el.attrib and "value" in el.attrib:
                values.setdefault(el.attrib["name"], el.attrib["value"])
        if "date_tm" not in values:
            raise StationDataError(f"{source}: SWOB observation without date_tm")
        for key in ("stn_nam", "clim_id", "msc_id", "lat", "long"):
            if key in values:
                info.setdefault(key, values[key])
        speed, gust, direction = _swob_record(values)
        rows.append((_utc(values["date_tm"], source=source), speed, gust, direction, ""))
    if not rows:
        raise StationDataError(f"{source}: no SWOB observations (om:Observation) in the XML")
    lat, lon = _num(info.get("lat")), _num(info.get("long"))
    station = StationInfo(name=info.get("stn_nam"), climate_id=info.get("clim_id") or info.get("msc_id"),
                          lat=None if np.isnan(lat) else lat, lon=None if np.isnan(lon) else lon,
                          source_format="swob-xml", files=(source,))
    return _series(rows, station, _swob_cadence(source), source=source)


def _features(doc: Any, *, source: str) -> list[Mapping[str, Any]]:
    if not isinstance(doc, Mapping):
        raise StationDataError(f"{source}: JSON is not a GeoJSON object")
    if doc.get("type") == "FeatureCollection":
        feats = doc.get("features")
        if not isinstance(feats, list):
            raise StationDataError(f"{source}: FeatureCollection without a 'features' list")
    elif doc.get("type") == "Feature":
        feats = [doc]
    else:
        raise StationDataError(f"{source}: expected a GeoJSON Feature or FeatureCollection, "
                               f"got type {doc.get('type')!r}")
    out = []
    for f in feats:
        props = f.get("properties") if isinstance(f, Mapping) else None
        if not isinstance(props, Mapping):
            raise StationDataError(f"{source}: a feature without properties")
        out.append(f)
    return out


def _coords(feature: Mapping[str, Any]) -> tuple[float | None, float | None]:
    geom = feature.get("geometry")
    if isinstance(geom, Mapping) and isinstance(geom.get("coordinates"), list):
        c = geom["coordinates"]
        if len(c) >= 2:
            lon, lat = _num(c[0]), _num(c[1])
            if not np.isnan(lat) and not np.isnan(lon):
                return lat, lon
    return None, None


@reader_guard
def parse_geojson(doc: Any, *, source: str = "<geojson>") -> WindSeries:
    """Parse GeoMet ``climate-hourly`` or ``swob-realtime`` GeoJSON (already decoded)."""
    feats = _features(doc, source=source)
    if not feats:
        raise StationDataError(f"{source}: the FeatureCollection has no features")
    props0 = feats[0]["properties"]
    lat, lon = _coords(feats[0])
    rows = []
    if "UTC_DATE" in props0:
        for f in feats:
            p = f["properties"]
            flag = str(p.get("WIND_SPEED_FLAG") or "").strip()
            speed = _num(p.get("WIND_SPEED"))
            if flag in MISSING_FLAGS or speed < 0:
                speed = np.nan
            direction = _num(p.get("WIND_DIRECTION")) * 10.0
            if not speed > 0 or not 0 < direction <= 360:
                direction = np.nan
            rows.append((_utc(p.get("UTC_DATE"), source=source), speed, np.nan, direction, flag))
        station = StationInfo(
            name=props0.get("STATION_NAME"), climate_id=props0.get("CLIMATE_IDENTIFIER"),
            lat=lat, lon=lon, source_format="geomet-climate-hourly-json", files=(source,))
        return _series(rows, station, pd.Timedelta(hours=1), source=source)
    if "date_tm-value" in props0 or "obs_date_tm" in props0 or any(
            k.startswith("avg_wnd_spd") for k in props0):
        for f in feats:
            p = f["properties"]
            when = p.get("date_tm-value") or p.get("obs_date_tm")
            speed, gust, direction = _swob_record(p)
            rows.append((_utc(when, source=source), speed, gust, direction, ""))
        station = StationInfo(
            name=props0.get("stn_nam-value"), climate_id=props0.get("clim_id-value") or props0.get("msc_id-value"),
            lat=lat, lon=lon, source_format="swob-realtime-json", files=(source,))
        return _series(rows, station, _swob_cadence(source), source=source)
    raise StationDataError(
        f"{source}: GeoJSON features carry neither GeoMet climate-hourly properties "
        "(UTC_DATE, WIND_SPEED) nor SWOB properties (date_tm-value, avg_wnd_spd_…)"
    )


@reader_guard
def parse_geomet_csv(text: str, *, source: str = "<csv>") -> WindSeries:
    """Parse the CSV form of GeoMet ``climate-hourly`` items (column ``UTC_DATE``)."""
    try:
        frame = pd.read_csv(io.StringIO(text), dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, ValueError, IndexError) as exc:
        raise StationDataError(f"{source}: malformed CSV ({exc})") from None
    if "UTC_DATE" not in frame or "WIND_SPEED" not in frame:
        raise StationDataError(f"{source}: GeoMet CSV needs columns UTC_DATE and WIND_SPEED")
    feats = []
    lat_col = next((c for c in ("LATITUDE_DECIMAL_DEGREES", "y") if c in frame), None)
    lon_col = next((c for c in ("LONGITUDE_DECIMAL_DEGREES", "x") if c in frame), None)
    for rec in frame.to_dict("records"):
        geom = None
        if lat_col and lon_col:
            geom = {"type": "Point", "coordinates": [rec[lon_col], rec[lat_col]]}
        feats.append({"type": "Feature", "geometry": geom, "properties": rec})
    series = parse_geojson({"type": "FeatureCollection", "features": feats}, source=source)
    return series.with_station(source_format="geomet-climate-hourly-csv")
