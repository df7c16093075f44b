"""`windcam inspect motion`: real footage against an independent implementation, and
synthetic motion with known answers."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from windcam.cli import main
from windcam.inspect import MotionParams, inspect_motion, read_footage
from windcam.inspect.motion import Footage, camera_path


def test_tree_window_agrees_with_an_independent_implementation(tree_video):
    """Crown 50,40,250,230, static box 0,0,60,240, first 56 frames (a hand enters after):
    the figures an independent implementation of the same definitions measured."""
    params = MotionParams(max_frames=56)
    report = inspect_motion(read_footage(tree_video, params), [(50, 40, 250, 230)], static=(0, 0, 60, 240),
                            params=params)
    crown = report.crowns[0]
    assert report.frames == 56 and report.fps == pytest.approx(15.0)
    assert crown.crown_flow_px_s == pytest.approx(3.9, abs=1.0)
    assert crown.coherence == pytest.approx(0.08, abs=0.04)
    assert crown.left_right_corr == pytest.approx(0.50, abs=0.15)
    assert report.camera_path_std_px == pytest.approx(0.15, abs=0.15)


def texture(seed: int, h: int = 120, w: int = 160) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = cv2.GaussianBlur(rng.random((h, w)).astype(np.float32) * 255, (0, 0), 1.5)
    return cv2.normalize(img, None, 20, 235, cv2.NORM_MINMAX)


def shifted(img: np.ndarray, dx: float, dy: float) -> np.ndarray:
    m = np.float32([[1, 0, dx], [0, 1, dy]])
    return np.clip(cv2.warpAffine(img, m, img.shape[::-1], flags=cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT),
                   0, 255).astype(np.uint8)


def footage(frames: np.ndarray, fps: float = 25.0) -> Footage:
    rgb = np.repeat(np.median(frames, axis=0).astype(np.uint8)[..., None], 3, axis=2)
    return Footage(frames, rgb, frames[:10], fps, 1.0)


def test_rigid_sway_is_coherent_and_both_halves_agree():
    base = texture(1)
    t = np.arange(100) / 25.0
    x = 2.0 * np.sin(2 * np.pi * 0.4 * t)  # a 0.4 Hz sway of 2 px
    frames = np.stack([shifted(base, xi, 0.0) for xi in x])
    report = inspect_motion(footage(frames), [(30, 20, 130, 100)], params=MotionParams(welch_s=4.0))
    c = report.crowns[0]
    assert c.coherence > 0.9 and c.left_right_corr > 0.95
    assert c.displacement_peak_hz == pytest.approx(0.4, abs=0.15)
    assert c.low_band_share > 0.9  # all the motion is sway
    speed = np.abs(np.diff(x)).mean() * 25.0
    assert c.crown_flow_px_s == pytest.approx(speed, rel=0.15)


def test_camera_shake_is_measured_and_removed():
    base = texture(2)
    rng = np.random.default_rng(3)
    path = np.cumsum(rng.normal(0, 0.6, (80, 2)), axis=0)
    path -= path[0]
    frames = np.stack([shifted(base, dx, dy) for dx, dy in path])  # a still scene, a shaking camera
    measured = camera_path(frames, (0, 0, 160, 120), 25.0, smooth_s=0.0)
    # phase correlation's sub-pixel steps are good to a few tenths of a pixel; the path's spread is right
    np.testing.assert_allclose(np.diff(measured, axis=0), np.diff(path, axis=0), atol=0.5)
    assert measured[:, 0].std() == pytest.approx(path[:, 0].std(), rel=0.15)
    shaken = inspect_motion(footage(frames), [(30, 20, 130, 100)], params=MotionParams(camera_smooth_s=0.0))
    fixed = inspect_motion(footage(frames), [(30, 20, 130, 100)], static=(0, 0, 160, 120),
                           params=MotionParams(camera_smooth_s=0.0))
    assert fixed.crowns[0].crown_flow_px_s < 0.35 * shaken.crowns[0].crown_flow_px_s
    assert fixed.camera_path_std_px == pytest.approx(path[:, 0].std() + path[:, 1].std(), rel=0.2)


def test_blockiness_sees_8px_blocks():
    smooth = np.stack([texture(k) for k in range(4)]).astype(np.uint8)
    blocks = np.stack([0.7 * np.kron(texture(k, 15, 20), np.ones((8, 8))) + 0.3 * texture(k + 9)
                       for k in range(4)]).astype(np.uint8)  # flat 8-px blocks plus a little texture
    params = MotionParams()
    a = inspect_motion(footage(smooth), [(30, 20, 130, 100)], params=params)
    b = inspect_motion(footage(blocks), [(30, 20, 130, 100)], params=params)
    assert a.blockiness == pytest.approx(1.0, abs=0.08) and b.blockiness > 2


def test_cli_json_and_bad_box(tree_video, capsys):
    code = main(["inspect", "motion", str(tree_video), "--crown", "50,40,250,230", "--static", "0,0,60,240",
                 "--max-frames", "20", "--json"])
    out = capsys.readouterr().out
    assert code == 0 and json.loads(out)["crowns"][0]["box"] == [50, 40, 250, 230]
    assert main(["inspect", "motion", str(tree_video), "--crown", "50,40,20,230"]) == 2
    assert "expected x1,y1,x2,y2" in capsys.readouterr().err
