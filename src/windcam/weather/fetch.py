"""Download ECCC station data with a cache, timeouts, retries and atomic writes.

* Bulk hourly CSV: one file per month from ``bulk_data_e.html`` (``timeframe=1``), by
  ``climate_id=`` (accepted now) or ``stationID=`` (the older key).
* GeoMet ``climate-hourly`` items as GeoJSON pages.

A file already in the output folder that reads as valid is never downloaded again. A body
that is an HTML page (ECCC answers bad requests that way), shorter than announced,
cut mid-row, or an HTTP 4xx/5xx or a timeout raises :class:`FetchError` after the retries,
and leaves no partial file.
"""

from __future__ import annotations

import datetime as dt
import http.client
import json
import logging
import socket
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from windcam.errors import ConfigError, FetchError, StationDataError
from windcam.io import write_bytes_atomic
from windcam.progress import Progress, ProgressUpdate
from windcam.weather.config import FetchConfig
from windcam.weather.eccc import decode_bytes, parse_bulk_hourly_text
from windcam.weather.geomet import parse_geojson

logger = logging.getLogger(__name__)

__all__ = [
    "bulk_hourly_url",
    "download",
    "fetch_bulk_hourly",
    "fetch_geomet_hourly",
    "geomet_url",
    "months_between",
]

USER_AGENT = "windcam (visual anemometry; +station-data fetcher)"


class _Retryable(Exception):
    """A failure worth another attempt (5xx, timeout, connection reset, truncation)."""


def months_between(start: dt.date, end: dt.date) -> list[tuple[int, int]]:
    """(year, month) pairs covering ``start``..``end`` inclusive."""
    if end < start:
        raise ConfigError(f"the period ends (end) on {end}, before it starts (start) on {start}",
                          settings=("end", "start"))
    out = []
    y, m = start.year, start.month
    while (y, m) <= (end.year, end.month):
        out.append((y, m))
        y, m = (y + 1, 1) if m == 12 else (y, m + 1)
    return out


def bulk_hourly_url(base_url: str, *, year: int, month: int, climate_id: str | None = None,
                    station_id: str | int | None = None) -> str:
    """The ECCC bulk-download URL of one month of hourly data for a station."""
    if (climate_id is None) == (station_id is None):
        raise ConfigError("give exactly one station key: a climate id (climate_id) or a station id (station_id)",
                          settings=("climate_id", "station_id"))
    params: dict[str, str | int] = {"format": "csv"}
    if climate_id is not None:
        params["climate_id"] = climate_id
    else:
        params["stationID"] = station_id  # type: ignore[assignment]
    params.update({"Year": year, "Month": month, "Day": 1, "time": "", "timeframe": 1,
                   "submit": "Download Data"})
    return f"{base_url.rstrip('/')}/climate_data/bulk_data_e.html?{urllib.parse.urlencode(params)}"


def geomet_url(base_url: str, *, climate_id: str, start: dt.date, end: dt.date,
               limit: int, offset: int) -> str:
    """One page of GeoMet ``climate-hourly`` items for a station and period."""
    params = {"f": "json", "CLIMATE_IDENTIFIER": climate_id,
              "datetime": f"{start.isoformat()}T00:00:00Z/{end.isoformat()}T23:59:59Z",
              "sortby": "UTC_DATE", "limit": limit, "offset": offset}
    return f"{base_url.rstrip('/')}/collections/climate-hourly/items?{urllib.parse.urlencode(params)}"


def _is_html(body: bytes) -> bool:
    head = body[:2048].lstrip().lower()
    return head.startswith((b"<!doctype html", b"<html")) or b"<html" in head[:512]


def download(url: str, *, config: FetchConfig, validate: Callable[[bytes], None]) -> bytes:
    """GET ``url`` with timeout and retries; ``validate`` raises on a bad body.

    ``validate`` may raise :class:`_Retryable` (e.g. a truncated body) or
    :class:`FetchError` (final).
    """
    last = "no attempt"
    for attempt in range(config.retries + 1):
        if attempt:
            delay = config.backoff_s * 2 ** (attempt - 1)
            logger.info("retry %d/%d in %.1f s after: %s", attempt, config.retries, delay, last)
            time.sleep(delay)
        request = urllib.request.Request(url, headers={"User-Agent": USER_AGENT})
        try:
            with urllib.request.urlopen(request, timeout=config.timeout_s) as response:
                body = response.read()
            if _is_html(body):
                raise FetchError(
                    f"{url}: the server answered with an HTML page, not data (ECCC does "
                    "this for a wrong station id or period)")
            validate(body)
            return body
        except urllib.error.HTTPError as exc:
            last = f"HTTP {exc.code} {exc.reason}"
            if exc.code < 500 and exc.code != 429:
                raise FetchError(f"{url}: HTTP {exc.code} {exc.reason}") from None
        except TimeoutError:
            last = f"timed out after {config.timeout_s:g} s"
        except http.client.IncompleteRead as exc:
            last = f"truncated body ({len(exc.partial)} bytes of {len(exc.partial) + (exc.expected or 0)})"
        except _Retryable as exc:
            last = str(exc)
        except (urllib.error.URLError, ConnectionError, http.client.HTTPException) as exc:
            reason = getattr(exc, "reason", exc)
            if isinstance(reason, (TimeoutError, socket.timeout)):
                last = f"timed out after {config.timeout_s:g} s"
            else:
                last = f"connection failed ({reason})"
    raise FetchError(f"{url}: failed after {config.retries + 1} attempt(s): {last}")


def _atomic_write(path: Path, body: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(path, body)


def _validate_bulk(body: bytes, *, source: str, year: int, month: int) -> None:
    text = decode_bytes(body, source=source)
    stripped = text.rstrip("\r\n")
    if not text.endswith("\n") or not stripped:
        raise _Retryable("body ends mid-line (truncated)")
    lines = stripped.splitlines()
    header, last = lines[0], lines[-1]
    if len(lines) < 2 or last.count('","') != header.count('","'):
        raise _Retryable("last row is incomplete (truncated)")
    try:
        series = parse_bulk_hourly_text(text, source=source)
    except StationDataError as exc:
        raise FetchError(f"downloaded data is not a valid hourly file: {exc}") from None
    offset = pd.Timedelta(hours=series.station.lst_offset_h or 0.0)
    first_local = series.time_utc[0].tz_convert(None) + offset
    if (first_local.year, first_local.month) != (year, month):
        raise FetchError(f"{source}: expected data for {month:02d}-{year}, the server sent "
                         f"{first_local.month:02d}-{first_local.year}")


def _cached_ok(path: Path, validate: Callable[[bytes], None]) -> bool:
    if not path.is_file():
        return False
    try:
        validate(path.read_bytes())
    except (_Retryable, FetchError, StationDataError, OSError):
        logger.warning("%s: cached file is invalid; downloading it again", path)
        return False
    return True


def fetch_bulk_hourly(out_dir: str | Path, *, start: dt.date, end: dt.date,
                      climate_id: str | None = None, station_id: str | int | None = None,
                      config: FetchConfig | None = None,
                      progress: Progress | None = None) -> list[Path]:
    """Download one ECCC bulk hourly CSV per month of ``start``..``end`` into ``out_dir``.

    Returns the paths, in month order (cached ones included). Names follow ECCC's
    ``en_climate_hourly_<id>_<MM>-<YYYY>_P1H.csv``.
    """
    config = config or FetchConfig()
    key = climate_id if climate_id is not None else f"stn{station_id}"
    months = months_between(start, end)
    if len(months) > config.max_months:
        raise ConfigError(f"the period {start} .. {end} spans {len(months)} months, more than the {config.max_months} "
                          "one fetch may request (max_months); check the years, or fetch in parts",
                          settings=("start", "end"))
    out_dir = Path(out_dir)
    paths = []
    for k, (year, month) in enumerate(months):
        path = out_dir / f"en_climate_hourly_{key}_{month:02d}-{year}_P1H.csv"

        def validate(body: bytes, _p: Path = path, _y: int = year, _m: int = month) -> None:
            _validate_bulk(body, source=str(_p), year=_y, month=_m)

        if _cached_ok(path, validate):
            logger.info("%s: cached", path)
        else:
            url = bulk_hourly_url(config.base_url, year=year, month=month,
                                  climate_id=climate_id, station_id=station_id)
            logger.info("downloading %s", url)
            _atomic_write(path, download(url, config=config, validate=validate))
        paths.append(path)
        if progress:
            progress(ProgressUpdate(path.name, k + 1, len(months)))
    return paths


def _validate_geojson(body: bytes, *, source: str) -> dict:
    try:
        doc = json.loads(body.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _Retryable(f"body is not complete JSON ({exc})") from None
    if not isinstance(doc, dict) or doc.get("type") != "FeatureCollection":
        raise FetchError(f"{source}: expected a GeoJSON FeatureCollection")
    if doc.get("features"):
        parse_geojson(doc, source=source)
    return doc


def fetch_geomet_hourly(out_dir: str | Path, *, climate_id: str, start: dt.date, end: dt.date,
                        config: FetchConfig | None = None,
                        progress: Progress | None = None) -> list[Path]:
    """Download GeoMet ``climate-hourly`` items for a station, one JSON file per page."""
    config = config or FetchConfig()
    out_dir = Path(out_dir)
    paths: list[Path] = []
    page = 0
    while True:
        path = out_dir / f"geomet_climate-hourly_{climate_id}_{start}_{end}_p{page:03d}.json"

        def validate(body: bytes, _p: Path = path) -> None:
            _validate_geojson(body, source=str(_p))

        if _cached_ok(path, validate):
            body = path.read_bytes()
        else:
            url = geomet_url(config.geomet_url, climate_id=climate_id, start=start, end=end,
                             limit=config.page_size, offset=page * config.page_size)
            body = download(url, config=config, validate=validate)
        doc = json.loads(body.decode("utf-8"))
        n = len(doc.get("features") or [])
        if n == 0:
            if page == 0:
                raise FetchError(f"GeoMet has no climate-hourly items for {climate_id} "
                                 f"between {start} and {end}")
            break
        if not path.is_file():
            _atomic_write(path, body)
        paths.append(path)
        page += 1
        if progress:
            progress(ProgressUpdate(path.name, page, None))
        if n < config.page_size:
            break
    return paths
