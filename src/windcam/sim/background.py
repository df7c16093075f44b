"""The world behind the trees: a sky matching the light with drifting clouds, a distant
tree line, and ground — lawn, or grass and crops that wave in the same wind as the trees.

Each layer is a periodic strip (two frame widths) shifted by its own offset each frame
(parallax, cloud drift) with sub-pixel precision; waving ground is remapped by a gust
pattern that travels downwind (see :func:`ground_wave`).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from windcam.sim.look import Light

__all__ = ["GRAIN_GREY", "Background", "ground_wave"]

#: Static fine texture of sky and tree line, grey levels (1σ).
GRAIN_GREY = 5.0

#: Sky colours (top, horizon, clouds), RGB, per light.
_SKIES: dict[str, tuple[tuple[int, int, int], tuple[int, int, int], tuple[int, int, int]]] = {
    "sunny": ((70, 120, 200), (175, 200, 230), (240, 242, 245)),
    "overcast": ((168, 172, 180), (204, 206, 211), (150, 154, 162)),
    "dusk": ((58, 66, 104), (228, 152, 104), (120, 100, 110)),
}
#: Ground base colours (RGB) and texture: (blade blur x, blade blur y, patch scale).
_GROUNDS: dict[str, tuple[tuple[int, int, int], tuple[float, float, float]]] = {
    "lawn": ((85, 120, 55), (1.2, 1.2, 25.0)),
    "grass": ((96, 122, 58), (0.8, 5.0, 18.0)),
    "crops": ((168, 150, 82), (1.0, 7.0, 40.0)),
}


def _blur_wrap(z: np.ndarray, sx: float, sy: float) -> np.ndarray:
    """Gaussian blur that wraps around horizontally (three copies side by side, the middle
    kept), so a strip still tiles."""
    w = z.shape[1]
    return cv2.GaussianBlur(np.hstack([z, z, z]), (0, 0), sigmaX=float(sx), sigmaY=float(sy),
                            borderType=cv2.BORDER_REFLECT)[:, w: 2 * w]


def _noise(rng: np.random.Generator, shape: tuple[int, int], scale: float | tuple[float, float]) -> np.ndarray:
    """Smooth noise in [0, 1] that tiles horizontally (blurred with wrap-around)."""
    sx, sy = (scale, scale) if isinstance(scale, (int, float)) else scale
    z = _blur_wrap(rng.standard_normal(shape).astype(np.float32), sx, sy)
    z -= z.min()
    return z / max(float(z.max()), 1e-6)


def _grain(rng: np.random.Generator, shape: tuple[int, int], sigma_grey: float) -> np.ndarray:
    """Static fine texture (unit-pixel scale, ``sigma_grey`` std, tiling horizontally),
    (h, w, 1): what a real sky or wall always has and a codec keeps, so flat areas do not
    decode as blocks."""
    z = _blur_wrap(rng.standard_normal(shape).astype(np.float32), 0.8, 0.8)
    return (z / max(float(z.std()), 1e-6) * sigma_grey)[..., None]


def _lit(rgb: np.ndarray, light: Light) -> np.ndarray:
    return np.clip(rgb * light.value_scale * np.array(light.tint_rgb, np.float32), 0, 255)


def ground_wave(rng: np.random.Generator, period: int) -> np.ndarray:
    """A smooth periodic gust pattern along the ground (unit RMS), one value per strip column."""
    z = rng.standard_normal(period).astype(np.float32)[None, :]
    big = _blur_wrap(z, period / 40, 0.1)[0]
    small = _blur_wrap(z, period / 300, 0.1)[0]
    line = big / max(float(big.std()), 1e-6) + 0.4 * small / max(float(small.std()), 1e-6)
    return (line / line.std()).astype(np.float32)


class Background:
    """Sky, tree line and ground as periodic strips, drawn into frames of ``width`` × ``height``."""

    def __init__(self, rng: np.random.Generator, width: int, height: int, horizon_y: float, *,
                 light: Light | None = None, ground: str = "lawn") -> None:
        from windcam.sim.look import LIGHTS

        light = light or LIGHTS["sunny"]
        self.width, self.height = width, height
        self.period = period = 2 * width
        hy = int(np.clip(horizon_y, 0.2 * height, 0.85 * height))
        hills_top = max(hy - int(0.08 * height), 1)
        self.rows = (hills_top, hy)
        top, low, cloud = (np.array(c, np.float32) for c in _SKIES[light.kind])
        y = np.linspace(0, 1, hills_top, dtype=np.float32)[:, None, None]
        sky = top * (1 - y) + low * y
        clouds = _noise(rng, (hills_top, period), scale=max(height / 12, 4))
        cover = 0.2 if light.kind == "sunny" else 0.0
        clouds = np.clip((clouds - cover) * 1.6, 0, 1)[..., None]
        depth = 0.8 if light.kind == "sunny" else 0.35
        sky = sky * (1 - depth * clouds) + cloud * depth * clouds
        sky = _lit(sky, light) + _grain(rng, (hills_top, period), GRAIN_GREY)
        self.sky = np.ascontiguousarray(np.clip(sky, 0, 255).astype(np.uint8))
        # tree line: a dark bumpy silhouette over a hazy band
        band_h = hy - hills_top
        xs = np.arange(period)
        ridge = (0.45 + 0.25 * np.sin(2 * np.pi * xs / period * 7 + rng.uniform(0, 6))
                 + 0.2 * _noise(rng, (1, period), scale=12)[0]) * band_h
        rows = np.arange(band_h)[:, None]
        mask = (rows >= band_h - ridge[None, :]).astype(np.float32)[..., None]
        haze = low * 0.75 + np.array([30, 40, 50], np.float32) * 0.25
        treeline = np.array([55, 80, 55], np.float32) * (0.8 + 0.4 * _noise(rng, (band_h, period), 3)[..., None])
        sky_band = np.broadcast_to(low, (band_h, period, 3))
        hills = sky_band * (1 - mask) + _lit(treeline * 0.6 + haze * 0.4, light) * mask * (1 / light.value_scale)
        hills += _grain(rng, (band_h, period), GRAIN_GREY)
        self.hills = np.ascontiguousarray(np.clip(hills, 0, 255).astype(np.uint8))
        g_h = height - hy
        base, (bx, by, patch) = _GROUNDS[ground]
        blades = _noise(rng, (g_h, period), scale=(bx, by))[..., None]
        patches = _noise(rng, (g_h, period), scale=patch)[..., None]
        colour = np.array(base, np.float32) * (0.75 + 0.35 * patches) * (0.7 + 0.6 * blades)
        ground_rgb = _lit(colour, light) + _grain(rng, (g_h, period), GRAIN_GREY)
        self.ground = np.ascontiguousarray(np.clip(ground_rgb, 0, 255).astype(np.uint8))
        # where the ground waves: nearer rows more (perspective), none at the horizon
        r = (np.arange(g_h, dtype=np.float32) + 0.5) / max(g_h, 1)
        self.wave_profile = r**1.5
        self._tmp = np.empty((max(hills_top, g_h, band_h), width, 3), np.uint8)
        self._gx = np.arange(width, dtype=np.float32)[None, :]
        self._gy = np.arange(g_h, dtype=np.float32)[:, None]

    def _copy(self, dst: np.ndarray, strip: np.ndarray, offset: float) -> None:
        """``dst`` = ``strip`` shifted left by ``offset`` px (sub-pixel, wrapping)."""
        base = math.floor(offset)
        frac = offset - base
        _copy_int(dst, strip, base)
        if frac > 1e-3:
            tmp = self._tmp[: dst.shape[0], : dst.shape[1]]
            _copy_int(tmp, strip, base + 1)
            cv2.addWeighted(dst, 1.0 - frac, tmp, frac, 0.0, dst=dst)

    def fill(self, out: np.ndarray, *, sky_px: float, hills_px: float, ground_px: float,
             wave_px: np.ndarray | None = None) -> None:
        """Write the background into ``out`` (h, w, 3), each layer shifted left by its offset;
        ``wave_px`` (w,) displaces the ground nearest the camera (px, decaying to the horizon)."""
        a, b = self.rows
        self._copy(out[:a], self.sky, sky_px)
        self._copy(out[a:b], self.hills, hills_px)
        ground = out[b:]
        if wave_px is None or float(np.abs(wave_px).max(initial=0.0)) < 0.05:
            self._copy(ground, self.ground, ground_px)
            return
        # rows whose displacement stays under 0.05 px are copied; the rest remapped
        peak = float(np.abs(wave_px).max())
        r0 = int(np.searchsorted(self.wave_profile, 0.05 / peak))
        if r0 >= ground.shape[0]:
            self._copy(ground, self.ground, ground_px)
            return
        if r0:
            self._copy(ground[:r0], self.ground[:r0], ground_px)
        mx = (self._gx + np.float32(ground_px % self.period)) + self.wave_profile[r0:, None] * wave_px[None, :]
        my = np.broadcast_to(self._gy[r0:], mx.shape)
        cv2.remap(self.ground, mx, np.ascontiguousarray(my + np.float32(0)), cv2.INTER_LINEAR,
                  dst=ground[r0:], borderMode=cv2.BORDER_WRAP)


def _copy_int(dst: np.ndarray, strip: np.ndarray, offset: int) -> None:
    p = strip.shape[1]
    w = dst.shape[1]
    o = offset % p
    first = min(w, p - o)
    dst[:, :first] = strip[: dst.shape[0], o: o + first]
    if first < w:
        dst[:, first:] = strip[: dst.shape[0], : w - first]
