"""Wind physics: Kaimal variance, gust factor, tree-to-tree correlation."""

from __future__ import annotations

import numpy as np
import pytest

from windcam.sim.wind import correlated_turbulence, gust_factor, kaimal_psd, turbulence


def test_kaimal_integrates_to_sigma_squared():
    f = np.linspace(0, 200, 2_000_001)
    psd = kaimal_psd(f, mean_kmh=30, sigma_kmh=6)
    assert np.trapezoid(psd, f) == pytest.approx(36.0, rel=0.02)


def test_turbulence_variance():
    u = turbulence(np.random.default_rng(0), 36_000, 0.1, mean_kmh=30, sigma_kmh=6, count=20)
    # a 1-hour record resolves most of the spectrum: within 10 % of sigma
    assert u.std(axis=1).mean() == pytest.approx(6.0, rel=0.1)


def test_turbulence_has_the_kaimal_spectrum():
    """Welch spectra of generated records follow the Kaimal formula written out here:
    S(f) = σ² · 4 L/U / (1 + 6 f L/U)^(5/3) with the default integral length L = 100 m,
    in octave bands from 0.01 to 2 Hz; the slope at high frequency is −5/3."""
    from scipy import signal

    fs, sigma, mean_kmh = 10.0, 6.0, 30.0
    u = turbulence(np.random.default_rng(5), 72_000, 1 / fs, mean_kmh=mean_kmh, sigma_kmh=sigma, count=16)
    f, pxx = signal.welch(u, fs=fs, nperseg=8192, axis=1)
    pxx = pxx.mean(axis=0)
    length_over_u = 100.0 / (mean_kmh / 3.6)
    expected = sigma**2 * 4 * length_over_u / (1 + 6 * f * length_over_u) ** (5 / 3)
    edges = 0.01 * 2.0 ** np.arange(0, 8)  # 0.01 .. 1.28 Hz octaves
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        band = (f >= lo) & (f < hi)
        assert pxx[band].mean() == pytest.approx(expected[band].mean(), rel=0.25), (lo, hi)
    hi = (f > 0.5) & (f < 4.0)
    slope = np.polyfit(np.log(f[hi]), np.log(pxx[hi]), 1)[0]
    assert slope == pytest.approx(-5 / 3, abs=0.15)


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
