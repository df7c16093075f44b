"""Keep Ultralytics offline: no hub, no analytics, no font or AMP-check downloads.

Call :func:`ultralytics_offline` before the first ``import ultralytics``; it points the
settings folder at a writable place of ours and turns every network feature off.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["ultralytics_offline"]


def ultralytics_offline(config_dir: str | Path | None = None) -> None:
    """Configure Ultralytics for offline use (idempotent)."""
    cfg = Path(config_dir) if config_dir else Path.home() / ".cache" / "windcam" / "ultralytics"
    cfg.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("YOLO_CONFIG_DIR", str(cfg))
    os.environ["YOLO_OFFLINE"] = "1"  # no online checks, no asset downloads
    os.environ.setdefault("YOLO_VERBOSE", "False")
    from ultralytics import settings

    off = {k: False for k in ("sync", "hub", "tensorboard", "wandb", "mlflow", "comet", "clearml", "dvc",
                              "neptune", "raytune", "platform") if k in settings}
    settings.update(off)
