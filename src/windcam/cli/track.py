"""``windcam track``: SORT over a MOT detections file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from windcam.cli._common import console


def track(
    detections: Annotated[Path, typer.Argument(help="MOT-format detections (frame,id,x,y,w,h,conf,...).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Tracks, MOT format.")],
    max_age: Annotated[int, typer.Option("--max-age", help="Frames a track survives unmatched.")] = 1,
    min_hits: Annotated[int, typer.Option("--min-hits", help="Matches before a track is reported.")] = 3,
    iou_threshold: Annotated[float, typer.Option("--iou-threshold", help="Minimum IoU of a match.")] = 0.3,
) -> None:
    """Track boxes with SORT (Bewley et al. 2016): constant-velocity Kalman filter, IoU matching."""
    from windcam.track import track_file

    n = track_file(detections, out, max_age=max_age, min_hits=min_hits, iou_threshold=iou_threshold)
    console.print(f"{n} track boxes in {out}")
