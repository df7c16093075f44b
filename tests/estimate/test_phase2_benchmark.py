"""benchmarks/estimate/phase2.py (docs/results.md's tables) runs end to end on a tiny pair
of campaigns and writes consistent tables: every ablation row, the sweep, the paired ratio."""

import json

import pytest


@pytest.fixture(scope="module")
def campaigns(tmp_path_factory):
    from windcam.sim.config import SimConfig
    from windcam.sim.run import run_sim

    root = tmp_path_factory.mktemp("p2bench")
    for name, speed in (("fixed", 0.0), ("vehicle", 6.0)):
        cfg = SimConfig(preset="phase2", days=2, minutes=0.1, fps=15, width=480, height=270, seed=5,
                        vehicle_speed_mps=speed, start_date="2025-07-01", end_date="2025-07-10")
        run_sim(cfg, root / name)
    return root


def test_phase2_benchmark_writes_every_table(campaigns, tmp_path, bench_script):
    mod = bench_script("estimate/phase2.py")
    assert mod.main([str(campaigns / "fixed"), str(campaigns / "vehicle"), "--out", str(tmp_path), "--threads",
                     "1"]) == 0
    res = json.loads((tmp_path / "results.json").read_text())
    assert list(res["campaigns"]) == ["fixed camera", "vehicle 6 m/s"]
    block = res["campaigns"]["fixed camera"]["station_kmh"]
    rows = {r["row"]: r for r in block["ablation"]}
    assert len(rows) == 7 and rows["segment max, + flow"]["bias_kmh"] >= rows["segment mean, + flow"]["bias_kmh"]
    assert rows["per tree, + flow"]["n"] >= rows["segment weighted, + flow"]["n"] > 0
    assert [s["c_min"] for s in block["sweep"]] == [0.3, 0.4, 0.5, 0.6, 0.7]
    assert 0 < block["fused_over_per_tree"]["value"] < 2
    assert 0 <= block["interval_coverage"]["share_inside"] <= 1
    for name in ("trees.csv", "results.md", "cmin_sweep.png", "per_tree_vs_fused.png"):
        assert (tmp_path / name).stat().st_size > 0


def test_camera_ratio_pairs_the_same_segments():
    import numpy as np
    import pandas as pd

    from windcam.bench.phase2 import camera_ratio

    rng = np.random.default_rng(5)
    n = 40
    station = rng.uniform(5, 40, n)
    base = pd.DataFrame({"video": np.repeat([f"v{k}" for k in range(10)], 4), "segment": np.tile(range(4), 10),
                         "day": np.repeat([f"2025-07-{k + 1:02d}" for k in range(10)], 4), "station_kmh": station,
                         "true_kmh": station})
    fixed = base.assign(wind_kmh=station + rng.choice([-2.0, 2.0], n))
    vehicle = base.assign(wind_kmh=station + rng.choice([-3.0, 3.0], n)).sample(frac=1.0, random_state=1)
    vehicle.loc[vehicle.index[:3], "wind_kmh"] = np.nan  # unread segments drop out of both
    r = camera_ratio(fixed, vehicle, "station_kmh", n_boot=200)
    assert r["value"] == pytest.approx(1.5) and r["ci95_low"] == pytest.approx(1.5)
    assert camera_ratio(fixed, vehicle.assign(wind_kmh=np.nan), "station_kmh")["value"] is None
