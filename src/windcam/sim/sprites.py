"""Tree sprites: an RGBA image of a tree at rest plus the fields that bend it.

Crowns are irregular (random low harmonics of the outline, lopsided, off-centre), filled
with leaves about 1 % of the crown height, clumped around the branch tips, lit from above
with shaded undersides and a dark interior; palms get fronds, conifers tiers of needles.
Small crowns are drawn supersampled and reduced (INTER_AREA), so their texture is the
average of real leaves, not aliased dots. Colours are drawn in HSV (OpenCV 0–255 scale)
within each species' daylight range, scaled by the session's :class:`~windcam.sim.look.Light`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from windcam.sim.look import LIGHTS, Light
from windcam.sim.trees import FLUTTER_COHERENT, MODE_EXPONENT, N_FLUTTER, REF_CROWN_PX, Species, TreeMotion

__all__ = ["TreeSprite", "bend_fields", "displacement", "farthest_points", "flutter_fields", "make_sprite",
           "patch_fields"]


@dataclass(frozen=True)
class TreeSprite:
    """A rendered tree at rest plus the fields that bend it.

    Attributes
    ----------
    rgba : ndarray, uint8, shape (h, w, 4)
        Straight (not premultiplied) RGBA, transparent around the tree (with a margin).
    base_xy : tuple of float
        Trunk base in sprite pixels.
    crown_xyxy : tuple of int
        Crown box (foliage and branches, without the trunk) at rest, sprite pixels.
    scale : float
        Crown height / reference crown height (converts reference px to sprite px).
    sway_shape : ndarray, float32, shape (h/q, w/q)
        Sway mode shape (0 at the trunk base, 1 at the crown top), coarse grid.
    tilt_shape : ndarray, float32, shape (h/q, w/q)
        Vertical displacement (down positive) per unit of crown-tip deflection: the bent
        stem's cross-sections rotate, so the crown rocks — cells right of the stem go down
        as the tree bends right (see :func:`bend_fields`), coarse grid.
    patch_fields : ndarray, float32, shape (k, h/q, w/q)
        Where each branch / leaf-cluster patch's motion applies (soft partition of the
        crown), coarse grid.
    flutter_fields : ndarray, float32, shape (N_FLUTTER, h/q, w/q)
        Smooth unit-RMS random fields of leaf size for flutter, coarse grid.
    coarse : int
        Coarse-grid factor ``q``.
    """

    rgba: np.ndarray
    base_xy: tuple[float, float]
    crown_xyxy: tuple[int, int, int, int]
    scale: float
    sway_shape: np.ndarray
    tilt_shape: np.ndarray
    patch_fields: np.ndarray
    flutter_fields: np.ndarray
    coarse: int


@dataclass(frozen=True)
class _Frame:
    """Where a sprite's parts sit (sprite pixels)."""

    w: int
    h: int
    cx: float
    base_y: float
    crown_w: float
    crown_h: float
    trunk_h: float

    @property
    def crown_top(self) -> float:
        return self.base_y - self.trunk_h - self.crown_h

    @property
    def crown_cy(self) -> float:
        return self.crown_top + self.crown_h / 2.0

    def scaled(self, k: float) -> _Frame:
        return _Frame(int(round(self.w * k)), int(round(self.h * k)), self.cx * k, self.base_y * k,
                      self.crown_w * k, self.crown_h * k, self.trunk_h * k)


def _sprite_frame(species: Species, crown_px: float, coarse: int) -> _Frame:
    """Sprite size (a multiple of ``coarse``, with a margin for motion) and the tree's anchor points."""
    s = crown_px / REF_CROWN_PX
    crown_w = crown_px * species.crown_aspect
    trunk_h = crown_px * species.trunk_frac
    margin = int(math.ceil(70 * s)) + 8
    w = int(math.ceil(crown_w * 1.25 + 2 * margin))
    h = int(math.ceil(crown_px * 1.1 + trunk_h + 2 * margin))
    w += (-w) % coarse
    h += (-h) % coarse
    return _Frame(w, h, w / 2.0, float(h - margin), crown_w, crown_px, trunk_h)


@dataclass(frozen=True)
class _Silhouette:
    """An irregular crown outline: the species' shape with random low harmonics, lopsided."""

    shape: str
    amp: np.ndarray  # harmonic amplitudes, orders 2..
    phase: np.ndarray
    skew: float  # right side scaled by 1 + skew, left by 1 - skew
    lift: float  # vertical offset of the widest part, half-heights

    @classmethod
    def draw(cls, rng: np.random.Generator, shape: str) -> _Silhouette:
        k = np.arange(2, 7)
        return cls(shape, rng.normal(0, 0.13, k.size) / np.sqrt(k - 1), rng.uniform(0, 2 * np.pi, k.size),
                   float(rng.uniform(-0.15, 0.15)), float(rng.uniform(-0.15, 0.15)))

    def inside(self, ux: np.ndarray, uy: np.ndarray) -> np.ndarray:
        """ux, uy in crown half-width / half-height units from the crown centre."""
        ux = ux / np.where(ux >= 0, 1.0 + self.skew, 1.0 - self.skew)
        k = np.arange(2, 2 + self.amp.size)
        if self.shape == "cone":
            # apex at uy = -1, base at +1; the half width grows downwards, ragged by tiers
            half = (uy + 1.0) / 2.0 * (1.0 + np.sum(self.amp[:, None] * np.cos(
                np.pi * k[:, None] * np.ravel(uy)[None, :] + self.phase[:, None]), axis=0).reshape(np.shape(uy)))
            return (np.abs(ux) <= half) & (uy >= -1.0) & (uy <= 1.0)
        theta = np.arctan2(uy - self.lift, ux)
        radius = 1.0 + np.sum(self.amp[:, None] * np.cos(k[:, None] * np.ravel(theta)[None, :] + self.phase[:, None]),
                              axis=0).reshape(np.shape(theta))
        return np.hypot(ux, uy - self.lift * (1 - uy**2)) <= radius


class _Canvas:
    """A premultiplied RGB image and its alpha, drawn with anti-aliased sub-pixel strokes."""

    def __init__(self, w: int, h: int) -> None:
        self.img = np.zeros((h, w, 3), np.uint8)
        self.alpha = np.zeros((h, w), np.uint8)

    def line(self, p0: tuple[float, float], p1: tuple[float, float], thick: float, colour: np.ndarray) -> None:
        a = (int(round(p0[0] * 16)), int(round(p0[1] * 16)))
        b = (int(round(p1[0] * 16)), int(round(p1[1] * 16)))
        t = max(int(round(thick)), 1)
        cv2.line(self.img, a, b, tuple(int(c) for c in colour), t, cv2.LINE_AA, shift=4)
        cv2.line(self.alpha, a, b, 255, t, cv2.LINE_AA, shift=4)

    def leaf(self, x: float, y: float, size: float, angle: float, rgb: tuple[int, int, int]) -> None:
        centre = (int(round(x * 16)), int(round(y * 16)))
        axes = (max(int(size * 8), 12), max(int(size * 0.55 * 8), 8))
        cv2.ellipse(self.img, centre, axes, float(angle), 0, 360, rgb, -1, cv2.LINE_AA, shift=4)
        cv2.ellipse(self.alpha, centre, axes, float(angle), 0, 360, 255, -1, cv2.LINE_AA, shift=4)

    def rgba(self, size: tuple[int, int]) -> np.ndarray:
        """Reduced to ``size`` (w, h) with INTER_AREA, un-premultiplied."""
        img: np.ndarray = self.img
        alpha: np.ndarray = self.alpha
        if (img.shape[1], img.shape[0]) != size:
            img = cv2.resize(img, size, interpolation=cv2.INTER_AREA)
            alpha = cv2.resize(alpha, size, interpolation=cv2.INTER_AREA)
        a = np.maximum(alpha.astype(np.float32), 1.0)[..., None] / 255.0
        rgb = np.clip(img.astype(np.float32) / a, 0, 255).astype(np.uint8)
        return np.dstack([rgb, alpha])


def _colours(rng: np.random.Generator, species: Species, light: Light, shade: np.ndarray) -> np.ndarray:
    """(m, 3) RGB foliage colours for shading factors ``shade`` in [0, 1] (1 = fully lit)."""
    m = shade.size
    if m == 0:
        return np.zeros((0, 3), np.uint8)
    hue = rng.integers(*species.hue_range, m)
    sat = rng.uniform(*species.sat_range, m) * light.sat_scale * (0.8 + 0.3 * shade)
    val = 255.0 * light.value_scale * np.clip(0.1 + 0.72 * shade, 0.05, 1.0)
    hsv = np.stack([hue, np.clip(sat, 0, 255), np.clip(val, 0, 255)], axis=1).astype(np.uint8)[None]
    rgb = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0].astype(np.float32) * np.array(light.tint_rgb, np.float32)
    return np.clip(rgb, 0, 255).astype(np.uint8)


def _bark(rng: np.random.Generator, light: Light) -> np.ndarray:
    base = np.array([rng.integers(60, 95), rng.integers(52, 80), rng.integers(45, 65)], float)
    return np.clip(base * light.value_scale * np.array(light.tint_rgb), 0, 255)


def _branch_end(fr: _Frame, sil: _Silhouette, x0: float, y0: float, ang: float,
                length: float) -> tuple[float, float]:
    """End of a branch from (x0, y0) at ``ang`` from vertical, shortened to stay in the crown."""
    for _ in range(8):
        x1, y1 = x0 + math.sin(ang) * length, y0 - math.cos(ang) * length
        ux = np.array([(x1 - fr.cx) / (fr.crown_w / 2)])
        uy = np.array([(y1 - fr.crown_cy) / (fr.crown_h / 2)])
        if sil.inside(ux * 1.05, uy * 1.02)[0]:
            break
        length *= 0.8
    return x1, y1


_Tip = tuple[float, float, int]  # x, y, main branch (−1: the leader)


def _draw_wood(rng: np.random.Generator, species: Species, fr: _Frame, sil: _Silhouette, canvas: _Canvas,
               bark: np.ndarray) -> list[_Tip]:
    """Trunk, main branches, sub-branches and twigs; returns the tips where leaves grow."""
    shape, crown_h = species.crown_shape, fr.crown_h
    cone = shape == "cone"
    trunk_w = max(2.0, 0.07 * crown_h * (1.0 if shape == "ellipse" else 0.6))
    top = (fr.cx, fr.crown_cy if not cone else fr.crown_top + 0.06 * crown_h)
    canvas.line((fr.cx, fr.base_y), top, trunk_w, bark)
    n_main = int(rng.integers(species.n_main[0], species.n_main[1] + 1))
    tips: list[_Tip] = []
    for k in range(n_main):
        frac = 0.2 + 0.7 * (k + rng.uniform(-0.4, 0.4)) / max(n_main - 1, 1)
        y0 = fr.base_y - fr.trunk_h - (1 - frac) * crown_h * (0.9 if cone else 0.55)
        side = 1 if k % 2 == 0 else -1
        ang = math.radians(rng.uniform(*((70, 105) if cone else (20, 70)))) * side
        length = crown_h * rng.uniform(0.25, 0.45) * (0.7 if shape == "narrow" else 1.0)
        x1, y1 = _branch_end(fr, sil, fr.cx, y0, ang, length * species.crown_aspect * 1.2)
        canvas.line((fr.cx, y0), (x1, y1), trunk_w * 0.45, bark * 1.05)
        tips.append((x1, y1, k))
        for _ in range(int(rng.integers(2, 4))):
            a2 = ang + math.radians(rng.uniform(-45, 45))
            l2 = length * rng.uniform(0.3, 0.6)
            t = rng.uniform(0.4, 1.0)
            xs, ys = fr.cx + (x1 - fr.cx) * t, y0 + (y1 - y0) * t
            x2, y2 = _branch_end(fr, sil, xs, ys, a2, l2)
            canvas.line((xs, ys), (x2, y2), trunk_w * 0.22, bark * 1.1)
            tips.append((x2, y2, k))
            for _ in range(int(rng.integers(1, 4))):  # twigs: the texture of a bare crown
                a3 = a2 + math.radians(rng.uniform(-50, 50))
                x3, y3 = _branch_end(fr, sil, x2, y2, a3, l2 * rng.uniform(0.35, 0.7))
                canvas.line((x2, y2), (x3, y3), max(trunk_w * 0.1, 1.0), bark * 1.15)
                tips.append((x3, y3, k))
    tips.append((fr.cx, fr.crown_top + 0.08 * crown_h, -1))
    return tips


def _draw_foliage(rng: np.random.Generator, species: Species, fr: _Frame, sil: _Silhouette, canvas: _Canvas,
                  tips: list[_Tip], leaf_density: float, light: Light) -> None:
    """Leaves (~1 % of the crown height) clumped around the tips inside the outline: a dark
    interior first, then leaves from shaded to lit, lit from above, undersides shaded."""
    density = max(leaf_density, species.leaf_floor)
    leaf = species.leaf_frac * fr.crown_h
    crown_area = math.pi / 4 * fr.crown_w * fr.crown_h * (0.5 if species.crown_shape == "cone" else 1.0)
    n_leaves = int(species.cover * density * crown_area / (0.43 * leaf * leaf))
    if n_leaves < 1:
        return
    tip_arr = np.array([(x, y) for x, y, _ in tips])
    spread = 0.06 * fr.crown_h
    # the shadowed interior: dark clumps behind the leaves (dense crowns look dark inside)
    n_core = int(len(tip_arr) * density)
    if n_core:
        core = tip_arr[rng.integers(0, len(tip_arr), n_core)] + rng.normal(0, 0.5 * spread, (n_core, 2))
        core = core[sil.inside((core[:, 0] - fr.cx) / (0.75 * fr.crown_w / 2),
                               (core[:, 1] - fr.crown_cy) / (0.75 * fr.crown_h / 2))]
        dark = _colours(rng, species, light, rng.uniform(0.0, 0.15, len(core)))
        for (x, y), c in zip(core, dark, strict=True):
            canvas.leaf(x, y, spread * rng.uniform(1.0, 1.6), rng.uniform(0, 180), (int(c[0]), int(c[1]), int(c[2])))
    centre = rng.integers(0, len(tip_arr), n_leaves)
    offset = rng.normal(0, spread, (n_leaves, 2))
    pts = tip_arr[centre] + offset
    inside = sil.inside((pts[:, 0] - fr.cx) / (fr.crown_w / 2), (pts[:, 1] - fr.crown_cy) / (fr.crown_h / 2))
    pts, offset = pts[inside], offset[inside]
    # lit from above: the upper side of each clump and the top of the crown are bright
    height = 1.0 - (pts[:, 1] - fr.crown_top) / fr.crown_h
    clump = np.clip(0.5 - offset[:, 1] / (2.2 * spread), 0, 1)
    lit = np.clip((0.45 * height + 0.55 * clump) * rng.uniform(0.6, 1.25, len(pts)), 0, 1)
    shade = 1.0 - light.contrast * (1.0 - lit)
    order = np.argsort(shade)
    pts, shade = pts[order], shade[order]
    rgb = _colours(rng, species, light, shade)
    size = leaf * rng.uniform(0.7, 1.3, len(pts))
    angle = rng.uniform(0, 180, len(pts))
    for (x, y), c, sz, an in zip(pts, rgb, size, angle, strict=True):
        canvas.leaf(x, y, sz, an, (int(c[0]), int(c[1]), int(c[2])))


def _draw_palm(rng: np.random.Generator, species: Species, fr: _Frame, canvas: _Canvas, bark: np.ndarray,
               light: Light) -> list[_Tip]:
    """A slightly bowed trunk and a head of arching fronds with drooping leaflets; returns
    the frond middles as tips (one patch per frond)."""
    h = fr.crown_h
    bow = rng.uniform(-0.15, 0.15) * fr.trunk_h
    top = (fr.cx + bow, fr.crown_cy - 0.1 * h)
    n_seg = 8
    pts = [(fr.cx + bow * math.sin(math.pi / 2 * i / n_seg), fr.base_y - (fr.base_y - top[1]) * i / n_seg)
           for i in range(n_seg + 1)]
    trunk_w = max(2.0, 0.05 * h)
    for a, b in zip(pts, pts[1:], strict=False):
        canvas.line(a, b, trunk_w, bark)
    n_fronds = int(rng.integers(species.n_main[0], species.n_main[1] + 1))
    tips: list[_Tip] = []
    reach = 0.5 * fr.crown_w
    for k in range(n_fronds):
        side = 1 if k % 2 == 0 else -1
        elev = math.radians(rng.uniform(-35, 75))  # initial angle above horizontal
        droop = math.radians(rng.uniform(60, 140))  # how much it turns down along its length
        length = reach * rng.uniform(0.55, 1.0)  # foreshortened when pointing at the camera
        x, y = top
        spine = [(x, y)]
        for s in np.linspace(0, 1, 14)[1:]:
            a = elev - droop * s * s
            x += side * math.cos(a) * length / 13
            y -= math.sin(a) * length / 13
            spine.append((x, y))
        shade_f = float(np.clip(0.55 + 0.5 * math.sin(elev) + rng.uniform(-0.2, 0.2), 0.1, 1.0))
        col = _colours(rng, species, light, np.array([1.0 - light.contrast * (1.0 - shade_f)]))[0]
        for (x0, y0), (x1, y1) in zip(spine, spine[1:], strict=False):
            canvas.line((x0, y0), (x1, y1), max(0.012 * h, 1.0), col * 0.8)
        leaflet = 0.13 * h * rng.uniform(0.8, 1.1)
        lcols = _colours(rng, species, light, np.clip(shade_f * rng.uniform(0.6, 1.1, 2 * len(spine)), 0, 1))
        for j, ((x0, y0), (x1, y1)) in enumerate(zip(spine, spine[1:], strict=False)):
            d = math.atan2(y1 - y0, x1 - x0)
            taper = (1.0 - j / len(spine)) ** 0.5
            for sgn in (1, -1):
                ang = d + sgn * math.radians(rng.uniform(55, 75)) + math.radians(25) * (1 if math.cos(d) > 0 else -1)
                ll = leaflet * taper
                ex, ey = x0 + math.cos(ang) * ll, y0 + math.sin(ang) * ll + 0.3 * ll
                canvas.line((x0, y0), (ex, ey), max(0.008 * h, 1.0), lcols[2 * j + (sgn > 0)])
        mid = spine[len(spine) // 2]
        tips.append((mid[0], mid[1], k))
    return tips


def _crown_box(fr: _Frame, alpha: np.ndarray, species: Species) -> tuple[int, int, int, int]:
    """Box of everything drawn above the trunk (foliage and branches), sprite pixels."""
    cut = int(fr.base_y - fr.trunk_h * (0.9 if species.crown_shape != "palm" else 1.0) + 0.1 * fr.crown_h)
    ys, xs = np.nonzero(alpha[: max(cut, 1)] > 24)
    if xs.size:
        return int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1
    return (int(fr.cx - fr.crown_w / 2), int(fr.crown_top), int(fr.cx + fr.crown_w / 2),
            int(fr.base_y - fr.trunk_h))


def patch_fields(centres: np.ndarray, shape: tuple[int, int], coarse: int, sigma_px: float,
                 support: np.ndarray) -> np.ndarray:
    """A soft partition of the crown into patches: at each coarse cell, the Gaussian weights
    of the patch ``centres`` (px, (k, 2)) normalised to sum to ``support`` (0–1, the crown's
    extent on the coarse grid). Returns (k, h/q, w/q) float32."""
    hc, wc = shape
    yy, xx = np.mgrid[0:hc, 0:wc].astype(np.float32) * coarse + coarse / 2
    d2 = (xx[None] - centres[:, 0, None, None]) ** 2 + (yy[None] - centres[:, 1, None, None]) ** 2
    logits = -d2 / (2 * sigma_px**2)
    logits -= logits.max(axis=0, keepdims=True)
    w = np.exp(logits)
    w /= w.sum(axis=0, keepdims=True)
    return (w * support[None]).astype(np.float32)


def bend_fields(height: np.ndarray, x_px: np.ndarray, tree_h_px: float) -> tuple[np.ndarray, np.ndarray]:
    """Sway mode shape and crown tilt on a coarse grid.

    Parameters
    ----------
    height : ndarray, shape (hc, 1)
        Height above the trunk base ÷ the tree's height (0 at the base, 1 at the top).
    x_px : ndarray, shape (1, wc)
        Horizontal offset from the stem axis, px (right positive).
    tree_h_px : float
        The tree's height, px (the ``height`` unit).

    Returns
    -------
    sway, tilt : ndarray, float32, shape (hc, wc)
        ``height^p`` (p = ``MODE_EXPONENT``), the horizontal displacement per unit tip
        deflection; and ``x · dφ/dz = x · p · height^(p-1) / tree_h_px``, the vertical
        displacement (down positive) of plane sections rotating with the bent stem.
    """
    h = np.clip(height, 0.0, 1.2)
    p = MODE_EXPONENT
    shape = np.broadcast_shapes(h.shape, x_px.shape)
    sway = np.broadcast_to(h**p, shape).astype(np.float32)
    tilt = (x_px * p * h ** (p - 1) / max(tree_h_px, 1.0)).astype(np.float32)
    return sway, np.broadcast_to(tilt, shape).astype(np.float32)


def farthest_points(points: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    """``k`` well-spread points of ``points`` (farthest-point sampling)."""
    chosen = [int(rng.integers(0, len(points)))]
    d = np.hypot(*(points - points[chosen[0]]).T)
    for _ in range(1, min(k, len(points))):
        chosen.append(int(np.argmax(d)))
        d = np.minimum(d, np.hypot(*(points - points[chosen[-1]]).T))
    return points[chosen]


def _fields(rng: np.random.Generator, species: Species, fr: _Frame, alpha: np.ndarray, tips: list[_Tip],
            coarse: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Sway mode shape, tilt, patch partition and flutter fields on the coarse grid."""
    hc, wc = fr.h // coarse, fr.w // coarse
    yy = (np.arange(hc, dtype=np.float32) * coarse + coarse / 2)[:, None]
    xx = (np.arange(wc, dtype=np.float32) * coarse + coarse / 2)[None, :]
    tree_h = fr.crown_h + fr.trunk_h
    sway, tilt = bend_fields((fr.base_y - yy) / tree_h, xx - fr.cx, tree_h)
    crown_bottom = fr.base_y - fr.trunk_h
    support = np.broadcast_to(np.clip((crown_bottom + 0.05 * fr.crown_h - yy) / (0.2 * fr.crown_h), 0, 1),
                              (hc, wc)).astype(np.float32)
    tip_arr = np.array([(x, y) for x, y, _ in tips], float)
    if species.crown_shape == "palm":
        centres = tip_arr
    else:
        area = math.pi / 4 * fr.crown_w * fr.crown_h
        k = int(np.clip(round(area / (math.pi * (species.patch_frac * fr.crown_h / 2) ** 2)), 4, 14))
        centres = farthest_points(tip_arr, k, rng)
    patches = patch_fields(centres, (hc, wc), coarse, 0.3 * species.patch_frac * fr.crown_h, support)
    flutter = flutter_fields(rng, support, max(species.leaf_frac * fr.crown_h * 1.5 / coarse, 0.8))
    return sway, tilt, patches, flutter


def flutter_fields(rng: np.random.Generator, support: np.ndarray, sigma: float) -> np.ndarray:
    """``N_FLUTTER`` flutter fields, shape (N_FLUTTER, h/q, w/q) float32: a smooth unit-RMS
    random field (Gaussian blur ``sigma`` coarse cells) plus ``FLUTTER_COHERENT`` (the part
    of the flutter the whole crown shares), times ``support``."""
    out = []
    for _ in range(N_FLUTTER):
        f = cv2.GaussianBlur(rng.standard_normal(support.shape).astype(np.float32), (0, 0), sigma)
        out.append((f / max(float(f.std()), 1e-6) + FLUTTER_COHERENT) * support)
    return np.stack(out).astype(np.float32)


def make_sprite(rng: np.random.Generator, species: Species, *, crown_px: float, leaf_density: float,
                light: Light | None = None, coarse: int = 4) -> TreeSprite:
    """Draw a tree (trunk, branches, foliage or fronds) as an RGBA sprite with the fields
    that bend it; crowns under 160 px are drawn supersampled and reduced."""
    light = light or LIGHTS["sunny"]
    fr = _sprite_frame(species, crown_px, coarse)
    ss = float(np.clip(160.0 / crown_px, 1.0, 4.0))
    dfr = fr.scaled(ss)
    canvas = _Canvas(dfr.w, dfr.h)
    sil = _Silhouette.draw(rng, species.crown_shape)
    bark = _bark(rng, light)
    if species.crown_shape == "palm":
        tips = _draw_palm(rng, species, dfr, canvas, bark, light)
    else:
        tips = _draw_wood(rng, species, dfr, sil, canvas, bark)
        _draw_foliage(rng, species, dfr, sil, canvas, tips, leaf_density, light)
    rgba = canvas.rgba((fr.w, fr.h))
    tips = [(x / ss, y / ss, k) for x, y, k in tips]
    sway, tilt, patches, flutter = _fields(rng, species, fr, rgba[..., 3], tips, coarse)
    return TreeSprite(rgba, (fr.cx, fr.base_y), _crown_box(fr, rgba[..., 3], species), crown_px / REF_CROWN_PX,
                      sway, tilt, patches, flutter, coarse)


def displacement(sprite: TreeSprite, motion: TreeMotion, i: int) -> tuple[np.ndarray, np.ndarray]:
    """Coarse displacement fields (sprite px) of frame ``i``: (dx, dy), each (h/q, w/q) float32."""
    s = np.float32(sprite.scale)
    dx = sprite.sway_shape * np.float32(motion.crown_dx[i] * s)
    dy = sprite.sway_shape * np.float32(motion.crown_dy[i] * s) + sprite.tilt_shape * np.float32(motion.crown_dx[i] * s)
    k = min(sprite.patch_fields.shape[0], motion.patch_dx.shape[0])
    if k:
        dx += np.tensordot(motion.patch_dx[:k, i].astype(np.float32) * s, sprite.patch_fields[:k], axes=1)
        dy += np.tensordot(motion.patch_dy[:k, i].astype(np.float32) * s, sprite.patch_fields[:k], axes=1)
    c = motion.flutter[:, i].astype(np.float32) * s
    if float(np.abs(c).max(initial=0.0)) > 1e-3:
        f = sprite.flutter_fields
        dx += c[0] * f[0] + c[1] * f[1]
        dy += c[2] * f[2] + c[3] * f[3]
    return dx, dy
