"""``windcam calibrate``: fit a site calibration from earlier ``estimate`` runs and the
station, and score it on the days it did not see.

The readings are the per-tree readings each segment fused (``segments.json``, trees with
``used``), labelled by the station at the segment's middle. The first ``fit_days``
recording days (chronological; default: the first half) fit the map; on the remaining days
each segment is fused again from its calibrated trees (the run's fusion) and both fusions
are scored against the station, with whole days resampled for the intervals.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from windcam.calibrate.map import Calibration, fit_calibration, read_json
from windcam.errors import CalibrationError

logger = logging.getLogger(__name__)

__all__ = ["CalibrationRun", "calibrate_runs", "read_runs"]


@dataclass(frozen=True)
class CalibrationRun:
    """The fitted map and its scores: ``held_out`` (MAE before / after with intervals and
    their paired difference; empty without held-out days)."""

    calibration: Calibration
    trees: pd.DataFrame
    held_out: dict[str, Any]


def _load(folder: Path) -> dict[str, Any]:
    path = folder / "segments.json"
    doc = read_json(path, missing=f"{folder} is not a windcam estimate folder (no segments.json)",
                    unreadable=f"{path} cannot be read")
    if doc.get("calibration"):
        raise CalibrationError(f"{folder} was estimated with a calibration ({doc['calibration'].get('path')}); "
                               "a calibration is fitted to uncalibrated readings: estimate again without one")
    if not doc.get("model_id"):
        raise CalibrationError(f"{folder} does not record its motion model's identity (an estimate of an older "
                               "windcam): estimate again")
    return doc


def read_runs(folders: list[str | Path]) -> pd.DataFrame:
    """One row per tree fused in a segment of the ``estimate`` runs in ``folders``: run,
    segment, t_mid_utc, day, wind_kmh, confidence, fusion, model_id."""
    rows = []
    for folder in map(Path, folders):
        doc = _load(folder)
        twin = bool(doc.get("moving_model"))
        for seg in doc["segments"]:
            if not seg.get("t_start_utc"):
                raise CalibrationError(f"{folder}: its segments have no UTC times; estimate with the video's start "
                                       "time (start_utc, or a dated file name) to pair them with the station")
            t_mid = pd.Timestamp(seg["t_start_utc"]) + pd.Timedelta(seconds=float(doc["clip_s"]) / 2)
            for tree in seg.get("trees", []):
                if not tree.get("used") or (twin and tree.get("camera") == "moving"):
                    continue  # not fused, or read by the moving-camera twin (another model)
                rows.append({"run": str(folder), "segment": int(seg["segment"]), "t_mid_utc": t_mid,
                             "wind_kmh": tree["wind_kmh"], "confidence": tree["confidence"],
                             "fusion": doc["fusion"], "model_id": doc["model_id"], "model": doc["model"]})
    trees = pd.DataFrame(rows)
    if trees.empty:
        raise CalibrationError(f"no fused tree reading in {', '.join(map(str, folders))}")
    models = trees.drop_duplicates("model_id")
    if len(models) > 1:
        raise CalibrationError("the runs read their trees with different motion models ("
                               + ", ".join(f"{r.model} in {r.run}" for r in models.itertuples())
                               + "); calibrate one model's runs at a time")
    t = pd.DatetimeIndex(trees["t_mid_utc"]).tz_convert("UTC")
    return trees.assign(t_mid_utc=t, day=t.strftime("%Y-%m-%d"))


def _label(trees: pd.DataFrame, station: list[str], lst_offset_h: float | None) -> pd.DataFrame:
    from windcam.weather.readers import read_station_files

    series = read_station_files(station, lst_offset_h=lst_offset_h)
    t = pd.DatetimeIndex(trees["t_mid_utc"]).tz_localize(None).to_numpy().astype("datetime64[ns]")
    trees = trees.assign(station_kmh=series.at(t))
    if not np.isfinite(trees["station_kmh"]).any():
        raise CalibrationError(f"the station files ({', '.join(map(str, station))}) do not cover any segment of "
                               f"the runs ({trees['day'].min()} to {trees['day'].max()})")
    return trees[np.isfinite(trees["station_kmh"])]


def _fused(trees: pd.DataFrame, column: str) -> pd.DataFrame:
    from windcam.estimate.fusion import fuse

    out = []
    for (run, segment), g in trees.groupby(["run", "segment"], sort=False):
        errors = g["expected_error_kmh"].to_numpy() if "expected_error_kmh" in g else None
        f = fuse(g[column].to_numpy(), g["confidence"].to_numpy(), method=g["fusion"].iloc[0], error_kmh=errors)
        out.append({"run": run, "segment": segment, "day": g["day"].iloc[0], "wind_kmh": f.wind_kmh,
                    "station_kmh": g["station_kmh"].iloc[0]})
    return pd.DataFrame(out)


def _scores(trees: pd.DataFrame, *, n_boot: int) -> dict[str, Any]:
    """MAE of the fused segments before and after, with day-block intervals, and the paired
    difference after − before."""
    from windcam.evaluate.metrics import block_groups, bootstrap, paired_difference

    before, after = _fused(trees, "wind_kmh"), _fused(trees, "calibrated_kmh")
    err_b = np.abs(before["wind_kmh"] - before["station_kmh"]).to_numpy()
    err_a = np.abs(after["wind_kmh"] - after["station_kmh"]).to_numpy()
    groups, how = block_groups(before["day"].to_numpy())
    ci = bootstrap(np.column_stack([err_b, err_a, np.ones_like(err_b)]), groups,
                   {"before": lambda s: s[0] / s[2], "after": lambda s: s[1] / s[2]}, n_boot=n_boot)
    return {"segments": len(before), "days": int(before["day"].nunique()), "resampling": how,
            "mae_before_kmh": ci["before"].to_dict(), "mae_after_kmh": ci["after"].to_dict(),
            "mae_after_minus_before_kmh": paired_difference(err_a, err_b, groups, n_boot=n_boot)}


def calibrate_runs(folders: list[str | Path], station: list[str], *, fit_days: int | None = None,
                   lst_offset_h: float | None = None, n_boot: int = 2000, kind: str = "isotonic") -> CalibrationRun:
    """Fit the calibration (``kind``: :data:`windcam.calibrate.map.KINDS`) on the first
    ``fit_days`` recording days of the runs (default: half of them, at least one) and score
    it on the rest."""
    trees = _label(read_runs(folders), station, lst_offset_h)
    days = sorted(trees["day"].unique())
    n_fit = (len(days) // 2 or 1) if fit_days is None else fit_days
    if not 1 <= n_fit <= len(days):
        raise CalibrationError(f"fit_days {n_fit}: the runs hold {len(days)} recording days with a station wind "
                               f"({days[0]} to {days[-1]}); fit on 1 to {len(days)} of them")
    fit = trees["day"].isin(days[:n_fit])
    info = {"model": str(trees["model"].iloc[0]), "fit_days": days[:n_fit], "held_out_days": days[n_fit:],
            "fit_readings": int(fit.sum()), "runs": sorted(trees["run"].unique().tolist())}
    cal = fit_calibration(trees.loc[fit, "wind_kmh"].to_numpy(), trees.loc[fit, "station_kmh"].to_numpy(),
                          model_id=str(trees["model_id"].iloc[0]), info=info, kind=kind)
    trees = trees.assign(calibrated_kmh=cal(trees["wind_kmh"].to_numpy()), fit=fit.to_numpy())
    held = _scores(trees[~fit], n_boot=n_boot) if (~fit).any() else {}
    if not held:
        logger.warning("every recording day fitted the calibration: nothing is left to score it on")
    cal = Calibration(cal.reading_kmh, cal.station_kmh, cal.model_id, {**info, "held_out": held}, kind=cal.kind)
    return CalibrationRun(cal, trees, held)
