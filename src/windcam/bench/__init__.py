"""``windcam bench``: the seed's whole study (Chapter 5) reproduced by one command.

:func:`run_bench` runs the stages of :data:`windcam.bench.stages.STAGES` (each cached by
the hash of the config it reads and of its upstream stages, see
:mod:`windcam.bench.runner`) and writes ``results.md`` and ``report.html``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

from windcam.bench.config import SIZES, BenchConfig, load_bench_config
from windcam.bench.runner import StageRun, run_stages

__all__ = ["SIZES", "BenchConfig", "load_bench_config", "run_bench"]


def run_bench(cfg: BenchConfig, out: str | Path, *, size: str = "custom", stages: Iterable[str] | None = None,
              rerun: Iterable[str] = (), on_stage: Callable[[str, str], None] | None = None) -> list[StageRun]:
    """Run the benchmark into ``out``; ``stages`` limits it to those stages and what they need;
    ``rerun`` runs those stages and everything downstream again even when cached."""
    from windcam.bench.runner import plan
    from windcam.bench.stages import STAGES, BenchContext
    from windcam.config import dump_config
    from windcam.io import check_out_folder, write_text_atomic

    rerun = list(rerun)
    plan(STAGES, stages)  # unknown stage names fail before anything is written
    plan(STAGES, rerun)
    out = check_out_folder(out, what="bench")
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "bench.yaml", dump_config(cfg))
    return run_stages(STAGES, BenchContext(cfg, out, size), out, cfg.model_dump(mode="json"),
                      wanted=stages, rerun=rerun, on_stage=on_stage)
