"""``windcam sim``: synthetic tree scenes with known wind."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from windcam.cli._common import console, pair, progress_display


def sim(
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")],
    preset: Annotated[Optional[str], typer.Option("--preset", help="phase1 | phase2 | vehicle-turns | photo.")] = None,
    backdrop: Annotated[Optional[Path], typer.Option(
        "--backdrop", help="photo preset: an image, or a video whose first frame is animated.")] = None,
    days: Annotated[Optional[int], typer.Option("--days", help="Recording days.")] = None,
    minutes: Annotated[Optional[float], typer.Option("--minutes", help="Minutes per session.")] = None,
    sessions_per_day: Annotated[Optional[int], typer.Option(
        "--sessions-per-day", help="Sessions per recording day, at distinct hours 09-16 UTC (default 1).")] = None,
    seed: Annotated[Optional[int], typer.Option("--seed", help="Random seed.")] = None,
    fps: Annotated[Optional[float], typer.Option("--fps", help="Frame rate (default 30 / 60).")] = None,
    size: Annotated[Optional[str], typer.Option("--size", help="WIDTHxHEIGHT, e.g. 1280x720.")] = None,
    species: Annotated[Optional[str], typer.Option(
        "--species", help="Comma list of broadleaf, conifer, slender, spruce, palm.")] = None,
    season: Annotated[Optional[str], typer.Option("--season", help="Leaf density first,last day, e.g. 0,1.")] = None,
    ti: Annotated[Optional[float], typer.Option("--ti", help="Turbulence intensity at the trees.")] = None,
    trees: Annotated[Optional[int], typer.Option("--trees", help="Trees in view (phase2).")] = None,
    start_date: Annotated[Optional[str], typer.Option("--start-date", help="First possible day, YYYY-MM-DD.")] = None,
    config: Annotated[Optional[Path], typer.Option("--config", "-c", help="YAML with any SimConfig field.")] = None,
    export_yolo: Annotated[Optional[Path], typer.Option("--export-yolo", help="Also write a YOLO dataset.")] = None,
    preview: Annotated[Optional[Path], typer.Option("--preview", help="Write a contact-sheet PNG here.")] = None,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an earlier simulation in --out.")] = False,
) -> None:
    """Render synthetic tree scenes with known wind: videos, station files, truth, floor."""
    from windcam.config import load_config, validate_config
    from windcam.sim import SimConfig, run_sim

    cfg = load_config(config, SimConfig) if config else SimConfig()
    flags: dict[str, object] = {"preset": preset, "backdrop": backdrop, "days": days, "minutes": minutes,
                                "sessions_per_day": sessions_per_day,
                                "seed": seed, "fps": fps, "turbulence_intensity": ti, "n_trees": trees,
                                "start_date": start_date}
    if size is not None:
        flags["width"], flags["height"] = pair(size, "--size", int)
    if species is not None:
        flags["species"] = [s.strip() for s in species.split(",") if s.strip()]
    if season is not None:
        flags["leaf_density_range"] = pair(season, "--season")
    overrides = {k: v for k, v in flags.items() if v is not None}
    if overrides:
        cfg = validate_config(SimConfig, {**cfg.model_dump(), **overrides}, source="options")
    with progress_display("rendering") as progress:
        result = run_sim(cfg, out, export_yolo=export_yolo, preview=preview, overwrite=overwrite, progress=progress)
    floor = result.floor["hourly"]
    console.print(f"{len(result.videos)} videos, {len(result.station_files)} station files in {out}")
    if isinstance(floor, dict) and floor.get("n"):
        console.print(f"floor vs hourly labels: MAE {floor['mae_kmh']:.2f} km/h, RMSE {floor['rmse_kmh']:.2f} km/h "
                      f"over {floor['n']} windows")
