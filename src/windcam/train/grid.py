"""``windcam grid``: the (lr, batch) grid of Table A.3, ranked by validation MAE."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from windcam.io import write_text_atomic
from windcam.progress import Progress, ProgressUpdate
from windcam.train.config import GridConfig

__all__ = ["run_grid"]


def run_grid(cfg: GridConfig, out: str | Path, *, base_dir: str | Path = ".",
             progress: Progress | None = None) -> pd.DataFrame:
    """Train one run per (lr, batch) pair under ``out/lr{lr}_b{batch}/`` (finished runs are
    reused, interrupted ones resumed); write ``grid.csv`` and ``grid.md``, best first."""
    from windcam.train.loop import train

    out = Path(out)
    rows = []
    for i, (lr, batch) in enumerate(cfg.pairs):
        run_cfg = cfg.train.model_copy(update={"lr": float(lr), "batch_size": int(batch)})
        folder = out / f"lr{lr:g}_b{batch}"
        result = train(run_cfg, folder, base_dir=base_dir, resume=(folder / "last.safetensors").is_file())
        best = result.best_row
        rows.append({"lr": lr, "batch": batch, "best_epoch": result.best_epoch, "epochs": result.epochs,
                     "val_loss": best["val_loss"], "val_mae_kmh": best["val_mae_kmh"],
                     "val_accuracy": best["val_accuracy"], "run": folder.name})
        if progress is not None:
            progress(ProgressUpdate("overall", i + 1, len(cfg.pairs)))
    table = pd.DataFrame(rows).sort_values(["val_mae_kmh", "val_loss"]).reset_index(drop=True)
    table.insert(0, "rank", range(1, len(table) + 1))
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "grid.csv", table.to_csv(index=False, lineterminator="\n"))
    write_text_atomic(out / "grid.md", _markdown(table))
    return table


def _markdown(table: pd.DataFrame) -> str:
    cols = list(table.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in table.itertuples(index=False):
        lines.append("| " + " | ".join(f"{v:.4g}" if isinstance(v, float) else str(v) for v in r) + " |")
    return "\n".join(lines) + "\n"
