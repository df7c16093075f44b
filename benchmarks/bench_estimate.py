"""End-to-end speed of ``windcam estimate`` (issue #12): real-time factor (video seconds per
wall second, decoding included) on simulated 30 fps ``phase2`` videos with 5 trees, at
1280×720 and 1920×1080, 2 threads, with a per-stage breakdown (decode, detect, track,
crop, flow, cnn, write). Targets: ≥ 3× at 720p30 and ≥ 1× at 1080p30.

    python benchmarks/bench_estimate.py [--model default] [--detector default] [--seconds 32.4]

"open" is the wall time outside the stages (importing, opening the models, probing the
video): a fixed cost per video, so a short clip understates the steady-state factor.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _util import machine
from windcam.estimate.config import EstimateConfig
from windcam.estimate.video import estimate_video
from windcam.models.shipped import resolve_motion_model
from windcam.sim.config import SimConfig
from windcam.sim.run import run_sim

STAGES = ("decode", "detect", "track", "crop", "flow", "cnn", "write")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default="default", help="motion model: default (shipped, ONNX Runtime), "
                                                       ".safetensors or .onnx")
    ap.add_argument("--detector", default="default")
    ap.add_argument("--seconds", type=float, default=32.4, help="video length (12 segments of 2.7 s)")
    ap.add_argument("--no-video", action="store_true", help="skip annotated.mp4")
    args = ap.parse_args()
    backend, path = resolve_motion_model(args.model)
    print(f"machine: {machine()}, 2 threads; detector {args.detector}, model {path} ({backend})")
    print("| video | video s | wall s | real-time factor | " + " | ".join(STAGES) + " | open |")
    print("| --- | --- | --- | --- | " + " | ".join("---" for _ in STAGES) + " | --- |")
    for w, h in ((1280, 720), (1920, 1080)):
        with tempfile.TemporaryDirectory() as tmp:
            cfg = SimConfig(preset="phase2", days=1, minutes=args.seconds / 60, fps=30, width=w, height=h, n_trees=5,
                            seed=5, start_date="2024-06-01", end_date="2024-06-02", threads=2)
            video = run_sim(cfg, Path(tmp) / "sim").videos[0]
            t0 = time.perf_counter()
            result = estimate_video(video, Path(tmp) / "out", model=path, detector=args.detector, backend=backend,
                                    cfg=EstimateConfig(threads=2), annotate=not args.no_video)
            wall = time.perf_counter() - t0
            s = result.seconds
            cells = " | ".join(f"{s.get(k, 0.0):.2f}" for k in STAGES)
            rest = wall - sum(s.values())
            print(f"| {w}x{h} 30 fps | {args.seconds:.1f} | {wall:.1f} | {args.seconds / wall:.2f}x | {cells} | "
                  f"{rest:.2f} |")


if __name__ == "__main__":
    main()
