"""The phase2 evaluation of ``windcam estimate`` (docs/results.md): per tree, per segment,
with and without the flow channel, on a fixed and a moving camera.

    windcam sim -c benchmarks/estimate/phase2_fixed.yaml --out SIM/fixed
    windcam sim -c benchmarks/estimate/phase2_vehicle.yaml --out SIM/vehicle
    python benchmarks/estimate/phase2.py SIM/fixed SIM/vehicle --out docs/results

Each segment is decoded and detected once; both motion models (``--model`` with its flow
channel, ``--grey`` without) read the same tracked crowns through the library's
``estimate_segment``, with c_min 0 so every tracked tree and its confidence is kept.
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
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from windcam.clips.labels import BINS_KMH
from windcam.clips.spec import ClipSpec
from windcam.detect import open_detector
from windcam.estimate.config import EstimateConfig
from windcam.estimate.fusion import fuse
from windcam.estimate.run import detect_segment, estimate_segment
from windcam.estimate.segments import iter_segments, segment_spec
from windcam.evaluate.metrics import bootstrap, regression_report
from windcam.models.backend import open_backend
from windcam.models.shipped import resolve_motion_model
from windcam.train.data import Norm
from windcam.video.names import start_or_none
from windcam.weather.readers import read_station_files

C_MIN = 0.4
SWEEP = (0.3, 0.4, 0.5, 0.6, 0.7)


def _open(spec: str, threads: int):
    backend, path = resolve_motion_model(spec)
    net = open_backend(path, backend=backend, threads=threads)
    return net, Norm.from_dict(net.header["norm"]), segment_spec(ClipSpec(**net.header["clip"])), path


def _truth(sim: Path, stem: str) -> pd.DataFrame:
    t = pd.read_csv(sim / "truth" / f"{stem}.csv.gz", usecols=["t_ns", "tree_id", "wind_kmh", "visible_frac"])
    t = t[t["visible_frac"] > 0.5]
    return t.assign(t_s=t["t_ns"] / 1e9).groupby("t_s")["wind_kmh"].mean()


def run_campaign(sim: Path, name: str, models: dict, detector, cfg: EstimateConfig) -> pd.DataFrame:
    """One row per (video, segment, tracked tree): confidence, both models' km/h, its
    window's distance from the frame centre (share of the half-diagonal)."""
    rows = []
    videos = sorted((sim / "videos").glob("*.mp4"))
    spec = next(iter(models.values()))[2]
    for n, video in enumerate(videos, 1):
        start = start_or_none(video, None)
        truth = _truth(sim, video.stem)
        for seg in iter_segments(video, spec):
            dets = detect_segment(detector, seg)
            w, h = seg.frame_wh
            t_true = truth.loc[seg.start_s: seg.start_s + spec.clip_s]
            base = {"campaign": name, "video": video.stem, "day": str(start.date()), "segment": seg.index,
                    "t_mid_utc": start + pd.Timedelta(seconds=seg.start_s + spec.clip_s / 2),
                    "true_kmh": float(t_true.mean()) if len(t_true) else np.nan}
            per_model = {}
            for key, (net, norm, mspec, _) in models.items():
                per_model[key] = estimate_segment(seg, dets, net, spec=mspec, norm=norm, cfg=cfg)
            first = next(iter(per_model.values()))
            if not first.trees:
                rows.append({**base, "track_id": -1, "reason": first.reason})
                continue
            for k, tree in enumerate(first.trees):
                x1, y1, x2, y2 = tree.window_xyxy
                centre = np.hypot((x1 + x2) / 2 - w / 2, (y1 + y2) / 2 - h / 2) / np.hypot(w / 2, h / 2)
                rows.append({**base, "track_id": tree.track_id, "confidence": tree.confidence,
                             "camera": tree.camera, "centre_dist": round(float(centre), 4),
                             **{f"{key}_kmh": est.trees[k].wind_kmh for key, est in per_model.items()},
                             "reason": ""})
        print(f"{name}: {n}/{len(videos)} videos", file=sys.stderr, flush=True)
    trees = pd.DataFrame(rows)
    series = read_station_files(sorted((sim / "station").glob("en_climate_hourly_*.csv")))
    t = pd.DatetimeIndex(trees["t_mid_utc"]).tz_localize(None).to_numpy().astype("datetime64[ns]")
    return trees.assign(station_kmh=series.at(t))


def segment_table(trees: pd.DataFrame, column: str, *, method: str, c_min: float = C_MIN) -> pd.DataFrame:
    """Fused estimate per segment (NaN where no tree reaches c_min)."""
    keys = ["campaign", "video", "segment"]
    out = []
    for key, g in trees.groupby(keys, sort=False):
        g = g[(g["track_id"] >= 0) & (g["confidence"] >= c_min)]
        f = fuse(g[column].to_numpy(), g["confidence"].to_numpy(), method=method) if len(g) else None  # type: ignore[arg-type]
        out.append({**dict(zip(keys, key, strict=True)), "wind_kmh": f.wind_kmh if f else np.nan,
                    "lo_kmh": f.lo_kmh if f else np.nan, "hi_kmh": f.hi_kmh if f else np.nan,
                    "n_trees": f.n_trees if f else 0})
    seg = pd.DataFrame(out)
    labels = trees.drop_duplicates(keys)[keys + ["day", "station_kmh", "true_kmh"]]
    return seg.merge(labels, on=keys)


def central_table(trees: pd.DataFrame, column: str, *, c_min: float = C_MIN) -> pd.DataFrame:
    """The single-tree baseline: per segment, the kept crown nearest the frame centre."""
    keys = ["campaign", "video", "segment"]
    g = trees[(trees["track_id"] >= 0) & (trees["confidence"] >= c_min)]
    pick = g.loc[g.groupby(keys)["centre_dist"].idxmin()]
    return pick.assign(wind_kmh=pick[column])


def score(pred: np.ndarray, label: np.ndarray, days: np.ndarray) -> dict:
    ok = np.isfinite(pred) & np.isfinite(label)
    groups = np.unique(days[ok], return_inverse=True)[1]
    return regression_report(label[ok], pred[ok], groups, train_mean_kmh=float(np.mean(label[ok])),
                             bins_kmh=BINS_KMH, n_boot=2000)


def paired_ratio(trees: pd.DataFrame, seg: pd.DataFrame, column: str, label: str) -> dict:
    """Fused MAE ÷ per-tree MAE over the same segments, bootstrapped over days (paired)."""
    keys = ["campaign", "video", "segment"]
    kept = trees[(trees["track_id"] >= 0) & (trees["confidence"] >= C_MIN)]
    per = kept.assign(ae=(kept[column] - kept[label]).abs()).groupby(keys).agg(n=("ae", "size"), ae=("ae", "sum"))
    both = seg.merge(per.reset_index(), on=keys)
    both = both[np.isfinite(both["wind_kmh"]) & np.isfinite(both[label])]
    values = np.column_stack([both["n"], both["ae"], (both["wind_kmh"] - both[label]).abs(), np.ones(len(both))])
    groups = np.unique(both["day"], return_inverse=True)[1]
    iv = bootstrap(values, groups, {"ratio": lambda s: (s[2] / s[3]) / (s[1] / s[0])}, n_boot=2000)["ratio"]
    return iv.to_dict()


def ablation(trees: pd.DataFrame, label: str) -> list[dict]:
    """Table 5.4 rows for one campaign, scored against ``label`` (station_kmh or true_kmh)."""
    kept = trees[(trees["track_id"] >= 0) & (trees["confidence"] >= C_MIN)]
    rows = [("per tree, grey only", kept["grey_kmh"].to_numpy(), kept[label].to_numpy(), kept["day"].to_numpy()),
            ("per tree, + flow", kept["flow_kmh"].to_numpy(), kept[label].to_numpy(), kept["day"].to_numpy())]
    central = central_table(trees, "flow_kmh")
    rows.append(("central crown only, + flow", central["wind_kmh"].to_numpy(), central[label].to_numpy(),
                 central["day"].to_numpy()))
    for method, title in (("mean", "segment mean, + flow"), ("weighted", "segment weighted, + flow"),
                          ("max", "segment max, + flow")):
        seg = segment_table(trees, "flow_kmh", method=method)
        rows.append((title, seg["wind_kmh"].to_numpy(), seg[label].to_numpy(), seg["day"].to_numpy()))
    seg = segment_table(trees, "grey_kmh", method="weighted")
    rows.append(("segment weighted, grey only", seg["wind_kmh"].to_numpy(), seg[label].to_numpy(),
                 seg["day"].to_numpy()))
    out = []
    for title, pred, y, days in rows:
        r = score(pred, y, days)
        ok = np.isfinite(pred) & np.isfinite(y)
        out.append({"row": title, "n": int(ok.sum()), "bias_kmh": float(np.mean(pred[ok] - y[ok])),
                    **{k: r[k] for k in ("mae_kmh", "rmse_kmh", "r2", "pearson_r", "bin_accuracy",
                                         "mae_0_10_kmh", "mae_10_20_kmh", "mae_20_35_kmh", "mae_over_35_kmh")}})
    return out


def sweep(trees: pd.DataFrame, label: str) -> list[dict]:
    """c_min 0.3–0.7: weighted-fusion MAE and the share of segments with an estimate."""
    out = []
    for c in SWEEP:
        seg = segment_table(trees, "flow_kmh", method="weighted", c_min=c)
        ok = np.isfinite(seg["wind_kmh"]) & np.isfinite(seg[label])
        r = score(seg["wind_kmh"].to_numpy(), seg[label].to_numpy(), seg["day"].to_numpy())
        out.append({"c_min": c, "coverage": float(ok.mean()), "mean_trees": float(seg.loc[ok, "n_trees"].mean()),
                    "mae_kmh": r["mae_kmh"]})
    return out


def coverage(seg: pd.DataFrame, label: str) -> dict:
    """How often the label falls inside the fused segment's interval (trees' spread);
    ``seg`` from :func:`segment_table`."""
    ok = np.isfinite(seg["lo_kmh"]) & np.isfinite(seg[label])
    inside = (seg[label] >= seg["lo_kmh"]) & (seg[label] <= seg["hi_kmh"])
    return {"share_inside": float(inside[ok].mean()), "segments": int(ok.sum()),
            "median_half_width_kmh": float(((seg["hi_kmh"] - seg["lo_kmh"]) / 2)[ok].median())}


def _fmt(iv: dict) -> str:
    return f"{iv['value']:.2f} ({iv['ci95_low']:.2f}–{iv['ci95_high']:.2f})" if iv["value"] is not None else "–"


def write_markdown(res: dict, path: Path) -> None:
    lines = []
    for camp, blocks in res["campaigns"].items():
        for label, b in blocks.items():
            lines += [f"### {camp}, against the {label.replace('_kmh', '')} wind", "",
                      "| | n | MAE km/h | RMSE km/h | bias km/h | r | bin acc. |",
                      "| --- | --- | --- | --- | --- | --- | --- |"]
            lines += [f"| {r['row']} | {r['n']} | {_fmt(r['mae_kmh'])} | {_fmt(r['rmse_kmh'])} | "
                      f"{r['bias_kmh']:+.2f} | {_fmt(r['pearson_r'])} | {_fmt(r['bin_accuracy'])} |"
                      for r in b["ablation"]]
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
    path.write_text("\n".join(lines), encoding="utf-8")


def plots(res: dict, trees: pd.DataFrame, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for camp, blocks in res["campaigns"].items():
        s = blocks["station_kmh"]["sweep"]
        c = [r["c_min"] for r in s]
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
        seg = segment_table(t, "flow_kmh", method="weighted")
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
    ap.add_argument("--grey", default="default-grey")
    ap.add_argument("--detector", default="default")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    cfg = EstimateConfig(c_min=0.0, threads=args.threads)
    models = {"flow": _open(args.model, args.threads), "grey": _open(args.grey, args.threads)}
    detector = open_detector(args.detector, cfg=cfg.detect)
    t0 = time.perf_counter()
    trees = pd.concat([run_campaign(args.fixed, "fixed camera", models, detector, cfg),
                       run_campaign(args.vehicle, "vehicle 6 m/s", models, detector, cfg)], ignore_index=True)
    trees.to_csv(args.out / "trees.csv", index=False)
    res: dict = {"model": str(models["flow"][3]), "grey": str(models["grey"][3]), "detector": args.detector,
                 "c_min": C_MIN, "seconds": round(time.perf_counter() - t0, 1), "campaigns": {}}
    for camp, t in trees.groupby("campaign", sort=False):
        res["campaigns"][camp] = {}
        seg = segment_table(t, "flow_kmh", method="weighted")
        for label in ("station_kmh", "true_kmh"):
            res["campaigns"][camp][label] = {"ablation": ablation(t, label), "sweep": sweep(t, label),
                                             "fused_over_per_tree": paired_ratio(t, seg, "flow_kmh", label),
                                             "interval_coverage": coverage(seg, label)}
    for sim in (args.fixed, args.vehicle):
        res.setdefault("floor", {})[sim.name] = json.loads((sim / "floor.json").read_text())["hourly"]
    (args.out / "results.json").write_text(json.dumps(res, indent=1, default=str), encoding="utf-8")
    write_markdown(res, args.out / "results.md")
    plots(res, trees, args.out)
    print((args.out / "results.md").read_text())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
