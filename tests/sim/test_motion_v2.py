"""Simulator v2 dynamics: turbulence-driven patches and flutter (no tones), lean growing as
U^(2+V), flutter smaller than sway; species and sprites."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from windcam.sim.sprites import make_sprite
from windcam.sim.trees import SPECIES, drag_load, simulate_motion
from windcam.sim.wind import turbulence

FPS = 30.0


def motion(species: str, wind: float, seed: int = 0, minutes: float = 5.0):
    rng = np.random.default_rng(seed)
    n = int(minutes * 60 * FPS)
    u = np.maximum(wind + turbulence(rng, n, 1 / FPS, mean_kmh=wind, sigma_kmh=0.2 * wind), 0.0)
    return simulate_motion(rng, u, 1 / FPS, SPECIES[species], leaf_density=1.0, n_patches=8)


def line_prominence(x: np.ndarray) -> float:
    """How far the summed velocity spectrum of the rows of ``x`` (8 s Welch segments, as
    `inspect motion` reads flow) rises above its own running median over ±half an octave,
    above 0.3 Hz: ~1-3 for broadband motion, large for a tone (the first simulator's
    flutter at 1.5 + 0.12·U Hz gives > 20)."""
    f, p = signal.welch(np.diff(x, axis=-1) * FPS, fs=FPS, nperseg=int(8 * FPS), axis=-1)
    total = p.reshape(-1, f.size).sum(axis=0)
    ratios = [total[k] / np.median(total[(f >= f[k] / 1.41) & (f <= f[k] * 1.41)])
              for k in np.flatnonzero((f > 0.3) & (f < 0.4 * FPS))]
    return float(max(ratios))


@pytest.mark.parametrize("species", sorted(SPECIES))
def test_patches_and_flutter_are_broadband_not_tones(species):
    m = motion(species, 35.0)
    assert line_prominence(m.patch_dx) < 4
    assert line_prominence(m.flutter) < 4
    t = np.arange(m.flutter.shape[1]) / FPS
    assert line_prominence(np.sin(2 * np.pi * (1.5 + 0.12 * 35) * t)[None]) > 20  # a tone would fail


def test_patches_move_with_random_phases():
    m = motion("broadleaf", 35.0)
    d = m.patch_dx - m.patch_dx.mean(axis=1, keepdims=True)
    c = np.corrcoef(d)[np.triu_indices(d.shape[0], 1)]
    assert c.mean() < 0.6 and c.max() < 0.8  # partly shared gusts, mostly their own


@pytest.mark.parametrize("species", sorted(SPECIES))
def test_flutter_smaller_than_sway(species):
    m = motion(species, 40.0)
    sway = np.std(m.crown_dx)
    assert np.sqrt(np.mean(m.flutter**2)) < 0.5 * sway


def test_lean_grows_as_drag():
    """The mean tip displacement (the static downwind bend) follows (U/50)^(2+V) above the
    reconfiguration speed: doubling U from 20 to 40 km/h multiplies it by 2^1.3."""
    lean = {w: float(np.mean(motion("broadleaf", w, minutes=10).crown_dx)) for w in (20.0, 40.0)}
    assert lean[40.0] / lean[20.0] == pytest.approx(2**1.3, rel=0.12)
    assert drag_load(np.array([40.0]))[0] / drag_load(np.array([20.0]))[0] == pytest.approx(2**1.3)
    # below 12 km/h leaves do not streamline yet: drag as U²
    assert drag_load(np.array([6.0]))[0] / drag_load(np.array([3.0]))[0] == pytest.approx(4.0)


@pytest.mark.parametrize("crown_px", [40, 120, 400])
@pytest.mark.parametrize("species", sorted(SPECIES))
def test_sprites_textured_at_every_size(species, crown_px):
    """Crowns of 40-400 px have a leaf texture (value std) and a box about crown_px tall."""
    import cv2

    s = make_sprite(np.random.default_rng(1), SPECIES[species], crown_px=crown_px, leaf_density=1.0)
    x1, y1, x2, y2 = s.crown_xyxy
    assert 0.7 * crown_px <= y2 - y1 <= 1.35 * crown_px
    inside = s.rgba[y1:y2, x1:x2]
    opaque = inside[..., 3] > 200
    assert opaque.mean() > 0.2
    v = cv2.cvtColor(np.ascontiguousarray(inside[..., :3]), cv2.COLOR_RGB2HSV)[..., 2][opaque]
    assert v.std() > 15


def test_crowns_are_irregular():
    """Left and right halves of a crown differ (lopsided outlines), unlike a symmetric ball."""
    diffs = []
    for seed in range(6):
        s = make_sprite(np.random.default_rng(seed), SPECIES["broadleaf"], crown_px=200, leaf_density=1.0)
        a = s.rgba[..., 3] > 128
        x1, y1, x2, y2 = s.crown_xyxy
        cx = (x1 + x2) // 2
        left, right = a[y1:y2, x1:cx].sum(), a[y1:y2, cx:x2].sum()
        diffs.append(abs(left - right) / (left + right))
    assert np.median(diffs) > 0.05
