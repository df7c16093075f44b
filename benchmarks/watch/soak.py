"""Soak: `windcam watch` on an RTSP stream for an hour (issue #34).

A clip (by default a simulated 60 s phase-2 scene at 1280×720, 30 fps) is looped into one
long MP4 (``ffmpeg -stream_loop``, no re-encoding) and served in real time by GStreamer's
RTSP server on loopback (tests/watch/rtsp_server.py). `windcam watch` (the CLI, shipped
defaults) reads it; the benchmark samples the watch's RSS and CPU time every 10 s and
times each JSON line against its segment's end (``t_end_utc`` on the arrival clock, which
starts when the first frame arrives) and reads the watch's own latency (its last frame
decoded → row written, ``watch.json``).

Prints: segments written / expected (real time; the baseline is the stream's own clock),
skipped (behind) and lost, the CPU share the watch used of its wall time, RSS at 5 min and
at the end (growth), and the latency from segment end to JSON line (median, p95).

    .venv/bin/python benchmarks/watch/soak.py --minutes 60 --out /tmp/soak/run

(the smoke test: ``--minutes 0.1 --sample-s 2 --clip tests/data/video/tree_window.mp4``).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[2]


def _clip(work: Path) -> Path:
    sim = work / "sim"
    videos = sorted((sim / "videos").glob("*.mp4")) if sim.is_dir() else []
    if not videos:
        subprocess.run([sys.executable, "-m", "windcam.cli", "sim", "--preset", "phase2", "--days", "1", "--minutes",
                        "1", "--size", "1280x720", "--fps", "30", "--seed", "5", "--out", str(sim), "--overwrite"],
                       check=True)
        videos = sorted((sim / "videos").glob("*.mp4"))
    return videos[0]


def _looped(clip: Path, minutes: float, work: Path) -> Path:
    from windcam.video.reader import probe

    loops = max(1, int(np.ceil(minutes * 60 / probe(clip).duration_s)))
    out = work / f"looped_{loops}.mp4"
    if not out.is_file():
        subprocess.run([shutil.which("ffmpeg") or "ffmpeg", "-loglevel", "error", "-y", "-stream_loop",
                        str(loops - 1), "-i", str(clip), "-c", "copy", str(out)], check=True)
    return out


def _proc_stats(pid: int) -> tuple[float, float]:
    """(RSS MiB, CPU seconds) of a process and its threads."""
    rss = 0.0
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            rss = int(line.split()[1]) / 1024
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    tick = os.sysconf("SC_CLK_TCK")
    return rss, (int(fields[11]) + int(fields[12])) / tick


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=60.0)
    ap.add_argument("--clip", type=Path, help="The clip to loop (default: a simulated 720p30 scene).")
    ap.add_argument("--out", type=Path, default=Path("/tmp/windcam-soak"))
    ap.add_argument("--port", type=int, default=8654)
    ap.add_argument("--sample-s", type=float, default=10.0, help="seconds between RSS and CPU samples")
    args = ap.parse_args(argv)
    work = args.out
    work.mkdir(parents=True, exist_ok=True)
    clip = args.clip or _clip(work)
    long = _looped(clip, args.minutes, work)
    server = subprocess.Popen(["/usr/bin/python3", str(ROOT / "tests" / "watch" / "rtsp_server.py"), str(long),
                               str(args.port)], stdout=subprocess.PIPE, text=True)
    assert server.stdout is not None and server.stdout.readline().strip() == "ready"
    out = work / "watch"
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.time()
    watch = subprocess.Popen([sys.executable, "-m", "windcam.cli", "watch", f"rtsp://127.0.0.1:{args.port}/trees",
                              "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    samples: list[tuple[float, float, float]] = []
    lines: list[tuple[float, dict]] = []

    def read() -> None:
        assert watch.stdout is not None
        for line in watch.stdout:
            lines.append((time.time(), json.loads(line)))

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    deadline = t0 + args.minutes * 60 + 5
    try:
        while time.time() < deadline and watch.poll() is None:
            rss, cpu = _proc_stats(watch.pid)
            samples.append((time.time() - t0, rss, cpu))
            time.sleep(args.sample_s)
    finally:
        watch.terminate()
        watch.wait(timeout=60)
        server.kill()
    reader.join(timeout=10)
    rows = [r for _, r in lines]
    from windcam.clips import ClipSpec

    clip_s = ClipSpec().clip_s
    expected = int(args.minutes * 60 / clip_s)
    latency = np.array([w - pd.Timestamp(r["t_end_utc"]).timestamp() for w, r in lines if r["n_trees"] > 0])
    frame = pd.DataFrame(samples, columns=["t_s", "rss_mib", "cpu_s"])
    at5 = frame.loc[frame["t_s"] >= min(300.0, frame["t_s"].max()), "rss_mib"].iloc[0]
    cpu_share = (frame["cpu_s"].iloc[-1] - frame["cpu_s"].iloc[0]) / max(frame["t_s"].iloc[-1] - frame["t_s"].iloc[0],
                                                                         1e-9)
    doc = {"minutes": args.minutes, "stream": "1280x720 30 fps H.264 over RTSP (loopback)", "rows": len(rows),
           "expected_rows": expected, "with_estimate": int(sum(r["n_trees"] > 0 for r in rows)),
           "behind": int(sum(r["reason"].startswith("skipped") for r in rows)),
           "lost": int(sum(r["reason"] == "stream lost" for r in rows)),
           "cpu_share_of_2_cores": round(float(cpu_share) / 2, 3),
           "rss_mib_at_5_min": round(float(at5), 1), "rss_mib_end": round(float(frame["rss_mib"].iloc[-1]), 1),
           "rss_growth_mib_after_5_min": round(float(frame["rss_mib"].iloc[-1] - at5), 1),
           "latency_s_median": round(float(np.median(latency)), 3) if latency.size else None,
           "latency_s_p95": round(float(np.percentile(latency, 95)), 3) if latency.size else None}
    inner = json.loads((out / "watch.json").read_text())
    doc.update(decode_to_row_s_median=inner.get("latency_s_median"), decode_to_row_s_p95=inner.get("latency_s_p95"))
    (work / "soak.json").write_text(json.dumps(doc, indent=2) + "\n")
    frame.to_csv(work / "rss.csv", index=False)
    print(json.dumps(doc, indent=2))
    print(f"real time: {len(rows)} / {expected} segments (ratio {len(rows) / max(expected, 1):.3f}); "
          f"RSS growth after 5 min {doc['rss_growth_mib_after_5_min']} MiB; latency median "
          f"{doc['latency_s_median']} s, p95 {doc['latency_s_p95']} s")


if __name__ == "__main__":
    main()
