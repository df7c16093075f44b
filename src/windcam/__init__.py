"""windcam: visual anemometry — wind speed from ordinary video of trees."""

from __future__ import annotations

__version__ = "0.1.0"

from windcam.errors import ConfigError, StationDataError, VideoError, WindcamError

__all__ = ["ConfigError", "StationDataError", "VideoError", "WindcamError", "__version__"]
