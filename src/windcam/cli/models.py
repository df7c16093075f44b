"""``windcam models``, ``train``, ``grid``, ``evaluate``, ``predict``, ``export``: the CNN stages."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from windcam.cli._common import LstOffsetOption, StationOption, console, print_table, progress_display
from windcam.errors import ConfigError


def models() -> None:
    """List the registered models with their parameter counts."""
    from rich.table import Table

    from windcam.models import create_model, list_models, model_entry, parameter_count

    table = Table("name", "task", "in_channels", "parameters", "what")
    for name in list_models():
        e = model_entry(name)
        for task in e.tasks:
            table.add_row(name, task, str(e.in_channels), f"{parameter_count(create_model(name, task=task)):,}",
                          e.summary)
    print_table(table)


def train(
    config: Annotated[Path, typer.Argument(help="Training YAML (dataset, model, task, Table 4.4 settings).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Run folder (checkpoints, history, curves).")],
    resume: Annotated[bool, typer.Option("--resume", help="Continue the run in --out from last.safetensors.")] = False,
    device: Annotated[Optional[str], typer.Option("--device", help="auto | cpu | cuda (overrides the YAML).")] = None,
) -> None:
    """Train a model (SPEC §3): best and last checkpoints, history.csv, training_curves.png."""
    from windcam.config import load_config
    from windcam.train import TrainConfig
    from windcam.train import train as run_train

    cfg = load_config(config, TrainConfig)
    if device is not None:
        if device not in ("auto", "cpu", "cuda"):
            raise ConfigError(f"--device must be auto, cpu or cuda, got {device!r}")
        cfg = cfg.model_copy(update={"device": device})
    with progress_display("epochs") as progress:
        result = run_train(cfg, out, base_dir=config.parent, resume=resume, progress=progress)
    h = result.best_row
    best = f"best epoch {result.best_epoch}" if result.best_epoch else "best: the init model (no epoch beat it)"
    console.print(f"{result.epochs} epochs{' (stopped early)' if result.stopped_early else ''}; {best}: val loss "
                  f"{h['val_loss']:.4f}, val MAE {h['val_mae_kmh']:.2f} km/h; in {out}")


def grid(
    config: Annotated[Path, typer.Argument(help="Grid YAML: train: {...} and pairs: [[lr, batch], ...].")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder: one run per pair, grid.md and grid.csv.")],
) -> None:
    """Grid search over (lr, batch) (Table A.3), ranked by validation MAE."""
    from windcam.config import load_config
    from windcam.train import GridConfig, run_grid

    cfg = load_config(config, GridConfig)
    with progress_display("grid") as progress:
        table = run_grid(cfg, out, base_dir=config.parent, progress=progress)
    console.print(table.to_string(index=False))


def evaluate(
    checkpoint: Annotated[Path, typer.Argument(help="A .safetensors checkpoint (or its exported .onnx).")],
    dataset: Annotated[Path, typer.Argument(help="A built dataset folder.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for metrics.json, figures, report.html.")],
    split: Annotated[str, typer.Option("--split", help="train | val | test.")] = "test",
    backend: Annotated[str, typer.Option("--backend", help="torch | onnx.")] = "torch",
    sim: Annotated[Optional[Path], typer.Option("--sim", help="The simulator folder the dataset came from: "
                                                               "adds the label-noise floor of these clips.")] = None,
    n_boot: Annotated[int, typer.Option("--n-boot", min=100, help="Bootstrap resamples.")] = 2000,
) -> None:
    """Score a checkpoint on a split (SPEC §4): metrics with day-block 95 % intervals."""
    from windcam.evaluate.run import evaluate as run_evaluate

    if split not in ("train", "val", "test"):
        raise ConfigError(f"--split must be train, val or test, got {split!r}")
    with progress_display("clips", transient=True) as progress:
        result = run_evaluate(checkpoint, dataset, out, split=split, backend=backend, n_boot=n_boot, sim=sim,
                              progress=progress)
    m = result["metrics"]
    keys = (["accuracy", "random_baseline_accuracy", "macro_f1"] if result["task"] == "classification"
            else ["mae_kmh", "baseline_mae_kmh", "rmse_kmh", "r2"])
    for k in keys:
        v = m[k]
        console.print(f"{k:>26}: {v['value']:.4g}  (95 % {v['ci95_low']:.4g} – {v['ci95_high']:.4g})")
    if "floor" in result:
        console.print(f"{'label-noise floor MAE':>26}: {result['floor']['mae_kmh']:.4g} km/h")
    console.print(f"report: {out / 'report.html'}")


def predict(
    checkpoint: Annotated[Path, typer.Argument(help="A .safetensors checkpoint (or its exported .onnx).")],
    video: Annotated[Path, typer.Argument(help="A video of one tree from a fixed camera.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for predictions.csv / .png.")],
    start_utc: Annotated[Optional[str], typer.Option("--start-utc", help="Video start, ISO-8601 UTC "
                                                                          "(default: from its name).")] = None,
    station: StationOption = None,
    lst_offset: LstOffsetOption = None,
    backend: Annotated[str, typer.Option("--backend", help="torch | onnx.")] = "torch",
    crop: Annotated[Optional[str], typer.Option("--crop", help="x1,y1,x2,y2 crop in this video "
                                                                "(default: the checkpoint's).")] = None,
) -> None:
    """Per-clip wind on a single-tree video: CSV and a plot of the series."""
    from windcam.predict import predict_video

    box = None
    if crop is not None:
        parts = crop.split(",")
        if len(parts) != 4:
            raise ConfigError(f"--crop {crop!r}: expected x1,y1,x2,y2")
        from windcam.detect.boxes import int_xyxy

        box = int_xyxy([int(p) for p in parts])
    with progress_display("clips", transient=True) as progress:
        result = predict_video(checkpoint, video, out, start_utc=start_utc,
                               station=[str(s) for s in station] if station else None, lst_offset_h=lst_offset,
                               backend=backend, crop=box, progress=progress)
    w = result.table["wind_kmh"]
    console.print(f"{len(w)} clips: wind {w.mean():.1f} km/h mean ({w.min():.1f} – {w.max():.1f}); "
                  f"{out / 'predictions.csv'}")
    if result.metrics:
        r = result.metrics["regression"]["mae_kmh"]
        console.print(f"MAE vs station {r['value']:.2f} km/h (95 % {r['ci95_low']:.2f} – {r['ci95_high']:.2f})")


def export(
    checkpoint: Annotated[Path, typer.Argument(help="A .safetensors checkpoint.")],
    onnx: Annotated[bool, typer.Option("--onnx", help="Write an ONNX model (the only format so far).")] = False,
    out: Annotated[Optional[Path], typer.Option("--out", "-o", help="Output path (default: beside it, .onnx).")] = None,
) -> None:
    """Export a checkpoint for ONNX Runtime (outputs equal PyTorch's within 1e-4)."""
    from windcam.models.backend import export_onnx

    if not onnx:
        raise ConfigError("say which format: --onnx")
    path = export_onnx(checkpoint, out)
    console.print(f"wrote {path}")
