"""``windcam dataset``: labelled clip datasets from videos and station records."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.markup import escape

from windcam.cli._common import console, err_console, progress_display

app = typer.Typer(help="Labelled clip datasets from videos and station records.", no_args_is_help=True)


@app.command("build")
def dataset_build(
    config: Annotated[Path, typer.Argument(help="Dataset YAML (videos, station, parameters).")],
    out: Annotated[Optional[Path], typer.Option("--out", "-o",
                                                help="Output folder (default: ./<config name>_dataset).")] = None,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1,
                                                   help="Local Dask workers, one video each (at most one per video and "
                                                        "per core).")] = None,
    scheduler: Annotated[Optional[str], typer.Option("--scheduler", help="Running Dask scheduler address.")] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Finish an interrupted build in --out.")] = False,
    strict: Annotated[bool, typer.Option("--strict", help="Stop at the first bad video.")] = False,
) -> None:
    """Cut videos into labelled, filtered, chronologically split clips (SPEC §2)."""
    from windcam.config import load_config
    from windcam.dataset import DatasetConfig, build_dataset

    cfg = load_config(config, DatasetConfig)
    out = out or Path.cwd() / f"{config.stem}_dataset"
    with progress_display("videos") as progress:
        summary = build_dataset(cfg, out, base_dir=config.parent, cfg_text=config.read_text(encoding="utf-8"),
                                workers=workers, scheduler=scheduler, resume=resume, strict=strict,
                                progress=progress)
    for e in summary.errors:
        err_console.print(f"[yellow]skipped:[/yellow] {escape(e)}", highlight=False, soft_wrap=True)
    for w in summary.warnings:
        err_console.print(f"[yellow]warning:[/yellow] {escape(w)}", highlight=False, soft_wrap=True)
    if not summary.rebuilt:
        console.print(f"{out} already holds this dataset (same config and inputs); nothing rebuilt")
    splits = ", ".join(f"{k} {v}" for k, v in summary.per_split.items())
    drops = ", ".join(f"{k} {v}" for k, v in summary.drops.items())
    console.print(f"{summary.kept} clips kept of {summary.windows} ({splits}); dropped: {drops or 'none'}")
    if summary.wall_s:
        console.print(f"{summary.frames / summary.wall_s:.0f} frames/s; dataset in {out} (see build.log)")


@app.command("flow")
def dataset_flow(
    dataset: Annotated[Path, typer.Argument(help="A built dataset folder.")],
    norm: Annotated[Optional[str], typer.Option("--norm", help="fixed (keeps the amount of motion) | minmax; "
                                                               "default: the flow channel's own (FlowParams).")
                    ] = None,
    cap_px: Annotated[Optional[float], typer.Option("--cap-px", help="Flow magnitude mapped to 1 (norm fixed), "
                                                                     "px/step; default: FlowParams'.")] = None,
    max_step_px: Annotated[float | None, typer.Option(
        "--max-step-px", help="Leave out of a pixel's mean the pairs in which it moves farther, px/step "
                              "(content sweeping past a moving camera's crown); default: keep all.")] = None,
) -> None:
    """Store the optical-flow channel of every clip (flow/; the motion-CNN's 21st channel)."""
    from windcam.config import validate_config
    from windcam.dataset.flow import add_flow
    from windcam.features.flow import FlowParams

    given = {"norm": norm, "cap_px": cap_px, "max_step_px": max_step_px}
    params = validate_config(FlowParams, {k: v for k, v in given.items() if v is not None}, source="the command line")
    with progress_display("flow") as progress:
        info = add_flow(dataset, params, progress=progress)
    console.print(f"flow channel of {info['clips']} clips in {dataset / 'flow'} (train mean {info['mean']:.4f}, "
                  f"std {info['std']:.4f})")
