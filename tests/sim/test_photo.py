"""Photo mode: the vegetation of a real still (a frame of tree_window.mp4) is found and
animated by the tree dynamics; the real background stays where it is."""

from __future__ import annotations

import numpy as np
import pytest

from windcam.errors import ConfigError
from windcam.inspect import inspect_motion, read_footage
from windcam.sim import SimConfig, read_truth, run_sim
from windcam.sim.photo import load_backdrop, vegetation_mask

CROWN = (50, 40, 250, 230)  # the tree in tree_window.mp4's 320x240 frame (tests/inspect)


def test_vegetation_mask_finds_the_tree(tree_video):
    rgb = load_backdrop(tree_video)
    assert rgb.shape == (240, 320, 3)
    mask = vegetation_mask(rgb)
    x1, y1, x2, y2 = CROWN
    inside = mask[y1:y2, x1:x2]
    assert inside.mean() > 0.5  # most of the crown box is vegetation
    assert mask[:, :20].mean() < 0.05  # the dark window frame on the left is not


def test_backdrop_errors_name_the_file(tmp_path):
    with pytest.raises(ConfigError, match="backdrop not found"):
        load_backdrop(tmp_path / "none.png")
    grey = tmp_path / "grey.png"
    import cv2

    cv2.imwrite(str(grey), np.full((64, 64, 3), 128, np.uint8))
    cfg = SimConfig(preset="photo", backdrop=grey, days=1, minutes=0.01)
    with pytest.raises(ConfigError, match="no vegetation"):
        run_sim(cfg, tmp_path / "o")
    from windcam.config import validate_config

    with pytest.raises(ConfigError, match="backdrop"):
        validate_config(SimConfig, {"preset": "photo"}, source="sim.yaml")


def test_photo_mode_moves_the_crown_with_the_wind(tree_video, tmp_path):
    cfg = SimConfig(preset="photo", backdrop=tree_video, days=2, minutes=0.3, seed=4, fps=30,
                    day_mean_range_kmh=(3, 40), randomize={"jitter_px": (0.2, 0.2), "pans_per_min": 0})
    result = run_sim(cfg, tmp_path / "photo")
    flows, backgrounds = {}, {}
    for video, truth_path in zip(result.videos, result.truth, strict=True):
        truth = read_truth(truth_path)
        box = tuple(int(v) for v in truth[["x1", "y1", "x2", "y2"]].median())
        assert box[0] < 60 and box[2] > 240  # the segmented crown spans the tree
        cam = truth.groupby("frame")[["cam_dx_px", "cam_dy_px"]].first().to_numpy()
        report = inspect_motion(read_footage(video), [box], camera_px=cam)
        wind = float(truth["wind_kmh"].mean())
        flows[wind] = report.crowns[0].crown_flow_px_s
        backgrounds[wind] = report.background_over_crown
    calm, windy = sorted(flows)
    assert windy > 20 and calm < 8
    assert flows[windy] > 3 * flows[calm]
    assert backgrounds[windy] < 0.5  # the real background stays still
