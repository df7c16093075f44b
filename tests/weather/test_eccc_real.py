"""Every real ECCC file in tests/data/eccc, against values counted from the file by hand.

The expected numbers were counted with Python's csv module reading the raw files
(rows, blank/``M`` wind values, zero speeds, mean and max of the valid speeds), and the
UTC instants from the first/last LST stamp plus the station's standard-time offset.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from windcam.errors import StationDataError
from windcam.weather import read_station_file, read_station_files

# file, lst offset given (None = from coordinates), rows, missing, calm, first UTC, last UTC,
# mean and max of valid wind, format
CASES = [
    ("en_climate_hourly_BC_1096453_01-2022_P1H.csv", None, 744, 0, 72,
     "2022-01-01T08:00Z", "2022-02-01T07:00Z", 14.448924731182796, 41.0, "eccc-bulk-v4"),
    ("en_climate_hourly_BC_1096453_02-2022_P1H.csv", None, 672, 0, 47,
     "2022-02-01T08:00Z", "2022-03-01T07:00Z", 14.175595238095237, 50.0, "eccc-bulk-v4"),
    ("hourly_data_2019.csv", None, 8016, 325, 144,
     "2019-01-01T05:00Z", "2019-12-01T04:00Z", 12.084124301131192, 46.0, "eccc-bulk-v2-excel"),
    ("test_climate_data.csv", -5, 2160, 1, 106,
     "2013-01-01T05:00Z", "2013-04-01T04:00Z", 17.40852246410375, 56.0, "eccc-bulk-subset"),
    ("met_6358_hourly_2003_09_01.csv", None, 720, 0, 37,
     "2003-09-01T04:00Z", "2003-10-01T03:00Z", 12.616666666666667, 85.0, "eccc-bulk-v1"),
    ("test_met_vsn2.csv", None, 5, 0, 0,
     "2019-10-01T06:00Z", "2019-10-01T10:00Z", 32.0, 37.0, "eccc-bulk-v2"),
    ("test_met_vsn3.csv", None, 5, 0, 0,
     "2022-01-01T04:00Z", "2022-01-01T08:00Z", 10.8, 13.0, "eccc-bulk-v3"),
]


@pytest.mark.parametrize(("name", "lst", "rows", "missing", "calm", "first", "last", "mean", "vmax", "fmt"),
                         CASES, ids=[c[0] for c in CASES])
def test_real_hourly_file(eccc_dir, name, lst, rows, missing, calm, first, last, mean, vmax, fmt):
    s = read_station_file(eccc_dir / name, lst_offset_h=lst)
    assert len(s) == rows
    assert s.n_missing == missing
    assert s.n_valid == rows - missing
    assert s.n_calm == calm
    assert s.time_utc[0] == pd.Timestamp(first)
    assert s.time_utc[-1] == pd.Timestamp(last)
    assert np.nanmean(s.wind_kmh) == pytest.approx(mean, rel=1e-12)
    assert np.nanmax(s.wind_kmh) == vmax
    assert s.station.source_format == fmt
    assert s.cadence == pd.Timedelta(hours=1)
    assert s.time_utc.tz is not None and str(s.time_utc.tz) == "UTC"
    # hourly, no gaps in the index (missing rows are kept as NaN)
    assert (np.diff(s.time_utc.asi8) == 3600 * 10**9).all()


def test_lst_offsets_from_coordinates(eccc_dir):
    expected = {"en_climate_hourly_BC_1096453_01-2022_P1H.csv": -8.0,  # Prince George
                "hourly_data_2019.csv": -5.0,  # Ottawa
                "met_6358_hourly_2003_09_01.csv": -4.0,  # Halifax (V1 metadata block)
                "test_met_vsn3.csv": -4.0}  # Halifax
    for name, offset in expected.items():
        assert read_station_file(eccc_dir / name).station.lst_offset_h == offset, name


def test_station_metadata_v1_and_v4(eccc_dir):
    v1 = read_station_file(eccc_dir / "met_6358_hourly_2003_09_01.csv").station
    assert (v1.name, v1.climate_id, v1.lat, v1.lon) == ("HALIFAX STANFIELD INT'L A", "8202250", 44.88, -63.50)
    v4 = read_station_file(eccc_dir / "en_climate_hourly_BC_1096453_01-2022_P1H.csv").station
    assert (v4.name, v4.climate_id, v4.lat, v4.lon) == ("PRINCE GEORGE AIRPORT AUTO", "1096453", 53.89, -122.67)


def test_subset_without_coordinates_needs_offset(eccc_dir):
    with pytest.raises(StationDataError, match=r"\(lst_offset_h\)"):
        read_station_file(eccc_dir / "test_climate_data.csv")


def test_london_dst_night_present_and_missing_row(eccc_dir):
    s = read_station_file(eccc_dir / "test_climate_data.csv", lst_offset_h=-5)
    # 2013-03-10 02:00 LST exists (no DST gap) -> 07:00 UTC
    assert pd.Timestamp("2013-03-10T07:00Z") in s.time_utc
    # the one M/M row: 2013-03-19 16:00 LST
    row = s.data.loc[pd.Timestamp("2013-03-19T21:00Z")]
    assert np.isnan(row["wind_kmh"]) and row["flag"] == "M"


def test_directions_calm_and_tens_of_degrees(eccc_dir):
    s = read_station_file(eccc_dir / "en_climate_hourly_BC_1096453_01-2022_P1H.csv")
    # first rows: dir 1 -> 10 deg at 8 km/h, dir 36 -> 360 deg
    assert s.data["dir_deg"].iloc[0] == 10.0
    assert s.data["dir_deg"].iloc[1] == 360.0
    calm = s.wind_kmh == 0
    assert np.isnan(s.data["dir_deg"].to_numpy()[calm]).all()
    ottawa = read_station_file(eccc_dir / "hourly_data_2019.csv")
    d = ottawa.data["dir_deg"].to_numpy()
    w = ottawa.wind_kmh
    # 92 rows with direction 0 and speed 1: direction undefined, speed kept
    assert np.isnan(d[w == 0]).all()
    assert np.nanmin(d) >= 10
    # blank rows come out as missing with undefined direction
    assert np.isnan(d[np.isnan(w)]).all()


def test_first_row_prince_george(eccc_dir):
    s = read_station_file(eccc_dir / "en_climate_hourly_BC_1096453_01-2022_P1H.csv")
    assert s.time_utc[0].isoformat() == "2022-01-01T08:00:00+00:00"
    assert s.wind_kmh[0] == 8.0


@pytest.mark.parametrize("name", ["en_climate_daily_BC_1096453_2022_P1D.csv",
                                  "en_climate_daily_ON_6106001_2019_P1D.csv"])
def test_daily_files_rejected(eccc_dir, name):
    with pytest.raises(StationDataError, match=r"daily data.*hourly.*timeframe=1"):
        read_station_file(eccc_dir / name)


def test_monthly_files_concatenate(eccc_dir):
    s = read_station_files([eccc_dir / "en_climate_hourly_BC_1096453_02-2022_P1H.csv",
                            eccc_dir / "en_climate_hourly_BC_1096453_01-2022_P1H.csv"])
    assert len(s) == 744 + 672
    assert s.n_calm == 72 + 47
    assert s.time_utc[0] == pd.Timestamp("2022-01-01T08:00Z")
    assert (np.diff(s.time_utc.asi8) == 3600 * 10**9).all()
    assert len(s.station.files) == 2


def test_same_file_twice_deduplicates(eccc_dir):
    f = eccc_dir / "en_climate_hourly_BC_1096453_01-2022_P1H.csv"
    assert len(read_station_files([f, f])) == 744


def test_overlap_with_different_values_is_error(eccc_dir, tmp_path):
    src = eccc_dir / "en_climate_hourly_BC_1096453_01-2022_P1H.csv"
    text = src.read_bytes().decode("utf-8-sig")
    lines = text.split("\r\n")
    # change the wind of the first data row (8 km/h) to 9
    lines[1] = lines[1].replace('"1","","8",""', '"1","","9",""')
    assert lines[1] != text.split("\r\n")[1]
    other = tmp_path / "edited.csv"
    other.write_bytes("\r\n".join(lines).encode("utf-8-sig"))
    with pytest.raises(StationDataError, match="different values"):
        read_station_files([src, other])


def test_cp1252_fallback(eccc_dir, tmp_path):
    src = eccc_dir / "test_met_vsn3.csv"
    text = src.read_bytes().decode("utf-8-sig")
    f = tmp_path / "cp1252.csv"
    f.write_bytes(text.encode("cp1252"))  # '°' becomes a single 0xB0 byte
    s = read_station_file(f)
    assert len(s) == 5 and np.mean(s.wind_kmh) == pytest.approx(10.8)


def test_estimated_flag_kept(eccc_dir, tmp_path):
    src = eccc_dir / "test_met_vsn3.csv"
    text = src.read_bytes().decode("utf-8-sig")
    lines = text.split("\r\n")
    lines[1] = lines[1].replace('"14","","10",""', '"14","","10","E"')
    f = tmp_path / "e.csv"
    f.write_text("\r\n".join(lines), encoding="utf-8")
    s = read_station_file(f)
    assert s.data["flag"].iloc[0] == "E" and s.wind_kmh[0] == 10.0 and s.n_estimated == 1


@pytest.mark.parametrize("name", ["2020-05-31-0200-CYBQ-AUTO-swob.xml",
                                  "2020-05-31-0200-CYBQ-AUTO-swob.geojson"])
def test_swob_cybq(eccc_dir, name):
    s = read_station_file(eccc_dir / name)
    assert len(s) == 1
    assert s.time_utc[0] == pd.Timestamp("2020-05-31T02:00Z")
    assert s.wind_kmh[0] == 9.4  # 10-minute mean
    assert s.data["dir_deg"].iloc[0] == 4.0
    assert np.isnan(s.data["gust_kmh"].iloc[0])  # MSNG
    assert s.station.climate_id == "5062835"


@pytest.mark.parametrize("name", ["2020-06-08-0000-CAAW-AUTO-minute-swob.xml",
                                  "2020-06-08-0000-CAAW-AUTO-minute-swob.geojson"])
def test_swob_minute_prefers_10_minute_mean(eccc_dir, name):
    s = read_station_file(eccc_dir / name)
    assert s.wind_kmh[0] == 14.9  # pst10mts, not the 1-minute 14.0
    assert s.data["dir_deg"].iloc[0] == 343.0
    assert s.cadence == pd.Timedelta(minutes=1)


@pytest.mark.parametrize("name", ["2020-07-14-0300-CABB-AUTO-swob.xml",
                                  "2020-07-14-0300-CABB-AUTO-swob.geojson"])
def test_swob_cabb(eccc_dir, name):
    s = read_station_file(eccc_dir / name)
    assert s.time_utc[0] == pd.Timestamp("2020-07-14T03:00Z")
    assert s.wind_kmh[0] == 6.2


def test_swob_fallback_to_2_and_1_minute(eccc_dir, tmp_path):
    xml = (eccc_dir / "2020-06-08-0000-CAAW-AUTO-minute-swob.xml").read_text(encoding="utf-8")
    no10 = xml.replace('name="avg_wnd_spd_10m_pst10mts" uom="km/h" value="14.9"',
                       'name="avg_wnd_spd_10m_pst10mts" uom="km/h" value="MSNG"')
    f = tmp_path / "a-swob.xml"
    f.write_text(no10, encoding="utf-8")
    assert read_station_file(f).wind_kmh[0] == 12.8  # 2-minute
    no2 = no10.replace('name="avg_wnd_spd_10m_pst2mts" uom="km/h" value="12.8"',
                       'name="avg_wnd_spd_10m_pst2mts" uom="km/h" value="MSNG"')
    f.write_text(no2, encoding="utf-8")
    assert read_station_file(f).wind_kmh[0] == 14.0  # 1-minute


def test_swob_files_concatenate(eccc_dir):
    files = [eccc_dir / "2020-05-31-0200-CYBQ-AUTO-swob.xml"]
    assert len(read_station_files(files * 2)) == 1


def test_geomet_csv_and_geojson_agree(tmp_path):
    rows = [("2024-05-01T10:00:00", 12, 27, ""), ("2024-05-01T11:00:00", 0, 0, ""),
            ("2024-05-01T12:00:00", "", "", "M"), ("2024-05-01T13:00:00", 30, 36, "E")]
    lines = ["x,y,CLIMATE_IDENTIFIER,STATION_NAME,UTC_DATE,WIND_SPEED,WIND_DIRECTION,WIND_SPEED_FLAG"]
    lines += [f"-75.67,45.32,6106001,OTTAWA INTL A,{t},{s},{d},{f}" for t, s, d, f in rows]
    csv_path = tmp_path / "climate-hourly.csv"
    csv_path.write_text("\n".join(lines) + "\n")
    s = read_station_file(csv_path)
    assert s.station.source_format == "geomet-climate-hourly-csv" and s.station.climate_id == "6106001"
    assert s.station.lat == 45.32 and s.station.lon == -75.67 and s.station.lst_offset_h is None
    np.testing.assert_array_equal(s.wind_kmh, [12, 0, np.nan, 30])
    np.testing.assert_array_equal(s.data["dir_deg"].to_numpy(), [270, np.nan, np.nan, 360])
    assert s.data["flag"].tolist() == ["", "", "M", "E"]
    assert s.time_utc[0] == pd.Timestamp("2024-05-01T10:00Z")
