"""The shipped examples load and point where the README says (fast checks; the full
quickstart run is the slow test in test_reliability.py)."""

from __future__ import annotations

from pathlib import Path

from windcam.config import load_config
from windcam.dataset import DatasetConfig
from windcam.sim import SimConfig

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_example_configs_validate():
    assert load_config(EXAMPLES / "sim_small.yaml", SimConfig).days == 14
    assert load_config(EXAMPLES / "sim_phase1.yaml", SimConfig).minutes == 3
    template = load_config(EXAMPLES / "dataset.yaml", DatasetConfig)
    assert template.clip.clip_s == 2.7 and template.split == (9, 2, 3)
    pair = load_config(EXAMPLES / "dataset_sim.yaml", DatasetConfig)
    assert pair.videos == ["quickstart/sim/videos/*.mp4"]  # relative to examples/, where quickstart.sh writes


def test_quickstart_script_writes_where_the_dataset_config_reads():
    script = (EXAMPLES / "quickstart.sh").read_text()
    assert '--out "$here/quickstart/sim"' in script and "dataset_sim.yaml" in script
    assert "examples/quickstart/" in (EXAMPLES.parent / ".gitignore").read_text()


def test_the_estimate_example_is_what_its_config_renders(tmp_path):
    """examples/phase2 (README command 1's input) is reproduced by its recipe: the same UTC
    start, frame count and station file."""
    import av

    from windcam.sim.run import run_sim

    cfg = load_config(EXAMPLES / "sim_phase2_example.yaml", SimConfig)
    result = run_sim(cfg, tmp_path / "sim")
    shipped = EXAMPLES / "phase2"
    assert [v.name for v in result.videos] == [p.name for p in sorted(shipped.glob("*.mp4"))]
    station = sorted((tmp_path / "sim" / "station").glob("en_climate_hourly_*.csv"))
    assert [p.read_bytes() for p in station] == [p.read_bytes() for p in sorted(shipped.glob("en_climate_*.csv"))]
    counts = []
    for video in (result.videos[0], shipped / result.videos[0].name):
        with av.open(str(video)) as c:
            counts.append(c.streams.video[0].frames)
    assert counts[0] == counts[1] == 900
    assert (shipped / result.videos[0].name).stat().st_size <= 10e6


def test_the_model_recipes_validate(tmp_path):
    """Every config of benchmarks/motion (the recipes of the shipped motion models,
    docs/models.md) loads into its stage's model, its @PLACEHOLDER@ paths filled in."""
    import re

    from windcam.train.config import TrainConfig

    kinds = {"sim": SimConfig, "dataset": DatasetConfig, "train": TrainConfig}
    loaded = {}
    for path in sorted((EXAMPLES.parent / "benchmarks" / "motion").glob("*.yaml")):
        filled = tmp_path / path.name
        filled.write_text(re.sub(r"@[A-Z0-9]+@", str(tmp_path), path.read_text()))
        loaded[path.stem] = load_config(filled, kinds[path.stem.split("_")[0]])
    assert {"sim", "sim_vehicle", "dataset", "dataset_moving", "train", "train_moving"} <= set(loaded)
    assert loaded["dataset"].flow_params.max_step_px is None  # the shipped default model: every pair
    assert loaded["dataset_moving"].flow_params.max_step_px == 2.0
    assert loaded["dataset_moving"].clip.out_size == 112
    assert loaded["train_moving"].early_stop_patience >= loaded["train_moving"].max_epochs
