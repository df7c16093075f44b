"""How small a crown the motion reader can read: per-tree error against each tree's own
true wind, by crown height in px (``EstimateConfig.min_crown_px`` is set from it).

    windcam sim -c benchmarks/estimate/crown_size_sim.yaml --out SIM
    python benchmarks/estimate/crown_size.py SIM --out docs/results/crown_size

Every segment of every video of a simulated fixed-camera campaign is read at several frame
scales (the frames resized, as a camera with fewer pixels or trees farther away would see
them), with the simulator's own crown boxes as the crowns (so the detector plays no part).
Each tree's reading is compared with that tree's own true local wind over the segment.
The floor is the crown size below which the per-tree MAE is (within its 95 % interval)
twice that of crowns of ``--reference-px`` and more.

Writes ``crowns.csv`` (one row per scale, segment and tree), ``crown_size.json`` (MAE, bias
and count per height bin, the reference MAE and the floor) and ``crown_size.png``.
"""

from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from windcam.estimate.config import EstimateConfig
from windcam.estimate.crowns import Crown, CrownMap
from windcam.estimate.run import estimate_tracks, open_motion_model
from windcam.estimate.segments import Segment, iter_segments

logger = logging.getLogger("crown_size")

#: Crown-height bins, px (lower edges; the last is open).
BINS_PX = (0, 4, 6, 8, 10, 12, 16, 20, 24, 32, 48, 64, 96, 128)


def _scaled(seg: Segment, scale: float) -> Segment:
    if scale == 1.0:
        return seg
    w, h = seg.frame_wh
    size = (max(2, round(w * scale)), max(2, round(h * scale)))

    def resize(f: np.ndarray) -> np.ndarray:
        return cv2.resize(f, size, interpolation=cv2.INTER_AREA)

    return Segment(seg.index, seg.start_s, seg.instants_s, [resize(f) for f in seg.bgr], [resize(f) for f in seg.grey],
                   seg.first_pts_s)


def _truth_crowns(truth: pd.DataFrame, seg: Segment, clip_s: float) -> pd.DataFrame:
    """Each tree mostly in view over the segment: its median box and mean true wind."""
    t_s = truth["t_ns"] / 1e9
    rows = truth[(t_s >= seg.offset_s) & (t_s < seg.offset_s + clip_s)]
    per = rows.groupby("tree_id").agg(x1=("x1", "median"), y1=("y1", "median"), x2=("x2", "median"),
                                      y2=("y2", "median"), visible=("visible_frac", "min"),
                                      true_kmh=("wind_kmh", "mean"), species=("species", "first"))
    return per[per["visible"] >= 0.9]


def truth_segments(sim: Path, spec, *, max_videos: int | None = None):
    """Every segment of a campaign's videos with its crowns mostly in view (:func:`_truth_crowns`),
    as (video, n of the video, videos, segment, crowns); segments without one are left out."""
    videos = sorted((sim / "videos").glob("*.mp4"))[:max_videos]
    for n, video in enumerate(videos, 1):
        truth = pd.read_csv(sim / "truth" / f"{video.stem}.csv.gz")
        if "species" not in truth:
            truth["species"] = ""
        for seg in iter_segments(video, spec):
            crowns = _truth_crowns(truth, seg, spec.clip_s)
            if not crowns.empty:
                yield video, n, len(videos), seg, crowns
        logger.info("%d/%d videos", n, len(videos))


def read_campaign(sim: Path, scales: list[float], *, model: str = "default",
                  max_videos: int | None = None) -> pd.DataFrame:
    """One row per (scale, video, segment, tree): crown height px, reading and truth, km/h."""
    mm = open_motion_model(model, threads=2)
    cfg = EstimateConfig(c_min=0.0, min_crown_px=0)
    rows = []
    for video, _, _, seg, crowns in truth_segments(sim, mm.spec, max_videos=max_videos):
        for scale in scales:
            small = _scaled(seg, scale)
            boxes = tuple(Crown(int(i), tuple(float(v) * scale for v in r[["x1", "y1", "x2", "y2"]]), 1.0)
                          for i, r in crowns.iterrows())
            cmap = CrownMap(boxes, small.frame_wh)  # type: ignore[arg-type]
            est = estimate_tracks(small, cmap.tracks(len(small.grey)), mm.net, spec=mm.spec, norm=mm.norm,
                                  cfg=cfg, camera="fixed")
            for crown, tree in zip(boxes, est.trees, strict=True):
                r = crowns.loc[crown.crown_id]
                rows.append({"scale": scale, "video": video.stem, "segment": seg.index,
                             "tree_id": crown.crown_id, "species": r["species"],
                             "height_px": round(crown.xyxy[3] - crown.xyxy[1], 1),
                             "width_px": round(crown.xyxy[2] - crown.xyxy[0], 1),
                             "reading_kmh": tree.wind_kmh, "true_kmh": round(float(r["true_kmh"]), 3)})
    return pd.DataFrame(rows)


def summarise(rows: pd.DataFrame, *, reference_px: float, n_boot: int = 500, seed: int = 0) -> dict:
    """MAE and bias per crown-size bin, each bin's MAE over the reference MAE with its 95 %
    interval (bootstrap over segments: every tree of a segment, at every scale, goes
    together), and the floor: the upper edge of the largest bin whose interval reaches 2×."""
    rows = rows.assign(err=rows["reading_kmh"] - rows["true_kmh"],
                       size=np.minimum(rows["height_px"], rows["width_px"]))
    edges = np.asarray(BINS_PX, float)
    rows["bin"] = np.searchsorted(edges, rows["size"].to_numpy(), side="right") - 1
    groups = [g for _, g in rows.groupby(["video", "segment"])]
    rng = np.random.default_rng(seed)

    def ratios(frame: pd.DataFrame) -> np.ndarray:
        ref = frame.loc[frame["size"] >= reference_px, "err"].abs().mean()
        mae = frame.assign(a=frame["err"].abs()).groupby("bin")["a"].mean()
        return mae.reindex(range(len(edges))).to_numpy() / ref

    boot = np.array([ratios(pd.concat([groups[i] for i in rng.integers(0, len(groups), len(groups))]))
                     for _ in range(n_boot)])
    ref = float(rows.loc[rows["size"] >= reference_px, "err"].abs().mean())
    bins = []
    for k, lo in enumerate(edges):
        e = rows.loc[rows["bin"] == k, "err"]
        if len(e):
            hi = float(edges[k + 1]) if k + 1 < len(edges) else None
            lo_r, hi_r = np.nanpercentile(boot[:, k], [2.5, 97.5])
            bins.append({"from_px": float(lo), "to_px": hi, "n": int(len(e)),
                         "mae_kmh": round(float(e.abs().mean()), 2), "bias_kmh": round(float(e.mean()), 2),
                         "over_reference": round(float(e.abs().mean()) / ref, 2),
                         "over_reference_ci95": [round(float(lo_r), 2), round(float(hi_r), 2)]})
    doubled = [b for b in bins if b["over_reference_ci95"][1] >= 2 and b["to_px"] is not None]
    floor = max((b["to_px"] for b in doubled), default=float(edges[1]))
    return {"reference_px": reference_px, "reference_mae_kmh": round(ref, 2), "bins": bins, "floor_px": floor}


def plot(summary: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    b = summary["bins"]
    x = [f"{d['from_px']:g}–{d['to_px']:g}" if d["to_px"] else f"≥{d['from_px']:g}" for d in b]
    fig, ax = plt.subplots(figsize=(7, 3.6), dpi=120)
    ref = summary["reference_mae_kmh"]
    mae = np.array([d["mae_kmh"] for d in b])
    ci = np.array([d["over_reference_ci95"] for d in b]) * ref
    ax.bar(x, mae, color="#3a7", yerr=np.abs(ci.T - mae), capsize=3, ecolor="#555")
    ax.tick_params(axis="x", labelrotation=45)
    ax.axhline(2 * summary["reference_mae_kmh"], color="#c33", ls="--",
               label=f"2 × MAE of crowns ≥ {summary['reference_px']:g} px")
    ax.set_xlabel("crown size (smaller side of the box), px")
    ax.set_ylabel("per-tree MAE vs the tree's true wind, km/h")
    ax.set_title(f"floor (min_crown_px): {summary['floor_px']:g} px; bars: 95 % interval over segments")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sim", type=Path, help="A windcam sim campaign (fixed camera).")
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--scales", default="1,0.5,0.35,0.25,0.18,0.13,0.09")
    ap.add_argument("--reference-px", type=float, default=64.0)
    ap.add_argument("--max-videos", type=int, default=None)
    ap.add_argument("--model", default="default")
    ap.add_argument("--rows", type=Path, default=None, help="An earlier run's crowns.csv: summarise it again.")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(name)s: %(message)s")
    args.out.mkdir(parents=True, exist_ok=True)
    if args.rows is not None:  # summarise an earlier run's rows again
        rows = pd.read_csv(args.rows)
    else:
        rows = read_campaign(args.sim, [float(s) for s in args.scales.split(",")], model=args.model,
                             max_videos=args.max_videos)
        rows.to_csv(args.out / "crowns.csv", index=False)
    summary = summarise(rows, reference_px=args.reference_px)
    (args.out / "crown_size.json").write_text(json.dumps(summary, indent=1) + "\n")
    plot(summary, args.out / "crown_size.png")
    print(json.dumps(summary, indent=1))
    return summary


if __name__ == "__main__":
    main()
