"""The stages of ``windcam bench`` (issue: the whole study by one command).

simulate → build datasets → train (Phase-1 classifier and regressor, the grid, the motion
models, the thesis-faithful motion model) → fit the flow baseline → fine-tune the detector
→ run the Phase-2 pipeline on the validation and test days → write the report. Every stage
calls the library function that owns its step; nothing here restates one.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import pandas as pd

from windcam.bench.config import BenchConfig
from windcam.bench.runner import Stage
from windcam.io import write_json_atomic, write_text_atomic

logger = logging.getLogger(__name__)

__all__ = ["STAGES", "BenchContext"]


@dataclass(frozen=True)
class BenchContext:
    """What every stage sees: the config and the run folder."""

    cfg: BenchConfig
    out: Path
    size: str = "custom"

    def stage(self, name: str) -> Path:
        return self.out / name


# ------------------------------------------------------------------ 1 simulate
def _sim_phase1(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    from windcam.sim.run import run_sim

    cfg = ctx.cfg.phase1.model_copy(update={"clip": ctx.cfg.phase1_data.clip, "crop_sidecar": True})
    res = run_sim(cfg, folder / "sim", overwrite=True)
    return {"videos": len(res.videos), "floor_hourly_mae_kmh": res.floor["hourly"]["mae_kmh"]}


def _phase2_sim(ctx: BenchContext, speed: float) -> Any:
    p2 = ctx.cfg.phase2
    return p2.sim.model_copy(update={"vehicle_speed_mps": speed, "split": p2.split})


def _sim_phase2(ctx: BenchContext, folder: Path, speed: float) -> dict[str, Any]:
    from windcam.sim.run import run_sim

    res = run_sim(_phase2_sim(ctx, speed), folder / "sim", export_yolo=folder / "yolo",
                  yolo_every_s=ctx.cfg.detector.frame_every_s, overwrite=True)
    return {"videos": len(res.videos), "floor_hourly_mae_kmh": res.floor["hourly"]["mae_kmh"]}


def _sim_fixed(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    return _sim_phase2(ctx, folder, 0.0)


def _sim_vehicle(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    return _sim_phase2(ctx, folder, ctx.cfg.phase2.vehicle_speed_mps)


# ------------------------------------------------------------------ 2 datasets
def _dataset_phase1(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    from windcam.dataset import DatasetConfig
    from windcam.dataset.build import build_dataset

    sim = ctx.stage("sim-phase1") / "sim"
    d = ctx.cfg.phase1_data
    cfg = DatasetConfig(videos=[str(sim / "videos" / "*.mp4")], station=[str(sim / "station" /
                                                                              "en_climate_hourly_*.csv")],
                        clip=d.clip, blur_threshold=d.blur_threshold, split=ctx.cfg.phase1.split, flow=True)
    build_dataset(cfg, folder / "ds", resume=(folder / "ds").exists())
    meta = pd.read_csv(folder / "ds" / "clips_metadata.csv")
    return {"clips": {s: int((meta["split"] == s).sum()) for s in ("train", "val", "test")},
            "days": {s: int(meta.loc[meta["split"] == s, "day"].nunique()) for s in ("train", "val", "test")}}


def _dataset_phase1_seed(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    """The same clips (hard links) with the seed's per-clip min-max flow channel."""
    from windcam.dataset.flow import FLOW_DIR, add_flow
    from windcam.features.flow import FlowParams

    src, dst = ctx.stage("dataset-phase1") / "ds", folder / "ds"
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(src, dst, copy_function=os.link, ignore=shutil.ignore_patterns(FLOW_DIR))
    info = add_flow(dst, FlowParams(norm="minmax"))
    return {"flow_mean": info["mean"], "flow_std": info["std"]}


def _dataset_phase2(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    """Table 4.5: the Phase-2 days split chronologically into detector / validation / test."""
    from windcam.clips.splits import split_days
    from windcam.video.names import start_time_for

    sim = ctx.stage("sim-phase2-fixed") / "sim"
    per_video = int(ctx.cfg.phase2.sim.minutes * 60 // ctx.cfg.phase1_data.clip.clip_s)
    rows = [{"video": v.stem, "day": str(start_time_for(v).date()), "segments": per_video}
            for v in sorted((sim / "videos").glob("*.mp4"))]
    table = pd.DataFrame(rows)
    split = split_days(table["day"], ctx.cfg.phase2.split)
    table["split"] = table["day"].map(split).replace({"train": "detector"})
    write_text_atomic(folder / "days.csv", table.to_csv(index=False, lineterminator="\n"))
    per = table.groupby("split", sort=False).agg(days=("day", "nunique"), segments=("segments", "sum"))
    return {s: {"days": int(r.days), "segments_per_camera": int(r.segments)} for s, r in per.iterrows()}


# ------------------------------------------------------------------ 3–4 training
def _train_cfg(ctx: BenchContext, dataset: Path, model: str, task: str, *, max_epochs: int | None = None) -> Any:
    from windcam.train.config import TrainConfig

    t = ctx.cfg.train
    epochs = max_epochs or (t.max_epochs_motion if model.startswith("motion-cnn") else t.max_epochs_phase1)
    loss = ({"class_weights": t.classifier_class_weights, "ordinal_sigma_bins": t.classifier_ordinal_sigma_bins,
             "augment": t.classifier_augment} if task == "classification" else {})
    return TrainConfig(dataset=str(dataset.resolve()), model=model, task=task, threads=t.threads,
                       device=t.device, epoch_clips=t.epoch_clips, max_epochs=epochs, **loss)


def _train_and_evaluate(ctx: BenchContext, folder: Path, dataset: Path, model: str, task: str) -> dict[str, Any]:
    from windcam.evaluate.run import evaluate
    from windcam.models.backend import export_onnx
    from windcam.train.loop import train

    run = folder / "run"
    result = train(_train_cfg(ctx, dataset, model, task), run, resume=(run / "last.safetensors").is_file())
    best = run / "best.safetensors"
    export_onnx(best)
    metrics = evaluate(best, dataset, folder / "eval", split="test", backend="onnx",
                       n_boot=ctx.cfg.n_boot, threads=ctx.cfg.train.threads,
                       sim=ctx.stage("sim-phase1") / "sim")
    key = "accuracy" if task == "classification" else "mae_kmh"
    return {"best_epoch": result.best_epoch, "epochs": result.epochs, key: metrics["metrics"][key]["value"]}


def _phase1_ds(ctx: BenchContext) -> Path:
    return ctx.stage("dataset-phase1") / "ds"


def _train_classifier(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    return _train_and_evaluate(ctx, folder, _phase1_ds(ctx), "phase1-cnn", "classification")


def _train_regressor(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    return _train_and_evaluate(ctx, folder, _phase1_ds(ctx), "phase1-cnn", "regression")


def _train_motion(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    return _train_and_evaluate(ctx, folder, _phase1_ds(ctx), "motion-cnn", "regression")


def _train_motion_grey(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    return _train_and_evaluate(ctx, folder, _phase1_ds(ctx), "motion-cnn-grey", "regression")


def _train_motion_seed(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    return _train_and_evaluate(ctx, folder, ctx.stage("dataset-phase1-seed") / "ds", "motion-cnn", "regression")


def _grid(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    """Table A.3 on the Phase-1 regressor; each run's validation MAE with a day interval."""
    from windcam.evaluate.run import evaluate
    from windcam.train.config import GridConfig
    from windcam.train.grid import run_grid

    g = ctx.cfg.grid
    base = _train_cfg(ctx, _phase1_ds(ctx), "phase1-cnn", "regression", max_epochs=g.max_epochs)
    table = run_grid(GridConfig(train=base, pairs=g.pairs), folder / "runs")
    rows = []
    for r in table.itertuples():
        m = evaluate(folder / "runs" / r.run / "best.safetensors", _phase1_ds(ctx), folder / "eval" / r.run,
                     split="val", n_boot=ctx.cfg.n_boot, threads=ctx.cfg.train.threads)["metrics"]
        rows.append({"lr": r.lr, "batch": r.batch, "best_epoch": r.best_epoch, "epochs": r.epochs,
                     "val_mae_kmh": m["mae_kmh"]})
    write_json_atomic(folder / "grid.json", rows)
    return {"runs": len(rows)}


# ------------------------------------------------------------------ 7 baselines
def _baseline_flow(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    """The isotonic flow baseline, fitted on the training days, scored on the test clips
    (and on the validation clips, for Table A.3)."""
    from windcam.clips.labels import BINS_KMH
    from windcam.evaluate.baselines import dataset_flow_features, fit_flow_baseline
    from windcam.evaluate.metrics import block_groups, regression_report

    ds = _phase1_ds(ctx)
    train = dataset_flow_features(ds, "train")
    base = fit_flow_baseline(train["flow_mean"].to_numpy(), train["wind_kmh"].to_numpy())
    write_json_atomic(folder / "flow_baseline.json", base.to_dict())
    scored: dict[str, tuple[pd.DataFrame, dict[str, Any]]] = {}
    for split, name in (("test", "metrics.json"), ("val", "metrics_val.json")):
        clips = dataset_flow_features(ds, split)
        if not len(clips):
            continue
        pred = base.predict(clips["flow_mean"].to_numpy())
        groups, how = block_groups(clips["day"].to_numpy())
        metrics = regression_report(clips["wind_kmh"].to_numpy(), pred, groups,
                                    train_mean_kmh=float(train["wind_kmh"].mean()), bins_kmh=BINS_KMH,
                                    n_boot=ctx.cfg.n_boot)
        write_json_atomic(folder / name, {"model": "flow-isotonic", "resampling": how, "metrics": metrics})
        scored[split] = (clips.assign(pred_wind_kmh=pred.round(4)), metrics)
    test, metrics = scored["test"]
    out = test[["filename", "day", "wind_kmh", "flow_mean", "pred_wind_kmh"]]
    write_text_atomic(folder / "predictions.csv", out.to_csv(index=False, lineterminator="\n"))
    return {"mae_kmh": metrics["mae_kmh"]["value"], "knots": int(base.feature_knots.size)}


# ------------------------------------------------------------------ 5 detector
def _detector(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    """Fine-tune on the detector days of both cameras; mAP on the validation days."""
    from windcam.detect import DetectConfig, export_detector, resolve_weights
    from windcam.detect.evaluate import evaluate_detector
    from windcam.detect.train import train_detector

    d = ctx.cfg.detector
    yolos = [ctx.stage(s) / "yolo" for s in ("sim-phase2-fixed", "sim-phase2-vehicle")]
    lines = ["train: [" + ", ".join(str((y / "images" / "train").resolve()) for y in yolos) + "]",
             "val: [" + ", ".join(str((y / "images" / "val").resolve()) for y in yolos) + "]",
             "names:", "  0: tree", ""]
    data = folder / "data.yaml"
    write_text_atomic(data, "\n".join(lines))
    start = str(resolve_weights("default", "yolo")[1]) if d.start == "default" else d.start
    device = "cpu" if _device(ctx) == "cpu" else "0"
    best = train_detector(data, folder / "run", model=start, threads=ctx.cfg.train.threads, device=device,
                          epochs=d.epochs, imgsz=d.imgsz)
    onnx = export_detector(best, imgsz=d.imgsz)
    metrics = evaluate_detector(onnx, data, split="val", cfg=DetectConfig(imgsz=d.imgsz))
    write_json_atomic(folder / "detector.json", metrics)
    return {"map50": metrics["map50"], "map50_95": metrics["map50_95"]}


def _device(ctx: BenchContext) -> str:
    from windcam.train.loop import resolve_device

    return resolve_device(ctx.cfg.train.device)


# ------------------------------------------------------------------ 6 Phase-2 pipeline
#: Model columns of the Phase-2 tables: key → the training stage whose model it is.
PHASE2_MODELS = {"flow": "train-motion", "grey": "train-motion-grey", "seed": "train-motion-seed"}


def _phase2_models(ctx: BenchContext) -> dict[str, Any]:
    from windcam.bench.phase2 import MotionModel, open_motion_model
    from windcam.evaluate.baselines import FlowBaseline, FlowBaselineBackend

    threads = ctx.cfg.phase2.estimate.threads
    models = {k: open_motion_model(ctx.stage(s) / "run" / "best.onnx", threads=threads, backend="onnx")
              for k, s in PHASE2_MODELS.items()}
    base = FlowBaseline.from_dict(json.loads((ctx.stage("baseline-flow") / "flow_baseline.json").read_text()))
    flow = models["flow"]
    models["shipped"] = open_motion_model(ctx.cfg.phase2.reader, threads=threads)
    models["flowbase"] = MotionModel(FlowBaselineBackend(base, norm=flow.norm, header=flow.net.header),
                                     flow.norm, flow.spec)
    return models


def _phase2(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    """Every tracked tree of the validation and test days, read by every model."""
    from windcam.bench.phase2 import run_campaign
    from windcam.estimate.pipeline import open_estimate_detector
    from windcam.estimate.preview import draw_segment_frame

    p2 = ctx.cfg.phase2
    days = pd.read_csv(ctx.stage("dataset-phase2") / "days.csv")
    split_of = dict(zip(days["day"], days["split"], strict=False))
    wanted = [d for d, s in split_of.items() if s in ("val", "test")]
    cfg = p2.estimate.model_copy(update={"c_min": 0.0})
    cfg = cfg.model_copy(update={"detect": cfg.detect.model_copy(update={"imgsz": ctx.cfg.detector.imgsz})})
    detector = open_estimate_detector(ctx.stage("detector") / "run" / "weights" / "best.onnx", cfg=cfg)
    models = _phase2_models(ctx)
    best_frame: dict[str, Any] = {"n": -1}

    def keep_frame(seg: Any, est: Any) -> None:  # the Fig. 4.7-style frame: the segment with most trees
        n = sum(t.confidence >= p2.estimate.c_min for t in est.trees)
        if n > best_frame["n"]:
            used = [replace(t, used=t.confidence >= p2.estimate.c_min) for t in est.trees]
            best_frame.update(n=n, img=draw_segment_frame(seg, replace(est, trees=used), len(seg.bgr) // 2))

    frames = []
    for stage, name in (("sim-phase2-fixed", "fixed camera"), ("sim-phase2-vehicle", "vehicle")):
        hook = keep_frame if stage == "sim-phase2-fixed" else None
        frames.append(run_campaign(ctx.stage(stage) / "sim", name, models, detector, cfg, days=wanted,
                                   on_segment=hook))
    trees = pd.concat(frames, ignore_index=True)
    trees["split"] = trees["day"].map(split_of)
    write_text_atomic(folder / "trees.csv", trees.to_csv(index=False, lineterminator="\n"))
    if "img" in best_frame:
        import cv2

        ok, png = cv2.imencode(".png", best_frame["img"])
        (folder / "frame.png").write_bytes(png.tobytes())
    return {"rows": len(trees), "segments": int(trees.drop_duplicates(["campaign", "video", "segment"]).shape[0])}


# ------------------------------------------------------------------ 8 report
def _report(ctx: BenchContext, folder: Path) -> dict[str, Any]:
    from windcam.bench.report import write_report

    return write_report(ctx, folder)


#: The estimate settings the pipeline stage depends on (c_min and the fusion are applied
#: by the report, so sweeping them does not rerun the pipeline).
_PIPELINE_KEYS = ("keep_share", "camera", "drift_frac", "fit_order", "detect_every", "sort", "detect")

_TRAIN_COMMON = ("train.epoch_clips", "train.threads", "train.device", "n_boot")
_TRAIN_PHASE1 = _TRAIN_COMMON + ("train.max_epochs_phase1",)
_TRAIN_MOTION = _TRAIN_COMMON + ("train.max_epochs_motion",)

STAGES: list[Stage] = [
    Stage("sim-phase1", ("phase1", "phase1_data.clip"), (), _sim_phase1, "Phase-1-like footage and station"),
    Stage("sim-phase2-fixed", ("phase2.sim", "phase2.split", "detector.frame_every_s"), (), _sim_fixed,
          "Phase-2-like footage, fixed camera, with annotated frames"),
    Stage("sim-phase2-vehicle", ("phase2.sim", "phase2.split", "phase2.vehicle_speed_mps",
                                 "detector.frame_every_s"), (), _sim_vehicle,
          "Phase-2-like footage, constant-speed vehicle"),
    Stage("dataset-phase1", ("phase1_data",), ("sim-phase1",), _dataset_phase1,
          "Phase-1 clips, 1 s stride, split by day, flow channel"),
    Stage("dataset-phase1-seed", (), ("dataset-phase1",), _dataset_phase1_seed,
          "the same clips with the seed's per-clip min-max flow"),
    Stage("dataset-phase2", ("phase2.split", "phase1_data.clip.clip_s"), ("sim-phase2-fixed",), _dataset_phase2,
          "Phase-2 days: detector / validation / test (Table 4.5)"),
    Stage("train-classifier", _TRAIN_PHASE1 + ("train.classifier_class_weights", "train.classifier_ordinal_sigma_bins",
                                               "train.classifier_augment"),
          ("dataset-phase1",), _train_classifier,
          "phase1-cnn classifier, test evaluation"),
    Stage("train-regressor", _TRAIN_PHASE1, ("dataset-phase1",), _train_regressor,
          "phase1-cnn regressor, test evaluation"),
    Stage("grid", _TRAIN_COMMON + ("grid",), ("dataset-phase1",), _grid, "(lr, batch) grid, Table A.3"),
    Stage("train-motion", _TRAIN_MOTION, ("dataset-phase1",), _train_motion, "motion-cnn (+ flow)"),
    Stage("train-motion-grey", _TRAIN_MOTION, ("dataset-phase1",), _train_motion_grey,
          "motion-cnn-grey (grey frames only)"),
    Stage("train-motion-seed", _TRAIN_MOTION, ("dataset-phase1-seed",), _train_motion_seed,
          "motion-cnn with the seed's min-max flow"),
    Stage("baseline-flow", ("n_boot",), ("dataset-phase1",), _baseline_flow,
          "optical-flow magnitude + isotonic regression"),
    Stage("detector", ("detector", "train.device", "train.threads"), ("sim-phase2-fixed", "sim-phase2-vehicle"),
          _detector, "YOLOv8 fine-tuned on the detector days"),
    Stage("phase2", tuple(f"phase2.estimate.{k}" for k in _PIPELINE_KEYS) + ("detector.imgsz",),
          ("dataset-phase2", "detector", "train-motion", "train-motion-grey", "train-motion-seed", "baseline-flow",
           "sim-phase2-vehicle"), _phase2, "the pipeline on the validation and test days"),
    Stage("report", ("phase2.estimate.fusion", "phase2.c_min_sweep", "n_boot"),
          ("train-classifier", "train-regressor", "grid", "train-motion", "train-motion-grey", "train-motion-seed",
           "baseline-flow", "detector", "phase2", "dataset-phase2", "sim-phase1", "sim-phase2-fixed",
           "sim-phase2-vehicle"), _report, "results.md and report.html"),
]

