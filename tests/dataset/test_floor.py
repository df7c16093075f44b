"""The label-noise floor of a simulated dataset's clips (windcam evaluate --sim)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from windcam.clips import ClipSpec
from windcam.evaluate.floor import clip_floor, true_wind_for_clips


def test_floor_of_all_clips_agrees_with_the_simulators_floor(built, sim_run):
    _, out, _ = built
    _, sim = sim_run
    meta = pd.read_csv(out / "clips_metadata.csv")
    true = true_wind_for_clips(meta, sim, ClipSpec())
    assert np.isfinite(true).all()
    floor = clip_floor(meta, true)
    reference = json.loads((sim / "floor.json").read_text())["hourly"]  # every window, the simulator's own code
    assert floor["clips"] == len(meta)
    assert abs(floor["mae_kmh"] - reference["mae_kmh"]) < 0.15 * reference["mae_kmh"]


def test_evaluate_with_sim_adds_the_floor_of_the_scored_clips(built, sim_run, tmp_path):
    from windcam.evaluate import evaluate
    from windcam.train import TrainConfig, train

    _, out, _ = built
    _, sim = sim_run
    train(TrainConfig(dataset=str(out), task="regression", max_epochs=1, threads=2, max_train_clips=64), tmp_path / "r")
    result = evaluate(tmp_path / "r" / "best.safetensors", out, tmp_path / "ev", sim=sim, n_boot=100)
    n_test = int((pd.read_csv(out / "clips_metadata.csv")["split"] == "test").sum())
    assert result["floor"]["clips"] == n_test and result["floor"]["mae_kmh"] > 0
    assert result["mae_vs_true_local_wind_kmh"] > 0
    assert json.loads((tmp_path / "ev" / "metrics.json").read_text())["floor"] == result["floor"]
