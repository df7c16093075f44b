"""Phase-2 evaluation on simulated campaigns (Tables 5.3–5.5): every tracked tree of every
segment read by several motion models at once, then per-tree, central-crown and fused
scores against the station, with day-bootstrap intervals.

Each video goes through the estimate's own path (:func:`windcam.estimate.pipeline.iter_estimates`:
a still camera's crown map, or SORT per segment, as ``cfg`` says); every model reads the
same crowns with c_min 0, so every tree and its
confidence is kept; fusions, the c_min sweep and the central-crown baseline are computed
afterwards with :func:`windcam.estimate.fusion.fuse`. Labels: the simulated station at
each segment's middle (as ``windcam estimate --station``) and the simulator's true wind at
the trees.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from windcam.clips.labels import BINS_KMH
from windcam.estimate.config import EstimateConfig
from windcam.estimate.fusion import fuse, fused_trees
from windcam.estimate.pipeline import iter_estimates, open_crowns
from windcam.estimate.run import MotionModel, SegmentEstimate, open_motion_model
from windcam.estimate.segments import Segment
from windcam.evaluate.metrics import block_groups, bootstrap, regression_report
from windcam.video.names import start_time_for
from windcam.video.reader import probe

logger = logging.getLogger(__name__)

__all__ = ["KEYS", "MotionModel", "ablation", "camera_ratio", "central_table", "coverage", "kept_trees",
           "open_motion_model", "paired_ratio", "resampling_groups", "run_campaign", "score", "segment_table", "sweep"]

#: Columns that identify one segment.
KEYS = ["campaign", "video", "segment"]


def _truth(sim: Path, stem: str) -> pd.Series:
    t = pd.read_csv(sim / "truth" / f"{stem}.csv.gz", usecols=["t_ns", "tree_id", "wind_kmh", "visible_frac"])
    t = t[t["visible_frac"] > 0.5]
    return t.assign(t_s=t["t_ns"] / 1e9).groupby("t_s")["wind_kmh"].mean()


def _tree_rows(base: dict, seg: Segment, per_model: dict[str, SegmentEstimate]) -> list[dict]:
    first = next(iter(per_model.values()))
    if not first.trees:
        return [{**base, "track_id": -1, "reason": first.reason}]
    w, h = seg.frame_wh
    rows = []
    for k, tree in enumerate(first.trees):
        x1, y1, x2, y2 = tree.window_xyxy
        centre = np.hypot((x1 + x2) / 2 - w / 2, (y1 + y2) / 2 - h / 2) / np.hypot(w / 2, h / 2)
        rows.append({**base, "track_id": tree.track_id, "confidence": tree.confidence, "camera": tree.camera,
                     "occluded": tree.occluded, "occluder_share": tree.occluder_share, "small": tree.small,
                     "centre_dist": round(float(centre), 4), "x1": x1, "y1": y1, "x2": x2, "y2": y2,
                     **{f"{key}_kmh": est.trees[k].wind_kmh for key, est in per_model.items()},
                     **{f"{key}_err_kmh": est.trees[k].expected_error_kmh for key, est in per_model.items()},
                     "reason": ""})
    return rows


def run_campaign(sim: str | Path, name: str, models: dict[str, MotionModel], detector: Any, cfg: EstimateConfig,
                 *, days: Iterable[str] | None = None, moving: dict[str, MotionModel] | None = None,
                 on_segment: Callable[[Segment, SegmentEstimate], None] | None = None) -> pd.DataFrame:
    """One row per (video, segment, tracked tree) of a simulated campaign: confidence, each
    model's km/h (column ``<key>_kmh``), the window's distance from the frame centre (share
    of the half-diagonal), the station and true wind; one row with ``track_id`` −1 and the
    reason for a segment without a tracked tree. ``days`` (``YYYY-MM-DD``) limits the videos;
    ``moving`` gives a model (same key) the twin that reads its moving-camera trees;
    ``on_segment`` sees each segment with the first model's estimate."""
    from windcam.weather.readers import read_station_files

    sim = Path(sim)
    keep = set(days) if days is not None else None
    spec = next(iter(models.values())).spec
    for key, twin in (moving or {}).items():
        models[key].check_twin(twin)
    rows = []
    videos = sorted((sim / "videos").glob("*.mp4"))
    for n, video in enumerate(videos, 1):
        start = start_time_for(video)
        day = str(start.date())
        if keep is not None and day not in keep:
            continue
        truth = _truth(sim, video.stem)
        info = probe(video)
        crowns = open_crowns(video, spec, detector, cfg, frame_wh=(info.width, info.height))
        for seg, per_model in iter_estimates(video, detector, models, cfg, crowns=crowns, moving=moving):
            t_true = truth.loc[seg.offset_s: seg.offset_s + spec.clip_s]
            base = {"campaign": name, "video": video.stem, "day": day, "segment": seg.index,
                    "t_mid_utc": start + pd.Timedelta(seconds=seg.offset_s + spec.clip_s / 2),
                    "true_kmh": float(t_true.mean()) if len(t_true) else np.nan}
            rows += _tree_rows(base, seg, per_model)
            if on_segment is not None:
                on_segment(seg, next(iter(per_model.values())))
        logger.info("%s: %d/%d videos", name, n, len(videos))
    trees = pd.DataFrame(rows)
    if trees.empty:
        return trees
    series = read_station_files(sorted((sim / "station").glob("en_climate_hourly_*.csv")))
    t = pd.DatetimeIndex(trees["t_mid_utc"]).tz_localize(None).to_numpy().astype("datetime64[ns]")
    return trees.assign(station_kmh=series.at(t))


def kept_trees(trees: pd.DataFrame, c_min: float) -> pd.DataFrame:
    """The rows each segment's fusion reads (:func:`~windcam.estimate.fusion.fused_trees`)."""
    trees = trees[trees["track_id"] >= 0]
    conf = trees["confidence"].to_numpy()
    # occluded, or too small to read: left out as the estimate leaves them out
    left_out = np.zeros(len(trees), bool)
    for column in ("occluded", "small"):
        if column in trees:
            left_out |= trees[column].fillna(False).astype(bool).to_numpy()
    keep = np.zeros(len(trees), bool)
    for idx in trees.groupby(KEYS, sort=False).indices.values():
        keep[idx] = fused_trees(conf[idx], left_out[idx], c_min=c_min)
    return trees[keep]


def segment_table(trees: pd.DataFrame, column: str, *, method: str, c_min: float,
                  interval_q: float | None = None) -> pd.DataFrame:
    """Fused estimate per segment (NaN where no tree reaches c_min) with its labels; the
    ``expected`` fusion (and ``auto`` where every reading has one) weighs each reading by its
    expected error (column ``<key>_err_kmh`` beside ``<key>_kmh``), with ``interval_q`` its
    calibrated interval."""
    out = []
    errors = column[: -len("_kmh")] + "_err_kmh"
    for key, g in trees.groupby(KEYS, sort=False):
        g = kept_trees(g, c_min)
        e = g[errors].to_numpy() if errors in g else None
        f = (fuse(g[column].to_numpy(), g["confidence"].to_numpy(), method=method, error_kmh=e,
                  interval_q=interval_q) if len(g) else None)
        out.append({**dict(zip(KEYS, key, strict=True)), "wind_kmh": f.wind_kmh if f else np.nan,
                    "lo_kmh": f.lo_kmh if f else np.nan, "hi_kmh": f.hi_kmh if f else np.nan,
                    "n_trees": f.n_trees if f else 0})
    labels = trees.drop_duplicates(KEYS)[KEYS + ["day", "station_kmh", "true_kmh"]]
    return pd.DataFrame(out).merge(labels, on=KEYS)


def central_table(trees: pd.DataFrame, column: str, *, c_min: float) -> pd.DataFrame:
    """The single-tree baseline: per segment, the kept crown nearest the frame centre."""
    g = kept_trees(trees, c_min)
    pick = g.loc[g.groupby(KEYS)["centre_dist"].idxmin()]
    return pick.assign(wind_kmh=pick[column])


def resampling_groups(days: np.ndarray) -> np.ndarray:
    """Bootstrap groups of rows in recording order: whole days when there are at least 8,
    else blocks of consecutive rows (:func:`windcam.evaluate.metrics.block_groups`)."""
    return block_groups(np.asarray(days))[0]


def score(pred: np.ndarray, label: np.ndarray, days: np.ndarray, *, n_boot: int = 2000) -> dict:
    """:func:`~windcam.evaluate.metrics.regression_report` over the finite pairs, days as groups."""
    ok = np.isfinite(pred) & np.isfinite(label)
    groups = resampling_groups(days[ok])
    return regression_report(label[ok], pred[ok], groups, train_mean_kmh=float(np.mean(label[ok])),
                             bins_kmh=BINS_KMH, n_boot=n_boot)


def paired_ratio(trees: pd.DataFrame, seg: pd.DataFrame, column: str, label: str, *, c_min: float,
                 n_boot: int = 2000) -> dict:
    """Fused MAE ÷ per-tree MAE over the same segments, bootstrapped over days (paired)."""
    kept = kept_trees(trees, c_min)
    per = kept.assign(ae=(kept[column] - kept[label]).abs()).groupby(KEYS).agg(n=("ae", "size"), ae=("ae", "sum"))
    both = seg.merge(per.reset_index(), on=KEYS)
    both = both[np.isfinite(both["wind_kmh"]) & np.isfinite(both[label])]
    if both.empty:  # no segment read (e.g. every crown of a short drive occluded)
        return {"value": None, "ci95_low": None, "ci95_high": None}
    values = np.column_stack([both["n"], both["ae"], (both["wind_kmh"] - both[label]).abs(), np.ones(len(both))])
    groups = resampling_groups(both["day"].to_numpy())
    return bootstrap(values, groups, {"ratio": lambda s: (s[2] / s[3]) / (s[1] / s[0])},
                     n_boot=n_boot)["ratio"].to_dict()


def camera_ratio(reference: pd.DataFrame, other: pd.DataFrame, label: str, *, n_boot: int = 2000) -> dict:
    """One camera's fused MAE over another's on the same recording segments, bootstrapped
    over days (paired): e.g. the vehicle's over the fixed camera's, which share days, times
    and station.

    Parameters
    ----------
    reference, other : DataFrame
        :func:`segment_table` of each campaign; segments are paired by ``video`` and
        ``segment`` (the simulator names a session's video by its UTC start).
    label : str
        ``station_kmh`` or ``true_kmh``.
    n_boot : int, optional
        Bootstrap resamples. Default 2000.

    Returns
    -------
    dict
        ``value``, ``ci95_low``, ``ci95_high``; None each where no segment is read by both.
    """
    on = ["video", "segment"]
    both = reference.merge(other, on=on, suffixes=("_ref", "_other"))
    both = both[np.isfinite(both["wind_kmh_ref"]) & np.isfinite(both["wind_kmh_other"])
                & np.isfinite(both[f"{label}_ref"]) & np.isfinite(both[f"{label}_other"])]
    if both.empty:
        return {"value": None, "ci95_low": None, "ci95_high": None}
    values = np.column_stack([(both["wind_kmh_ref"] - both[f"{label}_ref"]).abs(),
                              (both["wind_kmh_other"] - both[f"{label}_other"]).abs()])
    groups = resampling_groups(both["day_ref"].to_numpy())
    return bootstrap(values, groups, {"ratio": lambda s: s[1] / s[0]}, n_boot=n_boot)["ratio"].to_dict()


#: (title, kind, column, fusion): kind ``tree`` scores every kept tree, ``central`` the crown
#: nearest the centre, ``segment`` the fused segment.
Row = tuple[str, str, str, str]


def _row_values(trees: pd.DataFrame, label: str, kind: str, column: str, method: str,
                c_min: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if kind == "tree":
        t = kept_trees(trees, c_min)
        return t[column].to_numpy(), t[label].to_numpy(), t["day"].to_numpy()
    t = central_table(trees, column, c_min=c_min) if kind == "central" else \
        segment_table(trees, column, method=method, c_min=c_min)
    return t["wind_kmh"].to_numpy(), t[label].to_numpy(), t["day"].to_numpy()


def ablation(trees: pd.DataFrame, label: str, rows: list[Row], *, c_min: float, n_boot: int = 2000) -> list[dict]:
    """Table 5.4 rows for one campaign, scored against ``label`` (``station_kmh`` or ``true_kmh``)."""
    out = []
    for title, kind, column, method in rows:
        pred, y, days = _row_values(trees, label, kind, column, method, c_min)
        ok = np.isfinite(pred) & np.isfinite(y)
        if not ok.any():
            out.append({"row": title, "n": 0})
            continue
        r = score(pred, y, days, n_boot=n_boot)
        out.append({"row": title, "n": int(ok.sum()), "bias_kmh": float(np.mean(pred[ok] - y[ok])),
                    **{k: r[k] for k in ("mae_kmh", "rmse_kmh", "r2", "pearson_r", "bin_accuracy", "mape_pct",
                                         "mae_0_10_kmh", "mae_10_20_kmh", "mae_20_35_kmh", "mae_over_35_kmh")},
                    "regime_counts": r["regime_counts"]})
    return out


def sweep(trees: pd.DataFrame, label: str, column: str, values: Iterable[float], *, n_boot: int = 2000) -> list[dict]:
    """c_min sweep: weighted-fusion MAE and the share of segments with an estimate."""
    out = []
    for c in values:
        seg = segment_table(trees, column, method="weighted", c_min=c)
        ok = np.isfinite(seg["wind_kmh"]) & np.isfinite(seg[label])
        mae = score(seg["wind_kmh"].to_numpy(), seg[label].to_numpy(), seg["day"].to_numpy(),
                    n_boot=n_boot)["mae_kmh"] if ok.any() else None
        out.append({"c_min": float(c), "coverage": float(ok.mean()) if len(ok) else 0.0,
                    "mean_trees": float(seg.loc[ok, "n_trees"].mean()) if ok.any() else 0.0, "mae_kmh": mae})
    return out


def coverage(seg: pd.DataFrame, label: str) -> dict:
    """How often the label falls inside the fused segment's interval (trees' spread);
    ``seg`` from :func:`segment_table`."""
    ok = np.isfinite(seg["lo_kmh"]) & np.isfinite(seg[label])
    inside = (seg[label] >= seg["lo_kmh"]) & (seg[label] <= seg["hi_kmh"])
    return {"share_inside": float(inside[ok].mean()) if ok.any() else float("nan"), "segments": int(ok.sum()),
            "median_half_width_kmh": float(((seg["hi_kmh"] - seg["lo_kmh"]) / 2)[ok].median()) if ok.any()
            else float("nan")}
