"""Procedural trees: species presets, their response to wind, and their sprites.

Dynamics (per tree, all in pixels of a reference crown 400 px tall, scaled to the
tree's own crown height in the image):

* the crown is a damped oscillator, natural frequency ``f_crown`` (0.2–0.7 Hz), damping
  ``ζ = ζ_structural + ζ_aero · U/50`` forced by a drag load ``q(U) = (U/50)^(2+V)``
  (Vogel reconfiguration exponent V ≈ −0.7) times the crown's drag area, which grows
  with leaf density (bare branches keep ~35 %);
* each main branch is an oscillator (0.8–3 Hz) forced by the same wind plus its own
  small-scale gusts, with a response growing as U² (small branches move from ~20 km/h);
* leaves flutter with an amplitude rising from ~5 km/h and a frequency rising with U.

Gains are set so the motion follows the Beaufort land descriptions: near-still below
5 km/h (< 1 px at 3 km/h), leaves and twigs in constant motion at 12–19, small branches
at 20–28, small trees swaying at 29–38, large branches at 39–49, whole trees above 50.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy import signal

__all__ = [
    "REF_CROWN_PX",
    "SPECIES",
    "Species",
    "TreeMotion",
    "TreeSprite",
    "crown_response",
    "drag_load",
    "make_sprite",
    "simulate_motion",
]

REF_CROWN_PX = 400.0
U_REF_KMH = 50.0


@dataclass(frozen=True)
class Species:
    """A species preset: shape, look and mechanics."""

    name: str
    crown_shape: str  # "ellipse" | "cone" | "narrow"
    crown_aspect: float  # crown width / crown height
    f_crown_hz: float  # crown natural frequency
    zeta_structural: float
    zeta_aero: float  # added damping at U = 50 km/h
    static_px_at_50: float  # static tip deflection at 50 km/h, full leaf, reference crown
    branch_f_hz: tuple[float, float]
    branch_gain_px_at_50: float
    flutter_px_at_50: float
    leaf_px: float  # leaf size for the reference crown
    leaves_full: int  # leaves in full leaf
    leaf_floor: float  # leaf density that never falls (evergreens)
    hue_range: tuple[int, int]  # OpenCV hue (0-180) of foliage
    trunk_frac: float  # trunk height below the crown / crown height


SPECIES: dict[str, Species] = {
    "broadleaf": Species("broadleaf", "ellipse", 0.95, 0.30, 0.03, 0.06, 22.0, (0.8, 2.0), 7.0, 2.6,
                         7.0, 2600, 0.0, (30, 50), 0.35),
    "conifer": Species("conifer", "cone", 0.55, 0.45, 0.025, 0.05, 14.0, (1.2, 2.6), 4.0, 1.6,
                       4.0, 3200, 0.9, (45, 75), 0.15),
    "slender": Species("slender", "narrow", 0.5, 0.60, 0.03, 0.05, 30.0, (1.5, 3.0), 6.0, 2.4,
                       5.0, 1400, 0.0, (28, 48), 0.45),
}


def drag_load(wind_kmh: np.ndarray, *, vogel: float = -0.7) -> np.ndarray:
    """Non-dimensional drag ``(U/50)^(2+V)`` (Vogel reconfiguration), 0 for U ≤ 0."""
    u = np.maximum(np.asarray(wind_kmh, float), 0.0) / U_REF_KMH
    return u ** (2.0 + vogel)


def _oscillator(x: np.ndarray, dt: float, f_hz: float, zeta: float) -> np.ndarray:
    """Response of ``ÿ + 2ζω ẏ + ω² y = ω² x`` (unit static gain), exact ZOH discretisation."""
    w = 2 * math.pi * f_hz
    b, a, _ = signal.cont2discrete(([w * w], [1.0, 2 * zeta * w, w * w]), dt, method="zoh")
    b = np.ravel(b)
    zi = signal.lfilter_zi(b, a) * x[0]
    y, _ = signal.lfilter(b, a, x, zi=zi)
    return y


@dataclass(frozen=True)
class TreeMotion:
    """A tree's motion over a record, reference-crown pixels, sampled at the frames.

    Attributes
    ----------
    crown_dx, crown_dy : ndarray, shape (n,)
        Crown-tip displacement (horizontal, downwind positive; vertical, down positive).
    branch_dx, branch_dy : ndarray, shape (k, n)
        Tip displacement of each main branch, relative to the crown.
    flutter_amp : ndarray, shape (n,)
        Leaf flutter amplitude.
    flutter_phase : ndarray, shape (n,)
        Flutter phase, radians.
    """

    crown_dx: np.ndarray
    crown_dy: np.ndarray
    branch_dx: np.ndarray
    branch_dy: np.ndarray
    flutter_amp: np.ndarray
    flutter_phase: np.ndarray


def crown_response(wind_kmh: np.ndarray, dt: float, species: Species, *, leaf_density: float,
                   vogel: float = -0.7) -> np.ndarray:
    """Crown-tip horizontal displacement (reference px) for a local wind record."""
    drag_area = 0.35 + 0.65 * leaf_density
    force = species.static_px_at_50 * drag_area * drag_load(wind_kmh, vogel=vogel)
    mean_u = float(np.mean(wind_kmh))
    zeta = species.zeta_structural + species.zeta_aero * mean_u / U_REF_KMH
    return _oscillator(force, dt, species.f_crown_hz, zeta)


def simulate_motion(rng: np.random.Generator, wind_kmh: np.ndarray, dt: float, species: Species, *,
                    leaf_density: float, n_branches: int, vogel: float = -0.7) -> TreeMotion:
    """Crown, branch and leaf motion driven by a local wind record (km/h, step ``dt`` s)."""
    n = wind_kmh.size
    crown_dx = crown_response(wind_kmh, dt, species, leaf_density=leaf_density, vogel=vogel)
    # a bent cantilever's tip also drops a little (second order in the deflection)
    crown_dy = 0.5 * crown_dx**2 / REF_CROWN_PX
    drag_area = 0.35 + 0.65 * leaf_density
    mean_u = float(np.mean(wind_kmh))
    bdx = np.empty((n_branches, n))
    bdy = np.empty((n_branches, n))
    lo, hi = species.branch_f_hz
    t = np.arange(n) * dt
    for k in range(n_branches):
        f = rng.uniform(lo, hi)
        # branches feel small eddies the crown averages out: a fast random modulation
        eddies = 1.0 + 0.35 * np.sin(2 * np.pi * rng.uniform(0.3, 1.2) * t + rng.uniform(0, 6.3)) \
            * np.sin(2 * np.pi * rng.uniform(0.05, 0.2) * t + rng.uniform(0, 6.3))
        u_branch = wind_kmh * eddies
        load = (np.maximum(u_branch, 0.0) / U_REF_KMH) ** 2 * drag_area
        zeta = 0.04 + 0.08 * mean_u / U_REF_KMH
        resp = _oscillator(species.branch_gain_px_at_50 * load, dt, f, zeta)
        angle = rng.uniform(-0.5, 0.5)
        bdx[k] = resp * math.cos(angle) - resp.mean() * 0.5
        bdy[k] = resp * math.sin(angle) * 0.6
    u = np.maximum(wind_kmh, 0.0)
    onset = 1.0 - np.exp(-((u / 9.0) ** 3))
    density = max(leaf_density, species.leaf_floor)
    flutter_amp = species.flutter_px_at_50 * (0.25 + 0.75 * density) * (u / U_REF_KMH) ** 0.8 * onset
    freq = np.minimum(1.5 + 0.12 * u, 0.4 / dt)
    phase = np.cumsum(2 * np.pi * freq * dt) + rng.uniform(0, 2 * np.pi)
    return TreeMotion(crown_dx, crown_dy, bdx, bdy, flutter_amp, phase)


@dataclass(frozen=True)
class TreeSprite:
    """A rendered tree at rest plus the fields that bend it.

    Attributes
    ----------
    rgba : ndarray, uint8, shape (h, w, 4)
        Premultiplied-free RGBA image, transparent around the tree (with a margin).
    base_xy : tuple of float
        Trunk base in sprite pixels.
    crown_xyxy : tuple of int
        Crown box (foliage and branches, without the trunk) at rest, sprite pixels.
    scale : float
        Crown height / reference crown height (converts reference px to sprite px).
    sway_shape : ndarray, float32, shape (h/q, w/q)
        Cantilever mode shape (0 at the trunk base, 1 at the crown top), coarse grid.
    branch_blobs : ndarray, float32, shape (k, h/q, w/q)
        Where each main branch's motion applies, coarse grid.
    flutter_fields : ndarray, float32, shape (4, h/q, w/q)
        Smooth unit-RMS random fields for leaf flutter (x cos, x sin, y cos, y sin).
    coarse : int
        Coarse-grid factor ``q``.
    """

    rgba: np.ndarray
    base_xy: tuple[float, float]
    crown_xyxy: tuple[int, int, int, int]
    scale: float
    sway_shape: np.ndarray
    branch_blobs: np.ndarray
    flutter_fields: np.ndarray
    coarse: int


def _in_crown(shape: str, dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """dx, dy in crown half-width / half-height units from the crown centre; inside mask."""
    if shape == "cone":
        # apex at dy = -1, base at dy = +1; half width grows linearly downwards
        half = (dy + 1.0) / 2.0
        return (np.abs(dx) <= half) & (dy >= -1.0) & (dy <= 1.0)
    return dx**2 + dy**2 <= 1.0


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


def _sprite_frame(species: Species, crown_px: float, coarse: int) -> _Frame:
    """Sprite size (a multiple of ``coarse``, with a margin for motion) and the tree's anchor points."""
    s = crown_px / REF_CROWN_PX
    crown_w = crown_px * species.crown_aspect
    trunk_h = crown_px * species.trunk_frac
    margin = int(math.ceil(60 * s)) + 8
    w = int(math.ceil(crown_w + 2 * margin))
    h = int(math.ceil(crown_px + trunk_h + 2 * margin))
    w += (-w) % coarse
    h += (-h) % coarse
    return _Frame(w, h, w / 2.0, float(h - margin), crown_w, crown_px, trunk_h)


class _Canvas:
    """An RGB image and its alpha, drawn together with anti-aliased sub-pixel strokes."""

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
        axes = (max(int(size * 16), 16), max(int(size * 0.55 * 16), 12))
        cv2.ellipse(self.img, centre, axes, float(angle), 0, 360, rgb, -1, cv2.LINE_AA, shift=4)
        cv2.ellipse(self.alpha, centre, axes, float(angle), 0, 360, 255, -1, cv2.LINE_AA, shift=4)


def _branch_end(fr: _Frame, shape: str, x0: float, y0: float, ang: float, length: float) -> tuple[float, float]:
    """End of a branch from (x0, y0) at ``ang`` from vertical, shortened to stay in the crown."""
    for _ in range(8):
        x1, y1 = x0 + math.sin(ang) * length, y0 - math.cos(ang) * length
        ux = np.array([(x1 - fr.cx) / (fr.crown_w / 2)])
        uy = np.array([(y1 - fr.crown_cy) / (fr.crown_h / 2)])
        if _in_crown(shape, ux * 1.1, uy * 1.05)[0]:
            break
        length *= 0.8
    return x1, y1


_Tip = tuple[float, float, int]  # x, y, main branch (−1: the leader)


def _draw_wood(rng: np.random.Generator, species: Species, fr: _Frame,
               canvas: _Canvas) -> tuple[list[tuple[float, float]], list[_Tip], float]:
    """Trunk, main branches, sub-branches and twigs; returns the main-branch ends, the tips
    where leaves grow, and the trunk width."""
    bark = np.array([rng.integers(70, 95), rng.integers(60, 80), rng.integers(50, 65)], float)
    shape, crown_h = species.crown_shape, fr.crown_h
    trunk_w = max(3.0, 0.07 * crown_h * (0.6 if shape != "ellipse" else 1.0))
    top = (fr.cx, fr.crown_cy if shape != "cone" else fr.crown_top + 0.1 * crown_h)
    canvas.line((fr.cx, fr.base_y), top, trunk_w, bark)
    n_main = int(rng.integers(4, 8))
    tips: list[_Tip] = []
    mains: list[tuple[float, float]] = []
    for k in range(n_main):
        frac = 0.25 + 0.6 * (k + rng.uniform(-0.3, 0.3)) / max(n_main - 1, 1)
        y0 = fr.base_y - fr.trunk_h - (1 - frac) * crown_h * (0.8 if shape == "cone" else 0.55)
        side = 1 if k % 2 == 0 else -1
        ang = math.radians(rng.uniform(*((65, 100) if shape == "cone" else (25, 65)))) * side
        length = crown_h * rng.uniform(0.25, 0.42) * (0.7 if shape == "narrow" else 1.0)
        x1, y1 = _branch_end(fr, shape, fr.cx, y0, ang, length * species.crown_aspect * 1.1)
        canvas.line((fr.cx, y0), (x1, y1), trunk_w * 0.45, bark * 1.05)
        mains.append((x1, y1))
        for _ in range(int(rng.integers(2, 4))):
            a2 = ang + math.radians(rng.uniform(-40, 40))
            l2 = length * rng.uniform(0.3, 0.6)
            x2, y2 = _branch_end(fr, shape, x1, y1, a2, l2)
            canvas.line((x1, y1), (x2, y2), trunk_w * 0.22, bark * 1.1)
            tips.append((x2, y2, k))
            for _ in range(int(rng.integers(2, 5))):  # twigs: the texture of a bare crown
                a3 = a2 + math.radians(rng.uniform(-50, 50))
                x3, y3 = _branch_end(fr, shape, x2, y2, a3, l2 * rng.uniform(0.35, 0.7))
                canvas.line((x2, y2), (x3, y3), max(trunk_w * 0.1, 1.0), bark * 1.15)
                tips.append((x3, y3, k))
        tips.append((x1, y1, k))
    tips.append((fr.cx, fr.crown_top + 0.08 * crown_h, -1))
    return mains, tips, trunk_w


def _draw_foliage(rng: np.random.Generator, species: Species, fr: _Frame, canvas: _Canvas, tips: list[_Tip],
                  leaf_density: float) -> None:
    """Small leaves clustered around the tips, inside the crown silhouette, drawn back to
    front; leaves lower in the crown are darker (self-shading)."""
    n_leaves = int(species.leaves_full * max(leaf_density, species.leaf_floor))
    if not n_leaves:
        return
    tip_arr = np.array([(x, y) for x, y, _ in tips])
    pts = tip_arr[rng.integers(0, len(tip_arr), n_leaves)] + rng.normal(0, 0.16 * fr.crown_h, (n_leaves, 2))
    inside = _in_crown(species.crown_shape, (pts[:, 0] - fr.cx) / (fr.crown_w / 2),
                       (pts[:, 1] - fr.crown_cy) / (fr.crown_h / 2))
    pts = pts[inside]
    pts = pts[np.argsort(pts[:, 1])]
    m = len(pts)
    hue = rng.integers(*species.hue_range, m)
    sat = rng.integers(120, 230, m)
    shade = np.clip((1.0 - (pts[:, 1] - fr.crown_top) / fr.crown_h * 0.45) * rng.uniform(0.55, 1.0, m), 0.25, 1)
    hsv = np.stack([hue, sat, (shade * 235).astype(int)], axis=1).astype(np.uint8)[None]
    rgb = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0]
    size = species.leaf_px * (fr.crown_h / REF_CROWN_PX) * rng.uniform(0.6, 1.3, m)
    angle = rng.uniform(0, 180, m)
    for (x, y), (r, g, b), sz, an in zip(pts, rgb, size, angle, strict=True):
        canvas.leaf(x, y, sz, an, (int(r), int(g), int(b)))


def _crown_box(fr: _Frame, alpha: np.ndarray) -> tuple[int, int, int, int]:
    """Box of everything drawn above the trunk (foliage and branches), sprite pixels."""
    ys, xs = np.nonzero(alpha[: int(fr.base_y - fr.trunk_h * 0.9)])
    if xs.size:
        return int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1
    return (int(fr.cx - fr.crown_w / 2), int(fr.crown_top), int(fr.cx + fr.crown_w / 2),
            int(fr.base_y - fr.trunk_h))


def _motion_fields(rng: np.random.Generator, species: Species, fr: _Frame, mains: list[tuple[float, float]],
                   tips: list[_Tip], coarse: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sway mode shape, one Gaussian blob per main branch, and four unit-RMS flutter fields,
    on the coarse grid."""
    hc, wc = fr.h // coarse, fr.w // coarse
    yy, xx = np.mgrid[0:hc, 0:wc].astype(np.float32) * coarse + coarse / 2
    height = np.clip((fr.base_y - yy) / (fr.crown_h + fr.trunk_h), 0.0, 1.2)
    sway_shape = (height**2).astype(np.float32)
    r = 0.22 * fr.crown_h
    blobs = []
    for k, (bx, by) in enumerate(mains):
        own = [(x, y) for x, y, kk in tips if kk == k]
        gx, gy = np.mean([p[0] for p in own] + [bx]), np.mean([p[1] for p in own] + [by])
        blobs.append(np.exp(-((xx - gx) ** 2 + (yy - gy) ** 2) / (2 * r * r)).astype(np.float32))
    branch_blobs = np.stack(blobs) if blobs else np.zeros((0, hc, wc), np.float32)
    sigma = max(species.leaf_px * (fr.crown_h / REF_CROWN_PX) * 1.4 / coarse, 0.8)
    fields = []
    for _ in range(4):
        f = cv2.GaussianBlur(rng.standard_normal((hc, wc)).astype(np.float32), (0, 0), sigma)
        fields.append(f / max(float(f.std()), 1e-6))
    return sway_shape, branch_blobs, np.stack(fields).astype(np.float32)


def make_sprite(rng: np.random.Generator, species: Species, *, crown_px: float, leaf_density: float,
                coarse: int = 4) -> TreeSprite:
    """Draw a tree (trunk, branches, textured foliage of many small leaves) as an RGBA sprite,
    with the fields that bend it."""
    fr = _sprite_frame(species, crown_px, coarse)
    canvas = _Canvas(fr.w, fr.h)
    mains, tips, _ = _draw_wood(rng, species, fr, canvas)
    _draw_foliage(rng, species, fr, canvas, tips, leaf_density)
    sway, blobs, flutter = _motion_fields(rng, species, fr, mains, tips, coarse)
    return TreeSprite(np.dstack([canvas.img, canvas.alpha]), (fr.cx, fr.base_y), _crown_box(fr, canvas.alpha),
                      crown_px / REF_CROWN_PX, sway, blobs, flutter, coarse)


def displacement(sprite: TreeSprite, motion: TreeMotion, i: int) -> tuple[np.ndarray, np.ndarray]:
    """Coarse displacement fields (sprite px) of frame ``i``: (dx, dy), each (h/q, w/q) float32."""
    s = sprite.scale
    dx = sprite.sway_shape * np.float32(motion.crown_dx[i] * s)
    dy = sprite.sway_shape * np.float32(motion.crown_dy[i] * s)
    if sprite.branch_blobs.shape[0]:
        k = min(sprite.branch_blobs.shape[0], motion.branch_dx.shape[0])
        bx = motion.branch_dx[:k, i].astype(np.float32) * np.float32(s)
        by = motion.branch_dy[:k, i].astype(np.float32) * np.float32(s)
        dx += np.tensordot(bx, sprite.branch_blobs[:k], axes=1)
        dy += np.tensordot(by, sprite.branch_blobs[:k], axes=1)
    a = motion.flutter_amp[i] * s
    if a > 1e-3:
        c, sn = math.cos(motion.flutter_phase[i]), math.sin(motion.flutter_phase[i])
        f = sprite.flutter_fields
        dx += np.float32(a * c) * f[0] + np.float32(a * sn) * f[1]
        dy += np.float32(a * c) * f[2] + np.float32(a * sn) * f[3]
    return dx, dy
