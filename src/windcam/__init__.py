"""windcam: visual anemometry — wind speed from ordinary video of trees."""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:  # one owner of the version: pyproject.toml, as installed
    __version__ = version("windcam")
except PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"

from windcam.errors import ConfigError, StationDataError, VideoError, WindcamError

__all__ = ["ConfigError", "StationDataError", "VideoError", "WindcamError", "__version__"]
