"""benchmarks/motion/crown_tracks.py: moving-camera training crowns cut along detected
tracks with the estimate's own window (and the estimate's rule for which crowns it reads)."""

import json
from pathlib import Path

import av
import numpy as np

from windcam.clips.spec import ClipSpec
from windcam.detect.detections import Detections
from windcam.estimate.config import EstimateConfig
from windcam.estimate.run import readable_tracks
from windcam.estimate.segments import TreeTrack
from windcam.video.writer import VideoWriter


class BrightBoxes:
    """A stand-in detector: the bounding box of the bright pixels, confidence 0.9."""

    def detect(self, frames):
        out = []
        for f in frames:
            ys, xs = np.nonzero(f[..., 1] > 150)
            box = [[xs.min(), ys.min(), xs.max() + 1, ys.max() + 1]] if len(xs) else np.zeros((0, 4))
            out.append(Detections(np.asarray(box, np.float32), np.full(len(box), 0.9, np.float32)))
        return out


def _drive(path: Path, *, n: int = 150, fps: float = 30.0, speed_px: float = 1.5) -> None:
    """A 40x50 px textured bright crown crossing a 240x160 frame left to right."""
    rng = np.random.default_rng(2)
    crown = rng.integers(170, 256, (50, 40, 3), dtype=np.uint8)
    with VideoWriter(path, width=240, height=160, fps=fps, crf=12) as w:
        for i in range(n):
            f = np.full((160, 240, 3), 40, np.uint8)
            x = int(round(-30 + speed_px * i))
            lo, hi = max(x, 0), min(x + 40, 240)
            if hi > lo:
                f[50:100, lo:hi] = crown[:, lo - x:hi - x]
            w.write(f, bgr=True)


def test_pieces_follow_detected_crowns_with_the_estimates_window(bench_script, tmp_path):
    mod = bench_script("motion/crown_tracks.py")
    video = tmp_path / "20220301T120000Z.mp4"
    _drive(video)
    out = tmp_path / "pieces"
    out.mkdir()
    n = mod.write_pieces(video, out, BrightBoxes(), spec=ClipSpec(), cfg=EstimateConfig(), step_s=1.0)
    pieces = sorted(out.glob("*.mp4"))
    assert n == len(pieces) >= 2
    first = json.loads(pieces[0].with_suffix(".json").read_text())
    assert first["start_utc"].startswith("2022-03-01T12:00:0")  # its UTC start, by the name
    for p in pieces:
        with av.open(str(p)) as c:
            frames = [f.to_ndarray(format="gray") for f in c.decode(video=0)]
        assert len(frames) == int(np.ceil(ClipSpec().clip_s * 30)) + 1 and frames[0].shape == (224, 224)
        centre = np.stack(frames)[:, 80:144, 80:144].astype(float)
        assert centre.mean() > 150  # the crown sits in the middle of every frame of its piece


def test_a_moving_crown_whose_window_leaves_the_view_is_not_read():
    t = np.arange(20) * 0.135
    frames = np.arange(20)

    def track(x0, speed, tid):
        x1 = x0 + speed * t
        return TreeTrack(tid, frames, np.stack([x1, np.full(20, 40), x1 + 60, np.full(20, 120)], 1),
                         np.full(20, 0.8))

    staying = track(100, 40, 1)   # 100 -> 208 px: its centre stays in a 320 px frame
    leaving = track(200, 60, 2)   # centre 230 -> 384 px: it leaves
    still = track(280, 0, 3)      # at the edge but fixed: read as a fixed crown
    kept, cams = readable_tracks([staying, leaving, still], t, (320, 160), EstimateConfig())
    assert [k.track_id for k in kept] == [1, 3] and cams == ["moving", "fixed"]
