"""``windcam watch``: a live camera read segment by segment, for as long as it runs
(:func:`watch`); its sources (:mod:`~windcam.watch.sources`), durable log
(:mod:`~windcam.watch.sink`) and live page (:mod:`~windcam.watch.server`)."""

from __future__ import annotations

from windcam.watch.config import WatchConfig
from windcam.watch.run import LiveState, WatchResult, watch

__all__ = ["LiveState", "WatchConfig", "WatchResult", "watch"]
