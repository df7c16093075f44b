"""A small simulated Phase-1 campaign and its dataset config, shared by the dataset tests."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from windcam.sim import SimConfig, run_sim

SIM = dict(preset="phase1", days=14, minutes=0.4, seed=21, width=320, height=180, occluders_per_min=4,
           defocus_per_min=4)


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
