"""Small helpers shared by the benchmarks: best-of-N timing, a machine line and a still clip."""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Callable
from pathlib import Path


def best_of(fn: Callable[[], object], *, repeat: int = 5) -> float:
    """Fastest wall time of ``repeat`` calls, seconds."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def machine() -> str:
    return f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def still_clip(src: Path, out: Path, *, seconds: float = 11.0, sigma: float = 2.0, crf: int = 28,
               seed: int = 0) -> Path:
    """A still scene of ``src``: its first frame repeated for ``seconds`` at its own rate (at
    most 30 fps), with fresh sensor noise (σ ``sigma`` grey levels) in every frame, through
    H.264 at ``crf``: the frames differ only by noise and compression (issue #43)."""
    import av
    import numpy as np

    from windcam.video.writer import VideoWriter

    with av.open(str(src)) as c:
        stream = c.streams.video[0]
        fps = min(float(stream.average_rate or 25), 30.0)
        first = next(c.decode(video=0)).to_ndarray(format="bgr24")
    h, w = first.shape[0] - first.shape[0] % 2, first.shape[1] - first.shape[1] % 2
    first = first[:h, :w].astype(np.float32)
    rng = np.random.default_rng(seed)
    with VideoWriter(out, width=w, height=h, fps=fps, crf=crf) as writer:
        for _ in range(int(round(seconds * fps))):
            writer.write(np.clip(first + rng.normal(0, sigma, first.shape[:2])[..., None], 0, 255).astype(np.uint8),
                         bgr=True)
    return out
