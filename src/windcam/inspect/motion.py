"""Crown-motion and appearance statistics of a video (``windcam inspect motion``).

The same numbers are computed on real footage and on simulator output, so the simulator
can be judged against real trees, and a user can see whether their footage suits the
method (camera shake, coherent crowns, moving backgrounds). Definitions (also in
``docs/simulator.md``):

- frames are resized to ``width_px`` (320) wide with INTER_AREA and taken as greyscale;
  Farnebäck flow (the seed's parameters) between consecutive frames;
- **camera path**: phase correlation of the ``static`` box between consecutive frames,
  summed into the content's displacement from frame 0 and smoothed over ``camera_smooth_s``
  (1 s); its per-frame increment is subtracted from the flow everywhere;
- **crown pixels**: inside a crown box, where the 7×7 local standard deviation of the
  median frame exceeds 6 grey levels;
- per frame pair and crown: mean flow magnitude (→ ``crown_flow_px_s``, × fps), the share
  of crown pixels moving more than 0.5 px/frame, **coherence** |mean v|² ÷ mean |v|², and
  the mean horizontal flow of the crown's left and right halves (their Pearson
  correlation over the clip is ``left_right_corr``);
- per-pixel Welch spectra of the flow on a 4-px grid of crown pixels, segments of 8 s (or
  the whole clip when shorter): the share of power in 0.15–1 Hz of all power ≥ 0.15 Hz,
  and the peak ÷ median of the summed spectrum above 1 Hz;
- crown displacement = cumulative mean horizontal crown flow; its spectrum's peak
  frequency and log-log slope from the peak up;
- background flow: textured pixels outside every crown box and the static box, ÷ the crown
  flow; colour: HSV saturation, value and value std of the crown pixels in the median
  frame (OpenCV scale 0–255), sky blue − red in the top 15 % of the frame outside the
  crowns; **blockiness**: mean absolute luma step across 8-px block edges ÷ elsewhere, at
  the video's native size.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from pydantic import Field
from scipy import signal

from windcam.config import StageConfig
from windcam.detect.boxes import int_xyxy
from windcam.errors import VideoError
from windcam.features.flow import FlowParams, pair_flow

__all__ = ["CrownStats", "Footage", "MotionParams", "MotionReport", "camera_path", "inspect_motion", "read_footage"]

Box = tuple[int, int, int, int]


class MotionParams(StageConfig):
    """Settings of ``windcam inspect motion`` (defaults: the definitions in the module docstring)."""

    width_px: int = Field(320, ge=32, le=4096, description="Frames are resized to this width (INTER_AREA), px.")
    max_frames: int | None = Field(None, ge=3, description="Use only the first frames (default: all).")
    texture_std: float = Field(6.0, ge=0, description="Crown pixels: 7x7 local std of the median frame above, grey.")
    texture_win: int = Field(7, ge=3, le=31, description="Window of the local std, px.")
    moving_px: float = Field(0.5, gt=0, description="A pixel 'moves' above this flow, px per frame.")
    grid_px: int = Field(4, ge=1, le=32, description="Grid step of the per-pixel spectra, px.")
    welch_s: float = Field(8.0, gt=0, description="Welch segment length, s (the clip's length when shorter).")
    low_band_hz: tuple[float, float] = Field((0.15, 1.0), description="The sway band, Hz.")
    camera_smooth_s: float = Field(1.0, ge=0, description="Moving-average window of the camera path, s.")
    block_px: int = Field(8, ge=2, le=64, description="Codec block size for blockiness, px.")
    sky_frac: float = Field(0.15, gt=0, le=1, description="Top share of the frame taken as sky.")
    flow: FlowParams = Field(default_factory=lambda: FlowParams(threads=1))


@dataclass(frozen=True)
class Footage:
    """What the statistics need from a video: greyscale frames at the working width, the
    median RGB frame, a few native-size luma frames, timing and scale."""

    grey: np.ndarray  # (T, H, W) uint8 at width_px
    median_rgb: np.ndarray  # (H, W, 3) uint8
    native_luma: np.ndarray  # (k, Hn, Wn) uint8, for blockiness
    fps: float
    scale: float  # working px per native px


def read_footage(path: str | Path, params: MotionParams | None = None) -> Footage:
    """Decode ``path`` once (PyAV, presentation order) into a :class:`Footage`."""
    from windcam.video.reader import iter_frames, luma, probe

    p = params or MotionParams()
    info = probe(path)
    scale = p.width_px / info.width
    size = (p.width_px, max(int(round(info.height * scale)), 2))
    grey: list[np.ndarray] = []
    rgb: list[np.ndarray] = []
    native: list[np.ndarray] = []
    times: list[float] = []
    for t, frame in iter_frames(path):
        y = luma(frame)
        grey.append(cv2.resize(y, size, interpolation=cv2.INTER_AREA))
        if len(rgb) < 200:
            rgb.append(cv2.resize(frame.to_ndarray(format="rgb24"), size, interpolation=cv2.INTER_AREA))
        if len(native) < 30:
            native.append(np.ascontiguousarray(y))
        times.append(t)
        if p.max_frames and len(grey) >= p.max_frames:
            break
    if len(grey) < 3:
        raise VideoError(f"{path}: {len(grey)} frames; motion statistics need at least 3")
    fps = (len(times) - 1) / (times[-1] - times[0]) if times[-1] > times[0] else info.fps
    return Footage(np.stack(grey), np.median(np.stack(rgb), axis=0).astype(np.uint8), np.stack(native), float(fps),
                   scale)


def camera_path(grey: np.ndarray, static: Box, fps: float, *, smooth_s: float = 1.0) -> np.ndarray:
    """The image content's displacement from frame 0 (px, positive = right/down), shape
    (T, 2), from phase correlation of the ``static`` box (working px) between consecutive
    frames, smoothed over ``smooth_s``."""
    x1, y1, x2, y2 = static
    win = cv2.createHanningWindow((x2 - x1, y2 - y1), cv2.CV_64F)
    steps = [np.zeros(2)]
    prev = grey[0, y1:y2, x1:x2].astype(np.float64)
    for frame in grey[1:]:
        cur = frame[y1:y2, x1:x2].astype(np.float64)
        (dx, dy), _ = cv2.phaseCorrelate(prev, cur, win)
        steps.append(np.array([dx, dy]))
        prev = cur
    path = np.cumsum(np.stack(steps), axis=0)
    k = max(int(round(smooth_s * fps)), 1)
    if k > 1:
        from scipy.ndimage import uniform_filter1d

        path = uniform_filter1d(path, size=k, axis=0, mode="nearest")
    return path


@dataclass(frozen=True)
class CrownStats:
    """The statistics of one crown box (see the module docstring for each definition)."""

    box: Box
    pixels: int
    crown_flow_px_s: float
    moving_share: float
    coherence: float
    left_right_corr: float
    low_band_share: float
    peak_over_median_hi: float
    displacement_peak_hz: float
    displacement_slope: float
    saturation: float
    value: float
    value_std: float
    #: Mean crown flow of each frame pair, px/s (not written by ``to_dict``).
    flow_px_s: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False, compare=False)


@dataclass(frozen=True)
class MotionReport:
    """All statistics of a video; ``crowns`` holds one entry per crown box."""

    video: str
    frames: int
    fps: float
    width_px: int
    crowns: list[CrownStats]
    background_over_crown: float
    camera_path_std_px: float
    sky_blue_minus_red: float
    blockiness: float

    def to_dict(self) -> dict[str, object]:
        out = asdict(self)
        for crown in out["crowns"]:
            crown.pop("flow_px_s", None)
        return out


def _scaled(box: Box, scale: float, shape: tuple[int, int]) -> Box:
    h, w = shape
    x1, y1, x2, y2 = (int(round(v * scale)) for v in box)
    x1, x2 = max(0, min(x1, w)), max(0, min(x2, w))
    y1, y2 = max(0, min(y1, h)), max(0, min(y2, h))
    if x2 - x1 < 4 or y2 - y1 < 4:
        raise VideoError(f"box {list(box)} leaves less than 4x4 px inside the frame")
    return x1, y1, x2, y2


def _texture(median: np.ndarray, win: int, thresh: float) -> np.ndarray:
    f = median.astype(np.float32)
    mean = cv2.blur(f, (win, win))
    var = np.maximum(cv2.blur(f * f, (win, win)) - mean * mean, 0)
    return np.sqrt(var) > thresh


class _CrownAccumulator:
    """Per-pair aggregates of one crown: what the statistics are computed from."""

    def __init__(self, box: Box, mask: np.ndarray, grid_px: int) -> None:
        self.box = box
        x1, y1, x2, y2 = box
        self.mask = np.zeros_like(mask)
        self.mask[y1:y2, x1:x2] = mask[y1:y2, x1:x2]
        cx = (x1 + x2) // 2
        self.left = self.mask.copy()
        self.left[:, cx:] = False
        self.right = self.mask & ~self.left
        grid = np.zeros_like(mask)
        grid[::grid_px, ::grid_px] = True
        self.grid = self.mask & grid
        self.mag: list[float] = []
        self.moving: list[float] = []
        self.coh: list[float] = []
        self.lu: list[float] = []
        self.ru: list[float] = []
        self.mu: list[float] = []
        self.samples: list[Any] = []

    def add(self, r: np.ndarray, moving_px: float) -> None:
        v = r[self.mask]
        mag = np.hypot(v[:, 0], v[:, 1])
        self.mag.append(float(mag.mean()))
        self.moving.append(float((mag > moving_px).mean()))
        mean = v.mean(axis=0)
        self.coh.append(float((mean @ mean) / max(float((mag**2).mean()), 1e-12)))
        self.lu.append(float(r[self.left][:, 0].mean()) if self.left.any() else np.nan)
        self.ru.append(float(r[self.right][:, 0].mean()) if self.right.any() else np.nan)
        self.mu.append(float(mean[0]))
        self.samples.append(r[self.grid])


def _spectral(acc: _CrownAccumulator, fps: float, p: MotionParams) -> tuple[float, float, float, float]:
    """(low-band share, peak/median above 1 Hz, displacement peak Hz, displacement slope)."""
    series = np.stack(acc.samples)  # (pairs, points, 2)
    n = series.shape[0]
    nper = int(min(max(round(p.welch_s * fps), 8), n))
    f, pxx = signal.welch(series, fs=fps, nperseg=nper, axis=0, detrend="constant")
    total = pxx.sum(axis=(1, 2))  # summed over points and components
    lo, hi = p.low_band_hz
    above = f >= lo
    band = (f >= lo) & (f < hi)
    share = float(total[band].sum() / total[above].sum()) if total[above].sum() > 0 else math.nan
    high = f > 1.0
    peak_med = float(total[high].max() / np.median(total[high])) if high.sum() >= 3 else math.nan
    disp = np.cumsum(acc.mu)
    fd, pd_ = signal.welch(disp, fs=fps, nperseg=nper, detrend="linear")
    ok = fd > 0
    fd, pd_ = fd[ok], pd_[ok]
    k = int(np.argmax(pd_))
    up = (fd >= fd[k]) & (fd <= min(5.0, fps / 2)) & (pd_ > 0)
    slope = float(np.polyfit(np.log(fd[up]), np.log(pd_[up]), 1)[0]) if up.sum() >= 3 else math.nan
    return share, peak_med, float(fd[k]), slope


def _colour(acc: _CrownAccumulator, hsv: np.ndarray) -> tuple[float, float, float]:
    px = hsv[acc.mask].astype(np.float64)
    return float(px[:, 1].mean()), float(px[:, 2].mean()), float(px[:, 2].std())


def _blockiness(luma: np.ndarray, block: int) -> float:
    f = luma.astype(np.float32)
    ratios = []
    for axis in (2, 1):
        d = np.abs(np.diff(f, axis=axis)).mean(axis=tuple(a for a in (0, 1, 2) if a != axis))
        idx = np.arange(d.size)
        edge = (idx + 1) % block == 0
        if edge.any() and (~edge).any() and d[~edge].mean() > 0:
            ratios.append(float(d[edge].mean() / d[~edge].mean()))
    return float(np.mean(ratios)) if ratios else math.nan


def _sky(rgb: np.ndarray, crowns: list[Box], frac: float) -> float:
    h = max(int(round(rgb.shape[0] * frac)), 1)
    keep = np.ones(rgb.shape[:2], bool)
    for x1, y1, x2, y2 in crowns:
        keep[y1:y2, x1:x2] = False
    keep[h:] = False
    if not keep.any():
        return math.nan
    px = rgb[keep].astype(np.float64)
    return float(px[:, 2].mean() - px[:, 0].mean())


def inspect_motion(footage: Footage, crowns: list[Box], *, static: Box | None = None,
                   camera_px: np.ndarray | None = None, params: MotionParams | None = None,
                   video: str = "") -> MotionReport:
    """Every statistic of the module docstring for ``crowns`` (boxes in native video px).

    Parameters
    ----------
    footage : Footage
        From :func:`read_footage`.
    crowns : list of (x1, y1, x2, y2)
        Crown boxes, native px.
    static : (x1, y1, x2, y2), optional
        A box of still scenery for the camera path (native px).
    camera_px : ndarray (T, 2), optional
        The camera path itself (content displacement from frame 0, native px), e.g. the
        simulator's truth; wins over ``static``.
    """
    p = params or MotionParams()
    grey, fps, s = footage.grey, footage.fps, footage.scale
    shape = grey.shape[1:]
    if not crowns:
        raise VideoError(f"{video}: give at least one crown box")
    boxes = [_scaled(b, s, shape) for b in crowns]
    if camera_px is not None:
        path = np.asarray(camera_px, float)[: grey.shape[0]] * s
    elif static is not None:
        path = camera_path(grey, _scaled(static, s, shape), fps, smooth_s=p.camera_smooth_s)
    else:
        path = np.zeros((grey.shape[0], 2))
    median = np.median(grey, axis=0).astype(np.uint8)
    texture = _texture(median, p.texture_win, p.texture_std)
    accs = [_CrownAccumulator(b, texture, p.grid_px) for b in boxes]
    for acc in accs:
        if not acc.mask.any():
            raise VideoError(f"{video}: crown box {list(acc.box)} (working px) holds no textured pixel")
    background = texture.copy()
    for x1, y1, x2, y2 in boxes + ([_scaled(static, s, shape)] if static is not None else []):
        background[y1:y2, x1:x2] = False
    bg = []
    for i in range(grey.shape[0] - 1):
        r = pair_flow(grey[i], grey[i + 1], p.flow) - (path[i + 1] - path[i]).astype(np.float32)
        for acc in accs:
            acc.add(r, p.moving_px)
        if background.any():
            bg.append(float(np.hypot(r[background][:, 0], r[background][:, 1]).mean()))
    hsv = cv2.cvtColor(footage.median_rgb, cv2.COLOR_RGB2HSV)
    stats = []
    for acc in accs:
        share, peak_med, peak_hz, slope = _spectral(acc, fps, p)
        lu, ru = np.array(acc.lu), np.array(acc.ru)
        lr = float(np.corrcoef(lu, ru)[0, 1]) if np.isfinite(lu).all() and lu.std() > 0 and ru.std() > 0 else math.nan
        sat, val, val_std = _colour(acc, hsv)
        stats.append(CrownStats(int_xyxy(acc.box), int(acc.mask.sum()), float(np.mean(acc.mag)) * fps,
                                float(np.mean(acc.moving)), float(np.mean(acc.coh)), lr, share, peak_med, peak_hz,
                                slope, sat, val, val_std, np.asarray(acc.mag) * fps))
    crown_flow = float(np.mean([np.mean(a.mag) for a in accs]))
    cam_std = float(path[:, 0].std() + path[:, 1].std()) / s if (static is not None or camera_px is not None) \
        else math.nan
    return MotionReport(video, int(grey.shape[0]), fps, p.width_px, stats,
                        float(np.mean(bg) / crown_flow) if bg and crown_flow > 0 else math.nan, cam_std,
                        _sky(footage.median_rgb, boxes, p.sky_frac), _blockiness(footage.native_luma, p.block_px))
