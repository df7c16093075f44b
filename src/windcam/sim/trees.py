"""Tree species and their response to wind (arrays in, arrays out).

Dynamics (per tree, in pixels of a reference crown 400 px tall, scaled to the tree's own
crown height in the image):

* **sway and lean**: the crown is a damped oscillator, natural frequency ``f_crown``
  (0.2–0.7 Hz), damping ``ζ = ζ_structural + ζ_aero · U/50``, forced by the drag load
  ``q(U) = (U/50)^(2+V)`` (Vogel reconfiguration exponent V ≈ −0.7; ∝ U² below 20 km/h,
  where leaves do not yet streamline) times the crown's drag
  area, which grows with leaf density (bare branches keep ~35 %), for the tree's wind plus
  canopy-scale gusts (Kaimal, L = 25 m, intensity 0.2). The load's mean is a static
  downwind bend — the lean, growing as U^(2+V) — and its turbulent part the sway. The
  crown bends with the mode shape (height / tree height)^2.3 (``MODE_EXPONENT``), and its
  cross-sections rotate with the bent stem, so the crown rocks: the side the tree bends
  towards goes down, the other up (``sprites.bend_fields``);
* **patches**: branches and leaf clusters, each covering 0.2–0.4 crown heights, move
  relative to the crown. Each is a heavily damped oscillator (0.4–1.5 Hz by species, ζ 0.25–0.45)
  driven by the drag of its *own* gusts: the tree's wind plus small-scale Kaimal turbulence
  (length scale 12 m, σ = 0.2·U) drawn independently per patch, so patches move with random phases,
  slowly and broadband, never as tones;
* **flutter**: leaf-scale motion, band-limited noise (flat to 2.5 + 0.01·U Hz, f^-2 to 3× that, then f^-4)
  whose amplitude grows as U^0.8 from ~5 km/h and stays well below the sway; a part of it
  (``FLUTTER_COHERENT``) is common to the whole crown — leaves moving in step as a gust
  front passes — which gives the crown's mean motion the broadband tail above 1 Hz that
  real crowns show.

Gains are set so the motion follows the Beaufort land descriptions: near-still below
5 km/h (< 1 px at 3 km/h), leaves and twigs in constant motion at 12–19, small branches
at 20–28, small trees swaying at 29–38, large branches at 39–49, whole trees above 50.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from windcam.sim.wind import turbulence

__all__ = [
    "REF_CROWN_PX",
    "SPECIES",
    "Species",
    "TreeMotion",
    "crown_response",
    "drag_load",
    "simulate_motion",
]

REF_CROWN_PX = 400.0
U_REF_KMH = 50.0
#: Canopy-scale gusts driving the crown on top of the tree's wind: intensity and length scale.
CANOPY_TI = 0.2
CANOPY_L_M = 25.0
#: Leaf flutter band edge: ``FLUTTER_CUTOFF_HZ + FLUTTER_CUTOFF_PER_KMH · U`` Hz.
FLUTTER_CUTOFF_HZ = 2.5
FLUTTER_CUTOFF_PER_KMH = 0.01
#: Part of the flutter common to the whole crown (leaves moving in step under a gust
#: front), relative to the unit-RMS leaf-scale fields.
FLUTTER_COHERENT = 0.4
#: Sway mode shape: displacement ∝ (height / tree height)^MODE_EXPONENT — steeper than a
#: uniform cantilever's parabola, because the upper crown's thinner stem and branches bend too.
MODE_EXPONENT = 2.3
#: Flutter fields per tree (unit-RMS random fields, see ``sprites``).
N_FLUTTER = 4
#: Above ``FLUTTER_ROLLOFF`` × the band edge the flutter spectrum falls as f^-4.
FLUTTER_ROLLOFF = 3.0


@dataclass(frozen=True)
class Species:
    """A species preset: shape, look and mechanics (lengths in reference-crown px)."""

    name: str
    crown_shape: str  # "ellipse" | "cone" | "narrow" | "palm"
    crown_aspect: float  # crown width / crown height
    f_crown_hz: float  # crown natural frequency
    zeta_structural: float
    zeta_aero: float  # added damping at U = 50 km/h
    static_px_at_50: float  # static tip deflection (lean) at 50 km/h, full leaf
    patch_f_hz: tuple[float, float]  # natural frequencies of branches / leaf clusters
    patch_px_at_50: float  # patch deflection per unit load at 50 km/h
    flutter_px_at_50: float  # leaf flutter RMS at 50 km/h, full leaf
    leaf_frac: float  # leaf length / crown height (~1 %)
    cover: float  # leaf area / crown area in full leaf (overlapping)
    leaf_floor: float  # leaf density that never falls (evergreens)
    hue_range: tuple[int, int]  # OpenCV hue (0-180) of foliage
    sat_range: tuple[int, int]  # HSV saturation (0-255) of foliage in daylight
    trunk_frac: float  # trunk height below the crown / crown height
    patch_frac: float  # patch size / crown height
    n_main: tuple[int, int] = (4, 8)  # main branches (fronds for palms), range


SPECIES: dict[str, Species] = {
    "broadleaf": Species("broadleaf", "ellipse", 0.95, 0.30, 0.03, 0.04, 110.0, (0.4, 1.2), 55.0, 1.12,
                         0.011, 2.6, 0.0, (34, 52), (35, 95), 0.35, 0.3),
    "conifer": Species("conifer", "cone", 0.55, 0.45, 0.025, 0.035, 80.0, (0.6, 1.3), 38.0, 0.8,
                       0.008, 2.4, 0.9, (45, 75), (30, 80), 0.15, 0.25),
    "slender": Species("slender", "narrow", 0.5, 0.60, 0.03, 0.035, 110.0, (0.6, 1.5), 55.0, 1.04,
                       0.010, 2.2, 0.0, (32, 50), (35, 95), 0.45, 0.3),
    "spruce": Species("spruce", "cone", 0.42, 0.50, 0.03, 0.035, 70.0, (0.7, 1.5), 30.0, 0.64,
                      0.006, 4.0, 1.0, (50, 80), (30, 75), 0.08, 0.22, (12, 18)),
    "palm": Species("palm", "palm", 1.1, 0.25, 0.025, 0.05, 110.0, (0.4, 1.1), 100.0, 1.28,
                    0.012, 1.0, 1.0, (32, 48), (40, 100), 1.6, 0.4, (12, 18)),
}


#: Below this speed leaves and twigs do not yet streamline: drag grows as U² (rigid body).
U_RECONFIG_KMH = 20.0


def drag_load(wind_kmh: np.ndarray, *, vogel: float = -0.7) -> np.ndarray:
    """Non-dimensional drag: ``(U/50)^(2+V)`` above ``U_RECONFIG_KMH`` (Vogel
    reconfiguration), continuing as ``U²`` below it (a rigid crown); 0 for U ≤ 0."""
    u = np.maximum(np.asarray(wind_kmh, float), 0.0)
    uc = U_RECONFIG_KMH
    high = (np.maximum(u, uc) / U_REF_KMH) ** (2.0 + vogel)
    return np.where(u >= uc, high, (uc / U_REF_KMH) ** (2.0 + vogel) * (u / uc) ** 2)


def _oscillator(x: np.ndarray, dt: float, f_hz: float, zeta: float) -> np.ndarray:
    """Response of ``ÿ + 2ζω ẏ + ω² y = ω² x`` (unit static gain), exact ZOH discretisation,
    along the last axis (started at rest in the first sample's static state)."""
    w = 2 * math.pi * f_hz
    b, a, _ = signal.cont2discrete(([w * w], [1.0, 2 * zeta * w, w * w]), dt, method="zoh")
    b = np.ravel(b)
    zi = signal.lfilter_zi(b, a) * np.asarray(x)[..., :1]
    y, _ = signal.lfilter(b, a, x, axis=-1, zi=zi)
    return y


@dataclass(frozen=True)
class TreeMotion:
    """A tree's motion over a record, reference-crown pixels, sampled at the frames.

    Attributes
    ----------
    crown_dx, crown_dy : ndarray, shape (n,)
        Crown-tip displacement (horizontal, downwind positive; vertical, down positive),
        lean included.
    patch_dx, patch_dy : ndarray, shape (k, n)
        Displacement of each branch / leaf-cluster patch, relative to the crown.
    flutter : ndarray, shape (N_FLUTTER, n)
        Coefficients of the sprite's flutter fields (leaf motion).
    """

    crown_dx: np.ndarray
    crown_dy: np.ndarray
    patch_dx: np.ndarray
    patch_dy: np.ndarray
    flutter: np.ndarray


def crown_response(wind_kmh: np.ndarray, dt: float, species: Species, *, leaf_density: float,
                   vogel: float = -0.7, f_scale: float = 1.0) -> np.ndarray:
    """Crown-tip horizontal displacement (reference px) for a local wind record: lean + sway
    (natural frequency ``f_crown_hz · f_scale``)."""
    drag_area = 0.35 + 0.65 * leaf_density
    force = species.static_px_at_50 * drag_area * drag_load(wind_kmh, vogel=vogel)
    mean_u = float(np.mean(wind_kmh))
    zeta = species.zeta_structural + species.zeta_aero * mean_u / U_REF_KMH
    return _oscillator(force, dt, species.f_crown_hz * f_scale, zeta)


def _patch_motion(rng: np.random.Generator, wind_kmh: np.ndarray, dt: float, species: Species, *,
                  drag_area: float, n_patches: int, vogel: float) -> tuple[np.ndarray, np.ndarray]:
    """Each patch's displacement driven by the drag of its own gusts (see module docstring)."""
    n = wind_kmh.size
    mean_u = float(np.mean(wind_kmh))
    own = turbulence(rng, n, dt, mean_kmh=max(mean_u, 1.0), sigma_kmh=0.2 * mean_u + 0.3, length_m=12.0,
                     count=n_patches)
    load = drag_area * drag_load(wind_kmh[None, :] + own, vogel=vogel)
    lo, hi = species.patch_f_hz
    dx = np.empty((n_patches, n))
    dy = np.empty((n_patches, n))
    for k in range(n_patches):
        resp = species.patch_px_at_50 * _oscillator(load[k], dt, rng.uniform(lo, hi), rng.uniform(0.25, 0.45))
        resp -= 0.7 * resp.mean()  # patches bend with the crown's lean, mostly
        angle = rng.normal(0.0, 0.6)
        dx[k] = resp * math.cos(angle)
        dy[k] = resp * math.sin(angle) * 0.7
    return dx, dy


def _flutter(rng: np.random.Generator, wind_kmh: np.ndarray, dt: float, species: Species, *,
             density: float) -> np.ndarray:
    """Flutter coefficients: unit-RMS low-passed noise times an amplitude growing with wind."""
    n = wind_kmh.size
    u = np.maximum(wind_kmh, 0.0)
    mean_u = float(np.mean(u))
    cutoff = min(FLUTTER_CUTOFF_HZ + FLUTTER_CUTOFF_PER_KMH * mean_u, 0.4 / dt)
    # no resonance: flat to the cutoff, then f^-2 (velocity flat) to 3x the cutoff, then f^-4
    noise = rng.standard_normal((N_FLUTTER, n))
    for edge in (cutoff, min(FLUTTER_ROLLOFF * cutoff, 0.45 / dt)):
        b, a = signal.butter(1, edge, fs=1.0 / dt)
        noise = signal.lfilter(b, a, noise, axis=-1)
    noise /= np.maximum(noise.std(axis=-1, keepdims=True), 1e-9)
    onset = 1.0 - np.exp(-((u / 9.0) ** 3))
    amp = species.flutter_px_at_50 * (0.25 + 0.75 * density) * (u / U_REF_KMH) ** 0.8 * onset
    return noise * amp[None, :]


def simulate_motion(rng: np.random.Generator, wind_kmh: np.ndarray, dt: float, species: Species, *,
                    leaf_density: float, n_patches: int, vogel: float = -0.7) -> TreeMotion:
    """Crown, patch and leaf motion driven by a local wind record (km/h, step ``dt`` s)."""
    wind_kmh = np.asarray(wind_kmh, float)
    density = max(leaf_density, species.leaf_floor)
    # the crown also feels canopy-scale gusts the station-scale record smooths out
    mean_u = float(np.mean(wind_kmh))
    canopy = turbulence(rng, wind_kmh.size, dt, mean_kmh=max(mean_u, 1.0), sigma_kmh=CANOPY_TI * mean_u,
                        length_m=CANOPY_L_M)
    # each tree's own natural frequency, within ±20 % of its species'
    crown_dx = crown_response(wind_kmh + canopy, dt, species, leaf_density=density, vogel=vogel,
                              f_scale=float(rng.uniform(0.8, 1.2)))
    # a bent cantilever's tip also drops a little (second order in the deflection)
    crown_dy = 0.5 * crown_dx**2 / REF_CROWN_PX
    drag_area = 0.35 + 0.65 * density
    pdx, pdy = _patch_motion(rng, wind_kmh, dt, species, drag_area=drag_area, n_patches=max(n_patches, 1),
                             vogel=vogel)
    flutter = _flutter(rng, wind_kmh, dt, species, density=density)
    return TreeMotion(crown_dx, crown_dy, pdx, pdy, flutter)
