"""benchmarks/motion/crown_videos.py: moving-camera training crowns are cut only where the
crown stays whole in view, along the estimate's moving-camera window."""


import numpy as np
import pandas as pd

from windcam.clips.spec import ClipSpec


def _drive(fps: float = 30.0, n: int = 400, speed_px: float = 1.0, seed: int = 0) -> pd.DataFrame:
    """One 40×60 px crown crossing a 320×240 frame right to left at ``speed_px`` per frame,
    with a small sway; one passer-by hides it for frames 200-209."""
    rng = np.random.default_rng(seed)
    f = np.arange(n)
    x1 = 330.0 - speed_px * f + rng.normal(0, 0.2, n)
    sway = 1.5 * np.sin(2 * np.pi * 0.4 * f / fps)
    return pd.DataFrame({"frame": f, "tree_id": 3, "x1": x1 + sway, "y1": 80.0, "x2": x1 + 40 + sway, "y2": 140.0,
                         "visible_frac": 1.0, "occluded": (f >= 200) & (f < 210)})


def test_pieces_stay_whole_in_view_and_follow_the_crown(bench_script):
    mod = bench_script("motion/crown_videos.py")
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


def test_a_crown_that_never_fits_gives_no_piece(bench_script):
    mod = bench_script("motion/crown_videos.py")
    truth = _drive(speed_px=12.0)  # crosses the frame in under a clip
    assert mod.pieces(truth, fps=30.0, frame_wh=(320, 240), spec=ClipSpec(), step_s=1.0) == []


def test_a_simulated_drive_is_cut_into_decodable_pieces(bench_script, tmp_path):
    import json

    import av

    from windcam.sim.config import SimConfig
    from windcam.sim.run import run_sim

    mod = bench_script("motion/crown_videos.py")
    cfg = SimConfig(preset="phase2", days=1, minutes=0.15, fps=15, width=480, height=270, seed=4,
                    vehicle_speed_mps=3.0, start_date="2022-06-01", end_date="2022-06-02")
    sim = run_sim(cfg, tmp_path / "sim")
    video = sim.videos[0]
    truth = mod.read_truth(tmp_path / "sim" / "truth" / f"{video.stem}.csv.gz")
    n = mod.write_pieces(video, truth, tmp_path / "pieces", spec=ClipSpec(), step_s=2.0)
    files = sorted((tmp_path / "pieces").glob("*.mp4"))
    assert n == len(files) > 0
    start = mod.parse_start_utc(video.name)
    for f in files[:3]:
        with av.open(str(f)) as c:
            frames = [x.to_ndarray(format="gray") for x in c.decode(video=0)]
        assert len(frames) == int(np.ceil(ClipSpec().clip_s * 15)) + 1 and frames[0].shape == (224, 224)
        first = int(f.stem.rsplit("_f", 1)[1])
        sidecar = pd.Timestamp(json.loads(f.with_suffix(".json").read_text())["start_utc"])
        assert (sidecar - start).total_seconds() == first / 15
