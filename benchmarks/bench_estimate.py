"""End-to-end speed of ``windcam estimate`` (issues #12, #29): real-time factor (video
seconds per wall second, decoding included) on simulated 30 fps ``phase2`` videos with 5
trees, at 1280×720 and 1920×1080, 2 threads, with a per-stage breakdown (survey, decode,
detect, track, crop, flow, cnn, write). Targets: ≥ 3× at 720p30 and ≥ 1× at 1080p30.

Three runs per size: a fixed camera with the crown map (the default: a first pass gathers
detections on every 2nd sampled frame, the second pass reads the map without detecting),
the same video with per-segment SORT (``crowns.mode: sort``, the seed's route: the
baseline of the ratio), and a moving vehicle (camera auto: no still map, so SORT reuses the
survey's detections and detects the other frames).

    python benchmarks/bench_estimate.py [--model default] [--detector default] [--seconds 32.4] [--sizes 1280x720]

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

STAGES = ("survey", "decode", "detect", "track", "crop", "flow", "cnn", "write")
RUNS = (("fixed, SORT (baseline)", 0.0, "sort"), ("fixed, crown map", 0.0, "map"), ("vehicle 6 m/s, auto", None, "map"))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default="default", help="motion model: default (shipped, ONNX Runtime), "
                                                       ".safetensors or .onnx")
    ap.add_argument("--detector", default="default")
    ap.add_argument("--seconds", type=float, default=32.4, help="video length (12 segments of 2.7 s)")
    ap.add_argument("--no-video", action="store_true", help="skip annotated.mp4")
    ap.add_argument("--sizes", default="1280x720,1920x1080", help="frame sizes, WxH[,WxH…] (the smoke test: "
                                                                  "320x180 with --seconds 2.7)")
    args = ap.parse_args(argv)
    backend, path = resolve_motion_model(args.model)
    print(f"machine: {machine()}, 2 threads; detector {args.detector}, model {path} ({backend})")
    print("| video | route | video s | wall s | real-time factor | ÷ SORT | " + " | ".join(STAGES) + " | open |")
    print("| --- | --- | --- | --- | --- | --- | " + " | ".join("---" for _ in STAGES) + " | --- |")
    sizes = [tuple(int(v) for v in size.split("x")) for size in args.sizes.split(",")]
    for w, h in sizes:
        with tempfile.TemporaryDirectory() as tmp:
            base = None
            for label, speed, mode in RUNS:
                cfg = SimConfig(preset="phase2", days=1, minutes=args.seconds / 60, fps=30, width=w, height=h,
                                n_trees=5, seed=5, start_date="2024-06-01", end_date="2024-06-02", threads=2,
                                vehicle_speed_mps=speed)
                sim = Path(tmp) / f"sim_{speed}"
                if not sim.exists():
                    run_sim(cfg, sim)
                video = sorted((sim / "videos").glob("*.mp4"))[0]
                est = EstimateConfig.model_validate({"threads": 2, "crowns": {"mode": mode}})
                t0 = time.perf_counter()
                result = estimate_video(video, Path(tmp) / f"out_{mode}_{speed}", model=path, detector=args.detector,
                                        backend="auto", cfg=est, annotate=not args.no_video)
                wall = time.perf_counter() - t0
                base = wall if mode == "sort" else base
                s = result.seconds
                cells = " | ".join(f"{s.get(k, 0.0):.2f}" for k in STAGES)
                rest = wall - sum(s.values())
                ratio = f"{wall / base:.2f}" if base and mode == "map" and speed == 0.0 else "–"
                print(f"| {w}x{h} 30 fps | {label} | {args.seconds:.1f} | {wall:.1f} | {args.seconds / wall:.2f}x | "
                      f"{ratio} | {cells} | {rest:.2f} |", flush=True)


if __name__ == "__main__":
    main()
