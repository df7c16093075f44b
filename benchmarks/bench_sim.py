"""Simulator throughput: rendered + encoded frames per second, on one core.

For phase1 (one tree, 30 fps) and phase2 (8 trees in view, 60 fps, moving camera) at
1280x720 and 640x360, with the v2 look (waving grass, drifting clouds, camera shake,
exposure flicker; x264 ultrafast with the loop filter on, CRF 23), times scene rendering
plus H.264 encoding of N seconds of video, and as a baseline in the same run, encoding
alone of the same frames (rendered beforehand into memory).
Target (issue #9): >= 40 fps for phase2 at 1280x720 with 8 trees and a moving background
on one core, deblocked preset.

    python benchmarks/bench_sim.py [--seconds 8] [--sizes 1280x720,640x360]

(the smoke test: ``--seconds 0.2 --sizes 320x180``).
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _util import machine

os.environ.setdefault("OMP_NUM_THREADS", "1")
import cv2

from windcam.sim import SimConfig
from windcam.sim.run import Synoptic, build_scene, plan_days
from windcam.sim.scene import project, render
from windcam.video.writer import VideoWriter


def bench(preset: str, width: int, height: int, seconds: float, tmp: Path) -> dict[str, float]:
    cfg = SimConfig(preset=preset, days=1, minutes=seconds / 60, seed=3, width=width, height=height,
                    leaf_density_range=(1, 1), fps=30.0 if preset == "phase1" else 60.0, crf=23,
                    x264_preset="ultrafast", randomize={"ground": {"grass": 1.0}, "jitter_px": (0.5, 0.5),
                                                        "flicker": (0.003, 0.003)})
    plans = plan_days(cfg)
    syn = Synoptic(cfg, plans, dt.date(2024, 1, 1), dt.date(2024, 7, 31))
    t0 = time.perf_counter()
    scene, _ = build_scene(cfg, plans[0], syn)
    proj = project(scene)
    setup = time.perf_counter() - t0
    path = tmp / f"{preset}_{width}.mp4"
    t0 = time.perf_counter()
    with VideoWriter(path, width=width, height=height, fps=scene.fps, crf=cfg.crf, preset=cfg.x264_preset,
                     threads=1, x264_options=cfg.x264_options()) as w:
        for frame in render(scene, proj):
            w.write(frame)
    full = time.perf_counter() - t0
    frames = [f.copy() for f in render(scene, proj)]
    t0 = time.perf_counter()
    with VideoWriter(tmp / "enc.mp4", width=width, height=height, fps=scene.fps, crf=cfg.crf,
                     preset=cfg.x264_preset, threads=1, x264_options=cfg.x264_options()) as w:
        for frame in frames:
            w.write(frame)
    enc = time.perf_counter() - t0
    n = scene.n_frames
    trees = float(proj.visible.sum(axis=0).mean())
    return {"fps": n / full, "encode_fps": n / enc, "ratio": enc / full, "trees": trees, "setup_s": setup,
            "mb": path.stat().st_size / 1e6}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seconds", type=float, default=8.0)
    parser.add_argument("--sizes", default="1280x720,640x360", help="frame sizes, WxH[,WxH…]")
    args = parser.parse_args(argv)
    sizes = [tuple(int(v) for v in size.split("x")) for size in args.sizes.split(",")]
    cv2.setNumThreads(1)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    print(f"machine: {machine()} (pinned to one core)")
    print(f"{'preset':8} {'size':>9} {'trees':>5} {'render+encode fps':>18} {'encode-only fps':>16} "
          f"{'ratio':>6} {'MB':>6}")
    with tempfile.TemporaryDirectory() as tmp:
        for preset in ("phase1", "phase2"):
            for w, h in sizes:
                r = bench(preset, w, h, args.seconds, Path(tmp))
                flag = ""
                if preset == "phase2" and w == 1280:
                    flag = "  target >= 40 fps: " + ("PASS" if r["fps"] >= 40 else "FAIL")
                print(f"{preset:8} {w:>4}x{h:<4} {r['trees']:5.1f} {r['fps']:18.1f} {r['encode_fps']:16.1f} "
                      f"{r['ratio']:6.2f} {r['mb']:6.1f}{flag}")


if __name__ == "__main__":
    main()
