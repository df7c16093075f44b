"""``windcam inspect``: statistics of footage (does it suit the method? does the simulator look like it?)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.table import Table

from windcam.cli._common import console, print_table
from windcam.errors import ConfigError

app = typer.Typer(help="Inspect footage: crown motion, camera shake, background motion, colour, compression.",
                  no_args_is_help=True)


def _box(text: str, name: str) -> tuple[int, int, int, int]:
    try:
        values = tuple(int(round(float(v))) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 4 or values[2] <= values[0] or values[3] <= values[1]:
        raise ConfigError(f"{name} {text!r}: expected x1,y1,x2,y2 in video pixels with x2 > x1 and y2 > y1")
    from windcam.detect.boxes import int_xyxy

    return int_xyxy(values)


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return "—" if math.isnan(v) else f"{v:.3g}"
    return str(v)


@app.command("motion")
def inspect_motion_cmd(
    video: Annotated[Path, typer.Argument(help="A video file (any format PyAV reads).")],
    crown: Annotated[list[str], typer.Option("--crown", help="Crown box x1,y1,x2,y2 in video px (repeatable).")],
    static: Annotated[Optional[str], typer.Option("--static", help="Box of still scenery x1,y1,x2,y2, for the "
                                                                   "camera path.")] = None,
    max_frames: Annotated[Optional[int], typer.Option("--max-frames", min=3, help="Use only the first frames.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the statistics as JSON.")] = False,
) -> None:
    """Crown-motion and appearance statistics (definitions: docs/simulator.md)."""
    from windcam.inspect import MotionParams, inspect_motion, read_footage

    crowns = [_box(c, "--crown") for c in crown]
    static_box = _box(static, "--static") if static else None
    params = MotionParams(max_frames=max_frames)
    report = inspect_motion(read_footage(video, params), crowns, static=static_box, params=params, video=str(video))
    if as_json:
        console.print_json(json.dumps(report.to_dict(), default=lambda v: None if v != v else v))
        return
    table = Table(title=f"{video.name}: {report.frames} frames at {report.fps:.3g} fps, {report.width_px} px wide")
    table.add_column("statistic", style="bold")
    for k, _ in enumerate(report.crowns):
        table.add_column(f"crown {k + 1}")
    fields = [f for f in report.crowns[0].__dataclass_fields__ if f not in ("box", "flow_px_s")]
    for f in fields:
        table.add_row(f, *(_fmt(getattr(c, f)) for c in report.crowns))
    for f in ("background_over_crown", "camera_path_std_px", "sky_blue_minus_red", "blockiness"):
        table.add_row(f, _fmt(getattr(report, f)), *[""] * (len(report.crowns) - 1))
    print_table(table)


@app.command("sim")
def inspect_sim_cmd(
    folder: Annotated[Path, typer.Argument(help="A `windcam sim` output folder (phase1 or photo).")],
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object per session.")] = False,
) -> None:
    """The statistics of every session of a simulated campaign, crown box and camera offset
    from the truth, checked against the ranges of real footage (docs/simulator.md)."""
    from windcam.cli._common import progress_display
    from windcam.inspect.campaign import check_realism, inspect_sim

    with progress_display("inspecting", transient=True) as progress:
        result = inspect_sim(folder, progress=progress)
    rows = result.sessions.to_dict(orient="records")
    if as_json:
        console.print_json(json.dumps({"sessions": rows, "spearman_flow_wind": result.spearman},
                                      default=lambda v: None if v != v else v))
        return
    table = Table(title=f"{folder}: {len(rows)} sessions")
    cols = ["video", "mean_wind_kmh", "light", "crown_px", "crown_flow_px_s", "coherence", "left_right_corr",
            "low_band_share", "peak_over_median_hi", "displacement_peak_hz", "saturation", "background_over_crown",
            "blockiness"]
    for c in cols:
        table.add_column(c.replace("_", " "))
    for r in rows:
        table.add_row(*(_fmt(r[c]) for c in cols))
    print_table(table)
    console.print(f"Spearman rho (2.7 s window crown flow vs true wind): {result.spearman:.3f}")
    misses = check_realism(result)
    for line in misses:
        console.print(f"outside the real range: {line}")
    if not misses:
        console.print("every statistic within the ranges of real footage")
