"""``windcam predict``: per-clip wind from one fixed camera on one tree.

Clips follow the checkpoint's :class:`~windcam.clips.ClipSpec` (crop, stride, frames, size);
each becomes a model input through :func:`windcam.models.inputs.input_tensor` (the flow
channel computed live for the motion-CNN). Output: ``predictions.csv`` (``t_mid_utc,
t_mid_s, wind_kmh`` and, for a classifier, ``class_id, p0..p7``; with a station, its label
``station_wind_kmh``), ``predictions.png`` and, with a station, ``metrics.json``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy.special import softmax

from windcam.clips import ClipSpec, class_ids
from windcam.clips.stream import iter_clips
from windcam.errors import VideoError
from windcam.features.transform import crop_box
from windcam.io import write_json_atomic, write_text_atomic
from windcam.models.backend import open_backend
from windcam.models.inputs import Norm, input_tensor
from windcam.progress import Progress, ProgressUpdate
from windcam.timeutil import iso_utc_array
from windcam.video.names import start_or_none
from windcam.video.reader import probe

logger = logging.getLogger(__name__)

__all__ = ["PredictResult", "predict_video"]


@dataclass(frozen=True)
class PredictResult:
    out: Path
    table: pd.DataFrame
    metrics: dict[str, Any] | None


def _box(header: dict[str, Any], path: Path, crop: tuple[int, int, int, int] | None) -> tuple[int, int, int, int]:
    info = probe(path)
    spec = ClipSpec(**header["clip"])
    try:
        return crop_box(info.width, info.height, crop_xyxy=crop or spec.crop_xyxy, size=spec.crop_size)
    except ValueError as exc:
        raise VideoError(f"{path}: {exc}; give a crop box x1,y1,x2,y2 for this video (crop)",
                         settings=("crop",)) from None


def _outputs_to_table(raw: np.ndarray, header: dict[str, Any]) -> pd.DataFrame:
    from windcam.models.inputs import bin_centres_kmh

    if header["task"] == "classification":
        prob = softmax(raw, axis=1)
        cls = prob.argmax(axis=1)
        table = pd.DataFrame({"wind_kmh": bin_centres_kmh(tuple(header["bins_kmh"]))[cls], "class_id": cls})
        for k in range(prob.shape[1]):
            table[f"p{k}"] = prob[:, k].round(6)
        return table
    from windcam.models.backend import wind_kmh

    return pd.DataFrame({"wind_kmh": wind_kmh(raw).round(4), "clipped": np.asarray(raw).reshape(-1) < 0})


def predict_video(checkpoint: str | Path, video: str | Path, out: str | Path, *, start_utc: str | None = None,
                  station: list[str] | None = None, lst_offset_h: float | None = None, backend: str = "torch",
                  crop: tuple[int, int, int, int] | None = None, batch: int = 16, threads: int | None = None,
                  progress: Progress | None = None) -> PredictResult:
    """Predict the wind of every clip of ``video``; write CSV, PNG (and metrics with a station)."""
    video, out = Path(video), Path(out)
    model = open_backend(checkpoint, backend=backend, threads=threads)
    h = model.header
    spec = ClipSpec(**h["clip"])
    norm = Norm.from_dict(h["norm"])
    box = _box(h, video, crop)
    start = start_or_none(video, start_utc)
    rows: list[float] = []
    inputs: list[np.ndarray] = []
    raw: list[np.ndarray] = []
    duration = probe(video).duration_s
    total = spec.count(duration) if math.isfinite(duration) else None

    def flush() -> None:
        if inputs:
            raw.append(np.asarray(model(np.stack(inputs))))
            inputs.clear()

    first_pts = None  # times count from the first frame, whatever the stream's clock starts at
    for clip in iter_clips(video, spec, box):
        if first_pts is None:
            first_pts = clip.start_s - clip.index * spec.stride_s
        inputs.append(input_tensor(clip.stack(), norm))
        rows.append(clip.start_s - first_pts + spec.t_mid_offset_s)
        if len(inputs) >= batch:
            flush()
        if progress is not None:
            progress(ProgressUpdate("overall", len(rows), total))
    flush()
    if not rows:
        raise VideoError(f"{video} is shorter than one {spec.clip_s} s clip")
    table = _outputs_to_table(np.concatenate(raw), h)
    table.insert(0, "t_mid_s", np.round(rows, 4))
    table.insert(0, "t_mid_utc", "" if start is None else
                 iso_utc_array(start + pd.to_timedelta(np.asarray(rows), unit="s")))
    metrics = None
    if station:
        table, metrics = _with_station(table, h, station, start, lst_offset_h)
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "predictions.csv", table.to_csv(index=False, lineterminator="\n"))
    _plot(table, out / "predictions.png", title=f"{video.name} — {h['model']} ({h['task']})")
    if metrics is not None:
        write_json_atomic(out / "metrics.json", metrics)
    return PredictResult(out, table, metrics)


def _with_station(table: pd.DataFrame, h: dict[str, Any], station: list[str], start: pd.Timestamp | None,
                  lst_offset_h: float | None) -> tuple[pd.DataFrame, dict[str, Any]]:
    from windcam.evaluate.station import score_against_station

    bins = tuple(h["bins_kmh"])
    score = score_against_station(start, table["t_mid_s"].to_numpy(), table["wind_kmh"].to_numpy(), station,
                                  lst_offset_h=lst_offset_h, bins_kmh=bins)
    label, ok = score.label_kmh, score.ok
    table = table.assign(station_wind_kmh=np.round(label, 3))
    metrics: dict[str, Any] = {"clips": int(ok.sum()), "resampling": score.resampling, "regression": score.regression}
    metrics["regression"]["baseline_note"] = "baseline = the video's own station mean (not a training mean)"
    if h["task"] == "classification":
        metrics["accuracy"] = float((table["class_id"].to_numpy()[ok] == class_ids(label[ok], bins)).mean())
    return table, metrics


def _plot(table: pd.DataFrame, path: Path, *, title: str) -> None:
    from windcam.io import pyplot

    plt = pyplot()

    from windcam.io import save_figure_atomic

    fig, ax = plt.subplots(figsize=(9, 3.4), constrained_layout=True)
    ax.plot(table["t_mid_s"], table["wind_kmh"], ".-", ms=3, lw=0.8, label="predicted")
    if "station_wind_kmh" in table:
        ax.plot(table["t_mid_s"], table["station_wind_kmh"], "-", lw=1.5, color="k", label="station")
    ax.set(xlabel="time from video start, s", ylabel="wind, km/h", title=title)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend()
    save_figure_atomic(fig, path)
