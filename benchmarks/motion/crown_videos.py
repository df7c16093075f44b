"""Moving-camera training crowns: cut every tree of a simulated drive into short videos of
its crown window, as ``windcam estimate`` crops a tracked crown from a moving camera.

    python benchmarks/motion/crown_videos.py SIM_DIR OUT_DIR [--step-s 2.0]

For each session video and tree, every ``--step-s`` a piece of one clip's length (plus a
frame) is cut where the tree's true box (sway included, as a perfect detector sees it) and
its padded window stay whole in the frame and unoccluded; the window is
``windcam.estimate.windows.crop_windows`` with ``camera="moving"`` fitted on the clip's
sampled instants, exactly the estimate's call. Each piece is written at 224x224 with a
JSON sidecar holding its UTC start, so ``windcam dataset build`` labels it by the station
and splits it by day like any tripod video.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import av
import cv2
import numpy as np
import pandas as pd

from windcam.clips.spec import ClipSpec
from windcam.estimate.windows import crop_windows
from windcam.sim import read_truth
from windcam.video.names import parse_start_utc
from windcam.video.writer import VideoWriter

SIZE = 224


def pieces(truth: pd.DataFrame, *, fps: float, frame_wh: tuple[int, int], spec: ClipSpec, step_s: float
           ) -> list[tuple[int, int, np.ndarray]]:
    """(tree id, first frame, windows (n, 4)) of every piece that stays whole in view."""
    w, h = frame_wh
    n = int(np.ceil(spec.clip_s * fps)) + 1
    k_inst = np.round(spec.sample_offsets_s() * fps).astype(int)  # the frames a clip samples
    out = []
    for tree, g in truth.groupby("tree_id"):
        g = g.set_index("frame").sort_index()
        ok = ((g.x1 > 1) & (g.y1 > 1) & (g.x2 < w - 1) & (g.y2 < h - 1) & (g.visible_frac > 0.98)
              & ~g.occluded.astype(bool))
        for a in range(int(g.index.min()), int(g.index.max()) - n + 2, max(int(round(step_s * fps)), 1)):
            frames = np.arange(a, a + n)
            if not ok.reindex(frames, fill_value=False).all():
                continue
            boxes = g.loc[a + k_inst, ["x1", "y1", "x2", "y2"]].to_numpy()
            win = crop_windows(k_inst / fps, boxes, (frames - a) / fps, frame_wh=frame_wh, camera="moving",
                               margin=spec.crop_margin)
            inside = (win[:, 0] > 0) & (win[:, 1] > 0) & (win[:, 2] < w) & (win[:, 3] < h)
            if inside.all():
                out.append((int(tree), a, win))
    return out


def write_pieces(video: Path, truth: pd.DataFrame, out: Path, *, spec: ClipSpec, step_s: float) -> int:
    start = parse_start_utc(video.name)
    with av.open(str(video)) as c:
        st = c.streams.video[0]
        fps = float(st.average_rate)
        frame_wh = (st.codec_context.width, st.codec_context.height)
        todo = pieces(truth, fps=fps, frame_wh=frame_wh, spec=spec, step_s=step_s)
        if not todo:
            return 0
        by_frame: dict[int, list[int]] = {}
        for j, (_, a, win) in enumerate(todo):
            for i in range(a, a + len(win)):
                by_frame.setdefault(i, []).append(j)
        writers: dict[int, VideoWriter] = {}
        for i, frame in enumerate(c.decode(st)):
            if i not in by_frame:
                continue
            bgr = frame.to_ndarray(format="bgr24")
            for j in by_frame[i]:
                tree, a, win = todo[j]
                if j not in writers:
                    name = out / f"{video.stem}_t{tree:02d}_f{a:05d}.mp4"
                    writers[j] = VideoWriter(name, width=SIZE, height=SIZE, fps=fps, crf=12)
                    t0 = start + pd.Timedelta(seconds=a / fps)
                    name.with_suffix(".json").write_text(json.dumps({"start_utc": t0.isoformat()}))
                x1, y1, x2, y2 = win[i - a]
                writers[j].write(cv2.resize(bgr[y1:y2, x1:x2], (SIZE, SIZE), interpolation=cv2.INTER_LINEAR),
                                 bgr=True)
                if i == a + len(win) - 1:
                    writers.pop(j).close()
    return len(todo)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sim", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--step-s", type=float, default=2.0)
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    spec = ClipSpec()
    total = 0
    for video in sorted((args.sim / "videos").glob("*.mp4")):
        done = args.out / f".{video.stem}.done"  # resumes: a video's pieces are cut once
        if done.is_file():
            continue
        truth = read_truth(args.sim / "truth" / f"{video.stem}.csv.gz")
        n = write_pieces(video, truth, args.out, spec=spec, step_s=args.step_s)
        done.write_text(f"{n}\n")
        total += n
    print(f"{total} crown pieces cut into {args.out}")


if __name__ == "__main__":
    main()
