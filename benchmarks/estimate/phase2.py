"""The phase2 evaluation of ``windcam estimate`` (docs/results.md): per tree, per segment,
with and without the flow channel, on a fixed and a moving camera.

    windcam sim -c benchmarks/estimate/phase2_fixed.yaml --out SIM/fixed
    windcam sim -c benchmarks/estimate/phase2_vehicle.yaml --out SIM/vehicle
    python benchmarks/estimate/phase2.py SIM/fixed SIM/vehicle --out docs/results

Each video goes through the estimate's own path (a still camera's crown map, SORT per
segment otherwise; ``--crowns sort``: the seed's rule everywhere); both motion models
(``--model`` with its flow channel, ``--grey`` without) read the same crowns, with c_min
0 so every tracked tree and its confidence is kept; with
``--moving-model`` the flow model's trees seen from a moving camera are read by that model
(as ``windcam estimate --moving-model`` does).
Fusions (weighted / mean / max), the c_min sweep and the central-crown baseline are then
computed from those rows with ``windcam.estimate.fusion.fuse``. Labels: the simulated
station at each segment's middle (as ``windcam estimate --station``); the simulator's
true wind at the trees is reported beside it. Intervals: percentile bootstrap over
recording days (``windcam.evaluate.metrics``).

Writes ``trees.csv`` (one row per tree and segment), ``results.json``, ``results.md``
(the tables) and the plots into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import logging
import time
from pathlib import Path

import numpy as np
import pandas as pd

from windcam.bench.phase2 import (
    ablation,
    camera_ratio,
    coverage,
    open_motion_model,
    paired_ratio,
    run_campaign,
    segment_table,
    sweep,
)
from windcam.bench.report import ROWS as TABLE_ROWS
from windcam.estimate.config import EstimateConfig
from windcam.estimate.pipeline import open_estimate_detector

C_MIN = EstimateConfig().c_min
SWEEP = (0.3, 0.4, 0.5, 0.6, 0.7)
#: Table 5.4's rows (windcam.bench.report, their one owner) this benchmark's two models read.
ROWS = [row for row in TABLE_ROWS if row[2] in ("grey_kmh", "flow_kmh")]


def _fmt(iv: dict | None) -> str:
    return f"{iv['value']:.2f} ({iv['ci95_low']:.2f}–{iv['ci95_high']:.2f})" if iv and iv["value"] is not None else "–"


def _row(r: dict) -> str:
    if not r["n"]:  # nothing read (e.g. a short drive whose every crown is occluded)
        return f"| {r['row']} | 0 | – | – | – | – | – |"
    return (f"| {r['row']} | {r['n']} | {_fmt(r['mae_kmh'])} | {_fmt(r['rmse_kmh'])} | {r['bias_kmh']:+.2f} | "
            f"{_fmt(r['pearson_r'])} | {_fmt(r['bin_accuracy'])} |")


def write_markdown(res: dict, path: Path) -> None:
    lines = []
    for camp, blocks in res["campaigns"].items():
        for label, b in blocks.items():
            lines += [f"### {camp}, against the {label.replace('_kmh', '')} wind", "",
                      "| | n | MAE km/h | RMSE km/h | bias km/h | r | bin acc. |",
                      "| --- | --- | --- | --- | --- | --- | --- |"]
            lines += [_row(r) for r in b["ablation"]]
            cov = b["interval_coverage"]
            lines += ["", f"Fused (weighted) ÷ per-tree MAE over the same segments, paired over days: "
                          f"{_fmt(b['fused_over_per_tree'])}", "",
                      f"The segment's 95 % interval (trees' spread) holds the label in {cov['share_inside']:.0%} of "
                      f"{cov['segments']} segments (median half-width {cov['median_half_width_kmh']:.1f} km/h).", "",
                      "| c_min | segments with an estimate | trees per segment | MAE km/h |",
                      "| --- | --- | --- | --- |"]
            lines += [f"| {s['c_min']:.1f} | {s['coverage']:.1%} | {s['mean_trees']:.2f} | {_fmt(s['mae_kmh'])} |"
                      for s in b["sweep"]]
            lines.append("")
    for label, r in res.get("vehicle_over_fixed", {}).items():
        lines.append(f"Vehicle ÷ fixed camera, fused MAE against the {label.replace('_kmh', '')} wind, paired over "
                     f"days: {_fmt(r)}")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def plots(res: dict, trees: pd.DataFrame, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for camp, blocks in res["campaigns"].items():
        s = [r for r in blocks["station_kmh"]["sweep"] if r["mae_kmh"]]
        c = [r["c_min"] for r in s]
        if not s:
            continue
        m = np.array([[r["mae_kmh"]["value"], r["mae_kmh"]["ci95_low"], r["mae_kmh"]["ci95_high"]] for r in s])
        ax.errorbar(c, m[:, 0], yerr=[m[:, 0] - m[:, 1], m[:, 2] - m[:, 0]], marker="o", capsize=3, label=camp)
    ax.set(xlabel="c_min (mean detection confidence)", ylabel="fused MAE vs station, km/h",
           title="c_min sweep (weighted fusion, 95 % day-bootstrap)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "cmin_sweep.png", dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.5), sharey=True)
    for ax, camp in zip(axes, res["campaigns"], strict=False):
        t = trees[(trees["campaign"] == camp) & (trees["track_id"] >= 0) & (trees["confidence"] >= C_MIN)]
        seg = segment_table(t, "flow_kmh", method="weighted", c_min=C_MIN)
        ax.scatter(t["station_kmh"], t["flow_kmh"], s=4, alpha=0.25, color="grey", label="per tree")
        ax.scatter(seg["station_kmh"], seg["wind_kmh"], s=9, color="tab:green", label="fused (weighted)")
        top = float(np.nanmax([t["station_kmh"].max(), t["flow_kmh"].max()])) * 1.05
        ax.plot([0, top], [0, top], "k--", lw=1)
        ax.set(xlabel="station wind, km/h", title=camp)
        ax.legend(loc="upper left")
    axes[0].set_ylabel("estimate, km/h")
    fig.tight_layout()
    fig.savefig(out / "per_tree_vs_fused.png", dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("fixed", type=Path, help="windcam sim output of phase2_fixed.yaml")
    ap.add_argument("vehicle", type=Path, help="windcam sim output of phase2_vehicle.yaml")
    ap.add_argument("--model", default="default")
    ap.add_argument("--moving-model", default=None,
                    help="a second model (name or file) that reads the flow model's moving-camera trees")
    ap.add_argument("--grey", default="default-grey")
    ap.add_argument("--detector", default="default")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--crowns", choices=("map", "sort"), default="map",
                    help="map: the estimate's default (a still camera's crown map); sort: per-segment SORT")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    cfg = EstimateConfig.model_validate({"c_min": 0.0, "threads": args.threads, "crowns": {"mode": args.crowns}})
    models = {"flow": open_motion_model(args.model, threads=args.threads),
              "grey": open_motion_model(args.grey, threads=args.threads)}
    moving = {"flow": open_motion_model(args.moving_model, threads=args.threads)} if args.moving_model else None
    detector = open_estimate_detector(args.detector, cfg=cfg)
    t0 = time.perf_counter()
    trees = pd.concat([run_campaign(args.fixed, "fixed camera", models, detector, cfg, moving=moving),
                       run_campaign(args.vehicle, "vehicle 6 m/s", models, detector, cfg, moving=moving)],
                      ignore_index=True)
    trees.to_csv(args.out / "trees.csv", index=False)
    res: dict = {"model": args.model, "crowns": args.crowns, "moving_model": args.moving_model, "grey": args.grey,
                 "detector": args.detector,
                 "c_min": C_MIN, "seconds": round(time.perf_counter() - t0, 1), "campaigns": {}}
    for camp, t in trees.groupby("campaign", sort=False):
        res["campaigns"][camp] = {}
        seg = segment_table(t, "flow_kmh", method="weighted", c_min=C_MIN)
        for label in ("station_kmh", "true_kmh"):
            res["campaigns"][camp][label] = {"ablation": ablation(t, label, ROWS, c_min=C_MIN),
                                             "sweep": sweep(t, label, "flow_kmh", SWEEP),
                                             "fused_over_per_tree": paired_ratio(t, seg, "flow_kmh", label,
                                                                                 c_min=C_MIN),
                                             "interval_coverage": coverage(seg, label)}
    segs = {camp: segment_table(t, "flow_kmh", method="weighted", c_min=C_MIN)
            for camp, t in trees.groupby("campaign", sort=False)}
    if len(segs) == 2:
        fixed_seg, vehicle_seg = segs.values()
        res["vehicle_over_fixed"] = {label: camera_ratio(fixed_seg, vehicle_seg, label)
                                     for label in ("station_kmh", "true_kmh")}
    for sim in (args.fixed, args.vehicle):
        res.setdefault("floor", {})[sim.name] = json.loads((sim / "floor.json").read_text())["hourly"]
    (args.out / "results.json").write_text(json.dumps(res, indent=1, default=str), encoding="utf-8")
    write_markdown(res, args.out / "results.md")
    plots(res, trees, args.out)
    print((args.out / "results.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
