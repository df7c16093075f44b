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
