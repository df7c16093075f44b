"""The classifier's loss options: balanced class weights and ordinal soft targets."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from hypothesis import given
from hypothesis import strategies as st

from windcam.train import TrainConfig, train
from windcam.train.losses import balanced_class_weights, classification_loss, ordinal_targets


def test_balanced_weights_give_every_present_class_the_same_total():
    ids = np.array([0] * 30 + [1] * 10 + [3] * 5)
    w = balanced_class_weights(ids, 5)
    per_class_total = np.bincount(ids, minlength=5) * w  # n / k = 45 / 3 each
    assert per_class_total[[0, 1, 3]] == pytest.approx([15, 15, 15])
    assert w[2] == 0 and w[4] == 0  # absent classes never appear as targets
    assert w[3] > w[1] > w[0]


@given(st.integers(2, 12), st.floats(0.2, 3.0), st.data())
def test_ordinal_targets_are_distributions_peaked_at_the_true_bin(k, sigma, data):
    ids = np.array(data.draw(st.lists(st.integers(0, k - 1), min_size=1, max_size=20)))
    p = ordinal_targets(ids, k, sigma)
    assert p.shape == (len(ids), k)
    assert np.allclose(p.sum(axis=1), 1, atol=1e-5)
    assert np.array_equal(p.argmax(axis=1), ids)
    for row, i in zip(p, ids, strict=True):  # falls off on both sides of the true bin
        assert np.all(np.diff(row[: i + 1]) >= 0) and np.all(np.diff(row[i:]) <= 0)


def test_without_options_the_loss_is_the_seeds_cross_entropy():
    rng = np.random.default_rng(1)
    logits = torch.from_numpy(rng.normal(size=(16, 8)).astype(np.float32))
    ids = torch.from_numpy(rng.integers(0, 8, 16))
    seed = torch.nn.functional.cross_entropy(logits, ids)
    assert float(classification_loss(n_classes=8)(logits, ids)) == pytest.approx(float(seed))
    # the general form with weight 1 and sharp targets is the same number
    sharp = classification_loss(n_classes=8, class_weights=np.ones(8, np.float32))
    assert float(sharp(logits, ids)) == pytest.approx(float(seed), rel=1e-5)


def test_weights_match_torchs_weighted_cross_entropy_and_soft_targets_reward_a_near_miss():
    rng = np.random.default_rng(2)
    logits = torch.from_numpy(rng.normal(size=(32, 8)).astype(np.float32))
    ids = torch.from_numpy(rng.integers(0, 8, 32))
    w = rng.uniform(0.2, 3, 8).astype(np.float32)
    ours = classification_loss(n_classes=8, class_weights=w)(logits, ids)
    torchs = torch.nn.functional.cross_entropy(logits, ids, weight=torch.from_numpy(w))
    assert float(ours) == pytest.approx(float(torchs), rel=1e-5)
    soft = classification_loss(n_classes=8, sigma_bins=1.0)
    truth = torch.tensor([4])
    near, far = torch.full((1, 8), -5.0), torch.full((1, 8), -5.0)
    near[0, 5], far[0, 0] = 5.0, 5.0  # confident one bin off, and four bins off
    assert float(soft(near, truth)) < float(soft(far, truth))
    hard = classification_loss(n_classes=8)
    assert float(hard(near, truth)) == pytest.approx(float(hard(far, truth)))  # one-hot cannot tell them apart


def test_the_options_train_a_classifier_and_are_refused_for_a_regressor(tiny_dataset, tmp_path):
    cfg = TrainConfig(dataset=str(tiny_dataset), max_epochs=2, class_weights="balanced", ordinal_sigma_bins=1.0,
                      threads=1, batch_size=4)
    result = train(cfg, tmp_path / "run")
    assert result.epochs == 2 and np.isfinite(result.history[-1]["val_loss"])
    with pytest.raises(ValueError, match="regression"):
        TrainConfig(dataset="d", task="regression", class_weights="balanced")
    with pytest.raises(ValueError, match="regression"):
        TrainConfig(dataset="d", model="motion-cnn", ordinal_sigma_bins=1.0)
