"""What the shipped defaults read on real footage (the development clips): per clip, the
segments read, the median and range of the fused wind, and the crowns of its map.

    python benchmarks/real_footage.py [CLIP ...] [--detector default|vegetation]

Default clips: tests/data/video/tree_window.mp4 and every .mp4 in ../shared/real/ (research
footage for checks here, never copied into the project; see its SOURCES.md).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

from windcam.estimate.config import EstimateConfig
from windcam.estimate.video import estimate_video

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("clips", nargs="*", type=Path)
    ap.add_argument("--detector", default="default")
    args = ap.parse_args(argv)
    real = sorted((ROOT.parent / "shared" / "real").glob("*.mp4"))
    clips = args.clips or [ROOT / "tests" / "data" / "video" / "tree_window.mp4", *real]
    print("| clip | detector | segments read | median km/h | range km/h | crowns (confidence) |")
    print("| --- | --- | --- | --- | --- | --- |")
    for clip in clips:
        with tempfile.TemporaryDirectory() as tmp:
            r = estimate_video(clip, Path(tmp) / "e", detector=args.detector, start_utc="2024-06-01T12:00:00Z",
                               annotate=False)
            doc = json.loads((Path(tmp) / "e" / "crowns.json").read_text())
        w = r.segments["wind_kmh"].to_numpy()
        ok = np.isfinite(w)
        crowns = ", ".join(f"{c['crown_id']}: {tuple(round(v) for v in c['xyxy'])} ({c['confidence']:.2f})"
                           for c in doc["crowns"] if c["confidence"] >= EstimateConfig().c_min) or "–"
        rng = f"{w[ok].min():.1f}–{w[ok].max():.1f}" if ok.any() else "–"
        med = f"{np.median(w[ok]):.1f}" if ok.any() else "–"
        print(f"| {clip.name} | {args.detector} | {ok.sum()} of {len(w)} | {med} | {rng} | {crowns} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
