"""The fetcher against a local HTTP server on 127.0.0.1 serving real fixtures and faults."""

from __future__ import annotations

import datetime as dt
import urllib.parse

import pytest

from tests.conftest import Reply
from windcam.errors import ConfigError, FetchError
from windcam.weather import read_station_files
from windcam.weather.config import FetchConfig
from windcam.weather.fetch import bulk_hourly_url, fetch_bulk_hourly, fetch_geomet_hourly, months_between

BULK = "/climate_data/bulk_data_e.html"
JAN = "en_climate_hourly_BC_1096453_01-2022_P1H.csv"
FEB = "en_climate_hourly_BC_1096453_02-2022_P1H.csv"


def cfg(server, **kw) -> FetchConfig:
    return FetchConfig(base_url=server.url, geomet_url=server.url, backoff_s=0.01,
                       **{"timeout_s": 2.0, **kw})


def by_month(server, eccc_dir):
    """Serve the real Jan/Feb 2022 files by the Month= query parameter."""
    bodies = {"1": (eccc_dir / JAN).read_bytes(), "2": (eccc_dir / FEB).read_bytes()}

    def answer(path: str) -> Reply:
        month = urllib.parse.parse_qs(path.split("?", 1)[1])["Month"][0]
        return Reply(body=bodies[month])

    server.serve(BULK, answer)


def test_wrong_month_in_answer_is_error(http_server, eccc_dir, tmp_path):
    http_server.script(BULK, Reply(body=(eccc_dir / JAN).read_bytes()))
    with pytest.raises(FetchError, match="02-2022"):
        fetch_bulk_hourly(tmp_path, climate_id="1096453", start=dt.date(2022, 2, 1), end=dt.date(2022, 2, 2),
                          config=cfg(http_server))
    assert list(tmp_path.iterdir()) == []


def test_url_forms():
    u = bulk_hourly_url("https://x.test", year=2024, month=5, climate_id="6106001")
    q = urllib.parse.parse_qs(urllib.parse.urlsplit(u).query)
    assert q["climate_id"] == ["6106001"] and q["Year"] == ["2024"] and q["Month"] == ["5"]
    assert q["timeframe"] == ["1"] and q["format"] == ["csv"]
    u2 = bulk_hourly_url("https://x.test/", year=2010, month=12, station_id=4337)
    assert "stationID=4337" in u2 and u2.startswith("https://x.test/climate_data/bulk_data_e.html?")
    with pytest.raises(ConfigError, match=r"\(climate_id\) or a station id \(station_id\)"):
        bulk_hourly_url("https://x.test", year=2024, month=5)
    with pytest.raises(ConfigError, match=r"ends \(end\) on 2024-01-01, before it starts \(start\)"):
        months_between(dt.date(2024, 2, 1), dt.date(2024, 1, 1))
    assert months_between(dt.date(2024, 11, 5), dt.date(2025, 2, 1)) == [(2024, 11), (2024, 12), (2025, 1), (2025, 2)]


def test_success_two_months_then_cache_hit(http_server, eccc_dir, tmp_path):
    jan = (eccc_dir / JAN).read_bytes()
    http_server.script(BULK, Reply(body=jan))
    out = tmp_path / "dl"
    paths = fetch_bulk_hourly(out, climate_id="1096453", start=dt.date(2022, 1, 1), end=dt.date(2022, 1, 31),
                              config=cfg(http_server))
    assert [p.name for p in paths] == ["en_climate_hourly_1096453_01-2022_P1H.csv"]
    assert paths[0].read_bytes() == jan
    assert http_server.hits(BULK) == 1
    q = urllib.parse.parse_qs(http_server.requests[0].split("?", 1)[1])
    assert q["climate_id"] == ["1096453"] and q["Year"] == ["2022"] and q["Month"] == ["1"]
    # second run: cache hit, the server sees no second request
    again = fetch_bulk_hourly(out, climate_id="1096453", start=dt.date(2022, 1, 1), end=dt.date(2022, 1, 31),
                              config=cfg(http_server))
    assert again == paths and http_server.hits(BULK) == 1
    assert len(read_station_files(paths)) == 744


def test_two_months_by_station_id(http_server, eccc_dir, tmp_path):
    by_month(http_server, eccc_dir)
    paths = fetch_bulk_hourly(tmp_path, station_id=48248, start=dt.date(2022, 1, 1), end=dt.date(2022, 2, 28),
                              config=cfg(http_server))
    assert len(paths) == 2 and all("stationID=48248" in r for r in http_server.requests)
    assert len(read_station_files(paths)) == 744 + 672


def test_html_error_page(http_server, tmp_path):
    http_server.script(BULK, Reply(body=b"<!DOCTYPE html><html><body>Error</body></html>",
                                   headers={"Content-Type": "text/html"}))
    with pytest.raises(FetchError, match="HTML page"):
        fetch_bulk_hourly(tmp_path, climate_id="1", start=dt.date(2022, 1, 1), end=dt.date(2022, 1, 2),
                          config=cfg(http_server))
    assert list(tmp_path.iterdir()) == []
    assert http_server.hits(BULK) == 1  # a bad request is not retried


def test_truncated_body_retried_then_fails_without_file(http_server, eccc_dir, tmp_path):
    jan = (eccc_dir / JAN).read_bytes()
    # announce the full length, send half: the client sees an incomplete read
    http_server.script(BULK, Reply(body=jan[: len(jan) // 2], content_length=len(jan)))
    with pytest.raises(FetchError, match=r"truncated|incomplete"):
        fetch_bulk_hourly(tmp_path, climate_id="1096453", start=dt.date(2022, 1, 1), end=dt.date(2022, 1, 2),
                          config=cfg(http_server, retries=2))
    assert http_server.hits(BULK) == 3
    assert list(tmp_path.iterdir()) == []


def test_truncated_mid_row_without_length_mismatch(http_server, eccc_dir, tmp_path):
    jan = (eccc_dir / JAN).read_bytes()
    cut = jan[: jan.index(b"\r\n", 5000) + 30]  # a body that ends inside a row
    http_server.script(BULK, Reply(body=cut))
    with pytest.raises(FetchError, match="truncated"):
        fetch_bulk_hourly(tmp_path, climate_id="1096453", start=dt.date(2022, 1, 1), end=dt.date(2022, 1, 2),
                          config=cfg(http_server, retries=0))
    assert list(tmp_path.iterdir()) == []


def test_500_then_success(http_server, eccc_dir, tmp_path):
    jan = (eccc_dir / JAN).read_bytes()
    http_server.script(BULK, Reply(status=500, body=b"oops"), Reply(body=jan))
    paths = fetch_bulk_hourly(tmp_path, climate_id="1096453", start=dt.date(2022, 1, 1), end=dt.date(2022, 1, 2),
                              config=cfg(http_server))
    assert http_server.hits(BULK) == 2 and paths[0].read_bytes() == jan


def test_404_not_retried(http_server, tmp_path):
    with pytest.raises(FetchError, match="HTTP 404"):
        fetch_bulk_hourly(tmp_path, climate_id="1", start=dt.date(2022, 1, 1), end=dt.date(2022, 1, 2),
                          config=FetchConfig(base_url=http_server.url + "/nowhere", backoff_s=0.01))
    assert len(http_server.requests) == 1


def test_timeout(http_server, eccc_dir, tmp_path):
    jan = (eccc_dir / JAN).read_bytes()
    http_server.script(BULK, Reply(body=jan, delay_s=1.0))
    with pytest.raises(FetchError, match="timed out"):
        fetch_bulk_hourly(tmp_path, climate_id="1096453", start=dt.date(2022, 1, 1), end=dt.date(2022, 1, 2),
                          config=cfg(http_server, timeout_s=0.2, retries=1))
    assert http_server.hits(BULK) == 2
    assert [p for p in tmp_path.iterdir()] == []


def test_invalid_cached_file_is_refetched(http_server, eccc_dir, tmp_path):
    jan = (eccc_dir / JAN).read_bytes()
    http_server.script(BULK, Reply(body=jan))
    (tmp_path / "en_climate_hourly_1096453_01-2022_P1H.csv").write_bytes(jan[:1000])
    fetch_bulk_hourly(tmp_path, climate_id="1096453", start=dt.date(2022, 1, 1), end=dt.date(2022, 1, 2),
                      config=cfg(http_server))
    assert http_server.hits(BULK) == 1
    assert (tmp_path / "en_climate_hourly_1096453_01-2022_P1H.csv").read_bytes() == jan


def test_geomet_pages(http_server, tmp_path):
    import json

    def feature(hour: int) -> dict:
        return {"type": "Feature", "geometry": {"type": "Point", "coordinates": [-75.67, 45.32]},
                "properties": {"UTC_DATE": f"2024-05-01T{hour:02d}:00:00", "WIND_SPEED": hour,
                               "WIND_DIRECTION": 27, "WIND_SPEED_FLAG": None,
                               "CLIMATE_IDENTIFIER": "6106001", "STATION_NAME": "OTTAWA INTL A"}}

    page1 = {"type": "FeatureCollection", "features": [feature(h) for h in range(3)], "numberReturned": 3}
    page2 = {"type": "FeatureCollection", "features": [feature(3)], "numberReturned": 1}
    http_server.script("/collections/climate-hourly/items", Reply(body=json.dumps(page1).encode()),
                       Reply(body=json.dumps(page2).encode()))
    paths = fetch_geomet_hourly(tmp_path, climate_id="6106001", start=dt.date(2024, 5, 1),
                                end=dt.date(2024, 5, 1), config=cfg(http_server, page_size=3))
    assert len(paths) == 2
    s = read_station_files(paths)
    assert len(s) == 4 and s.wind_kmh.tolist() == [0, 1, 2, 3]
    assert s.station.climate_id == "6106001" and s.station.lst_offset_h is None
    assert s.data["dir_deg"].iloc[1] == 270.0
    offsets = [urllib.parse.parse_qs(r.split("?", 1)[1])["offset"][0] for r in http_server.requests]
    assert offsets == ["0", "3"]
    # a second fetch of the same period is served from the cache: no request at all
    again = fetch_geomet_hourly(tmp_path, climate_id="6106001", start=dt.date(2024, 5, 1),
                                end=dt.date(2024, 5, 1), config=cfg(http_server, page_size=3))
    assert again == paths and len(http_server.requests) == 2


def test_429_is_retried_then_succeeds(http_server, eccc_dir, tmp_path):
    jan = (eccc_dir / JAN).read_bytes()
    http_server.script(BULK, Reply(status=429, body=b"slow down", headers={"Retry-After": "0"}), Reply(body=jan))
    paths = fetch_bulk_hourly(tmp_path, climate_id="1096453", start=dt.date(2022, 1, 1), end=dt.date(2022, 1, 2),
                              config=cfg(http_server))
    assert http_server.hits(BULK) == 2 and paths[0].read_bytes() == jan


def test_no_temporary_file_is_left(http_server, eccc_dir, tmp_path):
    http_server.script(BULK, Reply(status=500, body=b"down"))
    with pytest.raises(FetchError, match="failed after 2 attempt"):
        fetch_bulk_hourly(tmp_path, climate_id="1096453", start=dt.date(2022, 1, 1), end=dt.date(2022, 1, 2),
                          config=cfg(http_server, retries=1))
    assert list(tmp_path.iterdir()) == []
