"""``windcam bench``: the seed's study reproduced by one command, every stage cached."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated, Optional

import typer

from windcam.cli._common import console


def bench(
    size: Annotated[str, typer.Option("--size", help="tiny (minutes, the test suite's run) | cpu (about an hour "
                                                     "on 2 cores: docs/results.md) | full (the seed's scale, GPU).")
                    ] = "tiny",
    config: Annotated[Optional[Path], typer.Option("--config", "-c", help="bench.yaml: values replacing the "
                                                                          "size's preset.")] = None,
    out: Annotated[Path, typer.Option("--out", "-o", help="Run folder (results.md, report.html, one folder "
                                                          "per stage).")] = Path("runs/bench"),
    device: Annotated[Optional[str], typer.Option("--device", help="cpu | cuda (default: CUDA when present).")
                      ] = None,
    stages: Annotated[Optional[list[str]], typer.Option("--stages", help="Run only these stages (and what they "
                                                                         "need); repeat the option.")] = None,
    rerun: Annotated[Optional[list[str]], typer.Option("--rerun", help="Run these stages and everything "
                                                                       "downstream again even when cached (after "
                                                                       "editing their code); repeat the option.")
                     ] = None,
) -> None:
    """Simulate, build, train, detect, estimate and report (Chapter 5's tables with intervals)."""
    from windcam.bench import load_bench_config, run_bench
    from windcam.errors import ConfigError

    cfg = load_bench_config(size, config)  # type: ignore[arg-type]
    if device is not None:
        if device not in ("cpu", "cuda"):
            raise ConfigError(f"--device must be cpu or cuda, got {device!r}")
        cfg = cfg.model_copy(update={"train": cfg.train.model_copy(update={"device": device})})
    started: dict[str, float] = {}

    def on_stage(name: str, status: str) -> None:
        if status == "start":
            started[name] = time.perf_counter()
            console.print(f"[bold]{name}[/bold] …")
        elif status == "cached":
            console.print(f"[dim]{name}: cached[/dim]")
        else:
            console.print(f"{name}: done in {time.perf_counter() - started[name]:.0f} s")

    runs = run_bench(cfg, out, size=size, stages=stages, rerun=rerun or (), on_stage=on_stage)
    ran = sum(r.status == "ran" for r in runs)
    console.print(f"{ran} stage(s) ran, {len(runs) - ran} cached; report: {out / 'report.html'}"
                  if (out / "report.html").is_file() else f"{ran} stage(s) ran, {len(runs) - ran} cached")
