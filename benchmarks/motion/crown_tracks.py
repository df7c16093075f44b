"""Moving-camera training crowns cut along *detected* tracks: every crown that
``windcam estimate`` would hand to a moving-camera model, cut as it would cut it.

    python benchmarks/motion/crown_tracks.py SIM_DIR OUT_DIR [--step-s 1.35] [--detector default]

For each session video, every ``--step-s`` a segment of the motion model's sampling
(``ClipSpec``: 20 frames over 2.7 s) is detected (the shipped detector by default) and
tracked with SORT by the estimate's own code (``windcam.estimate.pipeline.segment_crowns``,
which ``windcam dataset build`` with ``crowns: detect`` also calls: the kept share, the
camera test, the moving window's centre in view). Each kept crown
whose window follows a moving camera becomes one piece: every frame of the segment (plus
one) cropped along the estimate's own moving-camera window
(``windcam.estimate.run.tree_frames``: fitted on the boxes clear of the frame's edge,
sub-pixel, edge pixels repeated past the frame) at 224x224, with a JSON sidecar holding its
UTC start, so ``windcam dataset build`` labels it by the station and splits it by day like
any tripod video. The pieces hold what the estimate meets: the detector's boxes, crowns
entering and leaving the frame, crowns crossing each other (pieces cut along the true boxes
of wholly visible crowns read the vehicle worse: docs/notes/vehicle.md).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from windcam.clips.spec import ClipSpec
from windcam.detect import open_detector
from windcam.estimate.config import EstimateConfig
from windcam.estimate.pipeline import Crowns, segment_crowns
from windcam.estimate.run import tree_frames
from windcam.estimate.segments import Segment
from windcam.video.names import parse_start_utc
from windcam.video.reader import iter_frames
from windcam.video.writer import VideoWriter

SIZE = 224


def write_pieces(video: Path, out: Path, detector, *, spec: ClipSpec, cfg: EstimateConfig, step_s: float) -> int:
    """Cut one video's pieces; their count."""
    start = parse_start_utc(video.name)
    times, bgr = [], []
    for pts, frame in iter_frames(video):
        times.append(pts)
        bgr.append(frame.to_ndarray(format="bgr24"))
    t = np.asarray(times) - times[0]
    fps = (len(t) - 1) / max(t[-1], 1e-9)
    n = int(np.ceil(spec.clip_s * fps)) + 1
    k_inst = np.round(spec.sample_offsets_s() * fps).astype(int)
    piece_spec = spec.model_copy(update={"out_size": SIZE})
    count = 0
    for a in range(0, len(t) - n + 1, max(int(round(step_s * fps)), 1)):
        idx = a + k_inst
        seg = Segment(count, float(t[a]), t[idx], [bgr[i] for i in idx],
                      [cv2.cvtColor(bgr[i], cv2.COLOR_BGR2GRAY) for i in idx])
        for track, cam in zip(*segment_crowns(seg, detector, Crowns(), cfg), strict=True):
            if cam != "moving":
                continue
            crops, _ = tree_frames(bgr[a:a + n], t[idx[track.frames]], track.xyxy, t[a:a + n],
                                   spec=piece_spec, camera="moving", order=cfg.fit_order)
            name = out / f"{video.stem}_f{a:05d}_t{track.track_id:02d}.mp4"
            with VideoWriter(name, width=SIZE, height=SIZE, fps=fps, crf=12) as w:
                for im in crops:
                    w.write(im, bgr=True)
            t0 = start + pd.Timedelta(seconds=float(t[a]))
            name.with_suffix(".json").write_text(json.dumps({"start_utc": t0.isoformat()}))
            count += 1
    return count


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sim", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--step-s", type=float, default=1.35)
    ap.add_argument("--detector", default="default")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    detector = open_detector(args.detector)
    spec, cfg = ClipSpec(), EstimateConfig()
    total = 0
    for video in sorted((args.sim / "videos").glob("*.mp4")):
        done = args.out / f".{video.stem}.done"  # resumes: a video's pieces are cut once
        if done.is_file():
            continue
        n = write_pieces(video, args.out, detector, spec=spec, cfg=cfg, step_s=args.step_s)
        done.write_text(f"{n}\n")
        total += n
        print(f"{video.name}: {n} pieces", flush=True)
    print(f"{total} crown pieces cut into {args.out}")


if __name__ == "__main__":
    main()
