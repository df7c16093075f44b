"""The reader apart from the labels (issue #43): every per-tree reading against that tree's
own true local wind, with the estimate's own crowns, on simulated fixed-camera campaigns.

    windcam sim -c benchmarks/estimate/phase2_fixed.yaml --out SIM
    python benchmarks/estimate/reader.py SIM [NAME=SIM2 …] --out OUT [--model default]

Each video goes through the estimate's own path (a still camera's crown map, the shipped
detector, c_min 0 so every crown is kept; :func:`windcam.bench.phase2.run_campaign`). Each
crown read is matched to the simulator's crown boxes of its segment (Hungarian on IoU,
at least ``--min-iou``), and compared with that tree's own mean local wind over the same
2.7 s. Reported: per-tree MAE and bias, by species, crown height (px), true wind and
campaign (a capture condition per campaign: ``clean=SIM1 crf40=SIM2``); the share of the
per-tree error variance that is a constant offset per tree and session; and beside it the
fused estimate (weighted, c_min 0.4) against the station, with the floor (the trees' own
mean wind against the station: the label noise no reader can beat).

Writes ``reader_trees.csv`` (one row per matched reading), ``reader_rows.csv`` (every
reading, matched or not), ``reader.json`` and ``reader.md`` into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import linear_sum_assignment

from windcam.bench.phase2 import KEYS, kept_trees, run_campaign, segment_table
from windcam.estimate.config import EstimateConfig
from windcam.estimate.fusion import conformal_q, segment_error_kmh
from windcam.estimate.pipeline import open_estimate_detector
from windcam.estimate.run import open_motion_model

logger = logging.getLogger("reader")

HEIGHT_BINS_PX = (0, 32, 48, 64, 96, 128, 1e9)
WIND_BINS_KMH = (0, 10, 20, 35, 50, 1e9)


def _iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """IoU of boxes a (n, 4) with boxes b (m, 4): (n, m)."""
    x1 = np.maximum(a[:, None, 0], b[None, :, 0])
    y1 = np.maximum(a[:, None, 1], b[None, :, 1])
    x2 = np.minimum(a[:, None, 2], b[None, :, 2])
    y2 = np.minimum(a[:, None, 3], b[None, :, 3])
    inter = np.clip(x2 - x1, 0, None) * np.clip(y2 - y1, 0, None)
    area = lambda z: (z[:, 2] - z[:, 0]) * (z[:, 3] - z[:, 1])  # noqa: E731
    return inter / (area(a)[:, None] + area(b)[None, :] - inter)


def segment_truth(truth: pd.DataFrame, start_s: float, clip_s: float) -> pd.DataFrame:
    """Each tree at least half in view over a segment: its median box, mean true wind and species."""
    t_s = truth["t_ns"] / 1e9
    rows = truth[(t_s >= start_s) & (t_s < start_s + clip_s) & (truth["visible_frac"] >= 0.5)]
    return rows.groupby("tree_id").agg(x1=("x1", "median"), y1=("y1", "median"), x2=("x2", "median"),
                                       y2=("y2", "median"), tree_kmh=("wind_kmh", "mean"),
                                       species=("species", "first")).reset_index()


def capture_condition(look: dict) -> str:
    """A session's capture condition, from its look in ``scene.json``: the simulator's default
    camera, or the cheap camera's worst trait (a JPEG-coded stream, a small sensor, heavy
    compression, interlacing, a low frame rate)."""
    c = look.get("capture")
    if not c:
        return "default camera"
    if c.get("jpeg_quality"):
        return "cheap: MJPEG"
    if c.get("scale", 1.0) < 0.5:
        return "cheap: small sensor"
    if look.get("crf", 0) >= 34:
        return "cheap: CRF ≥ 34"
    if c.get("interlace"):
        return "cheap: interlaced"
    if look.get("fps", 30) <= 10:
        return "cheap: ≤ 10 fps"
    return "cheap: other"


def capture_conditions(sim: Path) -> dict[str, str]:
    """Video stem → :func:`capture_condition` of each session of a campaign."""
    doc = json.loads((sim / "scene.json").read_text())
    return {Path(s["video"]).stem: capture_condition(s["look"]) for s in doc["sessions"]}


def match_trees(readings: pd.DataFrame, truth: pd.DataFrame, *, min_iou: float) -> pd.DataFrame:
    """Each reading of one segment with the truth tree it shows (Hungarian on IoU of its crop
    window and the tree's box; unmatched readings are left out)."""
    if readings.empty or truth.empty:
        return readings.iloc[:0].assign(tree_id=[], tree_kmh=[], species=[], height_px=[])
    iou = _iou(readings[["x1", "y1", "x2", "y2"]].to_numpy(float), truth[["x1", "y1", "x2", "y2"]].to_numpy(float))
    r, c = linear_sum_assignment(-iou)
    keep = iou[r, c] >= min_iou
    r, c = r[keep], c[keep]
    t = truth.iloc[c].reset_index(drop=True)
    return readings.iloc[r].reset_index(drop=True).assign(
        tree_id=t["tree_id"].to_numpy(), tree_kmh=t["tree_kmh"].to_numpy(), species=t["species"].to_numpy(),
        height_px=(t["y2"] - t["y1"]).to_numpy())


def match_readings(read: pd.DataFrame, sim: Path, *, clip_s: float, min_iou: float) -> pd.DataFrame:
    """Every reading (one row per segment and crown read) with the simulator's tree it shows
    and that tree's own wind (:func:`match_trees`, segment by segment); unmatched ones left out."""
    matched = []
    for video, g in read.groupby("video"):
        truth = pd.read_csv(sim / "truth" / f"{video}.csv.gz")
        if "species" not in truth:
            truth["species"] = ""
        for segment, s in g.groupby("segment"):
            matched.append(match_trees(s, segment_truth(truth, segment * clip_s, clip_s), min_iou=min_iou))
    return pd.concat(matched, ignore_index=True) if matched else read.iloc[:0]


def read_campaign(sim: Path, name: str, model, detector, cfg: EstimateConfig, *,
                  min_iou: float) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Every crown of every segment read by ``model`` (key ``reader``), matched to its tree's truth."""
    rows = run_campaign(sim, name, {"reader": model}, detector, cfg)
    trees = match_readings(rows[rows["track_id"] >= 0], sim, clip_s=model.spec.clip_s, min_iou=min_iou)
    capture = capture_conditions(sim)
    return trees.assign(capture=trees["video"].map(capture)), rows.assign(capture=rows["video"].map(capture))


def _stats(err: pd.Series) -> dict:
    return {"n": int(len(err)), "mae_kmh": round(float(err.abs().mean()), 2) if len(err) else None,
            "bias_kmh": round(float(err.mean()), 2) if len(err) else None}


def _fused(rows: pd.DataFrame, *, c_min: float, method: str = "weighted", interval_q: float | None = None) -> dict:
    """The fused estimate (``method``, ``c_min``) against the station, the floor (the trees'
    own mean wind against the station over the same segments) and the share of segments
    whose interval contains the station."""
    fused = segment_table(rows, "reader_kmh", method=method, c_min=c_min, interval_q=interval_q)
    ok = fused["wind_kmh"].notna() & fused["station_kmh"].notna()
    f = fused[ok]
    f_mae = float((f["wind_kmh"] - f["station_kmh"]).abs().mean())
    floor = float((f["true_kmh"] - f["station_kmh"]).abs().mean())
    has = f["lo_kmh"].notna()
    inside = (f["lo_kmh"] <= f["station_kmh"]) & (f["station_kmh"] <= f["hi_kmh"])
    return {"method": method, "segments": int(ok.sum()), "of": int(len(fused)), "mae_vs_station_kmh": round(f_mae, 2),
            "floor_kmh": round(floor, 2), "over_floor": round(f_mae / floor, 2) if floor else None,
            "interval_coverage": round(float(inside[has].mean()), 3) if has.any() else None,
            "interval_segments": int(has.sum())}


def calibration_scores(rows: pd.DataFrame, *, c_min: float) -> np.ndarray:
    """Each fused segment's |fused − station| / σ_seg (:func:`windcam.estimate.fusion.segment_error_kmh`),
    fused as the estimate fuses by default."""
    kept = kept_trees(rows, c_min)
    fused = segment_table(rows, "reader_kmh", method=EstimateConfig().fusion, c_min=c_min)
    sigma = kept.groupby(KEYS)["reader_err_kmh"].apply(lambda e: segment_error_kmh(e.to_numpy()))
    fused = fused.merge(sigma.rename("sigma").reset_index(), on=KEYS)
    return ((fused["wind_kmh"] - fused["station_kmh"]).abs() / fused["sigma"]).to_numpy()


def calm_sessions(rows: pd.DataFrame, *, c_min: float, calm_kmh: float = 10.0) -> dict:
    """Per capture condition, the sessions whose true wind is below ``calm_kmh``: how many, and
    the highest of their median fused readings (the calm target: below 12 km/h)."""
    fused = segment_table(rows, "reader_kmh", method="weighted", c_min=c_min)
    fused = fused.merge(rows.drop_duplicates(KEYS)[KEYS + ["capture"]], on=KEYS)
    session = fused.groupby(["campaign", "video"]).agg(true_kmh=("true_kmh", "mean"), read_kmh=("wind_kmh", "median"),
                                                       capture=("capture", "first"))
    calm = session[session["true_kmh"] < calm_kmh]
    return {k: {"sessions": int(len(g)), "highest_median_kmh": round(float(g["read_kmh"].max()), 2)}
            for k, g in calm.groupby("capture")}


def summarise(trees: pd.DataFrame, rows: pd.DataFrame, *, c_min: float, interval_q: float | None = None) -> dict:
    """Per-tree error against each tree's own wind, by group; fused against the station; the floor."""
    err = trees["reader_kmh"] - trees["tree_kmh"]
    out = {"per_tree": _stats(err), "per_tree_vs_station": _stats(trees["reader_kmh"] - trees["station_kmh"]),
           "tree_vs_station": _stats(trees["tree_kmh"] - trees["station_kmh"])}
    out["by_species"] = {k: _stats(e) for k, e in err.groupby(trees["species"])}
    out["by_height_px"] = {str(k): _stats(e) for k, e in err.groupby(pd.cut(trees["height_px"], HEIGHT_BINS_PX),
                                                                      observed=True)}
    out["by_true_wind_kmh"] = {str(k): _stats(e) for k, e in err.groupby(pd.cut(trees["tree_kmh"], WIND_BINS_KMH),
                                                                           observed=True)}
    out["by_campaign"] = {k: _stats(e) for k, e in err.groupby(trees["campaign"])}
    out["by_capture"] = {k: _stats(e) for k, e in err.groupby(trees["capture"])}
    out["calm_by_capture"] = calm_sessions(rows, c_min=c_min)
    # the share of the error's variance that is one offset per tree and session
    offset = err.groupby([trees["campaign"], trees["video"], trees["tree_id"]]).transform("mean")
    total = float(err.var()) if len(err) > 1 else float("nan")
    out["variance_kmh2"] = {"total": round(total, 2), "offset_per_tree_and_session": round(float(offset.var()), 2),
                            "offset_share": round(float(offset.var()) / total, 3) if total else None}
    out["fused"] = _fused(rows, c_min=c_min, interval_q=interval_q)
    out["fused_by_campaign"] = {k: _fused(g, c_min=c_min, interval_q=interval_q) for k, g in rows.groupby("campaign")}
    if "reader_err_kmh" in rows and rows.loc[rows["track_id"] >= 0, "reader_err_kmh"].notna().all():
        out["fused_expected"] = _fused(rows, c_min=c_min, method="expected", interval_q=interval_q)
        out["fused_expected_by_campaign"] = {k: _fused(g, c_min=c_min, method="expected", interval_q=interval_q)
                                             for k, g in rows.groupby("campaign")}
    out["matched_readings"] = int(len(trees))
    out["readings"] = int((rows["track_id"] >= 0).sum())
    return out


def _fused_table(groups: dict) -> str:
    lines = ["| campaign | fusion | segments fused | fused vs station, km/h | floor, km/h | ÷ floor | "
             "interval coverage |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for k, v in groups.items():
        cover = "–" if v["interval_coverage"] is None else format(v["interval_coverage"], ".0%")
        lines.append(f"| {k} | {v['method']} | {v['segments']} of {v['of']} | {v['mae_vs_station_kmh']} | "
                     f"{v['floor_kmh']} | {v['over_floor']} | {cover} |")
    return "\n".join(lines)


def _calm_table(groups: dict) -> str:
    lines = ["| capture condition | calm sessions (true < 10 km/h) | highest median reading, km/h |",
             "| --- | --- | --- |"]
    lines += [f"| {k} | {v['sessions']} | {v['highest_median_kmh']} |" for k, v in groups.items()]
    return "\n".join(lines)


def _table(title: str, groups: dict) -> str:
    lines = [f"| {title} | readings | MAE, km/h | bias, km/h |", "| --- | --- | --- | --- |"]
    lines += [f"| {k} | {v['n']} | {v['mae_kmh']} | {v['bias_kmh']:+} |" for k, v in groups.items() if v["n"]]
    return "\n".join(lines)


def markdown(s: dict) -> str:
    p, f = s["per_tree"], s["fused"]
    head = (f"Per tree against the tree's own wind: MAE **{p['mae_kmh']} km/h**, bias {p['bias_kmh']:+} "
            f"({p['n']} readings of {s['readings']} matched); against the station "
            f"{s['per_tree_vs_station']['mae_kmh']}; the tree's own wind against the station (label noise) "
            f"{s['tree_vs_station']['mae_kmh']}. Offset per tree and session: "
            f"{s['variance_kmh2']['offset_share']:.0%} of the error variance. Fused (weighted, c_min 0.4) against "
            f"the station: **{f['mae_vs_station_kmh']}** km/h over {f['segments']} of {f['of']} segments, against a "
            f"floor of {f['floor_kmh']} ({f['over_floor']}×)"
            + (f"; its interval contains the station in {f['interval_coverage']:.0%} of {f['interval_segments']}."
               if f["interval_coverage"] is not None else "."))
    if "fused_expected" in s:
        e = s["fused_expected"]
        cover = f", its interval containing the station in {e['interval_coverage']:.0%} of {e['interval_segments']}" \
            if e["interval_coverage"] is not None else ""
        head += (f" Fused by expected error: **{e['mae_vs_station_kmh']}** km/h ({e['over_floor']}× the floor)"
                 f"{cover}.")
    return "\n\n".join([head, _table("species", s["by_species"]), _table("crown height, px", s["by_height_px"]),
                        _table("tree's true wind, km/h", s["by_true_wind_kmh"]),
                        _table("campaign", s["by_campaign"]), _table("capture condition", s["by_capture"]),
                        _calm_table(s["calm_by_capture"]), _fused_table(s["fused_by_campaign"]),
                        *([_fused_table(s["fused_expected_by_campaign"])] if "fused_expected_by_campaign" in s else [])]
                       ) + "\n"


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sims", nargs="+", help="simulated fixed-camera campaigns: SIM or NAME=SIM")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--model", default="default")
    ap.add_argument("--detector", default="default")
    ap.add_argument("--min-iou", type=float, default=0.3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--calibrate", type=float, metavar="LEVEL",
                    help="calibrate the reader's interval to this coverage on these campaigns (e.g. 0.9) and "
                         "record it in the model file (a gradient-boosted reader's .safetensors)")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    cfg = EstimateConfig.model_validate({"c_min": 0.0, "threads": args.threads})
    model = open_motion_model(args.model, threads=args.threads)
    detector = open_estimate_detector(args.detector, cfg=cfg)
    all_trees, all_rows = [], []
    for spec in args.sims:
        name, _, path = spec.rpartition("=")
        trees, rows = read_campaign(Path(path), name or Path(path).name, model, detector, cfg, min_iou=args.min_iou)
        all_trees.append(trees)
        all_rows.append(rows)
    trees, rows = pd.concat(all_trees, ignore_index=True), pd.concat(all_rows, ignore_index=True)
    c_min = EstimateConfig().c_min
    q = model.interval_q
    if args.calibrate is not None:
        from windcam.models.gbm import with_interval

        scores = calibration_scores(rows, c_min=c_min)
        q = conformal_q(scores, level=args.calibrate)
        finite = scores[np.isfinite(scores)]
        with_interval(model.path, {"level": args.calibrate, "q": round(q, 4), "segments": int(len(finite)),
                                   "coverage": round(float(np.mean(finite <= q)), 3),
                                   "campaigns": sorted(rows["campaign"].unique().tolist()),
                                   "what": "split-conformal: |fused - station| / segment expected error"})
        logger.info("interval: q %.3f for %.0f %% over %d segments, written to %s", q, 100 * args.calibrate,
                    np.isfinite(scores).sum(), model.path)
    summary = summarise(trees, rows, c_min=c_min, interval_q=q)
    args.out.mkdir(parents=True, exist_ok=True)
    trees.to_csv(args.out / "reader_trees.csv", index=False)
    rows.to_csv(args.out / "reader_rows.csv", index=False)
    (args.out / "reader.json").write_text(json.dumps(summary, indent=1) + "\n")
    (args.out / "reader.md").write_text(markdown(summary))
    print(markdown(summary))
    return summary


if __name__ == "__main__":
    main()
