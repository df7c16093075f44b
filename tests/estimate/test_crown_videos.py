"""benchmarks/motion/crown_videos.py: moving-camera training crowns are cut only where the
crown stays whole in view, along the estimate's moving-camera window."""

import importlib.util
from pathlib import Path

import numpy as np
import pandas as pd

from windcam.clips.spec import ClipSpec

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "motion" / "crown_videos.py"


def _module():
    spec = importlib.util.spec_from_file_location("crown_videos", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _drive(fps: float = 30.0, n: int = 400, speed_px: float = 1.0, seed: int = 0) -> pd.DataFrame:
    """One 40×60 px crown crossing a 320×240 frame right to left at ``speed_px`` per frame,
    with a small sway; one passer-by hides it for frames 200-209."""
    rng = np.random.default_rng(seed)
    f = np.arange(n)
    x1 = 330.0 - speed_px * f + rng.normal(0, 0.2, n)
    sway = 1.5 * np.sin(2 * np.pi * 0.4 * f / fps)
    return pd.DataFrame({"frame": f, "tree_id": 3, "x1": x1 + sway, "y1": 80.0, "x2": x1 + 40 + sway, "y2": 140.0,
                         "visible_frac": 1.0, "occluded": (f >= 200) & (f < 210)})


def test_pieces_stay_whole_in_view_and_follow_the_crown():
    mod = _module()
    spec = ClipSpec()
    truth = _drive()
    got = mod.pieces(truth, fps=30.0, frame_wh=(320, 240), spec=spec, step_s=1.0)
    assert len(got) >= 3, "the crown is whole in view for several seconds"
    n = int(np.ceil(spec.clip_s * 30)) + 1
    for tree, a, win in got:
        assert tree == 3 and win.shape == (n, 4)
        assert (win[:, 0] > 0).all() and (win[:, 2] < 320).all()  # the padded window inside the frame
        assert not ((a < 210) and (a + n > 200)), "no piece spans the passer-by"
        box = truth.set_index("frame").loc[a:a + n - 1]
        centre = (box.x1 + box.x2).to_numpy() / 2
        assert np.abs((win[:, 0] + win[:, 2]) / 2 - centre).max() < 4  # follows the crossing crown
    starts = [a for _, a, _ in got]
    assert np.all(np.diff(starts) % 30 == 0)  # every step_s from the tree's first frame
    assert min(starts) < 200 < max(starts)  # on both sides of the passer-by


def test_a_crown_that_never_fits_gives_no_piece():
    mod = _module()
    truth = _drive(speed_px=12.0)  # crosses the frame in under a clip
    assert mod.pieces(truth, fps=30.0, frame_wh=(320, 240), spec=ClipSpec(), step_s=1.0) == []
