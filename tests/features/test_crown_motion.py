"""windcam.features.crown_motion: a swaying crown moves, a still one with fresh noise does
not, and neither a mirror nor another brightness or contrast changes what it reads."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from windcam.features.crown_motion import FEATURE_NAMES, crown_motion_features

FPS = 20 / 2.7


def _texture(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return cv2.GaussianBlur(rng.integers(40, 220, (160, 160)).astype(np.uint8), (5, 5), 1.5)


def _sway(base: np.ndarray, amplitude_px: float, hz: float = 0.5) -> np.ndarray:
    shifts = np.round(amplitude_px * np.sin(2 * np.pi * hz * np.arange(20) / FPS)).astype(int)
    return np.stack([base[20 + s: 132 + s, 20:132] for s in shifts])


def _still(base: np.ndarray, seed: int, sigma: float = 2.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    crop = base[20:132, 20:132].astype(float)
    return np.stack([np.clip(crop + rng.normal(0, sigma, crop.shape), 0, 255).astype(np.uint8) for _ in range(20)])


def _f(crops: np.ndarray) -> dict[str, float]:
    return dict(zip(FEATURE_NAMES, crown_motion_features(crops, crown_wh_px=(100, 120), fps=FPS), strict=True))


def test_more_sway_reads_more_motion_and_a_noisy_still_reads_almost_none():
    base = _texture(1)
    small, large, still = _f(_sway(base, 2)), _f(_sway(base, 6)), _f(_still(base, 2))
    for name in ("mag_p90", "sway_speed_mean", "sway_disp_std"):
        assert still[name] < 0.2 * small[name] < 0.2 * large[name], name
    assert large["sway_disp_std"] > 2 * small["sway_disp_std"]
    assert small["coherence"] > 0.3 > still["coherence"]  # sway persists from pair to pair, noise does not
    assert 0.3 <= large["sway_peak_hz"] <= 0.7  # the 0.5 Hz sway


@pytest.mark.parametrize("change", ["mirror", "darker", "less contrast", "upside down"])
def test_a_mirror_or_another_brightness_reads_the_same(change):
    clip = _sway(_texture(3), 5)
    other = {"mirror": clip[:, :, ::-1], "upside down": clip[:, ::-1, :],
             "darker": (clip * 0.6).astype(np.uint8),
             "less contrast": (clip.astype(float) * 0.5 + 64).astype(np.uint8)}[change]
    a, b = _f(clip), _f(np.ascontiguousarray(other))
    for name in ("mag_p50", "mag_p90", "sway_speed_mean", "sway_disp_std", "coherence", "diff_over_gradient"):
        assert b[name] == pytest.approx(a[name], rel=0.1, abs=1e-3), name


def test_a_frame_repeated_by_a_slow_camera_is_one_frame():
    clip = _sway(_texture(5), 4)
    doubled = np.repeat(clip[::2], 2, axis=0)  # a camera at half the sampling rate
    assert np.isfinite(crown_motion_features(doubled, crown_wh_px=(100, 120), fps=FPS)).all()
    assert _f(doubled)["coherence"] > 0.3


def test_bad_crops_are_refused():
    with pytest.raises(ValueError, match="crops must be"):
        crown_motion_features(np.zeros((1, 32, 32), np.uint8), crown_wh_px=(10, 10), fps=FPS)


def test_the_box_gives_the_crown_size_and_a_tall_crown_its_aspect():
    f = _f(_sway(_texture(7), 3))
    assert f["log_crown_px"] == pytest.approx(np.log(100))  # the smaller side
    assert f["log_aspect"] == pytest.approx(np.log(1.2))  # height over width: taller than wide is > 0
