"""Build one session's scene: its drawn look, camera and its shake and pans, trees and
their motion, ground and clouds, passers-by, defocus, exposure and sensor noise.

Every random choice comes from :func:`rng_for` with the run's seed and fixed keys, so a
scene is the same whatever else the run renders.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy import signal

from windcam.sim.background import Background, ground_wave
from windcam.sim.config import SimConfig
from windcam.sim.look import LIGHTS, SessionLook, draw_look
from windcam.sim.scene import CameraPath, Defocus, GroundWave, Occluder, Scene, SceneTree, make_occluder_sprite
from windcam.sim.sprites import TreeSprite, make_sprite
from windcam.sim.trees import SPECIES, simulate_motion
from windcam.sim.wind import correlated_turbulence
from windcam.timeutil import iso_utc

if TYPE_CHECKING:
    from windcam.sim.run import DayPlan, Synoptic

__all__ = ["SCENE", "SceneParams", "SessionSpec", "build_scene", "camera_offsets", "exposure_gain", "finish_scene",
           "rng_for", "scene_trees", "session_look"]


def rng_for(seed: int, *keys: int) -> np.random.Generator:
    """An independent generator for one part of the simulation (order-independent)."""
    return np.random.default_rng([seed, *keys])


@dataclass(frozen=True)
class SessionSpec:
    """What a session's scene was built from (for scene.json)."""

    video: str
    start_utc: str
    n_frames: int
    fps: float
    trees: list[dict[str, object]]
    occluders: list[dict[str, float]]
    defocus: list[dict[str, float]]
    look: dict[str, Any] = field(default_factory=dict)


def _episodes(rng: np.random.Generator, rate_per_min: float, minutes: float, n_frames: int,
              fps: float, dur_s: tuple[float, float]) -> list[tuple[int, int]]:
    count = int(rng.poisson(rate_per_min * minutes))
    out: list[tuple[int, int]] = []
    for _ in range(count):
        length = int(rng.uniform(*dur_s) * fps)
        start = int(rng.integers(0, max(n_frames - length, 1)))
        if all(start >= e + fps or start + length + fps <= s for s, e in out):  # keep episodes apart
            out.append((start, start + length))
    return sorted(out)


@dataclass(frozen=True)
class SceneParams:
    """The fixed geometry and event constants of a scene (all documented in docs/simulator.md).

    Lengths in metres, image quantities as fractions of the frame, times in seconds.
    """

    #: Phase 1 (tripod): focal length / frame width, tree distance, crown height / frame height
    #: (scale range), and the height of the camera above the ground at the trunk.
    tripod_focal_frac: float = 0.9
    tripod_depth_m: float = 15.0
    tripod_crown_frac: float = 0.6
    tripod_crown_scale: tuple[float, float] = (0.92, 1.08)
    tripod_ground_y_frac: float = 0.93
    #: ... with a drawn look: the trunk base's row / frame height, and the crown's height, m.
    tripod_ground_y_range: tuple[float, float] = (0.8, 0.95)
    tripod_crown_m: tuple[float, float] = (4.0, 10.0)
    tripod_camera_height_m: float = 1.6
    #: Phase 2 (vehicle): focal / width, horizon height / frame height, tree depths, crown
    #: heights, and the cap on a crown's image height (fraction of the frame).
    vehicle_focal_frac: float = 0.8
    vehicle_horizon_frac: float = 0.55
    vehicle_depth_m: tuple[float, float] = (16.0, 45.0)
    vehicle_crown_m: tuple[float, float] = (3.5, 7.0)
    vehicle_crown_cap_frac: float = 0.62
    #: Tree spacing jitter (fraction of the spacing).
    spacing_jitter: float = 0.3
    #: vehicle-turns: relative speed swing, speed-change period, heading swing (rad), turn period.
    turn_speed_swing: float = 0.4
    turn_speed_period_s: tuple[float, float] = (20.0, 40.0)
    turn_heading_rad: float = 0.25
    turn_period_s: tuple[float, float] = (15.0, 30.0)
    #: Passers-by (s in view) and defocus episodes (s, blur σ in px at 720 p).
    occluder_s: tuple[float, float] = (1.0, 1.6)
    defocus_s: tuple[float, float] = (1.5, 4.0)
    defocus_sigma_px_720: tuple[float, float] = (8.0, 12.0)
    #: Lighting: slow gain drift amplitude and period, cloud-shadow depth and width (1σ).
    light_drift: float = 0.03
    light_period_s: tuple[float, float] = (20.0, 60.0)
    cloud_depth: float = 0.12
    cloud_width_s: tuple[float, float] = (3.0, 8.0)
    #: Frames of pre-drawn sensor noise, drawn from at random offsets (no periodicity).
    noise_bank: int = 8
    #: Camera shake band (a tripod rocking in gusts), Hz, and its growth with wind (factor
    #: at 0 km/h; 1 at 30 km/h).
    shake_band_hz: tuple[float, float] = (0.15, 0.8)
    shake_calm: float = 0.25
    #: Distance of the waving ground, m (sets how fast gusts travel across the image).
    ground_m: float = 20.0


SCENE = SceneParams()


def _tripod(cfg: SimConfig, look: SessionLook, rng: np.random.Generator,
            n: int) -> tuple[CameraPath, list[tuple[float, float, float]]]:
    """Phase 1: a fixed camera and one tree ahead, its crown ``look.crown_frac`` of the frame
    tall (capped so that the whole tree fits), at the distance that makes it so."""
    p = SCENE
    focal = p.tripod_focal_frac * cfg.width
    pool = [SPECIES[s] for s in cfg.resolved("species")]
    if look.crown_frac is None:
        ground_y = p.tripod_ground_y_frac * cfg.height
        crown_px = p.tripod_crown_frac * cfg.height * rng.uniform(*p.tripod_crown_scale)
        depth, x_m = p.tripod_depth_m, 0.0
    else:
        ground_y = rng.uniform(*p.tripod_ground_y_range) * cfg.height
        fit = (ground_y - 0.04 * cfg.height) / (1.15 + max(s.trunk_frac for s in pool))
        crown_px = min(look.crown_frac * cfg.height, fit)
        depth = focal * rng.uniform(*p.tripod_crown_m) / crown_px
        x_m = rng.uniform(-0.12, 0.12) * cfg.width * depth / focal
    horizon = ground_y - focal * p.tripod_camera_height_m / depth
    cam = CameraPath(np.zeros(n), np.zeros(n), np.zeros(n), focal, horizon)
    return cam, [(float(x_m), float(depth), float(crown_px))]


def _vehicle_path(cfg: SimConfig, rng: np.random.Generator, t_rel: np.ndarray, fps: float) -> CameraPath:
    """Phase 2: a camera looking sideways from a vehicle (straight, or turning for vehicle-turns)."""
    p = SCENE
    speed = float(cfg.resolved("vehicle_speed_mps"))
    if cfg.preset == "vehicle-turns":
        v = speed * (1 + p.turn_speed_swing * np.sin(2 * np.pi * t_rel / rng.uniform(*p.turn_speed_period_s)
                                                     + rng.uniform(0, 6)))
        heading = p.turn_heading_rad * np.sin(2 * np.pi * t_rel / rng.uniform(*p.turn_period_s) + rng.uniform(0, 6))
        heading *= np.clip(np.sin(2 * np.pi * t_rel / 60.0) * 3, -1, 1) ** 2
    else:
        v = np.full(t_rel.size, speed)
        heading = np.zeros(t_rel.size)
    x = np.concatenate([[0.0], np.cumsum(v * np.cos(heading) / fps)[:-1]])
    z = np.concatenate([[0.0], np.cumsum(v * np.sin(heading) / fps)[:-1]])
    return CameraPath(x, z, heading, p.vehicle_focal_frac * cfg.width, p.vehicle_horizon_frac * cfg.height)


def _roadside(cfg: SimConfig, rng: np.random.Generator, cam: CameraPath) -> list[tuple[float, float, float]]:
    """Trees along the road: (x m, depth m, crown px), spaced so ``n_trees`` are in view."""
    p = SCENE
    n_view = int(cfg.resolved("n_trees"))
    lo, hi = p.vehicle_depth_m
    view_m = cfg.width * (lo + hi) / 2 / cam.focal_px
    spacing = view_m / n_view
    base = np.arange(cam.x_m.min() - view_m, cam.x_m.max() + view_m, spacing)
    positions = base + rng.uniform(-p.spacing_jitter, p.spacing_jitter, base.size) * spacing
    layout = []
    for px in positions:
        d = rng.uniform(lo, hi)
        crown_m = rng.uniform(*p.vehicle_crown_m)
        crown_px = min(cam.focal_px * crown_m / d, p.vehicle_crown_cap_frac * cfg.height)
        layout.append((float(px), float(d), float(crown_px)))
    return layout


def scene_trees(cfg: SimConfig, plan: DayPlan, syn: Synoptic, layout: list[tuple[float, float, float]],
                t_abs: np.ndarray, fps: float, look: SessionLook, *,
                sprites: list[TreeSprite] | None = None) -> tuple[list[SceneTree], list[dict[str, object]]]:
    """Each tree's species, sprite (drawn, or the given one), local wind (shared + own
    turbulence) and motion; ``layout`` holds (x m, depth m, crown px) per tree."""
    seed = cfg.seed
    species_pool = list(cfg.resolved("species"))
    u_syn = syn.at(t_abs)
    mean_u = float(np.mean(u_syn))
    turb = correlated_turbulence(rng_for(seed, 11, plan.index), len(layout), t_abs.size, 1 / fps, mean_kmh=mean_u,
                                 sigma_kmh=cfg.turbulence_intensity * max(mean_u, 0.5),
                                 correlation=cfg.tree_correlation)
    trees, specs = [], []
    for k, (px, depth, crown_px) in enumerate(layout):
        trng = rng_for(seed, 12, plan.index, k)
        # the tree itself: drawn once per campaign with same_tree (phase1), else per session
        srng = rng_for(seed, 20, k) if cfg.same_tree and cfg.preset == "phase1" else trng
        sp = SPECIES[species_pool[int(srng.integers(0, len(species_pool)))]]
        wind = np.maximum(u_syn + turb[k] * (u_syn / max(mean_u, 0.5)), 0.0)
        sprite = sprites[k] if sprites is not None else make_sprite(
            srng, sp, crown_px=crown_px, leaf_density=plan.leaf_density, light=LIGHTS[look.light])
        motion = simulate_motion(trng, wind, 1 / fps, sp, leaf_density=plan.leaf_density,
                                 n_patches=max(sprite.patch_fields.shape[0], 1), vogel=cfg.vogel_exponent)
        trees.append(SceneTree(k, sp.name, px, depth, sprite, motion, wind, plan.leaf_density, depth))
        specs.append({"tree_id": k, "species": sp.name, "x_m": round(px, 4), "depth_m": round(depth, 4),
                      "crown_px": round(crown_px, 3), "f_crown_hz": sp.f_crown_hz,
                      "leaf_density": round(plan.leaf_density, 4), "mean_wind_kmh": round(float(wind.mean()), 4)})
    return trees, specs


def _quality_events(cfg: SimConfig, erng: np.random.Generator, n: int,
                    fps: float) -> tuple[list[Occluder], list[Defocus]]:
    """Passers-by walking across the view and defocus episodes (exercise the quality filters)."""
    p = SCENE
    W, H = cfg.width, cfg.height
    occluders = []
    for s, e in _episodes(erng, cfg.occluders_per_min, cfg.minutes, n, fps, p.occluder_s):
        sprite = make_occluder_sprite(erng, H)
        sw = sprite.shape[1]
        leftward = bool(erng.integers(0, 2))
        speed_px = (W + sw) / (e - s) * (-1 if leftward else 1)
        top = -int(0.1 * sprite.shape[0])  # head at the top edge: head to thighs in view
        occluders.append(Occluder(s, e, float(W if leftward else -sw), float(speed_px), sprite, top))
    defocus = [Defocus(s, e, float(erng.uniform(*p.defocus_sigma_px_720) * H / 720))  # autofocus lost
               for s, e in _episodes(erng, cfg.defocus_per_min, cfg.minutes, n, fps, p.defocus_s)]
    return occluders, defocus


def exposure_gain(look: SessionLook, minutes: float, lrng: np.random.Generator, t_rel: np.ndarray) -> np.ndarray:
    """Per-frame brightness gain: a slow drift, passing cloud shadows, auto-exposure steps
    (each settling over 0.2–0.6 s) and frame-to-frame flicker."""
    p = SCENE
    gain = 1.0 + p.light_drift * np.sin(2 * np.pi * t_rel / lrng.uniform(*p.light_period_s) + lrng.uniform(0, 6))
    for _ in range(int(lrng.poisson(minutes))):
        c = lrng.uniform(0, t_rel[-1] + 1e-9)
        gain -= p.cloud_depth * np.exp(-0.5 * ((t_rel - c) / lrng.uniform(*p.cloud_width_s)) ** 2)
    for _ in range(int(lrng.poisson(look.ae_steps_per_min * minutes))):
        c = lrng.uniform(0, t_rel[-1] + 1e-9)
        step = lrng.uniform(*look.ae_step) * lrng.choice([-1.0, 1.0])
        gain *= 1.0 + step * np.clip((t_rel - c) / lrng.uniform(0.2, 0.6), 0, 1)
    return gain * (1.0 + look.flicker * lrng.standard_normal(t_rel.size))


def _noise_bank(cfg: SimConfig, sigma: float, nrng: np.random.Generator,
                n: int) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Pre-drawn sensor noise as (positive, negative) uint8 parts, 16 px larger than the
    frame, and per frame a random bank index and offset (so the noise never repeats in step)."""
    if sigma <= 0:
        return None, None
    k = SCENE.noise_bank
    bank = nrng.normal(0, sigma, (k, cfg.height + 16, cfg.width + 16, 3))
    bank = np.stack([np.clip(bank, 0, 255), np.clip(-bank, 0, 255)], axis=1).round().astype(np.uint8)
    pick = np.stack([nrng.integers(0, k, n), nrng.integers(0, 17, n), nrng.integers(0, 17, n)], axis=1)
    return bank, pick


def camera_offsets(look: SessionLook, rng: np.random.Generator, n: int, fps: float, *, width: int,
                   mean_kmh: float, pans: bool) -> np.ndarray:
    """The image content's displacement from frame 0, (n, 2) px: band-limited shake growing
    with wind (``look.jitter_px`` std at 30 km/h, vertical 0.6 of horizontal) plus, when
    ``pans``, slow pans (smooth ramps to a new heading, alternating to stay near the start)."""
    p = SCENE
    off = np.zeros((n, 2))
    if look.jitter_px > 0 and n > 8:
        burn = int(4 * fps)
        hi = min(p.shake_band_hz[1], 0.45 * fps)
        b, a = signal.butter(2, [p.shake_band_hz[0], hi], btype="band", fs=fps)
        shake = signal.lfilter(b, a, rng.standard_normal((2, n + burn)), axis=1)[:, burn:]
        shake /= np.maximum(shake.std(axis=1, keepdims=True), 1e-9)
        sigma = look.jitter_px * float(np.clip(p.shake_calm + (1 - p.shake_calm) * mean_kmh / 30.0, p.shake_calm, 2))
        off += shake.T * sigma * np.array([1.0, 0.6])
    if pans and look.pans_per_min > 0:
        t = np.arange(n) / fps
        pos = 0.0
        for _ in range(int(rng.poisson(look.pans_per_min * n / fps / 60.0))):
            start, dur = rng.uniform(0, t[-1] + 1e-9), rng.uniform(*look.pan_s)
            amp = rng.uniform(*look.pan_frac) * width * (-np.sign(pos) if pos else rng.choice([-1.0, 1.0]))
            ramp = np.clip((t - start) / dur, 0, 1)
            off[:, 0] += amp * (3 * ramp**2 - 2 * ramp**3)
            pos += amp
    return off - off[0]


def session_look(cfg: SimConfig, plan: DayPlan) -> SessionLook:
    """The look drawn for ``plan``'s session (explicit settings win)."""
    return draw_look(rng_for(cfg.seed, 17, plan.index), cfg.randomize, fps=cfg.fps,
                     default_fps=float(cfg.resolved("fps")), crf=cfg.crf,
                     x264_preset=cfg.x264_preset, noise_sigma=cfg.noise_sigma, height=cfg.height,
                     campaign_rng=rng_for(cfg.seed, 17))


def _wave(look: SessionLook, rng: np.random.Generator, trees: list[SceneTree], period: int, fps: float,
          focal: float, height: int) -> GroundWave | None:
    """Grass or crops waving with the trees' mean wind: amplitude ∝ (U/50)^1.5, gusts
    travelling downwind at the wind speed seen from ``SCENE.ground_m``."""
    if look.wave_px <= 0 or not trees:
        return None
    u = np.mean([t.wind_kmh for t in trees], axis=0)
    amp = look.wave_px * height / 720.0 * (np.maximum(u, 0) / 50.0) ** 1.5
    speed = float(np.mean(u)) / 3.6 * focal / SCENE.ground_m / fps
    return GroundWave(ground_wave(rng, period), amp.astype(np.float32), speed)


def build_scene(cfg: SimConfig, plan: DayPlan, syn: Synoptic) -> tuple[Scene, SessionSpec]:
    """Build the scene of one recording session (no rendering yet)."""
    if cfg.preset == "photo":
        from windcam.sim.photo import build_photo_scene

        return build_photo_scene(cfg, plan, syn)
    look = session_look(cfg, plan)
    fps = look.fps
    n = int(round(cfg.minutes * 60 * fps))
    rng = rng_for(cfg.seed, 10, plan.index)
    t_rel = np.arange(n) / fps
    if cfg.preset == "phase1":
        # one tripod spot for the whole campaign, or a new one per session
        cam, layout = _tripod(cfg, look, rng_for(cfg.seed, 10) if cfg.same_tree else rng, n)
    else:
        cam = _vehicle_path(cfg, rng, t_rel, fps)
        layout = _roadside(cfg, rng, cam)
    trees, specs = scene_trees(cfg, plan, syn, layout, plan.start_utc.value / 1e9 + t_rel, fps, look)
    scene = finish_scene(cfg, plan, look, cam, trees, pans=cfg.preset == "phase1")
    m = scene.margin
    scene.background = Background(rng_for(cfg.seed, 16, plan.index), cfg.width + 2 * m, cfg.height + 2 * m,
                                  cam.horizon_y + m, light=LIGHTS[look.light], ground=look.ground)
    mean_u = _mean_wind(trees)
    scene.cloud_px = look.cloud_speed * cfg.width / 1280.0 * max(mean_u, 8.0) / 30.0 / fps
    scene.wave = _wave(look, rng_for(cfg.seed, 19, plan.index), trees, scene.background.period, fps, cam.focal_px,
                       cfg.height)
    return scene, session_spec(plan, scene, specs, look)


def _mean_wind(trees: list[SceneTree]) -> float:
    """The session's mean local wind over its trees, km/h (0 without trees)."""
    return float(np.mean([t.wind_kmh.mean() for t in trees])) if trees else 0.0


def finish_scene(cfg: SimConfig, plan: DayPlan, look: SessionLook, cam: CameraPath, trees: list[SceneTree], *,
                 pans: bool) -> Scene:
    """The scene around its trees: passers-by, defocus, exposure, noise and camera offsets
    (its background is set by the caller, sized ``margin`` px larger on each side)."""
    seed, fps = cfg.seed, look.fps
    n = int(round(cfg.minutes * 60 * fps))
    t_rel = np.arange(n) / fps
    occluders, defocus = _quality_events(cfg, rng_for(seed, 13, plan.index), n, fps)
    gain = exposure_gain(look, cfg.minutes, rng_for(seed, 14, plan.index), t_rel)
    noise, pick = _noise_bank(cfg, look.noise_sigma, rng_for(seed, 15, plan.index), n)
    mean_u = _mean_wind(trees)
    cam_px = camera_offsets(look, rng_for(seed, 18, plan.index), n, fps, width=cfg.width, mean_kmh=mean_u, pans=pans)
    background = None  # set by the caller
    return Scene(cfg.width, cfg.height, fps, n, cam, trees, background, gain, occluders, defocus,  # type: ignore[arg-type]
                 noise, pick, plan.start_utc, cam_px if np.abs(cam_px).max(initial=0) > 0 else None)


def session_spec(plan: DayPlan, scene: Scene, trees: list[dict[str, object]], look: SessionLook) -> SessionSpec:
    """What scene.json records of a session."""
    return SessionSpec(
        plan.start_utc.strftime("%Y%m%dT%H%M%SZ") + ".mp4", iso_utc(plan.start_utc), scene.n_frames, scene.fps, trees,
        [{"start_frame": o.start, "end_frame": o.end, "speed_px_per_frame": round(o.speed_px, 4)}
         for o in scene.occluders],
        [{"start_frame": d.start, "end_frame": d.end, "sigma_px": round(d.sigma_px, 4)} for d in scene.defocus],
        look.to_dict())
