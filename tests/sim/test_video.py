"""Measured from the rendered video: Farnebäck flow in each crown box tracks the true wind."""

from __future__ import annotations

import av
import numpy as np
from scipy.stats import spearmanr

from windcam.clips import ClipSpec
from windcam.features import FlowParams, flow_magnitude
from windcam.sim import SimConfig, read_truth, run_sim

FPS = 30


def flow_vs_wind(result) -> tuple[np.ndarray, np.ndarray]:
    """Per window of the default ClipSpec (2.7 s, 1 s stride, 20 sampled frames): the mean of
    the flow channel (windcam.features.flow, in px, no cap) in the crown box at its native
    size, and the window's true mean local wind."""
    spec = ClipSpec()
    raw = FlowParams(cap_px=100.0)
    flows, winds = [], []
    for video, truth_path in zip(result.videos, result.truth, strict=True):
        truth = read_truth(truth_path)
        with av.open(str(video)) as c:
            frames = np.stack([f.to_ndarray(format="gray") for f in c.decode(video=0)])
        for start in spec.window_starts(len(frames) / FPS):
            idx = np.minimum(np.round(spec.sample_instants(start) * FPS).astype(int), len(frames) - 1)
            rows = truth[truth["frame"].isin(idx)]
            x1, y1, x2, y2 = rows[["x1", "y1", "x2", "y2"]].median().round().astype(int)
            flows.append(float(flow_magnitude(frames[idx, y1:y2, x1:x2], raw).mean()) * raw.cap_px)
            winds.append(truth[(truth["frame"] >= idx[0]) & (truth["frame"] <= idx[-1])]["wind_kmh"].mean())
    return np.array(flows), np.array(winds)


def campaign(tmp_path, species, density, **extra):
    cfg = SimConfig(preset="phase1", days=20, minutes=0.25, seed=7, width=320, height=180, fps=FPS, species=species,
                    leaf_density_range=density, day_mean_range_kmh=(0.5, 50), occluders_per_min=0,
                    defocus_per_min=0, **extra)
    return run_sim(cfg, tmp_path / "sim")


def test_flow_tracks_wind_one_species_full_leaf(tmp_path):
    """On the fixed look (one crown size, still camera) the raw flow ranks the wind closely."""
    flows, winds = flow_vs_wind(campaign(tmp_path, ["broadleaf"], (1.0, 1.0), randomize={"enabled": False}))
    assert flows.size >= 200
    assert winds.min() < 5 and winds.max() > 45
    assert spearmanr(flows, winds).statistic >= 0.85


def test_flow_tracks_wind_all_species_and_seasons(tmp_path):
    """With every species, bare to full leaf, and the randomised look (crowns 40-400 px,
    camera shake not removed here), the raw flow still ranks the wind."""
    flows, winds = flow_vs_wind(campaign(tmp_path, ["broadleaf", "conifer", "slender", "spruce", "palm"], (0.0, 1.0)))
    assert flows.size >= 200
    assert spearmanr(flows, winds).statistic >= 0.6


def test_encoder_deblocks_like_a_camera(tmp_path):
    """x264 ultrafast alone leaves 8-px block edges; the default turns the loop filter on
    (blockiness as `windcam inspect motion` measures it; real footage: 1.02-1.09)."""
    from windcam.inspect import MotionParams, inspect_motion, read_footage

    def blockiness(deblock: bool) -> float:
        cfg = SimConfig(preset="phase1", days=1, minutes=0.05, seed=5, width=640, height=360, deblock=deblock,
                        occluders_per_min=0, defocus_per_min=0, leaf_density_range=(1.0, 1.0),
                        randomize={"enabled": False})
        video = run_sim(cfg, tmp_path / f"d{int(deblock)}").videos[0]
        params = MotionParams(max_frames=30)
        return inspect_motion(read_footage(video, params), [(200, 40, 440, 320)], params=params).blockiness

    on, off = blockiness(True), blockiness(False)
    assert on <= 1.12 < off
