"""``windcam detector frames | import | train | eval | export | run``: tree-crown detection."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Optional

import typer

from windcam.cli._common import config_help, console, pair, progress_display
from windcam.errors import ConfigError

app = typer.Typer(help="Tree-crown detectors: annotate, train, evaluate, export, run.", no_args_is_help=True)

_WEIGHTS = "Detector: 'default' (shipped YOLOv8n), 'vegetation' (no weights), a .pt or an .onnx file."


def _detect_help(name: str) -> str:
    from windcam.detect.config import DetectConfig

    return config_help(DetectConfig, name)


def _detect_config(config: Path | None, **overrides: object):  # -> DetectConfig
    from windcam.config import load_config, validate_config
    from windcam.detect import DetectConfig

    cfg = load_config(config, DetectConfig) if config else DetectConfig()
    update = {k: v for k, v in overrides.items() if v is not None}
    return validate_config(DetectConfig, {**cfg.model_dump(), **update}, source="the command line") if update else cfg


@app.command()
def frames(
    videos: Annotated[list[Path], typer.Argument(help="Videos to sample.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for the JPEGs and their JSON sidecars.")],
    every: Annotated[Optional[float], typer.Option("--every", help="Seconds between frames (default 5).")] = None,
    fps: Annotated[Optional[float], typer.Option("--fps", help="Frames per second instead of --every.")] = None,
    max_frames: Annotated[Optional[int], typer.Option("--max", help="At most this many, spread over all "
                                                                     "videos.")] = None,
    size: Annotated[Optional[str], typer.Option("--size", help="WIDTHxHEIGHT, bicubic (default: as "
                                                                "recorded).")] = None,
    start_utc: Annotated[Optional[str], typer.Option("--start-utc", help="Start of the (single) video, "
                                                                          "ISO-8601 UTC (default: its name).")] = None,
) -> None:
    """Frames for annotation (CVAT), named by their UTC time."""
    from windcam.detect.video import sample_frames
    from windcam.video.names import start_time_for

    if every is not None and fps is not None:
        raise ConfigError("give --every or --fps, not both")
    for flag, value in (("--every", every), ("--fps", fps)):
        if value is not None and not value > 0:  # NaN too
            raise ConfigError(f"{flag} must be positive, got {value:g}")
    if max_frames is not None and max_frames < 1:
        raise ConfigError(f"--max must be at least 1 frame, got {max_frames}")
    every_s = 1.0 / fps if fps is not None else every if every is not None else 5.0
    if start_utc is not None and len(videos) != 1:
        raise ConfigError("--start-utc applies to one video; name the others by their start time")
    starts = [start_time_for(v, explicit={v.name: start_utc} if start_utc else None) for v in videos]
    wh = None
    if size:
        w, h = pair(size.replace("x", ","), "--size", int)
        wh = (int(w), int(h))
    with progress_display("frames", transient=True) as progress:
        written = sample_frames(videos, out, starts_utc=starts, every_s=every_s, max_frames=max_frames, size=wh,
                                progress=progress)
    console.print(f"{len(written)} frames in {out}")


@app.command("import")
def import_(
    annotations: Annotated[Path, typer.Argument(help="CVAT export in YOLO format (zip or folder).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="New dataset folder.")],
    images: Annotated[Optional[Path], typer.Option("--images", help="Folder with the frames, when the "
                                                                     "export holds no images.")] = None,
) -> None:
    """CVAT export → Ultralytics dataset, 85/15 train/val by video and day."""
    from windcam.detect.cvat import import_cvat

    data = import_cvat(annotations, out, images_dir=images)
    counts = {p.name: len(list(p.iterdir())) for p in (out / "images").iterdir()}
    console.print(f"{data}: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))


def _overrides(values: list[str] | None) -> dict[str, object]:
    import yaml

    out: dict[str, object] = {}
    for item in values or []:
        if "=" not in item:
            raise ConfigError(f"override {item!r}: expected KEY=VALUE (an Ultralytics training argument)")
        key, value = item.split("=", 1)
        out[key.strip()] = yaml.safe_load(value)
    return out


@app.command()
def train(
    data: Annotated[Path, typer.Argument(help="Dataset data.yaml (detector import, or sim --export-yolo).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Run folder (weights/best.pt, results.csv).")],
    model: Annotated[str, typer.Option("--model", help="yolov8n.yaml (from scratch), a .pt to fine-tune, or "
                                                        "'default'.")] = "yolov8n.yaml",
    epochs: Annotated[Optional[int], typer.Option("--epochs", help="Epochs (seed: 100).")] = None,
    imgsz: Annotated[Optional[int], typer.Option("--imgsz", help="Training size, px (seed: 640).")] = None,
    batch: Annotated[Optional[int], typer.Option("--batch", help="Batch (seed: 16).")] = None,
    threads: Annotated[int, typer.Option("--threads", help="CPU threads.")] = 2,
    device: Annotated[str, typer.Option("--device", help="cpu | 0 (first GPU).")] = "cpu",
    overrides: Annotated[Optional[list[str]], typer.Argument(help="More Ultralytics arguments, KEY=VALUE.")] = None,
) -> None:
    """Train YOLOv8 with the seed's recipe (§4.3.3), offline."""
    from windcam.detect import resolve_weights
    from windcam.detect.train import train_detector

    start = str(resolve_weights("default", "yolo")[1]) if model == "default" else model
    extra = _overrides(overrides)
    extra.update({k: v for k, v in {"epochs": epochs, "imgsz": imgsz, "batch": batch}.items() if v is not None})
    best = train_detector(data, out, model=start, threads=threads, device=device, **extra)
    console.print(f"best weights: {best}")


@app.command("eval")
def eval_(
    weights: Annotated[str, typer.Argument(help=_WEIGHTS)],
    data: Annotated[Path, typer.Argument(help="Dataset data.yaml.")],
    split: Annotated[str, typer.Option("--split", help="val | test | train.")] = "val",
    imgsz: Annotated[Optional[int], typer.Option("--imgsz", help="Input size, px (default: the model's "
                                                                 "training size).")] = None,
    backend: Annotated[str, typer.Option("--backend", help="auto | yolo | onnx.")] = "auto",
    config: Annotated[Optional[Path], typer.Option("--config", "-c", help="DetectConfig YAML.")] = None,
    out: Annotated[Optional[Path], typer.Option("--out", "-o", help="Also write the JSON here.")] = None,
) -> None:
    """mAP@50, mAP@50-95, precision, recall as JSON (windcam's evaluator, every backend alike)."""
    from windcam.detect.evaluate import evaluate_detector
    from windcam.io import write_json_atomic

    cfg = _detect_config(config, imgsz=imgsz)
    with progress_display("frames", transient=True) as progress:
        metrics = evaluate_detector(weights, data, split=split, backend=backend, cfg=cfg,  # type: ignore[arg-type]
                                    progress=progress)
    text = json.dumps(metrics, indent=2)
    print(text)
    if out is not None:
        write_json_atomic(out, metrics)


@app.command()
def export(
    weights: Annotated[str, typer.Argument(help="A YOLOv8 .pt (or 'default').")],
    onnx: Annotated[bool, typer.Option("--onnx", help="Write ONNX (dynamic batch and size).")] = False,
    imgsz: Annotated[Optional[int], typer.Option("--imgsz", help="Size the graph is traced at, px (default: the "
                                                                 "training size).")] = None,
    out: Annotated[Optional[Path], typer.Option("--out", "-o", help="Output .onnx (default: beside it; for the "
                                                                    "shipped model: here).")] = None,
) -> None:
    """Export a detector for ONNX Runtime."""
    from windcam.detect import export_detector

    if not onnx:
        raise ConfigError("choose a format: --onnx")
    console.print(str(export_detector(weights, imgsz=imgsz, out=out)))


@app.command()
def run(
    weights: Annotated[str, typer.Argument(help=_WEIGHTS)],
    video: Annotated[Path, typer.Argument(help="A video.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder: detections.txt (MOT), annotated.mp4.")],
    backend: Annotated[str, typer.Option("--backend", help="auto | yolo | onnx.")] = "auto",
    every: Annotated[int, typer.Option("--every", help="Detect on every N-th frame.")] = 1,
    imgsz: Annotated[Optional[int], typer.Option("--imgsz", help="Input size, px (default: the model's "
                                                                 "training size).")] = None,
    conf: Annotated[Optional[float], typer.Option("--conf", help=_detect_help("conf_threshold"))] = None,
    config: Annotated[Optional[Path], typer.Option("--config", "-c", help="DetectConfig YAML.")] = None,
    no_video: Annotated[bool, typer.Option("--no-video", help="Skip annotated.mp4.")] = False,
) -> None:
    """Detect crowns in a video: MOT-format detections and an annotated MP4 (Fig. 5.7)."""
    from windcam.detect import open_detector
    from windcam.detect.video import detect_video

    if every < 1:
        raise ConfigError(f"--every must be ≥ 1, got {every}")
    cfg = _detect_config(config, imgsz=imgsz, conf_threshold=conf)
    detector = open_detector(weights, backend=backend, cfg=cfg)  # type: ignore[arg-type]
    with progress_display("frames", transient=True) as progress:
        result = detect_video(detector, video, out, every=every, annotate=not no_video, batch=cfg.batch,
                              progress=progress)
    console.print(f"{result.frames} frames, {result.boxes} boxes, crowns in {result.frames_with_detections} "
                  f"frames; {result.detections_txt}" + (f", {result.annotated_mp4}" if result.annotated_mp4 else ""))
