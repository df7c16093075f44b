"""Cheap cameras: what webcams, camcorders and phones do to a scene before windcam sees it.

A share of sessions (``randomize.capture.share``; 0 by default, so every earlier campaign
renders as before) is filmed by such a camera, drawn per session independently of the
wind: a low frame rate (5–30 fps), a sensor of a third of the render's size up to all of
it (the frame is rendered, shrunk to the sensor, damaged there and scaled back, so boxes
and crops keep the render's coordinates while the detail is the sensor's), sensor noise
whose level flickers from frame to frame, slow auto-exposure and white-balance drift,
interlacing, MJPEG-like blocking (each frame JPEG-coded at low quality) and x264 at CRF
up to 40. The crown stays at least ``min_crown_px`` sensor pixels tall.

:class:`CaptureCamera` applies one session's :class:`CaptureLook` to its frames in order
(interlacing needs the previous frame).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import cv2
import numpy as np
from pydantic import Field, field_validator

from windcam.config import StageConfig

__all__ = ["CaptureCamera", "CaptureConfig", "CaptureLook", "draw_capture"]


class CaptureConfig(StageConfig):
    """Per-session ranges of a cheap camera's damage (``randomize.capture``; ranges are [low, high])."""

    share: float = Field(
        0.0, ge=0, le=1, description="Share of sessions filmed by a cheap camera (0: none, the simulator as before)."
    )
    fps: list[float] = Field(
        [5.0, 10.0, 10.0, 12.5, 15.0, 15.0, 20.0, 25.0, 30.0],
        min_length=1,
        description="Frame rates drawn from (repeats weigh; webcams: 10 and 15), unless fps is set.",
    )
    scale: tuple[float, float] = Field((0.33, 1.0), description="Sensor size / render size, drawn log-uniform.")
    min_crown_px: float = Field(40.0, ge=8, description="The crown's height on the sensor is kept at least this, px.")
    crf: tuple[int, int] = Field((23, 40), description="x264 CRF range of these sessions, unless crf is set.")
    noise_sigma: tuple[float, float] = Field(
        (0.5, 6.0), description="Sensor noise on the sensor's pixels, grey levels (1σ), drawn log-uniform."
    )
    noise_flicker: tuple[float, float] = Field(
        (0.0, 0.4), description="Relative std of the noise level from frame to frame."
    )
    ae_drift: tuple[float, float] = Field((0.0, 0.08), description="Auto-exposure drift, relative gain amplitude.")
    wb_drift: tuple[float, float] = Field(
        (0.0, 0.06), description="White-balance drift, per-channel relative gain amplitude."
    )
    drift_s: tuple[float, float] = Field((4.0, 30.0), description="Period of the exposure and white-balance drift, s.")
    interlace_share: float = Field(
        0.15,
        ge=0,
        le=1,
        description="Share of these sessions interlaced (rows alternate between this frame and the last).",
    )
    mjpeg_share: float = Field(0.35, ge=0, le=1, description="Share of these sessions JPEG-coded frame by frame.")
    mjpeg_quality: tuple[int, int] = Field((8, 50), description="JPEG quality range (1-100) of those sessions.")

    @field_validator("scale", "crf", "noise_sigma", "noise_flicker", "ae_drift", "wb_drift", "drift_s", "mjpeg_quality")
    @classmethod
    def _ordered(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not 0 <= v[0] <= v[1]:
            raise ValueError(f"a range must satisfy 0 <= low <= high, got {list(v)}")
        return v

    @field_validator("scale")
    @classmethod
    def _scale(cls, v: tuple[float, float]) -> tuple[float, float]:
        if v[0] <= 0 or v[1] > 1:
            raise ValueError(f"scale is the sensor's size over the render's, in (0, 1], got {list(v)}")
        return v


@dataclass(frozen=True)
class CaptureLook:
    """One session's cheap camera (written to scene.json under ``look.capture``)."""

    scale: float  # sensor size / render size
    noise_sigma: float  # grey levels on the sensor, 1σ
    noise_flicker: float  # relative std of the noise level per frame
    ae_amp: float  # exposure drift, relative
    wb_amp: tuple[float, float, float]  # white-balance drift per channel (R, G, B), relative
    drift_s: float  # drift period, s
    drift_phase: tuple[float, float, float, float]  # exposure and R, G, B phases, rad
    interlace: bool
    jpeg_quality: int  # 0: no per-frame JPEG coding
    seed: int  # of the per-frame noise

    def to_dict(self) -> dict[str, object]:
        return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in asdict(self).items()}


def _four(values: np.ndarray) -> tuple[float, float, float, float]:
    return (float(values[0]), float(values[1]), float(values[2]), float(values[3]))


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(np.exp(rng.uniform(np.log(max(lo, 1e-6)), np.log(max(hi, 1e-6)))))


def draw_capture(rng: np.random.Generator, c: CaptureConfig, *, crown_px: float | None) -> CaptureLook:
    """Draw one session's camera; the sensor keeps a crown of ``crown_px`` render pixels at
    least ``c.min_crown_px`` tall (where it can)."""
    scale = _log_uniform(rng, *c.scale)
    if crown_px:
        scale = max(scale, min(1.0, c.min_crown_px / crown_px))
    wb = rng.uniform(*c.wb_drift, size=3)
    return CaptureLook(
        scale=scale,
        noise_sigma=_log_uniform(rng, *c.noise_sigma),
        noise_flicker=float(rng.uniform(*c.noise_flicker)),
        ae_amp=float(rng.uniform(*c.ae_drift)),
        wb_amp=(float(wb[0]), float(wb[1]), float(wb[2])),
        drift_s=float(rng.uniform(*c.drift_s)),
        drift_phase=_four(rng.uniform(0, 2 * np.pi, 4)),
        interlace=bool(rng.random() < c.interlace_share),
        jpeg_quality=int(rng.integers(c.mjpeg_quality[0], c.mjpeg_quality[1] + 1))
        if rng.random() < c.mjpeg_share
        else 0,
        seed=int(rng.integers(0, 2**31 - 1)),
    )


class CaptureCamera:
    """Apply a :class:`CaptureLook` to a session's frames, in order.

    Parameters
    ----------
    look : CaptureLook
    fps : float
        The session's frame rate (times the drift).
    """

    def __init__(self, look: CaptureLook, fps: float) -> None:
        self.look = look
        self.fps = fps
        self._rng = np.random.default_rng(look.seed)
        self._prev: np.ndarray | None = None
        self._i = 0
        self._bank: np.ndarray | None = None  # (k, h + 16, w + 16, 3) unit noise fields, drawn on first use

    def _noise(self, h: int, w: int) -> np.ndarray:
        """A unit-σ noise field (h, w, 3): one of a few drawn fields at a random offset (as
        the scene's own sensor noise), luma-heavy with some chroma."""
        if self._bank is None:
            luma = self._rng.standard_normal((4, h + 16, w + 16, 1), dtype=np.float32)
            chroma = self._rng.standard_normal((4, h + 16, w + 16, 3), dtype=np.float32)
            self._bank = 0.8 * luma + 0.6 * chroma
        k, oy, ox = self._rng.integers(0, 4), self._rng.integers(0, 17), self._rng.integers(0, 17)
        return self._bank[k, oy : oy + h, ox : ox + w]

    def gains(self, i: int) -> np.ndarray:
        """Per-channel gain (R, G, B) of frame ``i``: exposure × white balance, shape (3,)."""
        lk = self.look
        w = 2 * np.pi * i / (self.fps * lk.drift_s)
        ph = np.asarray(lk.drift_phase)
        ae = 1.0 + lk.ae_amp * np.sin(w + ph[0])
        return ae * (1.0 + np.asarray(lk.wb_amp) * np.sin(w * 0.7 + ph[1:]))

    def __call__(self, frame: np.ndarray) -> np.ndarray:
        """One RGB uint8 frame (h, w, 3) as the camera delivers it, same shape."""
        lk = self.look
        h, w = frame.shape[:2]
        sw, sh = max(int(round(w * lk.scale)), 8), max(int(round(h * lk.scale)), 8)
        img = cv2.resize(frame, (sw, sh), interpolation=cv2.INTER_AREA) if (sw, sh) != (w, h) else frame
        sigma = lk.noise_sigma * max(0.0, 1.0 + lk.noise_flicker * float(self._rng.standard_normal()))
        f = img.astype(np.float32) * self.gains(self._i).astype(np.float32)
        if sigma > 0:
            f += np.float32(sigma) * self._noise(sh, sw)
        f += np.float32(0.5)
        out = np.clip(f, 0, 255, out=f).astype(np.uint8)
        if lk.interlace:
            prev, self._prev = self._prev, out.copy()
            if prev is not None:
                out[1::2] = prev[1::2]
        if lk.jpeg_quality:
            ok, buf = cv2.imencode(".jpg", out[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, lk.jpeg_quality])
            out = np.asarray(cv2.imdecode(buf, cv2.IMREAD_COLOR), np.uint8)[..., ::-1]
        self._i += 1
        if (sw, sh) != (w, h):
            out = np.asarray(cv2.resize(out, (w, h), interpolation=cv2.INTER_LINEAR), np.uint8)
        return np.ascontiguousarray(out)
