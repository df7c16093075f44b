"""Compose frames: background with clouds and parallax, bending trees, occluders, defocus,
lighting drift and sensor noise, seen through a pinhole camera that may move.

The camera looks along +z (sideways out of a vehicle that drives along +x). A tree at
world ``(x, z)`` seen from camera position ``(cx, cz)`` with heading ``ψ`` has camera
coordinates ``lateral = dx cos ψ − dz sin ψ`` and ``forward = dx sin ψ + dz cos ψ``;
its image column is ``W/2 + f · lateral / forward`` and its scale ``f / forward``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import cv2
import numpy as np
import pandas as pd

from windcam.sim.trees import TreeMotion, TreeSprite, displacement

__all__ = [
    "Background",
    "CameraPath",
    "Defocus",
    "Occluder",
    "Projection",
    "Scene",
    "SceneTree",
    "make_occluder_sprite",
    "project",
    "render",
    "truth_table",
]


@dataclass(frozen=True)
class CameraPath:
    """Camera pose per frame: position (m) along the road ``x`` and across it ``z``, heading (rad)."""

    x_m: np.ndarray
    z_m: np.ndarray
    heading_rad: np.ndarray
    focal_px: float
    horizon_y: float
    height_m: float = 1.6


@dataclass
class SceneTree:
    """One tree: where it stands, how it looks at its reference depth, how it moves."""

    tree_id: int
    species: str
    x_m: float
    depth_m: float
    sprite: TreeSprite
    motion: TreeMotion
    wind_kmh: np.ndarray  # local wind at each frame
    leaf_density: float
    ref_forward_m: float  # forward distance at which the sprite was drawn


@dataclass(frozen=True)
class Occluder:
    """A passer-by crossing the view: frames [start, end), left edge moving at ``speed`` px/frame."""

    start: int
    end: int
    x0_px: float
    speed_px: float
    sprite: np.ndarray  # RGBA
    top_px: int


@dataclass(frozen=True)
class Defocus:
    """A focus failure: frames [start, end) blurred with a Gaussian of ``sigma_px``."""

    start: int
    end: int
    sigma_px: float


@dataclass
class Scene:
    """Everything needed to render one video."""

    width: int
    height: int
    fps: float
    n_frames: int
    camera: CameraPath
    trees: list[SceneTree]
    background: Background
    gain: np.ndarray  # lighting gain per frame
    occluders: list[Occluder] = field(default_factory=list)
    defocus: list[Defocus] = field(default_factory=list)
    noise: np.ndarray | None = None  # (k, h, w, 3) int8 bank of sensor noise
    t0_utc: pd.Timestamp | None = None


@dataclass(frozen=True)
class Projection:
    """Per tree and frame: sprite placement and crown boxes (rest pose), image pixels."""

    u_px: np.ndarray  # (n_trees, n) trunk-base column
    base_y: np.ndarray  # (n_trees, n) trunk-base row
    scale: np.ndarray  # (n_trees, n) image scale relative to the sprite
    forward_m: np.ndarray  # (n_trees, n)
    visible: np.ndarray  # (n_trees, n) bool: any part of the sprite in the frame


class Background:
    """Sky with drifting clouds, a distant tree line and ground, as periodic strips."""

    def __init__(self, rng: np.random.Generator, width: int, height: int, horizon_y: float) -> None:
        self.width, self.height = width, height
        period = 2 * width
        self.period = period
        hy = int(np.clip(horizon_y, 0.2 * height, 0.85 * height))
        hills_top = max(hy - int(0.08 * height), 1)
        self.rows = (hills_top, hy)
        y = np.linspace(0, 1, hills_top, dtype=np.float32)[:, None, None]
        top = np.array([70, 120, 200], np.float32)
        low = np.array([175, 200, 230], np.float32)
        sky = top * (1 - y) + low * y
        clouds = self._noise(rng, (hills_top, period), scale=max(height / 12, 4))
        clouds = np.clip((clouds - 0.2) * 1.6, 0, 1)[..., None]
        sky = sky * (1 - 0.8 * clouds) + np.array([240, 242, 245], np.float32) * 0.8 * clouds
        self.sky = np.ascontiguousarray(np.broadcast_to(sky, (hills_top, period, 3)).astype(np.uint8))
        # tree line: a dark bumpy silhouette over a hazy band
        band_h = hy - hills_top
        xs = np.arange(period)
        ridge = (0.45 + 0.25 * np.sin(2 * np.pi * xs / period * 7 + rng.uniform(0, 6))
                 + 0.2 * self._noise(rng, (1, period), scale=12)[0]) * band_h
        rows = np.arange(band_h)[:, None]
        mask = (rows >= band_h - ridge[None, :]).astype(np.float32)[..., None]
        haze = np.array([150, 175, 200], np.float32)
        treeline = np.array([55, 80, 55], np.float32) * (0.8 + 0.4 * self._noise(rng, (band_h, period), 3)[..., None])
        sky_band = np.broadcast_to(low, (band_h, period, 3))
        self.hills = (sky_band * (1 - mask) + (treeline * 0.6 + haze * 0.4) * mask).astype(np.uint8)
        g_h = height - hy
        grass = self._noise(rng, (g_h, period), scale=2.0)[..., None]
        patches = self._noise(rng, (g_h, period), scale=25.0)[..., None]
        base = np.array([85, 120, 55], np.float32) * (0.75 + 0.35 * patches)
        self.ground = np.clip(base * (0.8 + 0.4 * grass), 0, 255).astype(np.uint8)

    @staticmethod
    def _noise(rng: np.random.Generator, shape: tuple[int, int], scale: float) -> np.ndarray:
        """Smooth noise in [0, 1], periodic enough for tiling (blurred with wrap-around)."""
        z = rng.standard_normal(shape).astype(np.float32)
        w = shape[1]
        # blur three copies side by side and keep the middle: a circular blur, so strips tile
        z = cv2.GaussianBlur(np.hstack([z, z, z]), (0, 0), scale, borderType=cv2.BORDER_REFLECT)[:, w: 2 * w]
        z -= z.min()
        return z / max(float(z.max()), 1e-6)

    @staticmethod
    def _copy(dst: np.ndarray, strip: np.ndarray, offset: float) -> None:
        p = strip.shape[1]
        w = dst.shape[1]
        o = int(offset) % p
        first = min(w, p - o)
        dst[:, :first] = strip[:, o: o + first]
        if first < w:
            dst[:, first:] = strip[:, : w - first]

    def fill(self, out: np.ndarray, *, sky_px: float, hills_px: float, ground_px: float) -> None:
        """Write the background into ``out`` (h, w, 3) with each layer shifted by its offset."""
        a, b = self.rows
        self._copy(out[:a], self.sky, sky_px)
        self._copy(out[a:b], self.hills, hills_px)
        self._copy(out[b:], self.ground, ground_px)


def make_occluder_sprite(rng: np.random.Generator, frame_h: int) -> np.ndarray:
    """A passer-by close to the camera (RGBA, 2 × the frame height, so head and torso fill
    the view), in a coarsely patterned coat so that the pixels it covers change as it moves."""
    h = int(2.0 * frame_h)
    w = int(0.8 * h)
    img = np.zeros((h, w, 3), np.uint8)
    alpha = np.zeros((h, w), np.uint8)
    cx = w // 2
    head_r = int(0.075 * h)
    # shoulders to hips, arms at the sides: seen from 1 m the body fills most of the view
    body = np.array([[cx - int(0.38 * h), int(0.18 * h)], [cx + int(0.38 * h), int(0.18 * h)],
                     [cx + int(0.33 * h), int(0.62 * h)], [cx - int(0.33 * h), int(0.62 * h)]], np.int32)
    legs = [np.array([[cx - int(0.3 * h), int(0.6 * h)], [cx - int(0.02 * h), int(0.6 * h)],
                      [cx - int(0.06 * h), h - 1], [cx - int(0.26 * h), h - 1]], np.int32),
            np.array([[cx + int(0.02 * h), int(0.6 * h)], [cx + int(0.3 * h), int(0.6 * h)],
                      [cx + int(0.26 * h), h - 1], [cx + int(0.06 * h), h - 1]], np.int32)]
    colour = tuple(int(c) for c in rng.integers(100, 150, 3))
    for poly in [body, *legs]:
        cv2.fillPoly(alpha, [poly], 255, cv2.LINE_AA)
        cv2.fillPoly(img, [poly], colour, cv2.LINE_AA)
    cv2.circle(alpha, (cx, int(0.1 * h)), head_r, 255, -1, cv2.LINE_AA)
    cv2.circle(img, (cx, int(0.1 * h)), head_r, (200, 160, 130), -1, cv2.LINE_AA)
    # a coarse random check of dark to bright patches (a patterned coat): as the shape moves,
    # most covered pixels change by far more than the occlusion filter's 20 grey levels
    block = max(h // 60, 2)
    patches = rng.uniform(0.15, 1.9, (h // block + 1, w // block + 1)).astype(np.float32)
    texture = np.kron(patches, np.ones((block, block), np.float32))[:h, :w]
    img = np.clip(img.astype(np.float32) * texture[..., None], 0, 255).astype(np.uint8)
    return np.dstack([img, alpha])


def project(scene: Scene) -> Projection:
    """Where every tree appears in every frame (vectorised over trees and frames)."""
    cam = scene.camera
    xs = np.array([t.x_m for t in scene.trees])[:, None]
    zs = np.array([t.depth_m for t in scene.trees])[:, None]
    dx = xs - cam.x_m[None, :]
    dz = zs - cam.z_m[None, :]
    c, s = np.cos(cam.heading_rad)[None, :], np.sin(cam.heading_rad)[None, :]
    lateral = dx * c - dz * s
    forward = np.maximum(dx * s + dz * c, 0.5)
    u = scene.width / 2 + cam.focal_px * lateral / forward
    base_y = cam.horizon_y + cam.focal_px * cam.height_m / forward
    ref = np.array([t.ref_forward_m for t in scene.trees])[:, None]
    scale = ref / forward
    vis = np.zeros(u.shape, bool)
    for k, t in enumerate(scene.trees):
        sh, sw = t.sprite.rgba.shape[:2]
        bx, by = t.sprite.base_xy
        left = u[k] - bx * scale[k]
        right = left + sw * scale[k]
        top = base_y[k] - by * scale[k]
        vis[k] = (right > 0) & (left < scene.width) & (top < scene.height) & (top + sh * scale[k] > 0)
        vis[k] &= (dx[k] * s[0] + dz[k] * c[0]) > 1.0
    return Projection(u, base_y, scale, forward, vis)


def _crown_boxes(scene: Scene, proj: Projection) -> np.ndarray:
    """(n_trees, n, 4) crown boxes in image pixels including the current sway, unclipped."""
    out = np.empty(proj.u_px.shape + (4,))
    for k, t in enumerate(scene.trees):
        bx, by = t.sprite.base_xy
        x1, y1, x2, y2 = t.sprite.crown_xyxy
        sc = proj.scale[k]
        left = proj.u_px[k] + (x1 - bx) * sc
        right = proj.u_px[k] + (x2 - bx) * sc
        top = proj.base_y[k] + (y1 - by) * sc
        bottom = proj.base_y[k] + (y2 - by) * sc
        tip = t.motion.crown_dx * t.sprite.scale * sc
        out[k, :, 0] = left + np.minimum(tip, 0)
        out[k, :, 1] = top
        out[k, :, 2] = right + np.maximum(tip, 0)
        out[k, :, 3] = bottom
    return out


def truth_table(scene: Scene, proj: Projection | None = None) -> pd.DataFrame:
    """One row per frame and visible tree: time, local wind, visible crown box, tip displacement,
    occlusion and defocus flags (see ``docs/simulator.md`` for the columns)."""
    proj = proj or project(scene)
    boxes = _crown_boxes(scene, proj)
    n = scene.n_frames
    frame = np.arange(n)
    t_ns = (np.round(frame / scene.fps * 1e9)).astype(np.int64)
    occ_box = np.full((n, 4), np.nan)
    occ_cover = np.zeros(n)
    for o in scene.occluders:
        idx = np.arange(o.start, min(o.end, n))
        x0 = np.round(o.x0_px + (idx - o.start) * o.speed_px).astype(int)
        sh, sw = o.sprite.shape[:2]
        occ_box[idx] = np.stack([x0, np.full(idx.size, o.top_px), x0 + sw, np.full(idx.size, o.top_px + sh)], axis=1)
        # exact silhouette pixels inside the frame, from the alpha column sums of the visible rows
        rows = o.sprite[max(0, -o.top_px): max(0, min(sh, scene.height - o.top_px)), :, 3]
        col = np.concatenate([[0.0], np.cumsum(rows.sum(axis=0) / 255.0)])
        lo = np.clip(-x0, 0, sw)
        hi = np.clip(scene.width - x0, 0, sw)
        occ_cover[idx] += np.where(hi > lo, col[hi] - col[lo], 0.0) / (scene.width * scene.height)
    occ_box[:, [0, 2]] = np.clip(occ_box[:, [0, 2]], 0, scene.width)
    occ_box[:, [1, 3]] = np.clip(occ_box[:, [1, 3]], 0, scene.height)
    defocus = np.zeros(n)
    for d in scene.defocus:
        defocus[d.start:min(d.end, n)] = d.sigma_px
    rows = []
    for k, t in enumerate(scene.trees):
        vis = proj.visible[k]
        if not vis.any():
            continue
        b = boxes[k][vis]
        full = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
        cb = b.copy()
        cb[:, [0, 2]] = np.clip(cb[:, [0, 2]], 0, scene.width)
        cb[:, [1, 3]] = np.clip(cb[:, [1, 3]], 0, scene.height)
        area = np.maximum(cb[:, 2] - cb[:, 0], 0) * np.maximum(cb[:, 3] - cb[:, 1], 0)
        ob = occ_box[vis]
        ix = np.maximum(0, np.minimum(cb[:, 2], ob[:, 2]) - np.maximum(cb[:, 0], ob[:, 0]))
        iy = np.maximum(0, np.minimum(cb[:, 3], ob[:, 3]) - np.maximum(cb[:, 1], ob[:, 1]))
        inter = np.nan_to_num(ix * iy)
        sc = t.sprite.scale * proj.scale[k][vis]
        rows.append(pd.DataFrame({
            "frame": frame[vis].astype(np.int32),
            "t_ns": t_ns[vis],
            "tree_id": np.full(vis.sum(), t.tree_id, np.int32),
            "species": t.species,
            "leaf_density": np.full(vis.sum(), t.leaf_density),
            "wind_kmh": t.wind_kmh[vis],
            "x1": cb[:, 0], "y1": cb[:, 1], "x2": cb[:, 2], "y2": cb[:, 3],
            "visible_frac": np.where(full > 0, area / full, 0.0),
            "tip_dx_px": t.motion.crown_dx[vis] * sc,
            "tip_dy_px": t.motion.crown_dy[vis] * sc,
            "occluded_frac": np.where(area > 0, inter / np.maximum(area, 1e-9), 0.0),
            "occluder_x1": occ_box[vis, 0], "occluder_x2": occ_box[vis, 2],
            "occluder_cover": occ_cover[vis],
            "defocus_sigma_px": defocus[vis],
        }))
    table = pd.concat(rows, ignore_index=True).sort_values(["frame", "tree_id"], kind="stable")
    table["occluded"] = table["occluded_frac"] > 0
    table["defocus"] = table["defocus_sigma_px"] > 0
    if scene.t0_utc is not None:
        table.insert(0, "time_utc", scene.t0_utc + pd.to_timedelta(table["t_ns"], unit="ns"))
    return table.reset_index(drop=True)


def _composite(frame: np.ndarray, rgba: np.ndarray, x: int, y: int) -> None:
    """Alpha-blend ``rgba`` (h, w, 4) onto ``frame`` (H, W, 3) with its top-left at (x, y), clipped."""
    h, w = rgba.shape[:2]
    fh, fw = frame.shape[:2]
    x0, y0 = max(x, 0), max(y, 0)
    x1, y1 = min(x + w, fw), min(y + h, fh)
    if x1 <= x0 or y1 <= y0:
        return
    src = rgba[y0 - y: y1 - y, x0 - x: x1 - x]
    dst = frame[y0:y1, x0:x1]
    a = cv2.cvtColor(cv2.extractChannel(src, 3), cv2.COLOR_GRAY2RGB)
    fg = cv2.multiply(cv2.cvtColor(src, cv2.COLOR_RGBA2RGB), a, scale=1 / 255.0)
    bg = cv2.multiply(dst, cv2.bitwise_not(a), scale=1 / 255.0)
    cv2.add(fg, bg, dst=dst)


def render(scene: Scene, proj: Projection | None = None) -> Iterator[np.ndarray]:
    """Yield the frames (RGB uint8, (h, w, 3)) of ``scene``, one at a time."""
    proj = proj or project(scene)
    W, H = scene.width, scene.height
    cam = scene.camera
    order_depth = np.array([t.depth_m for t in scene.trees])
    frame = np.empty((H, W, 3), np.uint8)
    occ_by_frame = {}
    for o in scene.occluders:
        for i in range(o.start, min(o.end, scene.n_frames)):
            occ_by_frame.setdefault(i, []).append(o)
    blur = np.zeros(scene.n_frames)
    for d in scene.defocus:
        blur[d.start:min(d.end, scene.n_frames)] = d.sigma_px
    for i in range(scene.n_frames):
        f = cam.focal_px
        sky_shift = f * cam.x_m[i] / 3000.0 + f * cam.heading_rad[i] + i * 0.08
        hills_shift = f * cam.x_m[i] / 400.0 + f * cam.heading_rad[i]
        ground_shift = f * cam.x_m[i] / 12.0 + f * cam.heading_rad[i]
        scene.background.fill(frame, sky_px=sky_shift, hills_px=hills_shift, ground_px=ground_shift)
        visible = np.flatnonzero(proj.visible[:, i])
        for k in visible[np.argsort(-proj.forward_m[visible, i] - 1e-6 * order_depth[visible])]:
            t = scene.trees[k]
            sp = t.sprite
            sh, sw = sp.rgba.shape[:2]
            dxc, dyc = displacement(sp, t.motion, i)
            sc = float(proj.scale[k, i])
            bx, by = sp.base_xy
            left = proj.u_px[k, i] - bx * sc
            top = proj.base_y[k, i] - by * sc
            ix, iy = math.floor(left), math.floor(top)
            fx, fy = (left - ix) / sc, (top - iy) / sc
            # relative maps: each output pixel samples the sprite at (x - dx - fx, y - dy - fy)
            dxc += np.float32(fx)
            dyc += np.float32(fy)
            np.negative(dxc, out=dxc)
            np.negative(dyc, out=dyc)
            mx = cv2.resize(dxc, (sw, sh), interpolation=cv2.INTER_LINEAR)
            my = cv2.resize(dyc, (sw, sh), interpolation=cv2.INTER_LINEAR)
            if abs(sc - 1.0) <= 0.01:
                # warp only the part of the sprite that lands inside the frame; relative maps
                # are offsets from the output pixel, so shift them by the part's corner
                sx0, sy0 = max(0, -ix), max(0, -iy)
                sx1, sy1 = min(sw, W - ix), min(sh, H - iy)
                if sx1 <= sx0 or sy1 <= sy0:
                    continue
                mx, my = mx[sy0:sy1, sx0:sx1], my[sy0:sy1, sx0:sx1]
                if sx0 or sy0:
                    mx, my = mx + np.float32(sx0), my + np.float32(sy0)
                warped = cv2.remap(sp.rgba, mx, my, cv2.INTER_LINEAR | cv2.WARP_RELATIVE_MAP,
                                   borderMode=cv2.BORDER_CONSTANT, borderValue=(0, 0, 0, 0))
                _composite(frame, warped, ix + sx0, iy + sy0)
                continue
            warped = cv2.remap(sp.rgba, mx, my, cv2.INTER_LINEAR | cv2.WARP_RELATIVE_MAP,
                               borderMode=cv2.BORDER_CONSTANT, borderValue=(0, 0, 0, 0))
            size = (max(int(round(sw * sc)), 1), max(int(round(sh * sc)), 1))
            warped = cv2.resize(warped, size, interpolation=cv2.INTER_AREA if sc < 1 else cv2.INTER_LINEAR)
            _composite(frame, warped, ix, iy)
        for o in occ_by_frame.get(i, ()):
            _composite(frame, o.sprite, int(round(o.x0_px + (i - o.start) * o.speed_px)), o.top_px)
        g = float(scene.gain[i])
        if abs(g - 1.0) > 1e-3:
            cv2.convertScaleAbs(frame, dst=frame, alpha=g)
        if blur[i] > 0:
            cv2.GaussianBlur(frame, (0, 0), float(blur[i]), dst=frame)
        if scene.noise is not None:
            bank = scene.noise[i % scene.noise.shape[0]]
            cv2.add(frame, bank[0], dst=frame)
            cv2.subtract(frame, bank[1], dst=frame)
        yield frame
