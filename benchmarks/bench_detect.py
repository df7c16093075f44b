"""Detector speed on 1280×720 frames, 2 threads (issue #11).

ms/frame of each backend at imgsz 640, square (640×640) and rectangular (384×640), and at
the shipped model's own size (320, rectangular: 192×320):

- **yolo**: Ultralytics' own ``predict`` on the ``.pt`` (its letterbox, NMS, threads);
- **onnx**: windcam's ONNX Runtime path (own letterbox and NMS, batch 1 and 8);
- **vegetation**: the training-free detector.

Target: the ONNX path no slower than Ultralytics' predict timed in the same run (the ratio
onnx / yolo is printed; below 1 is faster). Frames: a simulated ``phase2`` scene.

    python benchmarks/bench_detect.py [--weights default] [--repeat 5] [--size 1280x720]

``--size`` sets the simulated frames' size (the smoke test: 320x180).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _util import best_of, machine
from windcam.detect import DetectConfig, open_detector, resolve_weights

THREADS = 2


def sim_frames(n: int = 8, width: int = 1280, height: int = 720) -> list[np.ndarray]:
    import av

    from windcam.sim.config import SimConfig
    from windcam.sim.run import run_sim

    with tempfile.TemporaryDirectory() as tmp:
        cfg = SimConfig(preset="phase2", days=1, minutes=n / 600, fps=10, width=width, height=height, seed=11,
                        start_date="2024-06-01", end_date="2024-06-02")
        result = run_sim(cfg, Path(tmp) / "sim")
        with av.open(str(result.videos[0])) as c:
            return [f.to_ndarray(format="bgr24") for f in c.decode(video=0)][:n]


def per_frame_ms(detector, frames: list[np.ndarray], *, batch: int, repeat: int) -> float:
    def run() -> None:
        for i in range(0, len(frames), batch):
            detector.detect(frames[i:i + batch])

    detector.detect(frames[:batch])  # warm-up
    return best_of(run, repeat=repeat) / len(frames) * 1000


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--weights", default="default")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--size", default="1280x720", help="frame size, WxH")
    args = ap.parse_args(argv)
    width, height = (int(v) for v in args.size.split("x"))
    frames = sim_frames(width=width, height=height)
    _, pt = resolve_weights(args.weights, "yolo")
    _, onnx = resolve_weights(args.weights, "onnx")
    print(f"machine: {machine()}, {THREADS} threads; {len(frames)} frames {width}x{height}")
    print("| input | yolo (Ultralytics predict) | onnx batch 1 | onnx batch 8 | onnx b1 / yolo | vegetation |")
    print("| --- | --- | --- | --- | --- | --- |")
    veg = per_frame_ms(open_detector("vegetation"), frames, batch=1, repeat=args.repeat)
    for size, rect, label in ((640, False, "640x640"), (640, True, "384x640"), (320, True, "192x320 (default)")):
        cfg = DetectConfig(imgsz=size, rect=rect, threads=THREADS, batch=1)
        yolo = per_frame_ms(open_detector(pt, backend="yolo", cfg=cfg), frames, batch=1, repeat=args.repeat)
        ort1 = per_frame_ms(open_detector(onnx, backend="onnx", cfg=cfg), frames, batch=1, repeat=args.repeat)
        cfg8 = cfg.model_copy(update={"batch": 8})
        ort8 = per_frame_ms(open_detector(onnx, backend="onnx", cfg=cfg8), frames, batch=8, repeat=args.repeat)
        print(f"| {label} | {yolo:.1f} ms | {ort1:.1f} ms | {ort8:.1f} ms | {ort1 / yolo:.2f} | {veg:.1f} ms |")


if __name__ == "__main__":
    main()
