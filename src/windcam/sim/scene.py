"""Compose frames: background with clouds and parallax, bending trees, occluders, defocus,
exposure and sensor noise, seen through a pinhole camera that may move, shake and pan.

The camera looks along +z (sideways out of a vehicle that drives along +x). A tree at
world ``(x, z)`` seen from camera position ``(cx, cz)`` with heading ``ψ`` has camera
coordinates ``lateral = dx cos ψ − dz sin ψ`` and ``forward = dx sin ψ + dz cos ψ``;
its image column is ``W/2 + f · lateral / forward`` and its scale ``f / forward``.

Camera shake and pans (small rotations) translate the whole image: frames are drawn on a
canvas ``margin`` px larger on each side and the output is the canvas shifted by the
per-frame offset ``cam_px`` (content displacement from frame 0, positive = right/down),
bilinearly, so the truth's boxes move by exactly that offset.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import cv2
import numpy as np
import pandas as pd

from windcam.sim.background import Background
from windcam.sim.sprites import TreeSprite, displacement
from windcam.sim.trees import TreeMotion

__all__ = [
    "Background",
    "CameraPath",
    "GroundWave",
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


@dataclass(frozen=True)
class GroundWave:
    """Waving grass or crops: a gust pattern (px per unit, one value per strip column) that
    travels ``speed_px`` per frame, scaled by ``amp_px`` (per frame)."""

    line: np.ndarray
    amp_px: np.ndarray
    speed_px: float

    def at(self, i: int, width: int, offset: float) -> np.ndarray:
        p = self.line.size
        x = (np.arange(width) + offset - self.speed_px * i) % p
        return (np.interp(x, np.arange(p), self.line, period=p) * self.amp_px[i]).astype(np.float32)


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
    noise: np.ndarray | None = None  # (k, 2, h + 16, w + 16, 3) uint8 bank of sensor noise (+, -)
    noise_pick: np.ndarray | None = None  # (n, 3) int: bank index, row and column offset per frame
    t0_utc: pd.Timestamp | None = None
    cam_px: np.ndarray | None = None  # (n, 2) content displacement from frame 0 (shake + pans), px
    cloud_px: float = 0.08  # cloud drift, px per frame
    wave: GroundWave | None = None
    placement: Projection | None = None  # fixed placement (photo mode) instead of the pinhole projection

    @property
    def margin(self) -> int:
        """Canvas margin, px, so that shifting by ``cam_px`` never exposes an edge."""
        if self.cam_px is None:
            return 0
        return int(math.ceil(float(np.abs(self.cam_px).max(initial=0.0)))) + 2


@dataclass(frozen=True)
class Projection:
    """Per tree and frame: sprite placement and crown boxes (rest pose), image pixels."""

    u_px: np.ndarray  # (n_trees, n) trunk-base column
    base_y: np.ndarray  # (n_trees, n) trunk-base row
    scale: np.ndarray  # (n_trees, n) image scale relative to the sprite
    forward_m: np.ndarray  # (n_trees, n)
    visible: np.ndarray  # (n_trees, n) bool: any part of the sprite in the frame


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
    if scene.placement is not None:
        return scene.placement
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
    if scene.cam_px is not None:
        out[..., [0, 2]] += scene.cam_px[None, :, 0, None]
        out[..., [1, 3]] += scene.cam_px[None, :, 1, None]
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
        alpha_rows = o.sprite[max(0, -o.top_px): max(0, min(sh, scene.height - o.top_px)), :, 3]
        col = np.concatenate([[0.0], np.cumsum(alpha_rows.sum(axis=0) / 255.0)])
        lo = np.clip(-x0, 0, sw)
        hi = np.clip(scene.width - x0, 0, sw)
        occ_cover[idx] += np.where(hi > lo, col[hi] - col[lo], 0.0) / (scene.width * scene.height)
    occ_box[:, [0, 2]] = np.clip(occ_box[:, [0, 2]], 0, scene.width)
    occ_box[:, [1, 3]] = np.clip(occ_box[:, [1, 3]], 0, scene.height)
    defocus = np.zeros(n)
    for d in scene.defocus:
        defocus[d.start:min(d.end, n)] = d.sigma_px
    cam = scene.cam_px if scene.cam_px is not None else np.zeros((n, 2))
    rows: list[pd.DataFrame] = []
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
            "cam_dx_px": cam[vis, 0], "cam_dy_px": cam[vis, 1],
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


def _shift(canvas: np.ndarray, d: np.ndarray, margin: int, size: tuple[int, int], buf: np.ndarray) -> np.ndarray:
    """The output frame: ``canvas`` seen with the content displaced by ``d`` (px), bilinear."""
    W, H = size
    sx, sy = margin - float(d[0]), margin - float(d[1])
    ix, iy = math.floor(sx), math.floor(sy)
    fx, fy = sx - ix, sy - iy
    if fx < 1e-3 and fy < 1e-3:
        return np.ascontiguousarray(canvas[iy: iy + H, ix: ix + W])
    k = np.array([[(1 - fx) * (1 - fy), fx * (1 - fy)], [(1 - fx) * fy, fx * fy]], np.float32)
    cv2.filter2D(canvas[iy: iy + H + 1, ix: ix + W + 1], -1, k, dst=buf, anchor=(0, 0),
                 borderType=cv2.BORDER_REPLICATE)
    return np.ascontiguousarray(buf[:H, :W])


def _draw_tree(canvas: np.ndarray, t: SceneTree, i: int, left: float, top: float, sc: float) -> None:
    """Bend tree ``t`` for frame ``i`` and composite it with its sprite's top-left at
    (``left``, ``top``) canvas px, scaled by ``sc``."""
    sp = t.sprite
    H, W = canvas.shape[:2]
    sh, sw = sp.rgba.shape[:2]
    dxc, dyc = displacement(sp, t.motion, i)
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
        # warp only the part of the sprite that lands inside the canvas; relative maps
        # are offsets from the output pixel, so shift them by the part's corner
        sx0, sy0 = max(0, -ix), max(0, -iy)
        sx1, sy1 = min(sw, W - ix), min(sh, H - iy)
        if sx1 <= sx0 or sy1 <= sy0:
            return
        mx, my = mx[sy0:sy1, sx0:sx1], my[sy0:sy1, sx0:sx1]
        if sx0 or sy0:
            mx, my = mx + np.float32(sx0), my + np.float32(sy0)
        warped = cv2.remap(sp.rgba, mx, my, cv2.INTER_LINEAR | cv2.WARP_RELATIVE_MAP,
                           borderMode=cv2.BORDER_CONSTANT, borderValue=(0, 0, 0, 0))
        _composite(canvas, warped, ix + sx0, iy + sy0)
        return
    warped = cv2.remap(sp.rgba, mx, my, cv2.INTER_LINEAR | cv2.WARP_RELATIVE_MAP,
                       borderMode=cv2.BORDER_CONSTANT, borderValue=(0, 0, 0, 0))
    size = (max(int(round(sw * sc)), 1), max(int(round(sh * sc)), 1))
    warped = cv2.resize(warped, size, interpolation=cv2.INTER_AREA if sc < 1 else cv2.INTER_LINEAR)
    _composite(canvas, warped, ix, iy)


def _sensor(frame: np.ndarray, scene: Scene, i: int, gain: float, blur: float) -> None:
    """Exposure gain, defocus and sensor noise, in place."""
    if abs(gain - 1.0) > 1e-3:
        cv2.convertScaleAbs(frame, dst=frame, alpha=gain)
    if blur > 0:
        cv2.GaussianBlur(frame, (0, 0), blur, dst=frame)
    if scene.noise is not None:
        H, W = frame.shape[:2]
        if scene.noise_pick is not None:
            k, oy, ox = (int(v) for v in scene.noise_pick[i])
        else:
            k, oy, ox = i % scene.noise.shape[0], 0, 0
        bank = scene.noise[k]
        cv2.add(frame, bank[0, oy: oy + H, ox: ox + W], dst=frame)
        cv2.subtract(frame, bank[1, oy: oy + H, ox: ox + W], dst=frame)


def render(scene: Scene, proj: Projection | None = None) -> Iterator[np.ndarray]:
    """Yield the frames (RGB uint8, (h, w, 3)) of ``scene``, one at a time."""
    proj = proj or project(scene)
    W, H = scene.width, scene.height
    m = scene.margin
    cam = scene.camera
    order_depth = np.array([t.depth_m for t in scene.trees])
    canvas = np.empty((H + 2 * m, W + 2 * m, 3), np.uint8)
    buf = np.empty((H + 1, W + 1, 3), np.uint8)
    occ_by_frame: dict[int, list[Occluder]] = {}
    for o in scene.occluders:
        for i in range(o.start, min(o.end, scene.n_frames)):
            occ_by_frame.setdefault(i, []).append(o)
    blur = np.zeros(scene.n_frames)
    for d in scene.defocus:
        blur[d.start:min(d.end, scene.n_frames)] = d.sigma_px
    for i in range(scene.n_frames):
        f = cam.focal_px
        sky_shift = f * cam.x_m[i] / 3000.0 + f * cam.heading_rad[i] + i * scene.cloud_px
        hills_shift = f * cam.x_m[i] / 400.0 + f * cam.heading_rad[i]
        ground_shift = f * cam.x_m[i] / 12.0 + f * cam.heading_rad[i]
        wave = scene.wave.at(i, canvas.shape[1], ground_shift) if scene.wave is not None else None
        scene.background.fill(canvas, sky_px=sky_shift, hills_px=hills_shift, ground_px=ground_shift, wave_px=wave)
        visible = np.flatnonzero(proj.visible[:, i])
        for k in visible[np.argsort(-proj.forward_m[visible, i] - 1e-6 * order_depth[visible])]:
            t = scene.trees[k]
            sc = float(proj.scale[k, i])
            bx, by = t.sprite.base_xy
            _draw_tree(canvas, t, i, proj.u_px[k, i] - bx * sc + m, proj.base_y[k, i] - by * sc + m, sc)
        for o in occ_by_frame.get(i, ()):
            _composite(canvas, o.sprite, int(round(o.x0_px + (i - o.start) * o.speed_px)) + m, o.top_px + m)
        frame = _shift(canvas, scene.cam_px[i], m, (W, H), buf) if scene.cam_px is not None else canvas
        _sensor(frame, scene, i, float(scene.gain[i]), float(blur[i]))
        yield frame
