"""Keep Ultralytics offline: no hub, no analytics, no font or AMP-check downloads.

Call :func:`ultralytics_offline` before the first ``import ultralytics``; it points the
settings folder at a writable place of ours and turns every network feature off.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["ultralytics_offline"]

#: Fonts Ultralytics' plots ask for; it downloads them unless a file of that name sits in its
#: config folder, so matplotlib's own DejaVu Sans is placed there under each name.
_FONTS = ("Arial.ttf", "Arial.Unicode.ttf")


def _place_fonts(folder: Path) -> None:
    import shutil

    import matplotlib

    src = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf"
    folder.mkdir(parents=True, exist_ok=True)
    for name in _FONTS:
        if not (folder / name).exists():
            tmp = folder / f".{name}.tmp"
            shutil.copyfile(src, tmp)
            tmp.replace(folder / name)


def ultralytics_offline(config_dir: str | Path | None = None) -> None:
    """Configure Ultralytics for offline use (idempotent)."""
    cfg = Path(config_dir) if config_dir else Path.home() / ".cache" / "windcam" / "ultralytics"
    cfg.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("YOLO_CONFIG_DIR", str(cfg))
    os.environ["YOLO_OFFLINE"] = "1"  # no online checks, no asset downloads
    os.environ.setdefault("YOLO_VERBOSE", "False")
    _place_fonts(Path(os.environ["YOLO_CONFIG_DIR"]) / "Ultralytics")
    import sys

    if "ultralytics" in sys.modules:  # imported before us: its config folder is already fixed
        from ultralytics.utils import USER_CONFIG_DIR

        _place_fonts(Path(USER_CONFIG_DIR))
    from ultralytics import settings

    off = {k: False for k in ("sync", "hub", "tensorboard", "wandb", "mlflow", "comet", "clearml", "dvc",
                              "neptune", "raytune", "platform") if k in settings}
    settings.update(off)
