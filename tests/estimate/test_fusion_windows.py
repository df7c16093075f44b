import numpy as np
import pytest

from windcam.estimate.fusion import fuse
from windcam.estimate.windows import crop_windows


def test_weighted_mean_trusts_confident_trees():
    f = fuse(np.array([10.0, 30.0]), np.array([0.9, 0.1]))
    assert f.wind_kmh == pytest.approx(12.0) and f.n_trees == 2
    assert fuse(np.array([10.0, 30.0]), np.array([0.9, 0.1]), method="mean").wind_kmh == pytest.approx(20.0)
    assert fuse(np.array([10.0, 30.0]), np.array([0.9, 0.1]), method="max").wind_kmh == 30.0


def test_interval_covers_the_truth_about_95_percent_for_equal_trees():
    rng = np.random.default_rng(0)
    hits = 0
    for _ in range(2000):
        v = 20 + rng.normal(0, 3, 5)
        f = fuse(v, np.ones(5))
        hits += f.lo_kmh <= 20 <= f.hi_kmh
    assert 0.93 <= hits / 2000 <= 0.97


def test_one_tree_has_no_interval_and_none_has_no_estimate():
    one = fuse(np.array([12.0]), np.array([0.7]))
    assert one.wind_kmh == pytest.approx(12.0) and np.isnan(one.lo_kmh) and np.isnan(one.hi_kmh)
    none = fuse(np.zeros(0), np.zeros(0))
    assert none.n_trees == 0 and np.isnan(none.wind_kmh)
    with pytest.raises(ValueError):
        fuse(np.array([1.0, 2.0]), np.array([0.5]))


def test_fixed_camera_window_is_the_padded_median_box():
    t = np.arange(10) * 0.135
    boxes = np.array([[100, 50, 200, 250]] * 10, float) + np.random.default_rng(1).normal(0, 1, (10, 4))
    win = crop_windows(t, boxes, t, frame_wh=(640, 360), margin=0.1)
    assert (win == win[0]).all()  # held fixed
    assert win[0].tolist() == pytest.approx([90, 30, 210, 270], abs=2)


def test_moving_camera_window_follows_the_drift_not_the_sway():
    t = np.linspace(0, 2.7, 20)
    drift = 40 * t  # the vehicle: 40 px/s
    sway = 3 * np.sin(2 * np.pi * 1.5 * t)  # the crown
    x1 = 100 + drift + sway
    boxes = np.stack([x1, np.full(20, 50), x1 + 80, np.full(20, 210)], axis=1)
    win = crop_windows(t, boxes, t, frame_wh=(640, 360), camera="moving", margin=0.0)
    centre = (win[:, 0] + win[:, 2]) / 2
    assert np.abs(centre - (140 + drift)).max() < 4  # the drift is removed ...
    residual = (x1 + 40) - centre
    assert np.std(residual) > 1.5  # ... the sway stays inside the crop
    clipped = crop_windows(t, boxes + [600, 0, 600, 0], t, frame_wh=(640, 360), camera="moving")
    assert clipped[:, 2].max() <= 640 and (clipped[:, 2] - clipped[:, 0] >= 2).all()


def test_report_leaves_out_metrics_of_variation_when_the_station_is_flat():
    import pandas as pd

    from windcam.estimate.report import render_estimate_report

    iv = {"value": 1.0, "ci95_low": 0.5, "ci95_high": 1.5}
    regression = {"mae_kmh": iv, "r2": iv, "pearson_r": iv, "mae_over_baseline": iv, "bin_accuracy": iv}
    meta = {"video": "v.mp4", "clip_s": 2.7, "n_frames": 20, "model": "m", "detector": "d", "fusion": "weighted",
            "c_min": 0.4, "keep_share": 0.75}
    metrics = {"segments": 3, "resampling": "block", "regression": regression}

    def page(labels):
        seg = pd.DataFrame({"wind_kmh": [20.0, 25.0, 30.0], "n_trees": [3, 3, 3], "reason": ["", "", ""],
                            "station_wind_kmh": labels})
        return render_estimate_report(meta, seg, [], metrics)

    flat, varied = page([22.9, 22.92, 22.95]), page([10.0, 20.0, 30.0])
    assert ">mean absolute error, km/h<" in flat and ">R²<" not in flat and ">Pearson r<" not in flat
    assert "barely changes" in flat
    assert ">R²<" in varied and "error ÷ the baseline" in varied and "barely changes" not in varied


def test_moving_window_path_ignores_boxes_cut_by_the_frame_edge():
    from windcam.estimate.windows import window_path

    t = np.linspace(0, 2.7, 20)
    x1 = -30 + 40 * t  # a crown 80 px wide entering at the left edge at 40 px/s
    true = np.stack([x1, np.full(20, 50), x1 + 80, np.full(20, 210)], axis=1)
    seen = true.copy()
    seen[:, 0] = np.maximum(seen[:, 0], 0)  # what a detector reports: the box cut by the edge
    centre, size = window_path(t, seen, t, frame_wh=(640, 360), camera="moving")
    assert np.abs(centre[:, 0] - (x1 + 40)).max() < 0.5
    assert np.abs(size[:, 0] - 80).max() < 0.5
    fixed_c, fixed_s = window_path(t, seen, t, frame_wh=(640, 360), camera="fixed")
    assert (fixed_s == fixed_s[0]).all()


def test_warp_crop_is_subpixel_keeps_its_size_past_the_edge_and_matches_preprocess():
    from windcam.features.transform import preprocess, warp_crop

    rng = np.random.default_rng(3)
    img = rng.integers(0, 256, (90, 160), dtype=np.uint8)
    whole = warp_crop(img, (80.0, 45.0), (80.0, 45.0), 64)
    assert np.abs(whole.astype(int) - preprocess(img, (0, 0, 160, 90), 64).astype(int)).max() <= 1
    ramp = np.tile(np.arange(160, dtype=np.float32), (90, 1))
    a = warp_crop(ramp, (60.0, 45.0), (20.0, 20.0), 40)
    b = warp_crop(ramp, (60.5, 45.0), (20.0, 20.0), 40)
    assert np.mean(b - a) == pytest.approx(0.5, abs=0.1)  # half a pixel to the right
    past = warp_crop(ramp, (5.0, 45.0), (20.0, 20.0), 40)
    assert past.shape == (40, 40) and (past[:, :15] == 0).all()  # the edge column repeats


def test_moving_crops_hold_a_crown_still_as_it_enters_the_frame():
    from windcam.clips.spec import ClipSpec
    from windcam.estimate.run import tree_frames

    rng = np.random.default_rng(5)
    crown = rng.integers(30, 226, (60, 60), dtype=np.uint8)
    t = np.arange(20) * 0.135
    x = -25 + 3 * np.arange(20)  # enters at the left, 3 px per sampled frame
    frames, boxes = [], []
    for xi in x:
        f = np.full((120, 200), 128, np.uint8)
        lo = max(xi, 0)
        f[30:90, lo:xi + 60] = crown[:, lo - xi:]
        frames.append(f)
        boxes.append([lo, 30, xi + 60, 90])
    spec = ClipSpec(out_size=60, crop_margin=0.0)
    crops, _ = tree_frames(frames, t, np.array(boxes, float), t, spec=spec, camera="moving", order=2)
    whole = x >= 0
    spread = np.abs(crops[whole].astype(int) - crops[whole][-1].astype(int)).mean()
    assert spread < 3  # the crown stays put in its window once it is in view
