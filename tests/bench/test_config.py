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


def test_classifier_loss_options_reach_the_classifier_only_and_rerun_only_it(tmp_path):
    from windcam.bench.runner import stage_keys
    from windcam.bench.stages import STAGES, BenchContext, _train_cfg

    path = tmp_path / "bench.yaml"
    path.write_text("train:\n  classifier_class_weights: balanced\n  classifier_ordinal_sigma_bins: 1.0\n"
                    "  classifier_augment: [hflip, reverse]\n")
    cfg, seed = load_bench_config("tiny", path), load_bench_config("tiny")
    ctx = BenchContext(cfg, tmp_path)
    clf = _train_cfg(ctx, tmp_path, "phase1-cnn", "classification")
    reg = _train_cfg(ctx, tmp_path, "phase1-cnn", "regression")
    assert (clf.class_weights, clf.ordinal_sigma_bins, clf.augment) == ("balanced", 1.0, ["hflip", "reverse"])
    assert (reg.class_weights, reg.ordinal_sigma_bins, reg.augment) == ("none", None, [])
    seed_clf = _train_cfg(BenchContext(seed, tmp_path), tmp_path, "phase1-cnn", "classification")
    assert (seed_clf.class_weights, seed_clf.ordinal_sigma_bins, seed_clf.augment) == ("none", None, [])  # the seed's
    new, old = stage_keys(STAGES, cfg.model_dump()), stage_keys(STAGES, seed.model_dump())
    changed = {name for name in new if new[name] != old[name]}
    assert "train-classifier" in changed and not changed & {"train-regressor", "grid", "train-motion"}
