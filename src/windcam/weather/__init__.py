"""Weather-station data: every ECCC format read into one UTC :class:`WindSeries`."""

from windcam.weather.config import FetchConfig, WeatherConfig
from windcam.weather.eccc import read_bulk_hourly, write_bulk_hourly_v4
from windcam.weather.fetch import fetch_bulk_hourly, fetch_geomet_hourly
from windcam.weather.lst import lst_offset_from_coords
from windcam.weather.plain import write_plain_csv
from windcam.weather.readers import read_station_file, read_station_files
from windcam.weather.series import StationInfo, WindSeries, concat_series

__all__ = [
    "FetchConfig", "StationInfo", "WeatherConfig", "WindSeries", "concat_series",
    "fetch_bulk_hourly", "fetch_geomet_hourly", "lst_offset_from_coords", "read_bulk_hourly",
    "read_station_file", "read_station_files", "write_bulk_hourly_v4", "write_plain_csv",
]
