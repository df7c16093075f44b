"""How each session looks and is filmed: lighting, ground, camera shake and pans, exposure,
noise, frame rate and encoder — drawn per session from the ``randomize:`` ranges.

A field set explicitly in :class:`~windcam.sim.config.SimConfig` (``fps``, ``crf``,
``x264_preset``, ``noise_sigma``) wins over its range; ``randomize.enabled: false`` gives
the fixed look of the first simulator (sunny, still grass, a still camera).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace
from typing import Any, Literal

import numpy as np
from pydantic import Field, field_validator

from windcam.config import StageConfig
from windcam.sim.capture import CaptureConfig, CaptureLook, draw_capture

__all__ = ["LIGHTS", "Light", "RandomizeConfig", "SessionLook", "X264Preset", "draw_look"]

#: libx264's speed presets (fastest first).
X264Preset = Literal["ultrafast", "superfast", "veryfast", "faster", "fast", "medium", "slow", "slower", "veryslow",
                     "placebo"]
LightKind = Literal["sunny", "overcast", "dusk"]
GroundKind = Literal["lawn", "grass", "crops"]


@dataclass(frozen=True)
class Light:
    """A lighting condition, applied when sprites and background are drawn.

    ``sat_scale`` and ``value_scale`` multiply foliage saturation and brightness,
    ``contrast`` (0–1) is how much darker the shaded side of a leaf cluster is, and
    ``tint_rgb`` multiplies every colour (warm at dusk)."""

    kind: str
    sat_scale: float
    value_scale: float
    contrast: float
    tint_rgb: tuple[float, float, float]


LIGHTS: dict[str, Light] = {
    "sunny": Light("sunny", 1.0, 1.0, 0.8, (1.0, 1.0, 1.0)),
    "overcast": Light("overcast", 0.7, 0.85, 0.55, (0.98, 1.0, 1.03)),
    "dusk": Light("dusk", 0.5, 0.62, 0.6, (1.1, 0.96, 0.85)),
}


class RandomizeConfig(StageConfig):
    """Per-session randomisation of look, camera and encoding (ranges are [low, high])."""

    enabled: bool = Field(True, description="Draw each session's look from these ranges (false: the fixed look "
                                            "of the first simulator: sunny, still grass and camera, CRF 23).")
    lighting: dict[LightKind, float] = Field(
        {"sunny": 0.35, "overcast": 0.45, "dusk": 0.2}, description="Relative weights of the lighting kinds.")
    fps: list[float] = Field([24.0, 25.0, 30.0, 60.0], min_length=1,
                             description="Frame rates drawn from (when fps is not set).")
    crf: tuple[int, int] = Field((18, 30), description="x264 CRF range (when crf is not set).")
    x264_presets: list[X264Preset] = Field(["ultrafast", "superfast"], min_length=1,
                                           description="x264 presets drawn from, always with the loop filter on.")
    noise_sigma: tuple[float, float] = Field((0.5, 1.5), description="Sensor noise range, grey levels (1σ).")
    crown_px: tuple[float, float] = Field(
        (40.0, 400.0), description="phase1 crown height, px, drawn once per campaign (one tree filmed from one "
                                   "place; ±8 % per session), capped so the tree fits the frame.")
    crown_per_session: bool = Field(False, description="phase1: draw the crown height per session instead of once "
                                                       "per campaign (many trees filmed from many distances: a "
                                                       "motion model's training data).")
    jitter_px: tuple[float, float] = Field(
        (0.1, 1.0), description="Camera shake (a tripod rocking in gusts, 0.15-0.8 Hz), std of the image offset "
                                "at 30 km/h, px.")
    pans_per_min: float = Field(0.25, ge=0, le=10, description="Slow pans per minute (phase1).")
    pan_frac: tuple[float, float] = Field((0.01, 0.04), description="Pan amplitude / frame width.")
    pan_s: tuple[float, float] = Field((4.0, 12.0), description="Pan duration, s.")
    flicker: tuple[float, float] = Field((0.0, 0.003), description="Exposure flicker, relative gain std per frame.")
    ae_steps_per_min: float = Field(0.5, ge=0, le=30, description="Auto-exposure steps per minute.")
    ae_step: tuple[float, float] = Field((0.03, 0.1), description="Auto-exposure step size, relative gain.")
    ground: dict[GroundKind, float] = Field(
        {"lawn": 0.25, "grass": 0.45, "crops": 0.3}, description="Relative weights of the ground kinds "
                                                                 "(grass and crops wave in the wind).")
    wave_px: tuple[float, float] = Field(
        (2.0, 6.0), description="Waving of grass/crops nearest the camera at 50 km/h, px per 720 rows.")
    cloud_speed: tuple[float, float] = Field(
        (0.5, 2.0), description="Cloud drift at 30 km/h surface wind, px/s per 1280 columns.")
    capture: CaptureConfig = Field(default_factory=CaptureConfig,
                                   description="Cheap cameras (low frame rate and resolution, noise, drift, "
                                               "interlacing, blocking) for a share of sessions; off by default.")

    @field_validator("crf", "noise_sigma", "crown_px", "jitter_px", "pan_frac", "pan_s", "flicker", "ae_step",
                     "wave_px", "cloud_speed")
    @classmethod
    def _ordered(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not 0 <= v[0] <= v[1]:
            raise ValueError(f"a range must satisfy 0 <= low <= high, got {list(v)}")
        return v

    @field_validator("lighting", "ground")
    @classmethod
    def _weights(cls, v: dict[str, float]) -> dict[str, float]:
        if not v or any(w < 0 for w in v.values()) or sum(v.values()) <= 0:
            raise ValueError(f"weights must be non-negative with a positive sum, got {v}")
        return v


@dataclass(frozen=True)
class SessionLook:
    """One session's drawn look (written to scene.json)."""

    light: str
    ground: str
    fps: float
    crf: int
    x264_preset: str
    noise_sigma: float
    crown_frac: float | None  # phase1 crown height / frame height (None: from the preset geometry)
    jitter_px: float
    pans_per_min: float
    pan_frac: tuple[float, float]
    pan_s: tuple[float, float]
    flicker: float
    ae_steps_per_min: float
    ae_step: tuple[float, float]
    wave_px: float
    cloud_speed: float
    capture: CaptureLook | None = None  # a cheap camera (windcam.sim.capture), or None

    def to_dict(self) -> dict[str, object]:
        d = {k: (round(v, 4) if isinstance(v, float) else v) for k, v in asdict(self).items() if k != "capture"}
        return d | ({"capture": self.capture.to_dict()} if self.capture is not None else {})


def _choice(rng: np.random.Generator, weights: Mapping[Any, float]) -> str:
    keys = sorted(weights)
    p = np.array([weights[k] for k in keys], float)
    return str(keys[int(rng.choice(len(keys), p=p / p.sum()))])


def draw_look(rng: np.random.Generator, r: RandomizeConfig, *, fps: float | None, default_fps: float,
              crf: int | None, x264_preset: str | None, noise_sigma: float | None,
              height: int, campaign_rng: np.random.Generator | None = None) -> SessionLook:
    """Draw one session's look; explicit settings (not None) win over the ranges. The crown
    height comes from ``campaign_rng`` (the same for every session of a campaign) times a
    per-session factor of 0.92–1.08 (from ``rng`` alone with ``crown_per_session``). A share
    ``capture.share`` of sessions is filmed by a cheap camera, whose frame rate and CRF then
    replace the drawn ones unless set explicitly."""
    if not r.enabled:
        return SessionLook("sunny", "lawn", fps or default_fps, 23 if crf is None else crf,
                           x264_preset or "ultrafast", 1.0 if noise_sigma is None else noise_sigma, None, 0.0, 0.0,
                           (0.0, 0.0), (1.0, 1.0), 0.0, 0.0, (0.0, 0.0), 0.0, 0.3)
    u = rng.uniform
    light = _choice(rng, r.lighting)
    ground = _choice(rng, r.ground)
    fps_drawn = float(r.fps[int(rng.integers(0, len(r.fps)))])
    crf_drawn = int(rng.integers(r.crf[0], r.crf[1] + 1))
    preset = str(r.x264_presets[int(rng.integers(0, len(r.x264_presets)))])
    sigma = float(u(*r.noise_sigma))
    # crown heights spread evenly in log between the bounds
    crng = campaign_rng if campaign_rng is not None and not r.crown_per_session else rng
    lo, hi = np.log(max(r.crown_px[0], 1.0)), np.log(max(r.crown_px[1], 1.0))
    crown = float(np.exp(crng.uniform(lo, hi))) * float(u(0.92, 1.08)) / height
    look = SessionLook(light, ground, fps or fps_drawn, crf_drawn if crf is None else crf, x264_preset or preset,
                       sigma if noise_sigma is None else noise_sigma, crown, float(u(*r.jitter_px)), r.pans_per_min,
                       r.pan_frac, r.pan_s, float(u(*r.flicker)), r.ae_steps_per_min, r.ae_step,
                       float(u(*r.wave_px)) if ground != "lawn" else 0.0, float(u(*r.cloud_speed)))
    c = r.capture
    if c.share <= 0 or rng.random() >= c.share:  # no draw at all at share 0: earlier campaigns unchanged
        return look
    cam = draw_capture(rng, c, crown_px=crown * height)
    cam_fps = float(c.fps[int(rng.integers(0, len(c.fps)))])
    cam_crf = int(rng.integers(c.crf[0], c.crf[1] + 1))
    return replace(look, fps=fps or cam_fps, crf=cam_crf if crf is None else crf, capture=cam)
