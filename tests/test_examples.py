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
