"""Wind physics: Kaimal variance, gust factor, tree-to-tree correlation."""

from __future__ import annotations

import numpy as np
import pytest

from windcam.sim.wind import correlated_turbulence, gust_factor, kaimal_psd, turbulence


def test_kaimal_integrates_to_sigma_squared():
    f = np.linspace(0, 200, 2_000_001)
    psd = kaimal_psd(f, mean_kmh=30, sigma_kmh=6)
    assert np.trapezoid(psd, f) == pytest.approx(36.0, rel=0.02)


def test_turbulence_variance_and_mean():
    u = turbulence(np.random.default_rng(0), 36_000, 0.1, mean_kmh=30, sigma_kmh=6, count=20)
    assert abs(u.mean()) < 0.5
    # a 1-hour record resolves most of the spectrum: within 10 % of sigma
    assert u.std(axis=1).mean() == pytest.approx(6.0, rel=0.1)


def test_gust_factor_at_ti_0_2():
    rng = np.random.default_rng(1)
    u = 30 + turbulence(rng, 600 * 10 * 30, 0.1, mean_kmh=30, sigma_kmh=0.2 * 30)  # 5 h at 10 Hz
    g = gust_factor(u, 10.0)
    assert g.size == 30
    assert 1.3 <= np.median(g) <= 1.6
    assert 1.3 <= g.mean() <= 1.6


@pytest.mark.parametrize("rho", [0.3, 0.7, 0.9])
def test_correlated_turbulence(rho):
    u = correlated_turbulence(np.random.default_rng(2), 8, 36_000, 0.2, mean_kmh=25, sigma_kmh=5,
                              correlation=rho)
    c = np.corrcoef(u)[np.triu_indices(8, 1)]
    assert abs(c.mean() - rho) < 0.1
    # averaging over trees helps less than 1/sqrt(n) because of the shared part
    assert u.mean(axis=0).std() > u.std(axis=1).mean() / np.sqrt(8) * 1.2
