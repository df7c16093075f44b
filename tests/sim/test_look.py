"""Per-session randomisation: the ``randomize:`` ranges, explicit settings winning, the
camera offset in the truth matching the rendered image, exposure and encoder draws."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from windcam.config import validate_config
from windcam.errors import ConfigError
from windcam.sim import SimConfig, run_sim
from windcam.sim.run import build_scene, campaign
from windcam.sim.scene import project, render, truth_table

STILL = {"lighting": {"sunny": 1}, "ground": {"lawn": 1}, "cloud_speed": (0, 0), "flicker": (0, 0),
         "ae_steps_per_min": 0}


def test_unknown_randomize_key_is_named_with_a_suggestion():
    with pytest.raises(ConfigError, match="jitter_px"):
        validate_config(SimConfig, {"randomize": {"jiter_px": [0, 1]}}, source="test.yaml")


def test_bad_ranges_and_weights_are_refused():
    with pytest.raises(ConfigError, match="low <= high"):
        validate_config(SimConfig, {"randomize": {"crf": [30, 18]}}, source="t")
    with pytest.raises(ConfigError, match="weights"):
        validate_config(SimConfig, {"randomize": {"lighting": {"sunny": -1}}}, source="t")


def test_draws_cover_the_ranges_and_explicit_settings_win(tmp_path):
    cfg = SimConfig(preset="phase1", days=12, minutes=0.01, seed=3, width=160, height=96)
    plans, syn, _ = campaign(cfg)
    looks = [build_scene(cfg, p, syn)[1].look for p in plans]
    assert {lk["fps"] for lk in looks} <= {24.0, 25.0, 30.0, 60.0} and len({lk["fps"] for lk in looks}) >= 3
    assert all(18 <= lk["crf"] <= 30 for lk in looks) and len({lk["crf"] for lk in looks}) >= 4
    assert len({lk["light"] for lk in looks}) == 3 and len({lk["ground"] for lk in looks}) >= 2
    crowns = np.array([lk["crown_frac"] for lk in looks])
    assert crowns.max() / crowns.min() <= 1.08 / 0.92 + 1e-6  # one tree per campaign, reframed
    fixed = SimConfig(**(cfg.model_dump() | {"fps": 25.0, "crf": 20, "x264_preset": "superfast"}))
    for p in plans[:3]:
        lk = build_scene(fixed, p, syn)[1].look
        assert (lk["fps"], lk["crf"], lk["x264_preset"]) == (25.0, 20, "superfast")


def test_scene_json_records_each_session_look(tmp_path):
    run_sim(SimConfig(preset="phase1", days=2, minutes=0.02, seed=1, width=160, height=96), tmp_path / "s")
    sessions = json.loads((tmp_path / "s" / "scene.json").read_text())["sessions"]
    assert all({"light", "ground", "fps", "crf", "x264_preset", "jitter_px"} <= set(s["look"]) for s in sessions)


def _shift(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Displacement of ``b``'s content relative to ``a``: phase correlation, refined to
    0.05 px by the least-squares translation (cv2.warpAffine) over the inner part."""
    (dx, dy), _ = cv2.phaseCorrelate(a.astype(np.float64), b.astype(np.float64), cv2.createHanningWindow(
        a.shape[::-1], cv2.CV_64F))
    af, bf = a.astype(np.float32), b.astype(np.float32)
    af, bf = (af - af.mean()) / af.std(), (bf - bf.mean()) / bf.std()  # exposure drifts
    mx, my = int(abs(dx)) + 4, int(abs(dy)) + 4
    inner = (slice(my, -my), slice(mx, -mx))
    best, err = (dx, dy), np.inf
    for ox in np.arange(-0.6, 0.61, 0.05):
        for oy in np.arange(-0.6, 0.61, 0.05):
            m = np.float32([[1, 0, dx + ox], [0, 1, dy + oy]])
            e = float(np.mean((cv2.warpAffine(af, m, af.shape[::-1], flags=cv2.INTER_LINEAR)[inner] - bf[inner]) ** 2))
            if e < err:
                best, err = (dx + ox, dy + oy), e
    return np.array(best)


def test_truth_camera_offset_is_the_image_displacement():
    """Shake and pans move the rendered background by exactly the truth's cam_dx/dy_px
    (content displacement from frame 0, positive = right/down)."""
    cfg = SimConfig(preset="phase1", days=1, minutes=0.5, seed=2, width=320, height=180, fps=30, noise_sigma=0,
                    occluders_per_min=0, defocus_per_min=0, day_mean_range_kmh=(30, 30),
                    randomize=STILL | {"jitter_px": (1.0, 1.0), "pans_per_min": 6, "pan_s": (2, 3),
                                       "pan_frac": (0.03, 0.04), "crown_px": (60, 60)})
    plans, syn, _ = campaign(cfg)
    scene, _ = build_scene(cfg, plans[0], syn)
    proj = project(scene)
    truth = truth_table(scene, proj)
    frames = [cv2.cvtColor(f, cv2.COLOR_RGB2GRAY) for f in render(scene, proj)]
    x1 = int(truth["x1"].min()) - 8
    x2 = int(truth["x2"].max()) + 8
    band = slice(100, 180)  # tree line and lawn, away from the drifting sky
    cols = slice(8, x1) if x1 - 8 >= 64 else slice(x2, 312)  # clear of the tree, wide enough
    assert cols.stop - cols.start >= 64
    ref = frames[0][band, cols]
    cam = truth.groupby("frame")[["cam_dx_px", "cam_dy_px"]].first().to_numpy()
    assert np.ptp(cam[:, 0]) > 5  # a pan happened
    for i in range(37, len(frames), 37):
        cur = frames[i][band, cols]
        assert _shift(ref, cur) == pytest.approx(cam[i], abs=0.15)


def test_exposure_flicker_and_steps_change_brightness():
    from windcam.sim.build import exposure_gain
    from windcam.sim.look import RandomizeConfig, draw_look

    look = draw_look(np.random.default_rng(0), RandomizeConfig(flicker=(0.004, 0.004), ae_steps_per_min=20),
                     fps=30.0, default_fps=30.0, crf=None, x264_preset=None, noise_sigma=None, height=360)
    t = np.arange(1800) / 30.0
    gain = exposure_gain(look, 1.0, np.random.default_rng(1), t)
    steps = np.abs(np.diff(gain))
    assert 0.002 < np.median(steps) < 0.01  # flicker frame to frame
    assert np.abs(gain[-1] / gain[0] - 1) > 0.01 or steps.max() > 0.01  # auto-exposure moved
