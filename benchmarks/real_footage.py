"""What the shipped defaults read on real footage (the development clips): per clip, the
segments read, the median and range of the fused wind, and the crowns of its map.

    python benchmarks/real_footage.py [CLIP ...] [--detector default|vegetation] [--model default]
    python benchmarks/real_footage.py --stills                    (and a noisy still of each)
    python benchmarks/real_footage.py --flow-baseline DATASET     (also the classical baseline)

``--stills`` also reads a still scene of each clip (:func:`_util.still_clip`: its first frame
repeated for 11 s with fresh sensor noise, σ 2 grey levels, through H.264): a tree that does
not move, which a reader of motion reads as calm (issue #43: ≤ 3 km/h for every crown).

With ``--flow-baseline`` the same crowns of the same segments are also read by the classical
flow baseline (the isotonic curve of a crown window's mean flow, fitted on ``DATASET``'s
train split, as ``windcam bench`` and ``benchmarks/motion/conditions.py`` fit it; for the
shipped ``default``, DATASET is the fine-tuning dataset of ``run_capture.sh``) and printed
beside the model's readings.

Default clips: tests/data/video/tree_window.mp4 and every .mp4 in ../shared/real/ (research
footage for checks here, never copied into the project; see its SOURCES.md).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

from _util import still_clip
from windcam.estimate.config import EstimateConfig
from windcam.estimate.video import estimate_video

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("clips", nargs="*", type=Path)
    ap.add_argument("--detector", default="default")
    ap.add_argument("--model", default="default", help="the motion model (a shipped name or a file)")
    ap.add_argument("--stills", action="store_true", help="also read a noisy still of each clip")
    ap.add_argument("--flow-baseline", type=Path, default=None, metavar="DATASET",
                    help="also read the clips with the flow baseline fitted on DATASET's train split")
    args = ap.parse_args(argv)
    real = sorted((ROOT.parent / "shared" / "real").glob("*.mp4"))
    clips = args.clips or [ROOT / "tests" / "data" / "video" / "tree_window.mp4", *real]
    print("| clip | detector | segments read | median km/h | range km/h | largest tree km/h | crowns (confidence) |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for clip in clips:
        with tempfile.TemporaryDirectory() as tmp:
            for name, path in [(clip.name, clip)] + ([(f"still of {clip.name}", None)] if args.stills else []):
                if path is None:
                    path = still_clip(clip, Path(tmp) / "still.mp4")
                print(_row(name, path, Path(tmp) / name, args.detector, args.model), flush=True)
    if args.flow_baseline is not None:
        side_by_side(clips, args.flow_baseline, args.detector, args.model)
    return 0


def _row(name: str, clip: Path, out: Path, detector: str, model: str) -> str:
    """One clip's table row: what the estimate read, its largest per-tree reading, its crowns."""
    r = estimate_video(clip, out, detector=detector, model=model, start_utc="2024-06-01T12:00:00Z", annotate=False)
    doc = json.loads((out / "crowns.json").read_text())
    crowns = ", ".join(f"{c['crown_id']}: {tuple(round(v) for v in c['xyxy'])} ({c['confidence']:.2f})"
                       for c in doc["crowns"] if c["confidence"] >= EstimateConfig().c_min) or "–"
    top = f"{r.trees['wind_kmh'].max():.1f}" if len(r.trees) else "–"
    return f"| {name} | {detector} | {_summary(r.segments['wind_kmh'])} | {top} | {crowns} |"


def side_by_side(clips: list[Path], dataset: Path, detector_name: str, model_name: str) -> None:
    """Each clip read by the shipped model and by the flow baseline, on the same crowns."""
    from windcam.estimate.pipeline import iter_estimates, open_crowns, open_estimate_detector
    from windcam.estimate.run import MotionModel, open_motion_model
    from windcam.evaluate.baselines import FlowBaselineBackend, dataset_flow_features, fit_flow_baseline
    from windcam.video.reader import probe

    cfg = EstimateConfig()
    train = dataset_flow_features(dataset, "train")
    baseline = fit_flow_baseline(train["flow_mean"].to_numpy(), train["wind_kmh"].to_numpy())
    model, cnn = open_motion_model(model_name, threads=cfg.threads), open_motion_model("default-cnn", threads=1)
    models = {model_name: model,  # the baseline reads the mean of the CNN's flow channel, over the CNN's crop
              "flow baseline": MotionModel(FlowBaselineBackend(baseline, norm=cnn.norm, header=cnn.net.header),
                                           cnn.norm, cnn.spec)}
    detector = open_estimate_detector(detector_name, cfg=cfg)
    print("\n| clip | reader | segments read | median km/h | range km/h |\n| --- | --- | --- | --- | --- |")
    for clip in clips:
        info = probe(clip)
        crowns = open_crowns(clip, model.spec, detector, cfg, frame_wh=(info.width, info.height))
        winds: dict[str, list[float]] = {name: [] for name in models}
        for _, per_model in iter_estimates(clip, detector, models, cfg, crowns=crowns):
            for name, est in per_model.items():
                winds[name].append(est.fused.wind_kmh)
        for name, values in winds.items():
            print(f"| {clip.name} | {name} | {_summary(values)} |", flush=True)


def _summary(winds) -> str:
    """``segments read | median | range`` cells of one clip's fused winds (NaN: not read)."""
    w = np.asarray(winds, np.float64)
    ok = np.isfinite(w)
    if not ok.any():
        return f"0 of {len(w)} | – | –"
    return f"{ok.sum()} of {len(w)} | {np.median(w[ok]):.1f} | {w[ok].min():.1f}–{w[ok].max():.1f}"


if __name__ == "__main__":
    raise SystemExit(main())
