"""Bench presets and YAML overrides."""

import pytest

from windcam.bench import SIZES, load_bench_config
from windcam.errors import ConfigError


@pytest.mark.parametrize("size", list(SIZES))
def test_every_size_validates(size):
    cfg = load_bench_config(size)
    assert cfg.phase1.preset == "phase1" and cfg.phase2.sim.preset == "phase2"
    assert sum(cfg.phase2.split) > 0


def test_yaml_replaces_nested_values_and_keeps_the_rest(tmp_path):
    path = tmp_path / "bench.yaml"
    path.write_text("phase1:\n  days: 3\ntrain:\n  threads: 1\n")
    cfg = load_bench_config("tiny", path)
    tiny = load_bench_config("tiny")
    assert cfg.phase1.days == 3 and cfg.train.threads == 1
    assert cfg.phase1.width == tiny.phase1.width and cfg.train.epoch_clips == tiny.train.epoch_clips


def test_unknown_key_is_refused_with_a_suggestion(tmp_path):
    path = tmp_path / "bench.yaml"
    path.write_text("phase2:\n  c_min_swep: [0.3]\n")
    with pytest.raises(ConfigError, match=r"bench.yaml.*c_min_swep.*c_min_sweep"):
        load_bench_config("tiny", path)


def test_unknown_size_is_refused():
    with pytest.raises(ConfigError, match=r"tiny, cpu, full.*'huge'"):
        load_bench_config("huge")  # type: ignore[arg-type]
