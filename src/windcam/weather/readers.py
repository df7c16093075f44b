"""One entry point for every station format: sniff the content, call the right reader."""

from __future__ import annotations

import json
import logging
from collections.abc import Iterable
from pathlib import Path

from windcam.errors import StationDataError
from windcam.weather.eccc import decode_bytes, parse_bulk_hourly_text
from windcam.weather.geomet import parse_geojson, parse_geomet_csv, parse_swob_xml
from windcam.weather.plain import parse_plain_csv
from windcam.weather.series import WindSeries, concat_series, exclude_implausible, reader_guard

logger = logging.getLogger(__name__)

__all__ = ["FORMATS", "parse_station_bytes", "read_station_file", "read_station_files"]

FORMATS = ("ECCC bulk hourly CSV (V1-V4, Excel re-saved, column subsets)",
           "GeoMet climate-hourly GeoJSON or CSV", "SWOB-ML XML", "swob-realtime GeoJSON",
           "plain CSV time_utc,wind_kmh[,gust_kmh,dir_deg]")


def parse_station_bytes(raw: bytes, *, source: str, lst_offset_h: float | None = None) -> WindSeries:
    """Parse the bytes of a station file of any supported format.

    Raises
    ------
    StationDataError
        For anything that is not a readable station file; no other exception escapes.

    Physically implausible values are excluded and flagged (:func:`~windcam.weather.series.exclude_implausible`).
    """
    return exclude_implausible(_dispatch(raw, source=source, lst_offset_h=lst_offset_h))


@reader_guard
def _dispatch(raw: bytes, *, source: str, lst_offset_h: float | None) -> WindSeries:
    text = decode_bytes(raw, source=source)
    head = text.lstrip()[:4096]
    if not head:
        raise StationDataError(f"{source}: the file is empty")
    if head.startswith("<"):
        if "<html" in head[:1024].lower() or "<!doctype html" in head[:1024].lower():
            raise StationDataError(f"{source}: an HTML page, not station data (an error page?)")
        return parse_swob_xml(text.encode("utf-8"), source=source)
    if head.startswith(("{", "[")):
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise StationDataError(f"{source}: not valid JSON ({exc})") from None
        return parse_geojson(doc, source=source)
    first_line = head.splitlines()[0]
    if "UTC_DATE" in first_line:
        return parse_geomet_csv(text, source=source)
    if "time_utc" in first_line:
        return parse_plain_csv(text, source=source)
    if "Date/Time" in head or first_line.lstrip('"').startswith("Station Name"):
        return parse_bulk_hourly_text(text, source=source, lst_offset_h=lst_offset_h)
    raise StationDataError(
        f"{source}: not a station file windcam knows; expected one of: {'; '.join(FORMATS)}"
    )


def read_station_file(path: str | Path, *, lst_offset_h: float | None = None) -> WindSeries:
    """Read one station file of any supported format into a :class:`WindSeries`."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise StationDataError(f"{path}: cannot read ({exc.strerror or exc})") from None
    return parse_station_bytes(raw, source=str(path), lst_offset_h=lst_offset_h)


def read_station_files(paths: Iterable[str | Path], *, lst_offset_h: float | None = None) -> WindSeries:
    """Read several files of one station (e.g. monthly downloads) into one series.

    Files are read in sorted order; the result is sorted, exact duplicate rows are
    dropped, and overlapping rows with different values are a :class:`StationDataError`.
    """
    files = sorted(str(p) for p in paths)
    if not files:
        raise StationDataError("no station files given")
    return concat_series([read_station_file(f, lst_offset_h=lst_offset_h) for f in files])
