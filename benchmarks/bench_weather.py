"""Parsing 12 monthly ECCC hourly files vs a bare ``pandas.read_csv`` of the same files.

Target (issue #2): windcam's reader costs at most 3x the bare read, measured in one run.
The 12 files (one year, V4 layout, 8760 rows) are written by windcam's V4 writer from a
seeded random series at Prince George's coordinates, then both are timed best-of-N.

    python benchmarks/bench_weather.py [--repeat 7]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).parent))
from _util import best_of, machine
from windcam.weather import StationInfo, WindSeries, read_station_files, write_bulk_hourly_v4


def make_year(out: Path, seed: int = 0) -> list[Path]:
    rng = np.random.default_rng(seed)
    st = StationInfo(name="PRINCE GEORGE AIRPORT AUTO", climate_id="1096453", lat=53.89, lon=-122.67,
                     lst_offset_h=-8.0)
    paths = []
    for month in range(1, 13):
        start = pd.Timestamp(2022, month, 1) + pd.Timedelta(hours=8)
        end = (pd.Timestamp(2022, month, 1) + pd.offsets.MonthBegin(1)) + pd.Timedelta(hours=8)
        idx = pd.date_range(start, end, freq="1h", inclusive="left", tz="UTC", name="time_utc")
        wind = np.rint(rng.gamma(2.0, 7.0, idx.size))
        wind[rng.random(idx.size) < 0.02] = np.nan
        data = pd.DataFrame({"wind_kmh": wind, "gust_kmh": np.nan, "dir_deg": rng.uniform(1, 360, idx.size),
                             "flag": np.full(idx.size, "", dtype=object)}, index=idx)
        series = WindSeries(data=data, station=st)
        paths.append(write_bulk_hourly_v4(series, out / f"en_climate_hourly_BC_1096453_{month:02d}-2022_P1H.csv"))
    return paths


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        paths = make_year(Path(tmp))
        rows = len(read_station_files(paths))  # warm-up (imports, time-zone lookup)

        def bare() -> None:
            for p in paths:
                pd.read_csv(p)

        t_bare = best_of(bare, repeat=args.repeat)
        t_windcam = best_of(lambda: read_station_files(paths), repeat=args.repeat)
    ratio = t_windcam / t_bare
    print(f"machine: {machine()}")
    print(f"files: 12 monthly V4 hourly CSVs, {rows} rows")
    print(f"bare pandas.read_csv: {t_bare * 1e3:.1f} ms")
    print(f"windcam read_station_files: {t_windcam * 1e3:.1f} ms")
    print(f"ratio windcam/bare: {ratio:.2f} (target <= 3.0) -> {'PASS' if ratio <= 3.0 else 'FAIL'}")


if __name__ == "__main__":
    main()
