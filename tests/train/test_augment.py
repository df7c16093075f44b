"""Label-preserving augmentation of training batches (windcam.train.augment)."""

from __future__ import annotations

from typing import get_args

import numpy as np
import pytest
import torch

from windcam.train.augment import AUGMENTATIONS, Augmentation, augment_batch


def _batch(n=64, frames=5, flow=True, seed=0):
    rng = np.random.default_rng(seed)
    return torch.from_numpy(rng.normal(size=(n, frames + flow, 6, 7)).astype(np.float32))


def _draws(seed=3):
    return torch.Generator().manual_seed(seed)


def test_hflip_mirrors_about_half_of_the_clips_every_channel_included():
    x = _batch()
    out = augment_batch(x, ["hflip"], n_frames=5, generator=_draws())
    mirrored = [bool(torch.equal(out[i], x[i].flip(-1))) for i in range(len(x))]
    kept = [bool(torch.equal(out[i], x[i])) for i in range(len(x))]
    assert all(m != k for m, k in zip(mirrored, kept, strict=True))  # each clip is one or the other
    assert 20 <= sum(mirrored) <= 44  # a random half of 64
    assert torch.equal(x, _batch())  # the input is not modified in place


def test_reverse_plays_the_frames_backwards_and_keeps_the_flow_channel():
    x = _batch(frames=5, flow=True)
    out = augment_batch(x, ["reverse"], n_frames=5, generator=_draws())
    reversed_ = [i for i in range(len(x)) if not torch.equal(out[i], x[i])]
    assert 20 <= len(reversed_) <= 44
    for i in reversed_:
        assert torch.equal(out[i, :5], x[i, [4, 3, 2, 1, 0]])
        assert torch.equal(out[i, 5], x[i, 5])  # the flow map is last and unchanged


def test_both_draw_independently_and_are_deterministic():
    x = _batch(n=200)
    a = augment_batch(x, ["hflip", "reverse"], n_frames=5, generator=_draws(1))
    b = augment_batch(x, ["hflip", "reverse"], n_frames=5, generator=_draws(1))
    c = augment_batch(x, ["hflip", "reverse"], n_frames=5, generator=_draws(2))
    assert torch.equal(a, b) and not torch.equal(a, c)
    untouched = sum(bool(torch.equal(a[i], x[i])) for i in range(len(x)))
    assert 25 <= untouched <= 75  # about a quarter escapes both


def test_no_ops_returns_the_batch_and_bad_arguments_are_refused():
    x = _batch()
    assert augment_batch(x, [], n_frames=5, generator=_draws()) is x
    with pytest.raises(ValueError, match="unknown augmentation 'vflip'"):
        augment_batch(x, ["vflip"], n_frames=5, generator=_draws())
    with pytest.raises(ValueError, match="n_frames 7"):
        augment_batch(x, ["reverse"], n_frames=7, generator=_draws())



def test_every_augmentation_is_described():
    assert list(AUGMENTATIONS) == list(get_args(Augmentation))
