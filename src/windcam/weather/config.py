"""Configuration of the weather stage (``weather:`` section of a windcam YAML)."""

from __future__ import annotations

from pydantic import Field, field_validator

from windcam.config import StageConfig

__all__ = ["FetchConfig", "WeatherConfig"]


class WeatherConfig(StageConfig):
    """How station files are read and labels interpolated."""

    lst_offset_h: float | None = Field(
        None, ge=-12, le=14,
        description="Local Standard Time offset from UTC, hours (e.g. -5 for Ottawa). "
                    "Default: derived from the station coordinates in the file.")
    max_gap_s: float | None = Field(
        None, gt=0,
        description="Longest gap between two valid observations bridged by interpolation, "
                    "seconds. Default: 2 x the series cadence (SPEC §1).")


class FetchConfig(StageConfig):
    """How station data are downloaded."""

    base_url: str = Field("https://climate.weather.gc.ca",
                          description="ECCC climate site serving bulk_data_e.html.")
    geomet_url: str = Field("https://api.weather.gc.ca",
                            description="MSC GeoMet OGC API root.")
    timeout_s: float = Field(30.0, gt=0, le=600, description="Per-request timeout, seconds.")
    retries: int = Field(3, ge=0, le=10, description="Retries after a failed attempt.")
    backoff_s: float = Field(1.0, ge=0, le=60,
                             description="First retry delay, seconds; doubles each retry.")
    page_size: int = Field(10000, ge=1, le=10000, description="GeoMet items per page.")
    max_months: int = Field(240, ge=1, le=2400,
                            description="Most monthly files one fetch may request (a guard against typos "
                                        "in the years: 1800-2100 would be 3,600 requests).")

    @field_validator("base_url", "geomet_url")
    @classmethod
    def _http(cls, v: str) -> str:
        import urllib.parse

        parts = urllib.parse.urlsplit(v)
        if parts.scheme not in ("http", "https") or not parts.netloc:
            raise ValueError(f"expected an http:// or https:// address, got {v!r}")
        return v
