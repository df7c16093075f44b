"""Measured from the rendered video: Farnebäck flow in each crown box tracks the true wind."""

from __future__ import annotations

import av
import cv2
import numpy as np
import pandas as pd
from scipy.stats import spearmanr

from windcam.sim import SimConfig, run_sim

FPS = 30


def flow_vs_wind(result) -> tuple[np.ndarray, np.ndarray]:
    """Per 2.7 s window (1 s stride): mean Farnebäck magnitude in the crown box over the 19
    pairs of 20 sampled frames, and the window's true mean local wind."""
    flows, winds = [], []
    for video, truth_path in zip(result.videos, result.truth, strict=True):
        truth = pd.read_parquet(truth_path)
        with av.open(str(video)) as c:
            frames = [f.to_ndarray(format="gray") for f in c.decode(video=0)]
        for start in np.arange(0, len(frames) / FPS - 2.7 + 1e-9, 1.0):
            idx = np.round(np.linspace(start * FPS, (start + 2.7) * FPS - 1, 20)).astype(int)
            rows = truth[truth["frame"].isin(idx)]
            x1, y1, x2, y2 = rows[["x1", "y1", "x2", "y2"]].median().round().astype(int)
            mags = []
            for a, b in zip(idx[:-1], idx[1:], strict=True):
                fl = cv2.calcOpticalFlowFarneback(frames[a][y1:y2, x1:x2], frames[b][y1:y2, x1:x2], None,
                                                  0.5, 3, 15, 3, 5, 1.2, 0)
                mags.append(float(np.hypot(fl[..., 0], fl[..., 1]).mean()))
            flows.append(np.mean(mags))
            winds.append(truth[(truth["frame"] >= idx[0]) & (truth["frame"] <= idx[-1])]["wind_kmh"].mean())
    return np.array(flows), np.array(winds)


def campaign(tmp_path, species, density):
    cfg = SimConfig(preset="phase1", days=20, minutes=0.25, seed=7, width=320, height=180, species=species,
                    leaf_density_range=density, day_mean_range_kmh=(0.5, 50), occluders_per_min=0,
                    defocus_per_min=0)
    return run_sim(cfg, tmp_path / "sim")


def test_flow_tracks_wind_one_species_full_leaf(tmp_path):
    flows, winds = flow_vs_wind(campaign(tmp_path, ["broadleaf"], (1.0, 1.0)))
    assert flows.size >= 200
    assert winds.min() < 5 and winds.max() > 45
    assert spearmanr(flows, winds).statistic >= 0.85


def test_flow_tracks_wind_all_species_and_seasons(tmp_path):
    flows, winds = flow_vs_wind(campaign(tmp_path, ["broadleaf", "conifer", "slender"], (0.0, 1.0)))
    assert flows.size >= 200
    assert spearmanr(flows, winds).statistic >= 0.6
