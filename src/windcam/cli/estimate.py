"""``windcam estimate``: wind per 2.7 s segment from every tree in a video."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from windcam.cli._common import LstOffsetOption, StationOption, console, progress_display
from windcam.errors import ConfigError


def estimate(
    videos: Annotated[list[Path], typer.Argument(help="Videos (UTC start in the name, or --start-utc).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder (one sub-folder per video when "
                                                          "several).")],
    model: Annotated[Path, typer.Option("--model", help="A motion-cnn regression checkpoint (.safetensors) or "
                                                        "its .onnx.")],
    detector: Annotated[str, typer.Option("--detector", help="default | vegetation | a .pt / .onnx file.")] = (
        "default"),
    detector_backend: Annotated[str, typer.Option("--detector-backend", help="auto | yolo | onnx.")] = "auto",
    fusion: Annotated[Optional[str], typer.Option("--fusion", help="weighted | mean | max.")] = None,
    c_min: Annotated[Optional[float], typer.Option("--c-min", help="Drop trees below this mean confidence.")] = None,
    camera: Annotated[Optional[str], typer.Option("--camera", help="auto | fixed | moving.")] = None,
    start_utc: Annotated[Optional[str], typer.Option("--start-utc", help="Start of the (single) video, "
                                                                          "ISO-8601 UTC.")] = None,
    station: StationOption = None,
    lst_offset: LstOffsetOption = None,
    config: Annotated[Optional[Path], typer.Option("--config", "-c", help="EstimateConfig YAML.")] = None,
    no_video: Annotated[bool, typer.Option("--no-video", help="Skip annotated.mp4.")] = False,
) -> None:
    """Detect crowns, track them, estimate each tree's wind and fuse them (Algorithm 4.1)."""
    from windcam.config import load_config
    from windcam.estimate.config import EstimateConfig
    from windcam.estimate.video import estimate_video

    cfg = load_config(config, EstimateConfig) if config else EstimateConfig()
    update = {k: v for k, v in {"fusion": fusion, "c_min": c_min, "camera": camera}.items() if v is not None}
    if update:
        cfg = EstimateConfig.model_validate({**cfg.model_dump(), **update})
    if start_utc is not None and len(videos) != 1:
        raise ConfigError("--start-utc applies to one video; name the others by their start time")
    backend = "onnx" if model.suffix == ".onnx" else "torch"
    for video in videos:
        target = out if len(videos) == 1 else out / video.stem
        with progress_display(video.name, transient=True) as progress:
            result = estimate_video(video, target, model=model, detector=detector, detector_backend=detector_backend,
                                    backend=backend, cfg=cfg, start_utc=start_utc, annotate=not no_video,
                                    station=[str(p) for p in station] if station else None,
                                    lst_offset_h=lst_offset, progress=progress)
        s = result.segments
        ok = s["n_trees"] > 0
        console.print(f"{video.name}: {len(s)} segments, {int(ok.sum())} with an estimate"
                      + (f", wind {s.loc[ok, 'wind_kmh'].mean():.1f} km/h mean" if ok.any() else "")
                      + f"; {target / 'segments.csv'}")
