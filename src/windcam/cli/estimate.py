"""``windcam estimate``: wind per 2.7 s segment from every tree in a video."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from windcam.cli._common import LstOffsetOption, StationOption, console, progress_display
from windcam.errors import ConfigError


def estimate(
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder (one sub-folder per video when "
                                                          "several).")],
    videos: Annotated[Optional[list[Path]], typer.Argument(help="Videos (UTC start in the name, or --start-utc); "
                                                              "none: the shipped example in examples/phase2 "
                                                              "with its station file.")] = None,
    model: Annotated[str, typer.Option(
        "--model", help="default (the shipped reader, motion-gbm) | default-cnn (the seed's CNN) | default-grey "
                        "(its grey-only twin) | a regression checkpoint (.safetensors) or its .onnx.")] = "default",
    moving_model: Annotated[Optional[str], typer.Option("--moving-model", help="A second regression model (a name "
                                                                              "or file as for --model; default-moving: "
                                                                              "the shipped one) that reads the trees "
                                                                              "seen from a moving camera; default: "
                                                                              "--model reads every tree.")
                            ] = None,
    model_backend: Annotated[str, typer.Option("--model-backend", help="auto | torch | onnx (auto: ONNX Runtime "
                                                                       "for .onnx and shipped models).")] = "auto",
    detector: Annotated[str, typer.Option("--detector", help="default | yolo | onnx (the shipped detector through "
                                                               "Ultralytics or ONNX Runtime) | vegetation | a .pt / "
                                                               ".onnx file.")] = (
        "default"),
    detector_backend: Annotated[str, typer.Option("--detector-backend", help="auto | yolo | onnx.")] = "auto",
    fusion: Annotated[Optional[str], typer.Option("--fusion", help="weighted | expected | mean | max.")] = None,
    c_min: Annotated[Optional[float], typer.Option("--c-min", help="Drop trees below this mean confidence.")] = None,
    camera: Annotated[Optional[str], typer.Option("--camera", help="auto | fixed | moving.")] = None,
    start_utc: Annotated[Optional[str], typer.Option("--start-utc", help="Start of the (single) video, "
                                                                          "ISO-8601 UTC.")] = None,
    station: StationOption = None,
    lst_offset: LstOffsetOption = None,
    crowns: Annotated[Optional[str], typer.Option("--crowns", help="The crowns to read in every segment, for a fixed "
                                                                   "camera: 'x1,y1,x2,y2[;x1,y1,x2,y2…]' (px), a "
                                                                   "crowns.json of an earlier estimate, or the "
                                                                   "detections.txt of windcam detector run; default: "
                                                                   "a crown map gathered over the video.")] = None,
    calibration: Annotated[Optional[Path], typer.Option("--calibration", help="A site calibration of --model "
                                                                              "(windcam calibrate): each tree's "
                                                                              "reading is mapped to the station "
                                                                              "before fusion.")] = None,
    config: Annotated[Optional[Path], typer.Option("--config", "-c", help="EstimateConfig YAML.")] = None,
    no_video: Annotated[bool, typer.Option("--no-video", help="Skip annotated.mp4.")] = False,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="Replace an earlier estimate in --out whole.")
                         ] = False,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1,
                                                   help="Local Dask workers, one video each (at most one per video and "
                                                        "per core).")] = None,
    scheduler: Annotated[Optional[str], typer.Option("--scheduler", help="Running Dask scheduler address.")] = None,
) -> None:
    """Detect crowns, track them, estimate each tree's wind and fuse them (Algorithm 4.1)."""
    from windcam.config import load_config, validate_config
    from windcam.estimate.config import EstimateConfig
    from windcam.estimate.run import NO_REASON
    from windcam.estimate.video import estimate_videos

    cfg = load_config(config, EstimateConfig) if config else EstimateConfig()
    update = {k: v for k, v in {"fusion": fusion, "c_min": c_min, "camera": camera}.items() if v is not None}
    if update:
        cfg = validate_config(EstimateConfig, {**cfg.model_dump(), **update}, source="the command line")
    if not videos:
        videos, station = _example(station)
    if start_utc is not None and len(videos) != 1:
        raise ConfigError("--start-utc applies to one video; name the others by their start time")
    label = videos[0].name if len(videos) == 1 else f"{len(videos)} videos"
    with progress_display(label, transient=True) as progress:
        results = estimate_videos(
            list(videos), out, workers=workers, scheduler=scheduler, progress=progress, model=model,
            moving_model=moving_model, crowns=crowns,
            detector=detector, detector_backend=detector_backend, backend=model_backend, cfg=cfg, start_utc=start_utc,
            annotate=not no_video, station=[str(p) for p in station] if station else None, lst_offset_h=lst_offset,
            calibration=calibration, overwrite=overwrite)
    for result in results:
        s = result.segments
        ok = s["n_trees"] > 0
        reasons = s.loc[~ok, "reason"].replace("", NO_REASON).value_counts()
        # "N segments, M with an estimate": a fixed form that scripts read (not pluralised)
        console.print(f"{result.video.name}: {len(s)} segments, {int(ok.sum())} with an estimate"
                      + (f", wind {s.loc[ok, 'wind_kmh'].mean():.1f} km/h mean" if ok.any() else "")
                      + "".join(f" ({reason}: {n})" for reason, n in reasons.items())
                      + _station_line(result.metrics) + f"; {result.out / 'segments.csv'}")


def _example(station: list[Path] | None) -> tuple[list[Path], list[Path]]:
    """The shipped example (a simulated phase2 scene and its station file) of a clone."""
    import windcam

    folder = Path(windcam.__file__).resolve().parents[2] / "examples" / "phase2"
    videos = sorted(folder.glob("*.mp4"))
    if not videos:
        raise ConfigError(f"no VIDEO given and the shipped example {folder} is not here (it comes with a clone of "
                          "the repository); name a video")
    console.print(f"no VIDEO given: the shipped example {videos[0].name} with its station file")
    return videos, station or sorted(folder.glob("en_climate_hourly_*.csv"))


def _station_line(metrics: dict | None) -> str:
    if not metrics:
        return ""
    mae = metrics["regression"]["mae_kmh"]
    lo, hi = mae["ci95_low"], mae["ci95_high"]
    interval = f" (95 % {lo:.1f}-{hi:.1f})" if lo is not None and hi is not None and lo != hi else ""
    return f"; vs station MAE {mae['value']:.1f} km/h{interval} over {metrics['segments']} segments"
