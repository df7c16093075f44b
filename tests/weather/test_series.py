"""WindSeries: interpolation against hand-computed values, aggregates, validation."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from windcam.errors import StationDataError
from windcam.weather.series import StationInfo, WindSeries, concat_series


def make(times, wind, *, cadence="1h", gust=None) -> WindSeries:
    index = pd.DatetimeIndex(pd.to_datetime(times, utc=True), name="time_utc").as_unit("ns")
    n = len(index)
    data = pd.DataFrame({"wind_kmh": np.asarray(wind, float),
                         "gust_kmh": np.full(n, np.nan) if gust is None else np.asarray(gust, float),
                         "dir_deg": np.full(n, np.nan), "flag": np.full(n, "", dtype=object)}, index=index)
    return WindSeries(data=data, station=StationInfo(name="T"), cadence=pd.Timedelta(cadence))


@pytest.fixture
def series() -> WindSeries:
    # 00:00 10, 01:00 20, 02:00 missing, 03:00 40, (gap) 06:00 70
    return make(["2024-05-01T00:00Z", "2024-05-01T01:00Z", "2024-05-01T02:00Z",
                 "2024-05-01T03:00Z", "2024-05-01T06:00Z"], [10, 20, np.nan, 40, 70])


def test_interpolation_hand_values(series):
    q = ["2024-05-01T00:00Z",   # first sample exactly: 10
         "2024-05-01T00:30Z",   # halfway 10..20: 15
         "2024-05-01T00:45Z",   # 10 + 0.75*10 = 17.5
         "2024-05-01T02:00Z",   # across the missing hour: 20..40 over 2 h (= max_gap): 30
         "2024-05-01T02:30Z",   # 20 + 0.75*20 = 35
         "2024-05-01T03:00Z",   # sample: 40
         "2024-05-01T04:00Z",   # inside a 3 h gap > 2 h: NaN
         "2024-05-01T06:00Z",   # last sample exactly: 70
         "2024-05-01T06:00:00.000000001Z",  # 1 ns after the end: NaN
         "2024-04-30T23:59:59.999999999Z"]  # 1 ns before the start: NaN
    got = series.at(q)
    want = [10, 15, 17.5, 30, 35, 40, np.nan, 70, np.nan, np.nan]
    np.testing.assert_array_equal(got, want)


def test_interpolation_nanosecond_exact(series):
    t = pd.Timestamp("2024-05-01T00:00Z") + pd.Timedelta(1, "ns")
    # one nanosecond into a 1 h span of +10 km/h
    assert series.at([t])[0] == 10 + 10 * (1 / 3.6e12)
    assert series.at([t])[0] > 10


def test_interpolation_max_gap_option(series):
    assert series.at(["2024-05-01T04:00Z"], max_gap="3h")[0] == pytest.approx(50.0)
    assert np.isnan(series.at(["2024-05-01T02:00Z"], max_gap="90min")[0])


def test_interpolation_naive_and_numpy_times(series):
    naive = np.array(["2024-05-01T00:30"], dtype="datetime64[ns]")
    assert series.at(naive)[0] == 15.0
    assert series.at(pd.DatetimeIndex(["2024-05-01 01:30+00:00"]))[0] == 25.0


def test_interpolation_gust_column():
    s = make(["2024-01-01T00:00Z", "2024-01-01T01:00Z"], [1, 2], gust=[10, 30])
    assert s.at(["2024-01-01T00:15Z"], column="gust_kmh")[0] == 15.0
    with pytest.raises(ValueError):
        s.at(["2024-01-01T00:15Z"], column="dir_deg")


def test_interpolation_vectorised_large():
    rng = np.random.default_rng(0)
    t = pd.date_range("2024-01-01", periods=10_000, freq="1h", tz="UTC")
    w = rng.uniform(0, 50, t.size)
    s = make(t, w)
    q = t[:-1] + pd.Timedelta("20min")
    np.testing.assert_allclose(s.at(q), w[:-1] + (w[1:] - w[:-1]) / 3, rtol=1e-12)


def test_summary(series):
    info = series.summary()
    # 7 hours expected 00:00..06:00: one NaN row and two absent rows (04:00, 05:00) are missing
    assert info["rows"] == 5 and info["expected_rows"] == 7 and info["missing"] == 3
    assert info["mean_wind_kmh"] == 35.0
    assert info["gaps"] == 1 and info["gap_list"] == [["2024-05-01T03:00:00Z", "2024-05-01T06:00:00Z"]]
    assert info["longest_gap_s"] == 3 * 3600 and series.summary(max_gap="3h")["gaps"] == 0
    assert info["first_utc"] == "2024-05-01T00:00:00Z" and info["max_wind_kmh"] == 70.0


def test_resample_and_rolling():
    t = pd.date_range("2024-01-01", periods=20, freq="1min", tz="UTC")
    s = make(t, np.arange(20.0), cadence="1min")
    r = s.resample("10min")
    np.testing.assert_array_equal(r["wind_kmh"].to_numpy(), [4.5, 14.5])
    np.testing.assert_array_equal(r["n"].to_numpy(), [10, 10])
    roll = s.rolling("10min")
    assert roll.iloc[9] == 4.5 and roll.iloc[19] == 14.5 and roll.iloc[0] == 0


def test_validation():
    idx = pd.DatetimeIndex(["2024-01-01"], name="time_utc")  # naive
    with pytest.raises(StationDataError):
        WindSeries(data=pd.DataFrame({"wind_kmh": [1.0], "gust_kmh": [1.0], "dir_deg": [1.0], "flag": [""]},
                                     index=idx))


def test_concat_different_stations_error():
    a = make(["2024-01-01T00:00Z"], [1]).with_station(climate_id="1")
    b = make(["2024-01-01T01:00Z"], [1]).with_station(climate_id="2")
    with pytest.raises(StationDataError, match="different stations"):
        concat_series([a, b])
