"""windcam predict on real footage (tree_window.mp4) and on a simulator video."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from tests.conftest import write_plain_station
from windcam.cli import main
from windcam.train import TrainConfig, train


@pytest.fixture(scope="module")
def classifier(tiny_dataset, tmp_path_factory):
    out = tmp_path_factory.mktemp("clf")
    train(TrainConfig(dataset=str(tiny_dataset), max_epochs=1, batch_size=8, threads=1), out)
    return out / "best.safetensors"


def test_predict_on_real_footage(classifier, tree_video, tmp_path):
    from windcam.predict import predict_video

    r = predict_video(classifier, tree_video, tmp_path / "p", start_utc="2024-05-01T12:00:00Z")
    t = pd.read_csv(tmp_path / "p" / "predictions.csv")
    # tree_window.mp4 lasts ~4.7 s: clips of 2.7 s every 1 s
    assert len(t) == len(r.table) >= 2
    assert list(t.columns[:4]) == ["t_mid_utc", "t_mid_s", "wind_kmh", "class_id"]
    assert t["t_mid_utc"].iloc[0] == "2024-05-01T12:00:01.35Z"
    probs = t[[f"p{k}" for k in range(8)]].to_numpy()
    assert np.allclose(probs.sum(axis=1), 1, atol=1e-5)
    assert (tmp_path / "p" / "predictions.png").stat().st_size > 1000


def test_predict_on_a_simulator_video_with_its_station(classifier, tmp_path):
    from windcam.sim import SimConfig, run_sim

    sim = run_sim(SimConfig(preset="phase1", days=1, minutes=0.2, seed=3, width=320, height=180,
                            randomize={"enabled": False}, occluders_per_min=0, defocus_per_min=0), tmp_path / "sim")
    video = sorted((sim.out / "videos").glob("*.mp4"))[0]
    station = sorted((sim.out / "station").glob("en_climate_hourly_*.csv"))
    out = tmp_path / "p"
    flags = [arg for s in station for arg in ("--station", str(s))]
    assert main(["predict", str(classifier), str(video), "--out", str(out), *flags]) == 0
    t = pd.read_csv(out / "predictions.csv")
    assert len(t) == 10 and t["station_wind_kmh"].notna().all()
    assert (out / "metrics.json").is_file()


def test_predict_with_station_needs_a_start_time(classifier, tree_video, tmp_path):
    station = write_plain_station(tmp_path / "s.csv", "2024-05-01T11:00:00Z", [0, 1, 2], [10, 12, 14])
    code = main(["predict", str(classifier), str(tree_video), "--out", str(tmp_path / "p"),
                 "--station", str(station)])
    assert code == 1
