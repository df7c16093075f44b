"""The issue's full-size check: a 14-day x 3-minute phase1 campaign at 1280x720 (slow:
~15 minutes on 2 cores; run with `pytest -m slow`)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from tests.dataset.conftest import write_config
from windcam.clips import expected_clip_count
from windcam.config import load_config
from windcam.dataset import DatasetConfig, build_dataset
from windcam.sim import SimConfig, run_sim

pytestmark = pytest.mark.slow


def test_full_size_campaign(tmp_path):
    sim = tmp_path / "sim"
    result = run_sim(SimConfig(preset="phase1", days=14, minutes=3, seed=42), sim)
    cfg_path = write_config(sim)
    out = tmp_path / "ds"
    summary = build_dataset(load_config(cfg_path, DatasetConfig), out, base_dir=sim, cfg_text=cfg_path.read_text())
    meta = pd.read_csv(out / "clips_metadata.csv")
    dropped = pd.read_csv(out / "clips_dropped.csv")
    assert summary.windows == 14 * expected_clip_count(180.0) == 14 * 178
    assert len(meta) + len(dropped) == summary.windows
    assert meta.groupby("split")["day"].nunique().to_dict() == {"train": 9, "val": 2, "test": 3}
    clips = pd.concat([meta, dropped], ignore_index=True)
    t_b, t_o, p_b, p_o = [], [], [], []
    for video, group in clips.groupby("video"):
        truth = pd.read_parquet(sim / "truth" / (video[:-4] + ".parquet")).groupby("frame").first()
        for r in group.itertuples():
            idx = np.clip(np.round((r.start_pts_s + np.arange(20) * 0.135) * 30).astype(int), 0, len(truth) - 1)
            cover = truth["occluder_cover"].iloc[idx].to_numpy()
            t_b.append(truth["defocus_sigma_px"].iloc[idx[0]] > 0)
            t_o.append(np.minimum(cover[:-1], cover[1:]).max() >= 0.3)
            p_b.append(r.blur_var < 80)
            p_o.append(r.occlusion_frac > 0.4)
    for name, t, p in (("blur", t_b, p_b), ("occlusion", t_o, p_o)):
        t, p = np.array(t), np.array(p)
        tp = int((t & p).sum())
        print(f"{name}: truth {t.sum()}, flagged {p.sum()}, precision {tp / max(p.sum(), 1):.3f}, "
              f"recall {tp / max(t.sum(), 1):.3f}")
        assert tp / max(p.sum(), 1) >= 0.9 and tp / t.sum() >= 0.9
    assert len(result.videos) == 14
