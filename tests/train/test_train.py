"""Training: overfits a tiny dataset, is deterministic, resumes bit-exactly, writes its artefacts."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from windcam.errors import CheckpointError, ConfigError
from windcam.models import create_model
from windcam.models.checkpoint import load_checkpoint
from windcam.progress import ProgressUpdate
from windcam.train import TrainConfig, train
from windcam.train.data import ClipDataset, Norm

FAST = dict(batch_size=8, threads=1, lr=3e-3)


def _weights(path):
    return load_checkpoint(path).model_state


def test_overfits_a_tiny_dataset(tiny_dataset, tmp_path):
    """Loss on the training clips (eval mode, no dropout) falls by >= 90 % from the initial model's."""
    cfg = TrainConfig(dataset=str(tiny_dataset), task="regression", max_epochs=40, early_stop_patience=100,
                      weight_decay=0, **FAST)
    result = train(cfg, tmp_path / "run")
    ck = load_checkpoint(tmp_path / "run" / "last.safetensors")
    ds = ClipDataset(tiny_dataset, "train", Norm.from_dict(ck.header["norm"]), task="regression",
                     bins_kmh=tuple(ck.header["bins_kmh"]))
    x = torch.from_numpy(np.stack([ds[i][0] for i in range(len(ds))]))
    y = torch.from_numpy(ds.wind_kmh)
    torch.manual_seed(cfg.seed)
    initial = create_model("phase1-cnn", task="regression", in_channels=20).eval()
    loss = torch.nn.SmoothL1Loss()
    with torch.no_grad():
        before, after = float(loss(initial(x), y)), float(loss(ck.build_model()(x), y))
    assert after <= 0.1 * before, (before, after)
    assert result.epochs == 40 and len(result.history) == 40
    for name in ("best.safetensors", "last.safetensors", "history.csv", "training_curves.png"):
        assert (tmp_path / "run" / name).stat().st_size > 0


def test_two_runs_with_seed_42_give_identical_weights(tiny_dataset, tmp_path):
    cfg = TrainConfig(dataset=str(tiny_dataset), max_epochs=2, **FAST)
    train(cfg, tmp_path / "a")
    train(cfg, tmp_path / "b")
    a, b = _weights(tmp_path / "a" / "last.safetensors"), _weights(tmp_path / "b" / "last.safetensors")
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    c = train(cfg.model_copy(update={"seed": 7}), tmp_path / "c")
    assert c.epochs == 2
    assert not np.array_equal(a["head.3.weight"], _weights(tmp_path / "c" / "last.safetensors")["head.3.weight"])


def test_resume_equals_an_uninterrupted_run(tiny_dataset, tmp_path):
    cfg = TrainConfig(dataset=str(tiny_dataset), task="regression", max_epochs=4, early_stop_patience=100, **FAST)
    train(cfg, tmp_path / "whole")

    def stop_after_two(u: ProgressUpdate) -> None:
        if u.overall and u.done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        train(cfg, tmp_path / "cut", progress=stop_after_two)
    assert len(load_checkpoint(tmp_path / "cut" / "last.safetensors").header["history"]) == 2
    with pytest.raises(ConfigError, match=r"\(resume\)"):
        train(cfg, tmp_path / "cut")
    resumed = train(cfg, tmp_path / "cut", resume=True)
    assert resumed.epochs == 4
    a, b = _weights(tmp_path / "whole" / "last.safetensors"), _weights(tmp_path / "cut" / "last.safetensors")
    assert all(np.array_equal(a[k], b[k]) for k in a)
    whole = load_checkpoint(tmp_path / "whole" / "last.safetensors").header["history"]
    assert [h["val_loss"] for h in resumed.history] == [h["val_loss"] for h in whole]


def test_checkpoint_header_describes_the_run(tiny_dataset, tmp_path):
    train(TrainConfig(dataset=str(tiny_dataset), max_epochs=1, **FAST), tmp_path / "r")
    h = load_checkpoint(tmp_path / "r" / "best.safetensors").header
    assert h["model"] == "phase1-cnn" and h["task"] == "classification" and h["in_channels"] == 20
    assert h["clip"]["out_size"] == 32 and h["clip"]["n_frames"] == 20
    assert h["bins_kmh"] == [5, 10, 15, 20, 25, 30, 35]
    assert 0 < h["norm"]["mean"] < 1 and h["norm"]["flow_mean"] is None
    assert len(h["data_digest"]) == 64 and "torch" in h["versions"] and h["parameters"] == 452_840
    assert "resume" not in h and "resume" in load_checkpoint(tmp_path / "r" / "last.safetensors").header


def test_motion_cnn_trains_on_the_stored_flow_channel(tiny_flow_dataset, tmp_path):
    result = train(TrainConfig(dataset=str(tiny_flow_dataset), model="motion-cnn", max_epochs=1, **FAST),
                   tmp_path / "m")
    h = load_checkpoint(tmp_path / "m" / "best.safetensors").header
    assert h["in_channels"] == 21 and h["task"] == "regression" and h["uses_flow"]
    assert h["norm"]["flow_params"]["norm"] == "fixed" and result.epochs == 1


def test_motion_cnn_needs_a_flow_channel(tiny_dataset, tmp_path):
    from windcam.errors import DatasetError

    with pytest.raises(DatasetError, match="windcam dataset flow"):
        train(TrainConfig(dataset=str(tiny_dataset), model="motion-cnn", max_epochs=1), tmp_path / "m")


def test_stored_flow_equals_flow_at_load_time(tiny_flow_dataset):
    from windcam.train.data import read_norm

    norm = read_norm(tiny_flow_dataset, flow=True)
    stored = ClipDataset(tiny_flow_dataset, "train", norm, task="regression", bins_kmh=(5.0,))
    live = ClipDataset(tiny_flow_dataset, "train", norm, task="regression", bins_kmh=(5.0,), flow_source="load")
    a, b = stored[3][0], live[3][0]
    assert a.shape == (21, 32, 32)
    assert np.array_equal(a[:20], b[:20])
    assert np.abs(a[20] - b[20]).max() * norm.flow_std < 1e-3  # float16 storage of a [0, 1] map


def test_config_defaults_follow_table_4_4():
    c = TrainConfig(dataset="d")
    assert (c.resolved_lr, c.betas, c.weight_decay, c.batch_size, c.resolved_epochs, c.plateau_factor,
            c.plateau_patience, c.early_stop_patience, c.early_stop_min_delta, c.resolved_delta, c.seed) == \
        (1e-4, (0.9, 0.999), 1e-4, 32, 50, 0.5, 3, 5, 1e-3, 1.0, 42)
    m = TrainConfig(dataset="d", model="motion-cnn")
    assert (m.resolved_task, m.resolved_epochs, m.resolved_delta) == ("regression", 120, 3.6)
    with pytest.raises(ValueError, match="regressor"):
        TrainConfig(dataset="d", model="motion-cnn", task="classification")


def test_epoch_clips_makes_longer_epochs_from_successive_passes(tiny_dataset, tmp_path):
    from windcam.train.loop import epoch_order

    order = epoch_order(48, 120, seed=42, epoch=3)
    assert order.size == 120 and set(np.bincount(order, minlength=48)) <= {2, 3}
    assert np.array_equal(epoch_order(48, None, seed=42, epoch=3), order[:48])  # one pass: the first permutation
    seen = []
    train(TrainConfig(dataset=str(tiny_dataset), max_epochs=1, epoch_clips=100, **FAST), tmp_path / "r",
          progress=lambda u: seen.append(u) if not u.overall else None)
    assert seen[-1].done == seen[-1].total == 100


def test_init_fine_tunes_from_a_checkpoint_and_keeps_its_norm(tiny_flow_dataset, tmp_path):
    """A run with ``init`` starts from the parent's weights (its first validation loss is the
    parent's best, not a random model's), keeps the parent's norm and records its sha256."""
    import hashlib
    import json
    import shutil

    site = shutil.copytree(tiny_flow_dataset, tmp_path / "site")
    cfg = dict(dataset=str(site), model="motion-cnn", early_stop_patience=100, **FAST)
    parent = train(TrainConfig(max_epochs=6, **cfg), tmp_path / "parent")
    best = tmp_path / "parent" / "best.safetensors"
    stats = site / "stats.json"
    stats.write_text(json.dumps(json.loads(stats.read_text()) | {"mean": 0.4}))  # the site's data differ
    child = train(TrainConfig(max_epochs=1, init=str(best), lr=1e-9, **{k: v for k, v in cfg.items() if k != "lr"}),
                  tmp_path / "child")
    h = load_checkpoint(tmp_path / "child" / "last.safetensors").header
    assert h["norm"] == load_checkpoint(best).header["norm"] and h["norm"]["mean"] != 0.4
    assert h["init"]["sha256"] == hashlib.sha256(best.read_bytes()).hexdigest()
    assert child.history[0]["val_loss"] == pytest.approx(parent.best_val_loss, rel=1e-3)
    with pytest.raises(CheckpointError, match=r"init checkpoint .* model 'motion-cnn', this run 'motion-cnn-grey'"):
        train(TrainConfig(max_epochs=1, init=str(best), **(cfg | {"model": "motion-cnn-grey"})), tmp_path / "g")


@pytest.mark.parametrize("metric, column, sign", [("val_loss", "val_loss", 1), ("val_macro_f1", "val_macro_f1", -1),
                                                  ("val_mae", "val_mae_kmh", 1)])
def test_early_stopping_watches_the_metric_asked_for(tiny_dataset, tmp_path, metric, column, sign):
    """best.safetensors is the epoch best by early_stop_metric (a classifier's macro F1 may
    rise while its cross-entropy does), and the checkpoint says which metric chose it."""
    cfg = TrainConfig(dataset=str(tiny_dataset), task="classification", max_epochs=8, early_stop_patience=100,
                      early_stop_min_delta=0, early_stop_metric=metric, **FAST)
    result = train(cfg, tmp_path / metric)
    values = np.array([sign * h[column] for h in result.history])
    assert result.best_epoch == int(np.argmin(values)) + 1 and result.metric == metric
    h = load_checkpoint(tmp_path / metric / "best.safetensors").header
    assert h["early_stop"]["metric"] == metric and h["best_epoch"] == result.best_epoch
    assert result.best_val_loss == result.history[result.best_epoch - 1]["val_loss"]
    f1 = np.array([h["val_macro_f1"] for h in result.history])
    assert np.all((f1 >= 0) & (f1 <= 1))


def test_early_stopping_defaults_to_the_metric_of_the_task():
    assert TrainConfig(dataset="d", task="classification").resolved_stop_metric == "val_macro_f1"
    assert TrainConfig(dataset="d", model="motion-cnn").resolved_stop_metric == "val_mae"
    with pytest.raises(ValueError, match="val_macro_f1 needs task classification"):
        TrainConfig(dataset="d", model="motion-cnn", early_stop_metric="val_macro_f1")


def test_fine_tuning_the_shipped_default_names_its_parent_and_can_keep_its_stem(tiny_flow_dataset, tmp_path):
    """One epoch from the shipped ``default``: its weights, not a random start's, moved by the
    site's clips; the stem frozen; the checkpoint names the parent."""
    from windcam.models.shipped import resolve_motion_model

    cfg = TrainConfig(dataset=str(tiny_flow_dataset), model="motion-cnn", init="default-cnn", freeze_stem=True,
                      max_epochs=1, batch_size=8, threads=1)
    assert cfg.resolved_lr == 3e-5 and cfg.model_copy(update={"max_epochs": None}).resolved_epochs == 15
    train(cfg, tmp_path / "ft")
    parent_path = resolve_motion_model("default-cnn", "torch")[1]
    parent, child = _weights(parent_path), _weights(tmp_path / "ft" / "last.safetensors")
    torch.manual_seed(cfg.seed)
    random_start = create_model("motion-cnn", in_channels=21).state_dict()
    assert load_checkpoint(tmp_path / "ft" / "last.safetensors").header["init"]["path"] == str(parent_path)
    assert np.array_equal(child["trunk.layers.0.weight"], parent["trunk.layers.0.weight"])  # the frozen stem
    assert not np.array_equal(child["trunk.layers.3.weight"], parent["trunk.layers.3.weight"])  # learnt
    moved = np.abs(child["trunk.layers.3.weight"] - parent["trunk.layers.3.weight"]).mean()
    from_random = np.abs(child["trunk.layers.3.weight"] - random_start["trunk.layers.3.weight"].numpy()).mean()
    assert moved < 0.1 * from_random
    with pytest.raises(ValueError, match=r"freeze_stem .* needs init"):
        TrainConfig(dataset="d", freeze_stem=True)


def test_a_fine_tune_that_only_gets_worse_hands_back_its_parent(tiny_flow_dataset, tmp_path):
    """The init model is scored before the first epoch: best.safetensors stays the parent
    unless an epoch beats it (here a learning rate that wrecks the weights)."""
    from windcam.models.shipped import resolve_motion_model

    cfg = TrainConfig(dataset=str(tiny_flow_dataset), model="motion-cnn", init="default-cnn", lr=0.5, max_epochs=2,
                      batch_size=8, threads=1)
    result = train(cfg, tmp_path / "ft")
    parent = _weights(resolve_motion_model("default-cnn", "torch")[1])
    best = _weights(tmp_path / "ft" / "best.safetensors")
    assert result.best_epoch == 0 and result.init_val is not None
    assert all(np.array_equal(best[k], parent[k]) for k in parent)
    assert result.best_row == result.init_val and all(h["val_mae_kmh"] > result.init_val["val_mae_kmh"]
                                                       for h in result.history)
    assert not np.array_equal(_weights(tmp_path / "ft" / "last.safetensors")["head.weight"], parent["head.weight"])


def test_the_default_reader_is_not_fine_tuned_by_train_and_says_what_to_start_from(tiny_flow_dataset, tmp_path):
    from windcam.errors import CheckpointError

    cfg = TrainConfig(dataset=str(tiny_flow_dataset), model="motion-cnn", init="default", max_epochs=1, threads=1)
    with pytest.raises(CheckpointError, match=r"gradient-boosted reader.*default-cnn"):
        train(cfg, tmp_path / "ft")


def test_augmented_training_is_deterministic_and_trains_on_other_inputs(tiny_flow_dataset, tmp_path):
    cfg = TrainConfig(dataset=str(tiny_flow_dataset), model="motion-cnn", max_epochs=2, augment=["hflip", "reverse"],
                      **FAST)
    train(cfg, tmp_path / "a")
    train(cfg, tmp_path / "b")
    train(cfg.model_copy(update={"augment": []}), tmp_path / "plain")
    a, b, plain = (_weights(tmp_path / r / "last.safetensors") for r in ("a", "b", "plain"))
    assert all(np.array_equal(a[k], b[k]) for k in a)
    assert not np.array_equal(a["head.weight"], plain["head.weight"])
    with pytest.raises(ValueError, match="hflip"):
        TrainConfig(dataset="d", augment=["vflip"])


def test_a_dataset_built_with_its_own_bins_trains_and_scores_on_them(tmp_path):
    """Training read the default bins whatever the dataset was built with (issue #45): a
    dataset of 4 classes trained and evaluated as 8, without a word."""
    import yaml

    from tests.tiny_dataset import make_dataset
    from windcam.evaluate import evaluate

    root = make_dataset(tmp_path / "ds", days=4, per_day=6)
    cfg = yaml.safe_load((root / "cfg.yaml").read_text())
    (root / "cfg.yaml").write_text(yaml.safe_dump({**cfg, "bins_kmh": [10.0, 20.0, 30.0]}))
    train(TrainConfig(dataset=str(root), max_epochs=1, **FAST), tmp_path / "r")
    ckpt = load_checkpoint(tmp_path / "r" / "best.safetensors")
    assert ckpt.header["bins_kmh"] == [10.0, 20.0, 30.0]
    linear = [v.shape for k, v in ckpt.model_state.items() if k.endswith("weight") and v.ndim == 2]
    assert linear[-1][0] == 4  # the last layer gives 4 classes
    result = evaluate(tmp_path / "r" / "best.safetensors", root, tmp_path / "ev", n_boot=50)
    assert sorted(r["class_id"] for r in result["metrics"]["per_class"]) == [0, 1, 2, 3]
