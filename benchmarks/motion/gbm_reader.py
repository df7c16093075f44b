"""A gradient-boosted reader on per-crown motion statistics against the shipped CNN (issue #43):
both read the same crowns of simulated fixed-camera campaigns, and both are scored against
each tree's own true local wind.

    windcam sim -c SIM.yaml --out SIM
    python benchmarks/motion/gbm_reader.py features SIM --out train.csv [--scales 1,0.5] [--stills 0.2]
    python benchmarks/motion/gbm_reader.py fit train.csv [more.csv …] --test test.csv --out OUT

``features``: every crown mostly in view (the simulator's own boxes, so the detector plays
no part) of every segment, at each frame scale, cut as the estimate cuts it
(:func:`windcam.estimate.run.tree_crops`); its motion statistics
(:func:`windcam.features.crown_motion.crown_motion_features`), the CNN's reading of the same
crops, and the tree's own true wind. ``--stills`` adds, for that share of segments, the
segment's first frame repeated with fresh sensor noise in every frame, through H.264 (a
tree that does not move; its truth is 0 km/h).

``fit``: scikit-learn's HistGradientBoostingRegressor on the statistics (early stopping on
a tenth of the training days), scored on the test campaign's rows against the CNN's.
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

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "estimate"))
from crown_size import _scaled, truth_segments

from windcam.estimate.config import EstimateConfig
from windcam.estimate.crowns import Crown, CrownMap
from windcam.estimate.run import estimate_tracks, open_motion_model, tree_crops
from windcam.estimate.segments import Segment
from windcam.features.crown_motion import FEATURE_NAMES, crown_motion_features

logger = logging.getLogger("gbm_reader")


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
    fps = mm.spec.n_frames / mm.spec.clip_s
    out = []
    for crown, track, tree in zip(boxes, tracks, est.trees, strict=True):
        crops, _, _ = tree_crops(seg, track, spec=mm.spec, camera="fixed", order=cfg.fit_order)
        side = min(crown.xyxy[2] - crown.xyxy[0], crown.xyxy[3] - crown.xyxy[1])
        f = crown_motion_features(crops, crown_px=side, fps=fps)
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


def _score(frame: pd.DataFrame, column: str) -> dict:
    err = frame[column] - frame["tree_kmh"]
    return {"n": int(len(err)), "mae_kmh": round(float(err.abs().mean()), 2), "bias_kmh": round(float(err.mean()), 2)}


def fit(train: pd.DataFrame, test: pd.DataFrame, *, seed: int, loss: str) -> tuple[object, dict]:
    from sklearn.ensemble import HistGradientBoostingRegressor

    names = list(FEATURE_NAMES)
    gbm = HistGradientBoostingRegressor(loss=loss, learning_rate=0.05, max_iter=800, max_leaf_nodes=31,
                                        min_samples_leaf=20, l2_regularization=1.0, early_stopping=True,
                                        validation_fraction=0.1, n_iter_no_change=40, random_state=seed)
    gbm.fit(train[names].to_numpy(), train["tree_kmh"].to_numpy())
    test = test.assign(gbm_kmh=np.clip(gbm.predict(test[names].to_numpy()), 0, None))
    report = {"train_rows": int(len(train)), "test_rows": int(len(test)), "iterations": int(gbm.n_iter_)}
    for kind, part in (("clips", test[~test["still"]]), ("stills", test[test["still"]])):
        if len(part):
            report[kind] = {"gbm": _score(part, "gbm_kmh"), "cnn": _score(part, "cnn_kmh")}
    clips = test[~test["still"]]
    for group in ("species", "scale"):
        report[f"by_{group}"] = {str(k): {"gbm": _score(g, "gbm_kmh"), "cnn": _score(g, "cnn_kmh")}
                                 for k, g in clips.groupby(group)}
    report["by_true_wind_kmh"] = {str(k): {"gbm": _score(g, "gbm_kmh"), "cnn": _score(g, "cnn_kmh")}
                                  for k, g in clips.groupby(pd.cut(clips["tree_kmh"], (0, 10, 20, 35, 50, 200)),
                                                            observed=True)}
    return gbm, report


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    f = sub.add_parser("features")
    f.add_argument("sim", type=Path)
    f.add_argument("--out", type=Path, required=True)
    f.add_argument("--scales", default="1")
    f.add_argument("--stills", type=float, default=0.2)
    f.add_argument("--model", default="default")
    f.add_argument("--seed", type=int, default=0)
    f.add_argument("--max-videos", type=int, default=None)
    t = sub.add_parser("fit")
    t.add_argument("train", type=Path, nargs="+")
    t.add_argument("--test", type=Path, nargs="+", required=True)
    t.add_argument("--out", type=Path, required=True)
    t.add_argument("--loss", default="absolute_error", choices=("absolute_error", "squared_error"))
    t.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    if args.command == "features":
        rows = features(args.sim, scales=[float(s) for s in args.scales.split(",")], stills=args.stills,
                        model=args.model, seed=args.seed, max_videos=args.max_videos)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        rows.to_csv(args.out, index=False)
        summary = {"rows": len(rows), "stills": int(rows["still"].sum()) if len(rows) else 0}
    else:
        train = pd.concat([pd.read_csv(p) for p in args.train], ignore_index=True)
        test = pd.concat([pd.read_csv(p) for p in args.test], ignore_index=True)
        _, summary = fit(train, test, seed=args.seed, loss=args.loss)
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "gbm_reader.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps(summary, indent=1))
    return summary


if __name__ == "__main__":
    main()
