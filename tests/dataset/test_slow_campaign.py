"""The issue's full-size check: a 14-day x 3-minute phase1 campaign at 1280x720 (slow:
~15 minutes on 2 cores; run with `pytest -m slow`)."""

from __future__ import annotations

import pandas as pd
import pytest

from tests.dataset.conftest import filter_scores, write_config
from windcam.clips import ClipSpec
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
    assert summary.windows == 14 * ClipSpec().count(180.0) == 14 * 178
    assert len(meta) + len(dropped) == summary.windows
    assert meta.groupby("split")["day"].nunique().to_dict() == {"train": 9, "val": 2, "test": 3}
    for name, (n_truth, flagged, precision, recall) in filter_scores(out, sim).items():
        print(f"{name}: truth {n_truth}, flagged {flagged}, precision {precision:.3f}, recall {recall:.3f}")
        assert precision >= 0.9 and recall >= 0.9, name
    assert len(result.videos) == 14
