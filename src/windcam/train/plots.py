"""Training curves: loss, and accuracy or MAE, per epoch (one PNG, two panels)."""

from __future__ import annotations

import math
from pathlib import Path

__all__ = ["plot_history"]


def plot_history(history: list[dict[str, float]], path: str | Path, *, task: str) -> Path:
    """Write the training curves of ``history`` (rows of ``history.csv``) to ``path``."""
    from windcam.io import pyplot

    plt = pyplot()

    from windcam.io import save_figure_atomic

    epochs = [h["epoch"] for h in history]
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.4), constrained_layout=True)
    a.plot(epochs, [h["train_loss"] for h in history], "o-", ms=3, label="train")
    a.plot(epochs, [h["val_loss"] for h in history], "o-", ms=3, label="validation")
    a.set(xlabel="epoch", ylabel="loss", title="loss")
    a.legend()
    if task == "classification" and not all(math.isnan(h["val_accuracy"]) for h in history):
        b.plot(epochs, [100 * h["val_accuracy"] for h in history], "o-", ms=3, color="C2")
        b.set(xlabel="epoch", ylabel="validation accuracy, %", title="accuracy")
    else:
        b.plot(epochs, [h["val_mae_kmh"] for h in history], "o-", ms=3, color="C2")
        b.set(xlabel="epoch", ylabel="validation MAE, km/h", title="MAE")
    for ax in (a, b):
        ax.grid(alpha=0.3)
    save_figure_atomic(fig, path)
    return Path(path)
