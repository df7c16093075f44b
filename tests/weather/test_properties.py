"""Hypothesis: every reader raises only StationDataError; plain CSV round-trips losslessly."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.conftest import ECCC, fixture_path
from windcam.errors import StationDataError
from windcam.weather.eccc import parse_bulk_hourly_text
from windcam.weather.geomet import parse_geojson, parse_geomet_csv, parse_swob_xml
from windcam.weather.plain import parse_plain_csv, write_plain_csv
from windcam.weather.readers import parse_station_bytes, read_station_file
from windcam.weather.series import MAX_WIND_KMH, StationInfo, WindSeries

REAL = sorted(p for p in ECCC.glob("*") if p.suffix in (".csv", ".xml", ".geojson"))
DAILY = {"en_climate_daily_BC_1096453_2022_P1D.csv", "en_climate_daily_ON_6106001_2019_P1D.csv"}
NEEDS_OFFSET = {"test_climate_data.csv": -5.0}


def test_every_real_fixture_is_there():
    fixture_path(ECCC)
    assert len(REAL) == 15 and {p.name for p in REAL} >= DAILY


SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def only_station_errors(fn, *args, **kwargs):
    try:
        fn(*args, **kwargs)
    except StationDataError:
        pass


@SETTINGS
@given(st.binary(max_size=2000))
def test_arbitrary_bytes(raw):
    only_station_errors(parse_station_bytes, raw, source="fuzz", lst_offset_h=-5)
    only_station_errors(parse_station_bytes, raw, source="fuzz")


TEXT_READERS = [parse_bulk_hourly_text, parse_plain_csv, parse_geomet_csv, parse_swob_xml]


@SETTINGS
@given(st.text(max_size=1500), st.sampled_from(TEXT_READERS))
def test_arbitrary_text_every_reader(text, reader):
    only_station_errors(reader, text, source="fuzz")


json_values = st.recursive(
    st.none() | st.booleans() | st.floats(allow_nan=True) | st.integers() | st.text(max_size=20),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=12), inner, max_size=5),
    max_leaves=25,
)
feature_props = st.dictionaries(
    st.sampled_from(["UTC_DATE", "WIND_SPEED", "WIND_DIRECTION", "WIND_SPEED_FLAG", "STATION_NAME",
                     "date_tm-value", "obs_date_tm", "avg_wnd_spd_10m_pst10mts",
                     "avg_wnd_dir_10m_pst10mts", "max_wnd_gst_spd_10m_pst10mts", "clim_id-value"]),
    json_values, max_size=8)


@SETTINGS
@given(st.one_of(json_values, st.builds(
    lambda props, geom: {"type": "FeatureCollection",
                         "features": [{"type": "Feature", "properties": props, "geometry": geom}]},
    feature_props, json_values)))
def test_arbitrary_json_geojson_reader(doc):
    only_station_errors(parse_geojson, doc, source="fuzz")
    only_station_errors(parse_station_bytes, json.dumps(doc).encode(), source="fuzz")


mutations = st.lists(
    st.tuples(st.sampled_from(["flip", "delete", "insert", "truncate", "dup_line"]),
              st.floats(0, 1), st.binary(min_size=1, max_size=40)),
    min_size=1, max_size=4)


def mutate(raw: bytes, ops) -> bytes:
    data = bytearray(raw)
    for op, where, payload in ops:
        if not data:
            break
        i = int(where * (len(data) - 1))
        if op == "flip":
            data[i] ^= payload[0] or 1
        elif op == "delete":
            del data[i: i + len(payload) * 7]
        elif op == "insert":
            data[i:i] = payload
        elif op == "truncate":
            del data[i:]
        else:
            j = data.find(b"\n", i)
            if j > 0:
                k = data.rfind(b"\n", 0, i)
                data[j:j] = data[k + 1: j + 1] if k >= 0 else b""
    return bytes(data)


@SETTINGS
@given(st.sampled_from(REAL), mutations)
def test_mutated_real_files(path, ops):
    raw = mutate(path.read_bytes()[:20000], ops)
    only_station_errors(parse_station_bytes, raw, source=path.name)
    only_station_errors(parse_station_bytes, raw, source=path.name, lst_offset_h=-5)


flags = st.sampled_from(["", "E", "M", "NA", "‡", "T"])
finite_or_nan = st.one_of(st.just(float("nan")), st.floats(0, MAX_WIND_KMH, allow_nan=False, width=64))


@st.composite
def series_strategy(draw):
    n = draw(st.integers(1, 40))
    base = draw(st.integers(0, 2_000_000_000)) * 10**9
    steps = draw(st.lists(st.integers(1, 10**13), min_size=n, max_size=n))
    ns = base + np.cumsum(np.array(steps, dtype=np.int64))
    index = pd.DatetimeIndex(pd.to_datetime(ns, unit="ns", utc=True), name="time_utc")
    data = pd.DataFrame({
        "wind_kmh": draw(st.lists(finite_or_nan, min_size=n, max_size=n)),
        "gust_kmh": draw(st.lists(finite_or_nan, min_size=n, max_size=n)),
        "dir_deg": draw(st.lists(st.one_of(st.just(float("nan")), st.floats(0.5, 360)), min_size=n, max_size=n)),
        "flag": np.array(draw(st.lists(flags, min_size=n, max_size=n)), dtype=object),
    }, index=index)
    return WindSeries(data=data, station=StationInfo(), cadence=pd.Timedelta(hours=1))


def assert_same_data(a: WindSeries, b: WindSeries) -> None:
    assert a.time_utc.asi8.tolist() == b.time_utc.asi8.tolist()
    for col in ("wind_kmh", "gust_kmh", "dir_deg"):
        np.testing.assert_array_equal(a.data[col].to_numpy(float), b.data[col].to_numpy(float))
    assert a.data["flag"].tolist() == b.data["flag"].tolist()


@settings(max_examples=100, deadline=None)
@given(series_strategy())
def test_plain_round_trip_lossless(tmp_path_factory, s):
    out = tmp_path_factory.mktemp("rt") / "s.csv"
    write_plain_csv(s, out)
    back = read_station_file(out)
    assert_same_data(s, back)
    assert out.read_text().splitlines()[0] == "time_utc,wind_kmh,gust_kmh,dir_deg,flag"


def test_real_files_round_trip(tmp_path):
    done = []
    for path in REAL:
        if path.name in DAILY:
            continue  # rejected on purpose: test_eccc_real.py checks the message
        s = read_station_file(path, lst_offset_h=NEEDS_OFFSET.get(path.name))
        assert len(s) > 0, path.name
        out = write_plain_csv(s, tmp_path / f"{path.stem}.csv")
        assert_same_data(s, read_station_file(out))
        first = out.read_text().splitlines()[1]
        assert first.split(",")[0].endswith("Z")
        done.append(path.name)
    assert len(done) == len(REAL) - len(DAILY) == 13


def test_geojson_numbers_beyond_int64_and_float_are_read_or_missing():
    # JSON integers have no bound; hypothesis found -2**63 - 1 raising TypeError in np.isfinite
    speeds = [-2**63 - 1, 2**64, 10**400, 12]
    doc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "geometry": None, "properties": {"UTC_DATE": f"2024-01-01T0{h}:00:00Z", "WIND_SPEED": v}}
        for h, v in enumerate(speeds)]}
    wind = parse_geojson(doc, source="big").wind_kmh
    # negative: missing; 2**64 km/h is a float (the series keeps it); beyond any float: missing
    assert np.isnan(wind[0]) and wind[1] == float(2**64) and np.isnan(wind[2]) and wind[3] == 12


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e4, 1e4, allow_nan=False), st.floats(-720, 720, allow_nan=False)),
                min_size=1, max_size=30))
def test_implausible_values_are_excluded_and_counted(tmp_path_factory, rows):
    """Speeds outside 0–408 km/h and directions outside 0–360° never reach a label; each
    row holding one is flagged and counted, and the plausible values beside it stay."""
    out = tmp_path_factory.mktemp("bounds") / "s.csv"
    lines = [f"2024-01-01T{k // 60:02d}:{k % 60:02d}:00Z,{w!r},,{d!r}" for k, (w, d) in enumerate(rows)]
    out.write_text("time_utc,wind_kmh,gust_kmh,dir_deg\n" + "\n".join(lines) + "\n")
    s = read_station_file(out)
    wind, direction = np.array([r[0] for r in rows]), np.array([r[1] for r in rows])
    bad_wind = (wind < 0) | (wind > MAX_WIND_KMH)
    bad_dir = (direction < 0) | (direction > 360)
    assert s.summary()["implausible"] == int((bad_wind | bad_dir).sum())
    assert np.isnan(s.wind_kmh[bad_wind]).all()
    np.testing.assert_allclose(s.wind_kmh[~bad_wind], wind[~bad_wind], rtol=1e-12)
    np.testing.assert_allclose(s.data["dir_deg"].to_numpy()[~bad_dir], direction[~bad_dir], rtol=1e-12)
