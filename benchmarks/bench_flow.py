"""The flow channel's time per clip (20 x 224 x 224 uint8) on 2 threads.

Times :func:`windcam.features.flow_magnitude` with the seed's Farnebäck parameters on a
clip of a textured scene moving by ~1 px per sampled frame, against a baseline timed in
the same run: one bare ``cv2.calcOpticalFlowFarneback`` call on one frame pair (so the
ratio says how many pair-equivalents a clip costs; the ideal on 2 cores is 19 / 2 = 9.5).
Target (issue #7): <= 8 ms per clip on 2 threads. The moving-camera twin's variant
(``max_step_px``: pairs that sweep past left out of each pixel's mean) is timed beside it.

    python benchmarks/bench_flow.py [--repeat 20]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _util import best_of, machine
from windcam.clips import ClipSpec
from windcam.features import FlowParams, flow_magnitude


def moving_clip(spec: ClipSpec, step_px: float = 1.0) -> np.ndarray:
    rng = np.random.default_rng(0)
    size = spec.out_size
    base = cv2.GaussianBlur(rng.random((size + 64, size + 64)).astype(np.float32) * 255, (0, 0), 2.0)
    frames = []
    for k in range(spec.n_frames):
        shift = np.float32([[1, 0, k * step_px], [0, 1, 0.3 * k * step_px]])
        moved = cv2.warpAffine(base, shift, base.shape[::-1], flags=cv2.INTER_LINEAR)
        frames.append(np.clip(moved[32:32 + size, 32:32 + size], 0, 255).astype(np.uint8))
    return np.stack(frames)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=20)
    args = parser.parse_args()
    spec = ClipSpec()
    clip = moving_clip(spec)
    p = FlowParams()
    print(f"machine: {machine()}, OpenCV {cv2.__version__}")
    cv2.setNumThreads(1)
    pair = best_of(lambda: cv2.calcOpticalFlowFarneback(clip[0], clip[1], None, p.pyr_scale, p.levels, p.winsize,
                                                        p.iterations, p.poly_n, p.poly_sigma, 0), repeat=args.repeat)
    rows = []
    for threads in (1, 2):
        params = FlowParams(threads=threads)
        flow_magnitude(clip, params)  # warm-up
        t = best_of(lambda params=params: flow_magnitude(clip, params), repeat=args.repeat)
        rows.append((threads, t))
    swept = FlowParams(threads=2, max_step_px=2.0)
    limited = best_of(lambda: flow_magnitude(clip, swept), repeat=args.repeat)
    cv2.setNumThreads(2)
    inner = best_of(lambda: flow_magnitude(clip, FlowParams(threads=1)), repeat=args.repeat)
    print(f"baseline: one Farnebäck pair at {spec.out_size} px, 1 OpenCV thread: {pair * 1e3:.2f} ms")
    for threads, t in rows:
        print(f"flow_magnitude, {spec.n_frames} frames, threads={threads}: {t * 1e3:7.2f} ms/clip "
              f"= {t / pair:.1f} pair-equivalents")
    print(f"flow_magnitude, threads=1 with OpenCV's own 2 threads: {inner * 1e3:7.2f} ms/clip")
    print(f"flow_magnitude, threads=2, max_step_px=2: {limited * 1e3:7.2f} ms/clip "
          f"= {limited / rows[1][1]:.3f}x the same without the limit")
    best = min(t for _, t in rows[1:])
    print(f"2 threads: {best * 1e3:.1f} ms/clip (target <= 8 ms) -> {'PASS' if best <= 0.008 else 'FAIL'}")


if __name__ == "__main__":
    main()
