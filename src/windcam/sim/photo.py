"""Photo mode: animate the vegetation of a real still with the simulator's tree dynamics.

``windcam sim --preset photo --backdrop IMAGE_OR_VIDEO`` takes an image (or a video's first
frame), finds its vegetation — excess-green chromaticity ``2g − r − b`` above an Otsu
threshold, on textured pixels (7×7 local std of grey ≥ ``texture_std``) — splits it into
connected crowns, and makes each a tree: its pixels become a sprite (feathered alpha),
swaying about the bottom of the crown's box with patches, flutter and lean driven by its
local wind exactly as drawn trees are, about the pose the still shows (its mean lean is
taken as already there). What the crowns uncover is filled by inpainting
(Telea) of the background around them; the rest of the real background stays as it is,
with the session's camera shake, exposure and sensor noise on top.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING

import cv2
import numpy as np

from windcam.errors import ConfigError
from windcam.sim.build import finish_scene, rng_for, scene_trees, session_look, session_spec
from windcam.sim.config import SimConfig
from windcam.sim.scene import CameraPath, Projection, Scene
from windcam.sim.sprites import TreeSprite, bend_fields, farthest_points, flutter_fields, patch_fields
from windcam.sim.trees import REF_CROWN_PX, SPECIES

if TYPE_CHECKING:
    from windcam.sim.build import SessionSpec
    from windcam.sim.run import DayPlan, Synoptic

__all__ = ["PhotoPlate", "build_photo_scene", "load_backdrop", "photo_sprites", "vegetation_mask"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")


def load_backdrop(path: str | Path, width: int | None = None) -> np.ndarray:
    """The backdrop as RGB uint8 with even sides: an image, or the first frame of a video;
    resized to ``width`` (keeping the aspect) when given."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: backdrop not found; give an image or a video file", settings=("backdrop",))
    if p.suffix.lower() in IMAGE_SUFFIXES:
        bgr = cv2.imread(str(p), cv2.IMREAD_COLOR)
        if bgr is None:
            raise ConfigError(f"{p}: not a readable image", settings=("backdrop",))
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    else:
        from windcam.video.reader import iter_frames

        try:
            rgb = next(iter(iter_frames(p)))[1].to_ndarray(format="rgb24")
        except StopIteration:
            raise ConfigError(f"{p}: the video has no frame", settings=("backdrop",)) from None
    h, w = rgb.shape[:2]
    tw = width or w
    size = (tw - tw % 2, max(int(round(h * tw / w)) // 2 * 2, 2))
    if size != (w, h):
        rgb = cv2.resize(rgb, size, interpolation=cv2.INTER_AREA if tw < w else cv2.INTER_CUBIC)
    return np.ascontiguousarray(rgb)


def vegetation_mask(rgb: np.ndarray, *, texture_std: float = 4.0, min_area_frac: float = 0.003) -> np.ndarray:
    """Vegetation pixels (bool, (h, w)): excess green above its Otsu threshold (at least
    0.03), textured, cleaned by a closing and an opening, components under
    ``min_area_frac`` of the frame dropped."""
    f = rgb.astype(np.float32)
    total = f.sum(axis=2) + 1e-6
    exg = (2 * f[..., 1] - f[..., 0] - f[..., 2]) / total
    scaled = np.clip((exg + 1) * 127.5, 0, 255).astype(np.uint8)
    thr, _ = cv2.threshold(scaled, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    green = exg > max(thr / 127.5 - 1, 0.03)
    grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY).astype(np.float32)
    mean = cv2.blur(grey, (7, 7))
    std = np.sqrt(np.maximum(cv2.blur(grey * grey, (7, 7)) - mean * mean, 0))
    mask = (green & (std >= texture_std)).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (7, 7)))
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3)))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    keep = np.zeros(n, bool)
    keep[1:] = stats[1:, cv2.CC_STAT_AREA] >= min_area_frac * mask.size
    return keep[np.asarray(labels)]


class PhotoPlate:
    """The real still behind the crowns: inpainted where vegetation was, so what a moving
    crown uncovers looks like its surroundings; drawn into canvases with a margin."""

    def __init__(self, rgb: np.ndarray, mask: np.ndarray, margin: int) -> None:
        grow = cv2.dilate(mask.astype(np.uint8), cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (9, 9)))
        scale = min(1.0, 480.0 / max(rgb.shape[:2]))
        small = cv2.resize(rgb, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        small_mask = cv2.resize(grow, (small.shape[1], small.shape[0]), interpolation=cv2.INTER_NEAREST)
        filled = cv2.inpaint(small, small_mask, 5, cv2.INPAINT_TELEA)
        filled = cv2.resize(filled, (rgb.shape[1], rgb.shape[0]), interpolation=cv2.INTER_LINEAR)
        plate = np.where(grow[..., None] > 0, filled, rgb)
        self.plate = cv2.copyMakeBorder(plate, margin, margin, margin, margin, cv2.BORDER_REFLECT)
        self.period = self.plate.shape[1]

    def fill(self, out: np.ndarray, **_: object) -> None:
        """Write the plate into ``out`` (the canvas); the tripod does not move."""
        out[...] = self.plate


def photo_sprites(rgb: np.ndarray, mask: np.ndarray, rng: np.random.Generator, *, max_trees: int,
                  species: str = "broadleaf", coarse: int = 4) -> list[tuple[TreeSprite, tuple[int, int]]]:
    """One sprite per vegetation component (largest first, at most ``max_trees``), with
    the image position of its top-left corner."""
    sp = SPECIES[species]
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    order = np.argsort(-stats[1:, cv2.CC_STAT_AREA])[:max_trees] + 1
    H, W = mask.shape
    out = []
    for lab in order:
        x, y, w, h = (int(v) for v in stats[lab, :4])
        pad = int(np.ceil(0.15 * h)) + 8
        x0, y0 = max(x - pad, 0), max(y - pad, 0)
        x1, y1 = min(x + w + pad, W), min(y + h + pad, H)
        x1 -= (x1 - x0) % coarse
        y1 -= (y1 - y0) % coarse
        comp = (labels[y0:y1, x0:x1] == lab).astype(np.float32)
        alpha = cv2.GaussianBlur(comp, (0, 0), 1.0)
        rgba = np.dstack([rgb[y0:y1, x0:x1], np.clip(alpha * 255, 0, 255).astype(np.uint8)])
        crown_h = float(h)
        base = (x + w / 2 - x0, float(y + h - y0))
        hc, wc = (y1 - y0) // coarse, (x1 - x0) // coarse
        yy = (np.arange(hc, dtype=np.float32) * coarse + coarse / 2)[:, None]
        xx = (np.arange(wc, dtype=np.float32) * coarse + coarse / 2)[None, :]
        sway, tilt = bend_fields((base[1] - yy) / crown_h, xx - base[0], crown_h)
        support = cv2.resize(cv2.dilate(comp, np.ones((5, 5), np.uint8)), (wc, hc), interpolation=cv2.INTER_AREA)
        support = cv2.GaussianBlur(support, (0, 0), 1.0)
        ys, xs = np.nonzero(comp > 0)
        pts = np.stack([xs, ys], axis=1).astype(float)[:: max(len(xs) // 4000, 1)]
        area = float(comp.sum())
        k = int(np.clip(round(area / (np.pi * (sp.patch_frac * crown_h / 2) ** 2)), 2, 14))
        patches = patch_fields(farthest_points(pts, k, rng), (hc, wc), coarse, 0.3 * sp.patch_frac * crown_h, support)
        flutter = flutter_fields(rng, support, max(sp.leaf_frac * crown_h * 1.5 / coarse, 0.8))
        sprite = TreeSprite(rgba, base, (x - x0, y - y0, x + w - x0, y + h - y0), crown_h / REF_CROWN_PX, sway, tilt,
                            patches, flutter, coarse)
        out.append((sprite, (x0, y0)))
    return out


def build_photo_scene(cfg: SimConfig, plan: DayPlan, syn: Synoptic) -> tuple[Scene, SessionSpec]:
    """A session animating the backdrop's vegetation (see the module docstring)."""
    if cfg.backdrop is None:
        raise ConfigError("photo mode needs a backdrop still", settings=("backdrop",))
    width = cfg.width if "width" in cfg.model_fields_set else None
    rgb = load_backdrop(cfg.backdrop, width)
    H, W = rgb.shape[:2]
    cfg = cfg.model_copy(update={"width": W, "height": H})
    mask = vegetation_mask(rgb)
    if not mask.any():
        raise ConfigError(f"{cfg.backdrop}: no vegetation found (green, textured pixels); choose a still with "
                          "trees or shrubs in view", settings=("backdrop",))
    look = session_look(cfg, plan)
    plan = dataclasses.replace(plan, leaf_density=1.0)  # the still shows the foliage there is
    pool = list(cfg.resolved("species"))
    placed = photo_sprites(rgb, mask, rng_for(cfg.seed, 20, plan.index), max_trees=int(cfg.resolved("n_trees")),
                           species=pool[0])
    n = int(round(cfg.minutes * 60 * look.fps))
    t_rel = np.arange(n) / look.fps
    focal = 0.9 * W
    layout = [(0.0, 10.0 + k, float(sprite.crown_xyxy[3] - sprite.crown_xyxy[1]))
              for k, (sprite, _) in enumerate(placed)]
    cfg_species = cfg.model_copy(update={"species": pool[:1]})
    trees, specs = scene_trees(cfg_species, plan, syn, layout, plan.start_utc.value / 1e9 + t_rel, look.fps, look,
                               sprites=[s for s, _ in placed])
    # the still shows each crown in its mean pose: sway about it instead of leaning away from it
    for t in trees:
        m = t.motion
        t.motion = dataclasses.replace(m, crown_dx=m.crown_dx - m.crown_dx.mean(),
                                       crown_dy=m.crown_dy - m.crown_dy.mean())
    cam = CameraPath(np.zeros(n), np.zeros(n), np.zeros(n), focal, H / 2)
    scene = finish_scene(cfg, plan, look, cam, trees, pans=False)
    k = len(trees)
    u = np.array([[x0 + s.base_xy[0]] for s, (x0, _) in placed]) * np.ones((1, n))
    by = np.array([[y0 + s.base_xy[1]] for s, (_, y0) in placed]) * np.ones((1, n))
    forward = np.arange(10.0, 10.0 + k)[:, None] * np.ones((1, n))
    scene.placement = Projection(u, by, np.ones((k, n)), forward, np.ones((k, n), bool))
    scene.background = PhotoPlate(rgb, mask, scene.margin)  # type: ignore[assignment]  # draws as a Background
    scene.occluders, scene.defocus = [], []
    return scene, session_spec(plan, scene, specs, look)
