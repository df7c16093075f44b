"""The crown map against the seed's per-segment rule on a simulated fixed-camera campaign
(docs/results.md, "Crown map"): which trees each keeps at c_min, how many segments read,
and the fused MAE against the station and the true wind, with day-bootstrap intervals.

    windcam sim -c benchmarks/estimate/phase2_fixed.yaml --out SIM/fixed
    python benchmarks/estimate/crown_map_vs_sort.py SIM/fixed [--c-min 0.4]

"Kept by the seed" are the trees SORT tracks through 75 % of a segment at mean confidence
≥ c_min; a map crown "keeps" one when it overlaps its window (IoU ≥ 0.5) at confidence
≥ c_min in the same segment.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

import numpy as np
import pandas as pd

from windcam.bench.phase2 import run_campaign, score, segment_table
from windcam.detect.boxes import iou_matrix
from windcam.estimate.config import EstimateConfig
from windcam.estimate.pipeline import open_estimate_detector
from windcam.estimate.run import open_motion_model


def _kept_share(sort: pd.DataFrame, crown: pd.DataFrame, c_min: float) -> tuple[float, int, int]:
    """Share of the seed's kept trees that the map keeps, and the kept counts of each."""
    hit = seed_n = 0
    for key, s in sort[(sort["track_id"] >= 0) & (sort["confidence"] >= c_min)].groupby(["video", "segment"]):
        seed_n += len(s)
        m = crown[(crown["video"] == key[0]) & (crown["segment"] == key[1]) & (crown["track_id"] >= 0)
                  & (crown["confidence"] >= c_min)]
        if len(m):
            iou = iou_matrix(s[["x1", "y1", "x2", "y2"]].to_numpy(float), m[["x1", "y1", "x2", "y2"]].to_numpy(float))
            hit += int((iou.max(axis=1) >= 0.5).sum())
    map_n = int(((crown["track_id"] >= 0) & (crown["confidence"] >= c_min)).sum())
    return hit / max(seed_n, 1), seed_n, map_n


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sim", type=Path, help="windcam sim output of a fixed-camera campaign")
    ap.add_argument("--model", default="default")
    ap.add_argument("--c-min", type=float, default=EstimateConfig().c_min)
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    rows = {}
    for mode in ("sort", "map"):
        cfg = EstimateConfig.model_validate({"c_min": 0.0, "crowns": {"mode": mode}})
        models = {"flow": open_motion_model(args.model, threads=cfg.threads)}
        rows[mode] = run_campaign(args.sim, mode, models, open_estimate_detector("default", cfg=cfg), cfg)
    share, seed_n, map_n = _kept_share(rows["sort"], rows["map"], args.c_min)
    print(f"trees kept at c_min {args.c_min}: seed's rule {seed_n}, crown map {map_n}; "
          f"the map keeps {share:.1%} of the seed's")
    print("| route | segments read | trees per segment | MAE vs station | MAE vs true wind |")
    print("| --- | --- | --- | --- | --- |")
    for mode, t in rows.items():
        seg = segment_table(t, "flow_kmh", method="weighted", c_min=args.c_min)
        ok = np.isfinite(seg["wind_kmh"])
        cells = []
        for label in ("station_kmh", "true_kmh"):
            mae = score(seg["wind_kmh"].to_numpy(), seg[label].to_numpy(), seg["day"].to_numpy())["mae_kmh"]
            cells.append(f"{mae['value']:.2f} ({mae['ci95_low']:.2f}–{mae['ci95_high']:.2f})")
        print(f"| {mode} | {ok.mean():.1%} of {len(seg)} | {seg.loc[ok, 'n_trees'].mean():.2f} | "
              f"{cells[0]} | {cells[1]} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
