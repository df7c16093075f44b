"""Fixtures of the estimate tests: a tiny motion model and a small simulated multi-tree video."""

import pytest


@pytest.fixture(scope="session")
def tiny_motion_model(tmp_path_factory, tiny_flow_dataset):
    from windcam.train import TrainConfig, train

    out = tmp_path_factory.mktemp("motion") / "run"
    train(TrainConfig(dataset=str(tiny_flow_dataset), model="motion-cnn", task="regression", max_epochs=1,
                      batch_size=8, threads=1), out)
    return out / "best.safetensors"


@pytest.fixture(scope="session")
def phase2_video(tmp_path_factory):
    from windcam.sim.config import SimConfig
    from windcam.sim.run import run_sim

    cfg = SimConfig(preset="phase2", days=1, minutes=0.1, fps=15, width=480, height=270, seed=21,
                    vehicle_speed_mps=0.0, start_date="2024-06-01", end_date="2024-06-02")
    return run_sim(cfg, tmp_path_factory.mktemp("p2") / "sim").videos[0]
