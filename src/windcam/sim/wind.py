"""Synthetic wind: a synoptic mean that drifts through the day, Kaimal turbulence,
partly shared between trees, and a distant station that measures its own turbulence.

All functions are pure: arrays in, arrays out, randomness only from the ``rng`` passed.
Speeds are km/h, times seconds, frequencies Hz.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "correlated_turbulence",
    "gust_factor",
    "kaimal_psd",
    "turbulence",
]

KMH_PER_MS = 3.6


def kaimal_psd(f_hz: np.ndarray, *, mean_kmh: float, sigma_kmh: float, length_m: float = 100.0) -> np.ndarray:
    """One-sided Kaimal spectrum of longitudinal turbulence, (km/h)² / Hz.

    ``f S(f) / σ² = 4 f L/U / (1 + 6 f L/U)^(5/3)`` (Kaimal et al. 1972, as in IEC 61400-1),
    with ``L`` the integral length scale (m) and ``U`` the mean speed (converted to m/s).
    It integrates to σ² over 0..∞.
    """
    u_ms = max(mean_kmh / KMH_PER_MS, 0.3)  # a floor: calm air still has slow eddies
    n = f_hz * length_m / u_ms
    return sigma_kmh**2 * 4.0 * (length_m / u_ms) / (1.0 + 6.0 * n) ** (5.0 / 3.0)


def turbulence(rng: np.random.Generator, n: int, dt_s: float, *, mean_kmh: float, sigma_kmh: float,
               length_m: float = 100.0, count: int | None = None) -> np.ndarray:
    """Gaussian turbulence with a Kaimal spectrum by random-phase FFT synthesis.

    Parameters
    ----------
    rng : numpy.random.Generator
    n : int
        Samples per realisation.
    dt_s : float
        Sample spacing, seconds.
    mean_kmh, sigma_kmh : float
        Mean speed (sets the spectrum's shape) and standard deviation, km/h.
    count : int, optional
        Independent realisations to draw at once.

    Returns
    -------
    ndarray, shape (n,) or (count, n)
        Zero-mean fluctuations, km/h. The variance is the spectrum's integral over the
        resolved band (slightly under σ² for short records, as in a real record).
    """
    m = 1 if count is None else count
    f = np.fft.rfftfreq(n, dt_s)
    df = 1.0 / (n * dt_s)
    psd = kaimal_psd(f, mean_kmh=mean_kmh, sigma_kmh=sigma_kmh, length_m=length_m)
    psd[0] = 0.0
    amp = np.sqrt(psd * df) / 2.0 * n  # E|X|² = 2A², a bin adds 2E|X|²/n² = S·df of variance
    spec = amp * (rng.standard_normal((m, f.size)) + 1j * rng.standard_normal((m, f.size)))
    if n % 2 == 0:
        spec[:, -1] = spec[:, -1].real * np.sqrt(2.0)
    out = np.fft.irfft(spec, n=n, axis=-1)
    return out[0] if count is None else out


def correlated_turbulence(rng: np.random.Generator, n_trees: int, n: int, dt_s: float, *, mean_kmh: float,
                          sigma_kmh: float, correlation: float, length_m: float = 100.0) -> np.ndarray:
    """Turbulence at ``n_trees`` trees sharing a part of it: pairwise correlation ``correlation``.

    ``u_i = √ρ · c + √(1-ρ) · e_i`` with ``c`` and ``e_i`` independent Kaimal records, so
    every tree has the same variance and each pair correlates by ρ; the mean over trees
    keeps the shared part, so averaging helps less than 1/√n (the seed, §5.2.3).

    Returns
    -------
    ndarray, shape (n_trees, n), km/h
    """
    parts = turbulence(rng, n, dt_s, mean_kmh=mean_kmh, sigma_kmh=sigma_kmh, length_m=length_m,
                       count=n_trees + 1)
    rho = float(np.clip(correlation, 0.0, 1.0))
    return np.sqrt(rho) * parts[:1] + np.sqrt(1.0 - rho) * parts[1:]


def gust_factor(wind_kmh: np.ndarray, fs_hz: float, *, gust_s: float = 3.0, mean_s: float = 600.0) -> np.ndarray:
    """Gust factors: max of the ``gust_s`` moving mean over each ``mean_s`` block / block mean."""
    g = max(int(round(gust_s * fs_hz)), 1)
    block = int(round(mean_s * fs_hz))
    m = wind_kmh.size // block
    out = np.empty(m)
    kernel = np.ones(g) / g
    for i in range(m):
        seg = wind_kmh[i * block: (i + 1) * block]
        out[i] = np.convolve(seg, kernel, mode="valid").max() / seg.mean()
    return out
