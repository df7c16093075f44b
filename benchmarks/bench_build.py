"""Dataset build throughput against decoding alone, peak memory on a long video, and the
naive per-clip-decoding approach.

1. Throughput: simulated phase1 videos (1280x720, 30 fps, encoded like a camera's with
   x264 veryfast) are built into a dataset (single process) and, as the baseline in the
   same run, decoded with PyAV without any processing (same threading); interleaved, best
   of 3. Target (issue #4): build frames/s >= 0.8 x decode frames/s.
2. Naive baseline: for each clip, open the video, seek to the clip and decode its frames
   (what a per-clip cutter does), timed on the first clips of one video and extrapolated.
3. Peak RSS (``--rss-hours 1``): a long synthetic 1920x1080 30 fps video (a scrolling
   texture with a swaying shape, written once to a cache folder) is built in a child
   process that reports its own peak resident memory (``VmHWM``). Target: <= 1 GB for 1 h.

    python benchmarks/bench_build.py [--minutes 1] [--days 4] [--rss-hours 0]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import av
import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).parent))
from _util import machine
from windcam.clips import ClipSpec
from windcam.config import validate_config
from windcam.dataset import DatasetConfig, build_dataset
from windcam.features import crop_box, preprocess
from windcam.sim import SimConfig, run_sim
from windcam.video.reader import luma


def decode_only(paths: list[Path]) -> tuple[int, float]:
    n = 0
    t0 = time.perf_counter()
    for p in paths:
        with av.open(str(p)) as c:
            s = c.streams.video[0]
            s.thread_type = "AUTO"
            for _ in c.decode(s):
                n += 1
    return n, time.perf_counter() - t0


def naive_per_clip(path: Path, clips: int) -> float:
    """Seconds per clip when every clip opens, seeks and decodes its own frames."""
    spec = ClipSpec()
    t0 = time.perf_counter()
    for start in spec.window_starts(clips * spec.stride_s + spec.clip_s)[:clips]:
        end = start + spec.clip_s
        targets = spec.sample_instants(start)
        with av.open(str(path)) as c:
            s = c.streams.video[0]
            s.thread_type = "AUTO"
            c.seek(int(start / s.time_base), stream=s, backward=True, any_frame=False)
            frames = []
            for f in c.decode(s):
                t = float(f.pts * s.time_base)
                if t >= end:
                    break
                if t >= start - 0.02:
                    frames.append((t, f))
            box = crop_box(f.width, f.height, size=spec.crop_size)
            times = np.array([t for t, _ in frames])
            for t in targets:
                preprocess(luma(frames[int(np.argmin(np.abs(times - t)))][1]), box, spec.out_size)
    return (time.perf_counter() - t0) / clips


def long_video(path: Path, hours: float) -> Path:
    """A synthetic 1080p30 H.264 video: a scrolling texture and a swaying dark shape."""
    if path.is_file():
        return path
    from windcam.video.writer import VideoWriter

    rng = np.random.default_rng(0)
    w, h = 1920, 1080
    base = (rng.random((h // 8, (w + 256) // 8)) * 200 + 30).astype(np.uint8)
    base = np.kron(base, np.ones((8, 8), np.uint8))
    import cv2

    tex = cv2.cvtColor(cv2.GaussianBlur(base, (0, 0), 2), cv2.COLOR_GRAY2RGB)
    n = int(hours * 3600 * 30)
    with VideoWriter(path, width=w, height=h, fps=30, crf=28, preset="ultrafast", threads=2) as out:
        for i in range(n):
            o = (i // 2) % 256
            frame = np.ascontiguousarray(tex[:, o: o + w])
            x = int(w / 2 + 200 * np.sin(i / 30 * 2 * np.pi * 0.4))
            cv2.circle(frame, (x, h // 2), 180, (20, 60, 20), -1)
            out.write(frame)
    return path


def rss_build(video: Path, start: pd.Timestamp, hours: float, tmp: Path) -> tuple[float, float, int]:
    """Build a dataset from ``video`` in a child process; (peak RSS MB, seconds, clips)."""
    station = tmp / "wind.csv"
    t = pd.date_range(start - pd.Timedelta(hours=1), periods=int(hours) + 3, freq="1h", tz="UTC")
    pd.DataFrame({"time_utc": t.strftime("%Y-%m-%dT%H:%M:%SZ"), "wind_kmh": np.linspace(5, 20, t.size)}).to_csv(
        station, index=False)
    out = tmp / "rss_ds"
    code = textwrap.dedent(f"""
        from windcam.config import validate_config
        from windcam.dataset import DatasetConfig, build_dataset
        cfg = validate_config(DatasetConfig, {{"videos": [{str(video)!r}], "station": [{str(station)!r}],
              "start_times": {{{video.name!r}: {start.isoformat()!r}}}}})
        s = build_dataset(cfg, {str(out)!r})
        # VmHWM: this process's own peak (ru_maxrss would include the parent's pages at fork)
        hwm = [l for l in open("/proc/self/status") if l.startswith("VmHWM")][0].split()[1]
        print(s.kept, hwm)
    """)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"RSS build failed: {proc.stderr[-2000:]}")
    kept, hwm_kb = proc.stdout.split()[-2:]
    return int(hwm_kb) / 1024.0, wall, int(kept)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--minutes", type=float, default=1.0, help="minutes per simulated video")
    parser.add_argument("--days", type=int, default=4, help="simulated videos")
    parser.add_argument("--naive-clips", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--preset", default="veryfast", help="x264 preset of the simulated footage")
    parser.add_argument("--rss-hours", type=float, default=0.0, help="length of the long video (0: skip)")
    parser.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "windcam_bench")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        sim = tmp / "sim"
        # camera-like encoding (x264 veryfast: CABAC, B-frames), as footage from a real camera
        result = run_sim(SimConfig(preset="phase1", days=args.days, minutes=args.minutes, seed=1,
                                   occluders_per_min=0.5, defocus_per_min=0.5, x264_preset=args.preset), sim)
        decode_only(result.videos[:1])  # warm the page cache
        cfg = validate_config(DatasetConfig, {"videos": [str(p) for p in result.videos],
                                              "station": [str(p) for p in result.station_files]})
        t_dec = t_build = float("inf")
        for k in range(args.repeat):  # interleaved, best of each: the machine is shared
            n_dec, t = decode_only(result.videos)
            t_dec = min(t_dec, t)
            t0 = time.perf_counter()
            summary = build_dataset(cfg, tmp / f"ds{k}")
            t_build = min(t_build, time.perf_counter() - t0)
        fps_dec, fps_build = n_dec / t_dec, summary.frames / t_build
        print(f"videos: {len(result.videos)} x {args.minutes:g} min, 1280x720 30 fps (x264 {args.preset}), "
              f"{n_dec} frames, {summary.kept} clips kept of {summary.windows}")
        print(f"decode only (PyAV, threaded): {fps_dec:8.1f} frames/s")
        print(f"windcam dataset build:        {fps_build:8.1f} frames/s  ({summary.windows / t_build:.1f} clips/s)")
        ratio = fps_build / fps_dec
        print(f"ratio build/decode: {ratio:.2f} (target >= 0.8) -> {'PASS' if ratio >= 0.8 else 'FAIL'}")
        n_naive = max(1, min(args.naive_clips, summary.windows // len(result.videos)))
        per_clip = naive_per_clip(result.videos[0], n_naive)
        naive_fps = summary.frames / (per_clip * summary.windows)
        print(f"naive per-clip decoding:      {naive_fps:8.1f} frames/s equivalent ({per_clip * 1e3:.0f} ms/clip); "
              f"build is {fps_build / naive_fps:.1f}x faster")
        if args.rss_hours > 0:
            args.cache.mkdir(parents=True, exist_ok=True)
            video = long_video(args.cache / f"long_{args.rss_hours:g}h_1080p30.mp4", args.rss_hours)
            rss, wall, kept = rss_build(video, pd.Timestamp("2024-05-01T10:00:00Z"), args.rss_hours, tmp)
            frames = int(args.rss_hours * 3600 * 30)
            print(f"long video: {args.rss_hours:g} h 1920x1080 30 fps ({frames} frames): build {wall:.0f} s "
                  f"({frames / wall:.0f} frames/s), {kept} clips, peak RSS {rss:.0f} MB (target <= 1024) -> "
                  f"{'PASS' if rss <= 1024 else 'FAIL'}")
        print(json.dumps({"decode_fps": fps_dec, "build_fps": fps_build, "ratio": ratio, "naive_fps": naive_fps}))


if __name__ == "__main__":
    main()
