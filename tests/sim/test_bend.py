"""The crown's bend: mode shape and the rocking of its cross-sections."""

from __future__ import annotations

import numpy as np

from windcam.sim.sprites import bend_fields, flutter_fields
from windcam.sim.trees import FLUTTER_COHERENT


def _grid(rows: int = 80, cols: int = 41, tree_h: float = 200.0):
    y = np.linspace(tree_h, 0.0, rows, dtype=np.float32)[:, None]  # px above the base, top row first
    x = np.linspace(-60.0, 60.0, cols, dtype=np.float32)[None, :]
    return y, x, tree_h


def test_sway_is_zero_at_the_base_one_at_the_top_and_grows_with_height():
    y, x, h = _grid()
    sway, _ = bend_fields(y / h, x, h)
    assert np.allclose(sway[-1], 0.0) and np.allclose(sway[0], 1.0)
    assert (np.diff(sway[:, 0]) < 0).all()  # rows go downwards: the shape falls towards the base


def test_cross_sections_stay_perpendicular_to_the_bent_stem():
    """For a small bend the cells at offset x from the stem move vertically by x times the
    stem's slope there — the slope measured from the sway field itself by finite differences."""
    y, x, h = _grid(rows=401)
    sway, tilt = bend_fields(y / h, x, h)
    slope = np.gradient(sway[:, 0], y[:, 0])  # horizontal deflection per px of height, per unit tip
    inner = slice(5, -5)
    expected = x * slope[:, None]
    assert np.allclose(tilt[inner], expected[inner], rtol=2e-2, atol=1e-5)
    # bending right (positive tip deflection): the right side goes down (image y grows), the left up
    top = 40
    assert tilt[top, -1] > 0 > tilt[top, 0] and abs(tilt[top, 20]) < 1e-6


def test_flutter_fields_share_a_crown_wide_part():
    """Each field is leaf-scale noise (unit RMS, zero mean over many draws) plus the part the
    whole crown shares; nothing outside the crown's support moves."""
    rng = np.random.default_rng(3)
    support = np.zeros((60, 50), np.float32)
    support[10:50, 8:42] = 1.0
    fields = np.concatenate([flutter_fields(rng, support, 1.5) for _ in range(25)])
    inside = fields[:, support > 0]
    assert abs(inside.mean() - FLUTTER_COHERENT) < 0.05
    assert abs(np.mean(inside.std(axis=1)) - 1.0) < 0.1
    assert (fields[:, support == 0] == 0).all()
