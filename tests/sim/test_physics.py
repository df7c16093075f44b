"""Tree response on the truth: Beaufort-like growth with wind, bare vs full, scene correlation."""

from __future__ import annotations

import numpy as np
import pytest

from windcam.sim import SimConfig
from windcam.sim.run import build_scene, campaign
from windcam.sim.scene import project, truth_table
from windcam.sim.trees import SPECIES, simulate_motion
from windcam.sim.wind import turbulence

FPS = 30.0


def rms_tip(species: str, wind: float, leaf_density: float = 1.0, seed: int = 0) -> float:
    """RMS crown-tip displacement (px, crown 400 px tall) over 5 min at mean ``wind``."""
    rng = np.random.default_rng(seed)
    n = int(300 * FPS)
    u = np.maximum(wind + turbulence(rng, n, 1 / FPS, mean_kmh=wind, sigma_kmh=0.2 * wind), 0.0)
    m = simulate_motion(rng, u, 1 / FPS, SPECIES[species], leaf_density=leaf_density, n_patches=5)
    return float(np.sqrt(np.mean(m.crown_dx**2)))


@pytest.mark.parametrize("species", sorted(SPECIES))
def test_displacement_grows_with_wind(species):
    winds = [1, 3, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50]
    rms = [rms_tip(species, w) for w in winds]
    assert all(b > a for a, b in zip(rms, rms[1:], strict=False)), rms
    assert rms_tip(species, 35) >= 4 * rms_tip(species, 10)
    for w in (0.5, 1.5, 2.9):
        assert rms_tip(species, w) < 1.0


@pytest.mark.parametrize("species", ["broadleaf", "slender"])
def test_bare_moves_less_than_full(species):
    for w in (10, 25, 40):
        assert rms_tip(species, w, leaf_density=0.0) < rms_tip(species, w, leaf_density=1.0)


def test_truth_tip_displacement_scales_with_wind():
    """The same growth read from a rendered scene's truth table (no encoding needed)."""
    out = {}
    for mean in (10.0, 35.0):
        cfg = SimConfig(preset="phase1", days=1, minutes=3, seed=5, width=1280, height=720,
                        day_mean_range_kmh=(mean, mean), leaf_density_range=(1, 1),
                        occluders_per_min=0, defocus_per_min=0, noise_sigma=0)
        plans, syn, _ = campaign(cfg)
        scene, _ = build_scene(cfg, plans[0], syn)
        truth = truth_table(scene, project(scene))
        crown_h = truth["y2"] - truth["y1"]
        ref = truth["tip_dx_px"] * 400.0 / crown_h.median()
        out[mean] = (float(np.sqrt(np.mean(ref**2))), float(truth["wind_kmh"].mean()))
    assert out[35.0][0] >= 4 * out[10.0][0]


def test_scene_tree_correlation_matches_config():
    cfg = SimConfig(preset="phase2", days=1, minutes=30, fps=10, seed=3, width=320, height=180,
                    vehicle_speed_mps=0.0, tree_correlation=0.7, day_mean_range_kmh=(20, 20))
    plans, syn, _ = campaign(cfg)
    scene, _ = build_scene(cfg, plans[0], syn)
    w = np.stack([t.wind_kmh for t in scene.trees])
    c = np.corrcoef(w)[np.triu_indices(len(w), 1)]
    assert len(w) >= 3
    assert abs(c.mean() - 0.7) < 0.1
