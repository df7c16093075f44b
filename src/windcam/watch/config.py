"""Settings of ``windcam watch`` (a live camera, segment by segment)."""

from __future__ import annotations

from pydantic import Field

from windcam.config import StageConfig
from windcam.estimate.config import EstimateConfig

__all__ = ["WatchConfig"]


class WatchConfig(StageConfig):
    """How a watch reads its source and keeps up; ``estimate`` reads each segment, exactly
    as ``windcam estimate`` does."""

    estimate: EstimateConfig = Field(default_factory=EstimateConfig)
    every: int = Field(1, ge=1, le=10_000, description="Read one segment in this many (the others get a row "
                                                      "with the reason).")
    queue_segments: int = Field(2, ge=1, le=64, description="Segments decoded ahead of the estimate; a segment "
                                                            "that finds them all waiting is skipped (the estimate "
                                                            "fell behind), never delayed.")
    open_timeout_s: float = Field(10.0, gt=0, le=600, description="Time a stream may take to open, s.")
    read_timeout_s: float = Field(10.0, gt=0, le=600, description="Silence after which a stream is lost, s.")
    reconnect_min_s: float = Field(1.0, gt=0, le=3600, description="First wait before reopening a lost stream, "
                                                                   "s (doubled on each failure).")
    reconnect_max_s: float = Field(30.0, gt=0, le=3600, description="Longest wait before reopening a lost "
                                                                    "stream, s.")
    retry_forever: bool = Field(False, description="Keep reopening a stream or device that never opened, or "
                                                   "whose server answers with an HTTP 4xx (by default the watch "
                                                   "ends with an error: a wrong address never starts working); a "
                                                   "stream that was read and dropped is always reopened.")
    follow_idle_s: float = Field(20.0, gt=0, le=86_400, description="A followed file that has not grown for "
                                                                    "this long has ended, s.")
    folder_poll_s: float = Field(1.0, gt=0, le=3600, description="How often a watched folder is listed, s.")
    folder_settle_s: float = Field(2.0, ge=0, le=3600, description="A dropped file is read once its size has "
                                                                   "held this long, s.")
    history_h: float = Field(6.0, gt=0, le=168, description="Hours of segments the live page shows.")
