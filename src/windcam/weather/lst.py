"""Local Standard Time: the fixed UTC offset ECCC uses for a station all year."""

from __future__ import annotations

import datetime as dt
import functools
import logging
from zoneinfo import ZoneInfo

from windcam.errors import StationDataError

logger = logging.getLogger(__name__)

__all__ = ["lst_offset_from_coords", "resolve_lst_offset"]


@functools.lru_cache(maxsize=1)
def _finder():
    from timezonefinder import TimezoneFinder

    return TimezoneFinder()


@functools.lru_cache(maxsize=4096)
def lst_offset_from_coords(lat: float, lon: float) -> float:
    """Standard-time UTC offset (hours) of the time zone at ``(lat, lon)``, ignoring DST.

    Examples
    --------
    >>> lst_offset_from_coords(53.89, -122.67)  # Prince George, BC
    -8.0
    """
    name = _finder().timezone_at(lng=float(lon), lat=float(lat))
    if name is None:
        raise StationDataError(f"no time zone found at lat={lat}, lon={lon}")
    # utcoffset − dst is the standard offset on any date, in either hemisphere
    moment = dt.datetime(2021, 1, 15, 12, tzinfo=ZoneInfo(name))
    offset = (moment.utcoffset() - moment.dst()).total_seconds() / 3600.0  # type: ignore[operator]
    logger.debug("time zone at (%s, %s) is %s, standard offset %s h", lat, lon, name, offset)
    return offset


def resolve_lst_offset(explicit: float | None, lat: float | None, lon: float | None,
                       *, source: str) -> float:
    """The LST offset to use: an explicit value wins, else derived from coordinates.

    Raises
    ------
    StationDataError
        Neither an explicit offset nor coordinates are available.
    """
    if explicit is not None:
        from windcam.config import validate_config
        from windcam.weather.config import WeatherConfig

        validate_config(WeatherConfig, {"lst_offset_h": explicit}, source=source)  # its range's one owner
        if lat is not None and lon is not None:
            derived = lst_offset_from_coords(lat, lon)
            if derived != explicit:
                logger.warning("%s: lst_offset_h %+g h overrides %+g h derived from the "
                               "station coordinates", source, explicit, derived)
        return float(explicit)
    if lat is None or lon is None:
        raise StationDataError(
            f"{source}: the file has no station coordinates, so its Local Standard Time "
            "offset is unknown; give it in hours (lst_offset_h), e.g. -5 for Ottawa or "
            "London, Ontario", settings=("lst_offset_h",))
    return lst_offset_from_coords(lat, lon)
