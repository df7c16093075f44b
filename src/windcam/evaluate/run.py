"""``windcam evaluate``: a checkpoint on one split of a dataset → metrics.json, PNGs, report.html."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
from scipy.special import softmax

from windcam.clips import bin_names, class_ids, n_classes
from windcam.evaluate.metrics import block_groups, classification_report, regression_report
from windcam.io import write_json_atomic, write_text_atomic
from windcam.models.backend import open_backend, wind_kmh
from windcam.models.checkpoint import check_compatible
from windcam.models.inputs import Norm
from windcam.progress import Progress, ProgressUpdate
from windcam.train.data import ClipDataset, dataset_clip_spec

logger = logging.getLogger(__name__)

__all__ = ["evaluate", "predict_split"]


def predict_split(backend: Any, ds: ClipDataset, *, batch: int = 32, progress: Progress | None = None) -> np.ndarray:
    """Raw model outputs over every clip of ``ds`` (in order)."""
    outs = []
    for a in range(0, len(ds), batch):
        x = np.stack([ds[i][0] for i in range(a, min(a + batch, len(ds)))])
        outs.append(np.asarray(backend(x)))
        if progress is not None:
            progress(ProgressUpdate("overall", min(a + batch, len(ds)), len(ds)))
    return np.concatenate(outs)


def _train_summary(root: Path, bins: tuple[float, ...], split: str) -> tuple[np.ndarray, float, str]:
    """Class frequencies and mean wind the baselines use, and the split they come from: the
    training split, or the evaluated ``split`` itself when the dataset has no training clips
    (a dataset built only to score a model on, e.g. ``split: [0, 0, 1]``)."""
    from windcam.dataset.layout import read_clips_metadata

    meta = read_clips_metadata(root)
    source = "train"
    train = meta[meta["split"] == "train"]["wind_kmh"].to_numpy(float)
    if train.size == 0:
        source = split
        train = meta[meta["split"] == split]["wind_kmh"].to_numpy(float)
        logger.warning("%s has no training clips: the baselines use the %s split's own class frequencies and mean "
                       "wind (an optimistic reference)", root, split)
    ids = class_ids(train, bins)
    return np.bincount(ids, minlength=n_classes(bins)) / ids.size, float(train.mean()), source


def evaluate(checkpoint: str | Path, dataset: str | Path, out: str | Path, *, split: str = "test",
             backend: str = "torch", n_boot: int = 2000, seed: int = 0, batch: int = 32, threads: int | None = None,
             sim: str | Path | None = None, progress: Progress | None = None) -> dict[str, Any]:
    """Score ``checkpoint`` on ``split`` of ``dataset``; write metrics.json, predictions.csv,
    figures and report.html to ``out``; return the metrics dict.

    With ``sim`` (the simulator folder the dataset was built from), the label-noise floor
    of the same clips is added (:func:`windcam.evaluate.floor.clip_floor`), and for a
    regressor its MAE against the true local wind."""
    from windcam.evaluate.plots import plot_confusion, plot_scatter
    from windcam.evaluate.report import render_report

    root, out = Path(dataset), Path(out)
    model = open_backend(checkpoint, backend=backend, threads=threads)
    h = model.header
    bins = tuple(h["bins_kmh"])
    norm = Norm.from_dict(h["norm"])
    ds = ClipDataset(root, split, norm, task=h["task"], bins_kmh=bins)
    check_compatible(h, in_channels=ds.shape[0], clip=dataset_clip_spec(root).model_dump(mode="json"),
                     where=f"dataset {root}")
    raw = predict_split(model, ds, batch=batch, progress=progress)
    groups, how = block_groups(ds.meta["day"].to_numpy() if "day" in ds.meta else np.zeros(len(ds)))
    freq, train_mean, baselines_from = _train_summary(root, bins, split)
    pred = ds.meta[["filename", "t_mid_utc", "wind_kmh", "day"]].copy()
    out.mkdir(parents=True, exist_ok=True)
    names = bin_names(bins)
    if h["task"] == "classification":
        cls = raw.argmax(axis=1)
        metrics = classification_report(ds.class_id, cls, groups, n_classes=n_classes(bins), train_freq=freq,
                                         n_boot=n_boot, seed=seed)
        pred["class_id"], pred["pred_class_id"] = ds.class_id, cls
        prob = softmax(raw, axis=1)
        for k in range(raw.shape[1]):
            pred[f"p{k}"] = prob[:, k].round(6)
        figures = [plot_confusion(np.asarray(metrics["confusion_counts"]),
                                  np.asarray(metrics["confusion_normalised"]), names, out / "confusion.png")]
    else:
        n_clipped = int((raw < 0).sum())
        raw = wind_kmh(raw)  # what windcam estimate and predict report: never below 0
        metrics = regression_report(ds.wind_kmh, raw, groups, train_mean_kmh=train_mean, bins_kmh=bins,
                                    n_boot=n_boot, seed=seed) | {"clipped_below_zero": n_clipped}
        pred["pred_wind_kmh"] = raw.round(4)
        figures = [plot_scatter(ds.wind_kmh, raw, out / "scatter.png", title=f"{h['model']} on {split}")]
    result = {"checkpoint": str(checkpoint), "model": h["model"], "task": h["task"], "dataset": str(root),
              "split": split, "backend": backend, "resampling": how, "n_boot": n_boot, "seed": seed,
              "baselines_from": baselines_from, "metrics": metrics}
    if sim is not None:
        result.update(_floor(ds, sim, h, raw))
    write_json_atomic(out / "metrics.json", result)
    write_text_atomic(out / "predictions.csv", pred.to_csv(index=False, lineterminator="\n"))
    write_text_atomic(out / "report.html", render_report(result, figures, names))
    return result


def _floor(ds: ClipDataset, sim: str | Path, header: dict[str, Any], raw: np.ndarray) -> dict[str, Any]:
    from windcam.clips import ClipSpec
    from windcam.evaluate.floor import clip_floor, true_wind_for_clips

    true = true_wind_for_clips(ds.meta, sim, ClipSpec(**header["clip"]))
    extra: dict[str, Any] = {"floor": clip_floor(ds.meta, true)}
    if header["task"] == "regression":
        ok = np.isfinite(true)
        extra["mae_vs_true_local_wind_kmh"] = float(np.mean(np.abs(raw[ok] - true[ok])))
    return extra
