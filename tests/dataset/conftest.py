"""A small simulated Phase-1 campaign and its dataset config, shared by the dataset tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from windcam.sim import SimConfig, read_truth, run_sim

# the first simulator's fixed look (30 fps, large crown, still camera): these tests score the
# dataset build's filters against the truth, not the simulator's realism
SIM = dict(preset="phase1", days=14, minutes=0.4, seed=21, width=320, height=180, occluders_per_min=4,
           defocus_per_min=4, randomize={"enabled": False})


@pytest.fixture(scope="session")
def sim_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("campaign")
    result = run_sim(SimConfig(**SIM), root / "sim")
    return result, root / "sim"


def write_config(folder: Path, **extra) -> Path:
    cfg = {"videos": ["videos/*.mp4"], "station": ["station/en_climate_hourly_*.csv"], **extra}
    path = folder / f"dataset_{abs(hash(yaml.safe_dump(extra))) % 10**8}.yaml"
    path.write_text("# dataset build of a simulated campaign\n" + yaml.safe_dump(cfg, sort_keys=False))
    return path


@pytest.fixture(scope="session")
def built(sim_run, tmp_path_factory):
    """One finished build of the campaign (default settings)."""
    from windcam.config import load_config
    from windcam.dataset import DatasetConfig, build_dataset

    _, sim = sim_run
    cfg_path = write_config(sim)
    out = tmp_path_factory.mktemp("built") / "ds"
    summary = build_dataset(load_config(cfg_path, DatasetConfig), out, base_dir=sim,
                            cfg_text=cfg_path.read_text())
    return summary, out, cfg_path


def filter_scores(out: Path, sim: Path) -> dict[str, tuple[int, int, float, float]]:
    """(truth count, flagged count, precision, recall) of the blur and occlusion filters of a
    built dataset against the simulator's truth.

    Truth: the first sampled frame is out of focus (blur); a passer-by hides at least 30 %
    of the view in two consecutive sampled frames (occlusion). Flagged: the clip's recorded
    blur variance below :class:`DatasetConfig`'s ``blur_threshold``, or its occlusion fraction
    above ``occlusion_frac`` (kept and dropped clips alike). Sampled instants map to each
    session's own frames (the simulator draws a frame rate per session).
    """
    from windcam.dataset import DatasetConfig

    defaults = DatasetConfig.model_validate({"videos": ["x"], "station": ["x"]})
    clips = pd.concat([pd.read_csv(out / "clips_metadata.csv"), pd.read_csv(out / "clips_dropped.csv")],
                      ignore_index=True)
    from windcam.clips import ClipSpec

    offsets = ClipSpec().sample_offsets_s()
    truth_blur, truth_occ, pred_blur, pred_occ = [], [], [], []
    for video, group in clips.groupby("video"):
        truth = read_truth(sim / "truth" / (video[:-4] + ".csv.gz")).groupby("frame").first()
        frame_s = (truth["t_ns"].to_numpy() - truth["t_ns"].iloc[0]) / 1e9  # each session's own frame rate
        for r in group.itertuples():
            want = r.start_pts_s + offsets
            after = np.clip(np.searchsorted(frame_s, want), 1, len(frame_s) - 1)
            idx = np.where(want - frame_s[after - 1] <= frame_s[after] - want, after - 1, after)  # nearest frame
            cover = truth["occluder_cover"].iloc[idx].to_numpy()
            truth_blur.append(truth["defocus_sigma_px"].iloc[idx[0]] > 0)
            truth_occ.append(np.minimum(cover[:-1], cover[1:]).max() >= 0.3)
            pred_blur.append(r.blur_var < defaults.blur_threshold)
            pred_occ.append(r.occlusion_frac > defaults.occlusion_frac)
    scores = {}
    for name, t, p in (("blur", truth_blur, pred_blur), ("occlusion", truth_occ, pred_occ)):
        t, p = np.array(t), np.array(p)
        tp = int((t & p).sum())
        scores[name] = (int(t.sum()), int(p.sum()), tp / max(int(p.sum()), 1), tp / max(int(t.sum()), 1))
    return scores
