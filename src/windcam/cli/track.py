"""``windcam track``: SORT over a MOT detections file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from windcam.cli._common import config_help, console


def _help(name: str) -> str:
    from windcam.track.config import SortConfig

    return config_help(SortConfig, name)


def track(
    detections: Annotated[Path, typer.Argument(help="MOT-format detections (frame,id,x,y,w,h,conf,...).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Tracks, MOT format.")],
    max_age: Annotated[Optional[int], typer.Option("--max-age", help=_help("max_age"))] = None,
    min_hits: Annotated[Optional[int], typer.Option("--min-hits", help=_help("min_hits"))] = None,
    iou_threshold: Annotated[Optional[float], typer.Option("--iou-threshold", help=_help("iou_threshold"))] = None,
) -> None:
    """Track boxes with SORT (Bewley et al. 2016): constant-velocity Kalman filter, IoU matching."""
    from windcam.config import validate_config
    from windcam.track import track_file
    from windcam.track.config import SortConfig

    given = {"max_age": max_age, "min_hits": min_hits, "iou_threshold": iou_threshold}
    cfg = validate_config(SortConfig, {k: v for k, v in given.items() if v is not None}, source="the command line")
    n = track_file(detections, out, cfg=cfg)
    console.print(f"{n} track boxes in {out}")
