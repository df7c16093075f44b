"""Evaluation figures: confusion matrices (Fig. 5.4) and predicted vs true (Fig. 5.6)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_confusion", "plot_scatter"]


def plot_confusion(counts: np.ndarray, normalised: np.ndarray, names: list[str], path: str | Path) -> Path:
    """Two panels: row-normalised (recall per true class) and counts."""
    from windcam.io import pyplot, save_figure_atomic

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), constrained_layout=True)
    for ax, mat, title, fmt in ((axes[0], normalised, "normalised by true class", "{:.2f}"),
                                (axes[1], counts, "counts", "{:d}")):
        im = ax.imshow(mat, cmap="Blues", vmin=0)
        fig.colorbar(im, ax=ax, shrink=0.8)
        ax.set(xticks=range(len(names)), yticks=range(len(names)), xlabel="predicted class, km/h",
               ylabel="true class, km/h", title=title)
        ax.set_xticklabels(names, rotation=45, ha="right")
        ax.set_yticklabels(names)
        top = float(np.max(mat)) if np.size(mat) else 1.0
        for i in range(mat.shape[0]):
            for j in range(mat.shape[1]):
                v = mat[i, j]
                ax.text(j, i, fmt.format(int(v) if fmt == "{:d}" else float(v)), ha="center", va="center",
                        fontsize=7, color="white" if v > 0.6 * top else "black")
    return save_figure_atomic(fig, path)


def plot_scatter(y_true: np.ndarray, y_pred: np.ndarray, path: str | Path, *, title: str = "") -> Path:
    """Predicted vs true wind with the diagonal, km/h."""
    from windcam.io import pyplot, save_figure_atomic

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 6.0), constrained_layout=True)
    n = len(np.asarray(y_true))
    ax.scatter(y_true, y_pred, s=36 if n < 100 else 14, alpha=0.9 if n < 100 else 0.55, color="tab:blue",
               edgecolors="white", linewidths=0.5, zorder=3)
    top = float(max(np.max(y_true, initial=1), np.max(y_pred, initial=1))) * 1.05
    ax.plot([0, top], [0, top], "k--", lw=1, label="y = x")
    bottom = min(-0.03 * top, float(np.min(y_pred, initial=0)))
    ax.set(xlim=(-0.03 * top, top), ylim=(bottom, top), xlabel="label (station) wind, km/h",
           ylabel="predicted wind, km/h", title=title)
    ax.legend(loc="upper left")
    ax.grid(alpha=0.3)
    return save_figure_atomic(fig, path)
