"""A gradient-boosted reader on per-crown motion statistics against the shipped CNN (issue #43):
both read the same crowns of simulated fixed-camera campaigns, and both are scored against
each tree's own true local wind.

    windcam sim -c SIM.yaml --out SIM
    python benchmarks/motion/gbm_reader.py features SIM --out train.csv [--scales 1,0.5] [--stills 0.2]
    python benchmarks/motion/gbm_reader.py fit train.csv [more.csv …] [--test test.csv] --out OUT [--save R.safetensors]

``features``: every crown mostly in view (the simulator's own boxes, so the detector plays
no part) of every segment, at each frame scale, cut as the estimate cuts it
(:func:`windcam.estimate.run.tree_crops`); its motion statistics
(:func:`windcam.features.crown_motion.crown_motion_features`), the CNN's reading of the same
crops, and the tree's own true wind. ``--stills`` adds, for that share of segments, the
segment's first frame repeated with fresh sensor noise in every frame, through H.264 (a
tree that does not move; its truth is 0 km/h).

``fit``: the reader (:func:`windcam.models.gbm.fit_gbm_reader`: scikit-learn's
HistGradientBoostingRegressor, early stopping) on the statistics, scored on the test
campaigns' rows against the CNN's; ``--save`` writes it (the recipe of the shipped
``default``: ``benchmarks/motion/run_gbm.sh``).
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "estimate"))  # crown_size.py, reader.py
from crown_size import _scaled, truth_segments

from windcam.estimate.config import EstimateConfig
from windcam.estimate.crowns import Crown, CrownMap
from windcam.estimate.run import estimate_tracks, open_motion_model, tree_crops
from windcam.estimate.segments import Segment
from windcam.features.crown_motion import FEATURE_NAMES, crown_motion_features
from windcam.models.gbm import CROWN_MOTION, GbmReader, fit_gbm_reader, prior_weights, save_gbm_reader

logger = logging.getLogger("gbm_reader")
#: The shipped CNN: it cuts the crops (its clip spec) and its readings are the comparison.
CNN = "default-cnn"


def _still(seg: Segment, rng: np.random.Generator, folder: Path) -> Segment:
    """The segment's first frame repeated, with fresh sensor noise in every frame, through
    H.264 at a drawn CRF and back (a tree that does not move, filmed by a real camera)."""
    import av

    from windcam.video.writer import VideoWriter

    sigma, crf = rng.uniform(1.0, 3.0), int(rng.integers(18, 40))
    h, w = seg.grey[0].shape
    path = folder / "still.mp4"
    with VideoWriter(path, width=w - w % 2, height=h - h % 2, fps=7.4, crf=crf) as out:
        for _ in seg.grey:
            noisy = np.clip(seg.grey[0][: h - h % 2, : w - w % 2] + rng.normal(0, sigma, (h - h % 2, w - w % 2)),
                            0, 255).astype(np.uint8)
            out.write(np.dstack([noisy] * 3))
    with av.open(str(path)) as c:
        grey = [f.to_ndarray(format="gray") for f in c.decode(video=0)][: len(seg.grey)]
    return Segment(seg.index, seg.start_s, seg.instants_s, [np.dstack([g] * 3) for g in grey], grey, seg.first_pts_s)


def _rows(seg: Segment, crowns: pd.DataFrame, scale: float, mm, cfg: EstimateConfig, base: dict,
          still: bool) -> list[dict]:
    boxes = tuple(Crown(int(i), tuple(float(v) * scale for v in r[["x1", "y1", "x2", "y2"]]), 1.0)  # type: ignore[arg-type]
                  for i, r in crowns.iterrows())
    boxes = tuple(b for b in boxes if min(b.xyxy[2] - b.xyxy[0], b.xyxy[3] - b.xyxy[1]) >= cfg.min_crown_px)
    if not boxes:
        return []
    cmap = CrownMap(boxes, seg.frame_wh)
    tracks = cmap.tracks(len(seg.grey))
    est = estimate_tracks(seg, tracks, mm.net, spec=mm.spec, norm=mm.norm, cfg=cfg, camera="fixed")
    fps = mm.spec.sample_hz
    out = []
    for crown, track, tree in zip(boxes, tracks, est.trees, strict=True):
        crops, _, _ = tree_crops(seg, track, spec=mm.spec, camera="fixed", order=cfg.fit_order)
        wh = (crown.xyxy[2] - crown.xyxy[0], crown.xyxy[3] - crown.xyxy[1])
        side = min(wh)
        f = crown_motion_features(crops, crown_wh_px=wh, fps=fps)
        r = crowns.loc[crown.crown_id]
        out.append({**base, "scale": scale, "still": still, "tree_id": crown.crown_id, "species": r["species"],
                    "crown_px": round(side, 1), "tree_kmh": 0.0 if still else round(float(r["true_kmh"]), 3),
                    "cnn_kmh": tree.wind_kmh, **dict(zip(FEATURE_NAMES, f, strict=True))})
    return out


def features(sim: Path, *, scales: list[float], stills: float, model: str, seed: int,
             max_videos: int | None) -> pd.DataFrame:
    mm = open_motion_model(model, threads=2)
    cfg = EstimateConfig(c_min=0.0)
    rng = np.random.default_rng(seed)
    rows: list[dict] = []
    t0 = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix="gbm-still-"))
    for video, n, total, seg, crowns in truth_segments(sim, mm.spec, max_videos=max_videos):
        base = {"campaign": sim.name, "video": video.stem, "day": video.stem[:8], "segment": seg.index}
        for scale in scales:
            small = _scaled(seg, scale)
            rows += _rows(small, crowns, scale, mm, cfg, base, still=False)
            if rng.random() < stills:
                rows += _rows(_still(small, rng, tmp), crowns, scale, mm, cfg, base, still=True)
        if seg.index == 0:
            logger.info("%s: video %d/%d, %d rows, %.0f s", sim.name, n, total, len(rows), time.perf_counter() - t0)
    return pd.DataFrame(rows)


class _Recorder:
    """A stand-in reader that keeps the statistics it is given (and reads 0): run through the
    estimate's own path, it records every crown as the estimate cuts and reads it."""

    def __init__(self, header: dict) -> None:
        self.header = {**header, "input": CROWN_MOTION, "norm": None}
        self.rows: list[np.ndarray] = []

    def __call__(self, batch: np.ndarray) -> np.ndarray:
        self.rows += list(np.asarray(batch, np.float64))
        return np.zeros(len(batch))


def estimate_crowns(sim: Path, *, model: str, detector: str, min_iou: float, with_cnn: bool) -> pd.DataFrame:
    """Every crown the estimate reads in a campaign (the shipped detector's crown map, c_min 0),
    its statistics as the estimate computes them (and with ``with_cnn`` the CNN's reading of
    it), matched to the simulator's tree it shows (:func:`reader.match_readings`) and that
    tree's own wind."""
    from reader import match_readings

    from windcam.bench.phase2 import run_campaign
    from windcam.estimate.pipeline import open_estimate_detector
    from windcam.estimate.run import MotionModel

    cnn = open_motion_model(model, threads=2)
    recorder = _Recorder(cnn.net.header)
    cfg = EstimateConfig(c_min=0.0)
    readers = {"stats": MotionModel.of(recorder)} | ({"cnn": cnn} if with_cnn else {})
    rows = run_campaign(sim, sim.name, readers, open_estimate_detector(detector, cfg=cfg), cfg)
    if not with_cnn:
        rows["cnn_kmh"] = np.nan
    read = rows[rows["track_id"] >= 0].reset_index(drop=True)
    read = pd.concat([read, pd.DataFrame(recorder.rows, columns=list(FEATURE_NAMES))], axis=1)
    out = match_readings(read, sim, clip_s=cnn.spec.clip_s, min_iou=min_iou)
    out["crown_px"] = np.minimum(out["x2"] - out["x1"], out["y2"] - out["y1"])
    return out.assign(scale=1.0, still=False, route="estimate")[
        ["campaign", "video", "day", "segment", "scale", "still", "route", "tree_id", "species", "crown_px",
         "tree_kmh", "cnn_kmh", *FEATURE_NAMES]]


def _score(frame: pd.DataFrame, column: str) -> dict:
    err = frame[column] - frame["tree_kmh"]
    return {"n": int(len(err)), "mae_kmh": round(float(err.abs().mean()), 2), "bias_kmh": round(float(err.mean()), 2)}


def fit(train: pd.DataFrame, test: pd.DataFrame | None, *, seed: int, label_max_kmh: float, clip: dict,
        storm_above_kmh: float, storm_weight: float) -> tuple[GbmReader, dict]:
    """The reader fitted on ``train`` (:func:`windcam.models.gbm.fit_gbm_reader`) and its
    scores on ``test`` against the CNN's, by species, frame scale and true wind."""
    names = list(FEATURE_NAMES)
    days = (train["campaign"].astype(str) + "/" + train["day"].astype(str)).to_numpy()
    weights = prior_weights(train["tree_kmh"].to_numpy(), above_kmh=storm_above_kmh, weight=storm_weight)
    reader = fit_gbm_reader(train[names].to_numpy(), train["tree_kmh"].to_numpy(), groups=days, clip=clip,
                            label_max_kmh=label_max_kmh, seed=seed, sample_weight=weights,
                            info={"train_campaigns": sorted(str(c) for c in train["campaign"].unique()),
                                  "prior": {"above_kmh": storm_above_kmh, "weight": storm_weight}})
    report = {"train_rows": int(len(train)), "iterations": reader.header["iterations"]}
    if test is None:
        return reader, report
    raw = reader.predict(test[names].to_numpy())
    test = test.assign(gbm_kmh=np.clip(raw, 0, None),
                       expected_kmh=reader.expected_error_kmh(test[names].to_numpy(), raw))
    report["test_rows"] = int(len(test))
    report["out_of_fold_mae_kmh"] = reader.header["out_of_fold_mae_kmh"]
    clips = test[~test["still"]]
    actual = (clips["gbm_kmh"] - clips["tree_kmh"]).abs()
    by_expected = pd.qcut(clips["expected_kmh"], 4, duplicates="drop")
    report["expected_error"] = {"spearman": round(float(clips["expected_kmh"].corr(actual, method="spearman")), 3),
                                "by_quartile": {str(k): {"expected_kmh": round(float(g["expected_kmh"].mean()), 2),
                                                         "actual_kmh": round(float(actual[g.index].mean()), 2)}
                                                for k, g in clips.groupby(by_expected, observed=True)}}
    for kind, part in (("clips", test[~test["still"]]), ("stills", test[test["still"]])):
        if len(part):
            report[kind] = {"gbm": _score(part, "gbm_kmh"), "cnn": _score(part, "cnn_kmh")}
    clips = test[~test["still"]]
    for group in ("campaign", "species", "scale"):
        report[f"by_{group}"] = {str(k): {"gbm": _score(g, "gbm_kmh"), "cnn": _score(g, "cnn_kmh")}
                                 for k, g in clips.groupby(group)}
    report["by_true_wind_kmh"] = {str(k): {"gbm": _score(g, "gbm_kmh"), "cnn": _score(g, "cnn_kmh")}
                                  for k, g in clips.groupby(pd.cut(clips["tree_kmh"], (0, 10, 20, 35, 50, 200)),
                                                            observed=True)}
    return reader, report


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    f = sub.add_parser("features")
    f.add_argument("sim", type=Path)
    f.add_argument("--out", type=Path, required=True)
    f.add_argument("--scales", default="1")
    f.add_argument("--stills", type=float, default=0.2)
    f.add_argument("--model", default=CNN, help="the CNN that cuts the crops and reads them beside")
    f.add_argument("--seed", type=int, default=0)
    f.add_argument("--max-videos", type=int, default=None)
    c = sub.add_parser("crowns")
    c.add_argument("sim", type=Path)
    c.add_argument("--out", type=Path, required=True)
    c.add_argument("--model", default=CNN, help="the CNN that cuts the crops and reads them beside")
    c.add_argument("--detector", default="default")
    c.add_argument("--min-iou", type=float, default=0.3)
    c.add_argument("--with-cnn", action="store_true", help="also read every crown with the CNN (for comparison)")
    t = sub.add_parser("fit")
    t.add_argument("train", type=Path, nargs="+")
    t.add_argument("--test", type=Path, nargs="+", default=[])
    t.add_argument("--out", type=Path, required=True)
    t.add_argument("--save", type=Path, help="write the fitted reader here (.safetensors)")
    t.add_argument("--label-max-kmh", type=float, default=100.0,
                   help="the strongest day mean the training campaigns drew, km/h")
    t.add_argument("--model", default=CNN, help="the model whose crops the statistics were cut from")
    t.add_argument("--storm-above-kmh", type=float, default=45.0, help="where the storm rows begin, km/h")
    t.add_argument("--storm-weight", type=float, default=1.0,
                   help="their weight in the fit (the prior: most days are not storms)")
    t.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    if args.command == "features":
        rows = features(args.sim, scales=[float(s) for s in args.scales.split(",")], stills=args.stills,
                        model=args.model, seed=args.seed, max_videos=args.max_videos)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        rows.to_csv(args.out, index=False)
        summary = {"rows": len(rows), "stills": int(rows["still"].sum()) if len(rows) else 0}
    elif args.command == "crowns":
        rows = estimate_crowns(args.sim, model=args.model, detector=args.detector, min_iou=args.min_iou,
                               with_cnn=args.with_cnn)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        rows.to_csv(args.out, index=False)
        summary = {"rows": len(rows)}
    else:
        train = pd.concat([pd.read_csv(p) for p in args.train], ignore_index=True)
        test = pd.concat([pd.read_csv(p) for p in args.test], ignore_index=True) if args.test else None
        clip = open_motion_model(args.model, threads=1).net.header["clip"]
        reader, summary = fit(train, test, seed=args.seed, label_max_kmh=args.label_max_kmh, clip=clip,
                              storm_above_kmh=args.storm_above_kmh, storm_weight=args.storm_weight)
        if args.save:
            args.save.parent.mkdir(parents=True, exist_ok=True)
            save_gbm_reader(args.save, reader)
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "gbm_reader.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))
    return summary


if __name__ == "__main__":
    main()
