"""Where a moving camera's extra motion inside a crown's window comes from (docs/results.md,
"The vehicle"): calm sessions rendered from a tripod and from a vehicle, each crown cropped
along its true path (``windcam.estimate.run.tree_frames``, as the estimate crops it) and
the flow channel's mean over the window's central third read, px per sampled-frame step
at 112 px — as rendered, on a plain grey background, and each crown alone on a plain
background.

    python benchmarks/motion/sweep_sources.py [--days 4] [--every 5]

A crown that barely sways (1.5-2 km/h) should read about the same whatever carries the
camera; what the vehicle adds beyond its lone crown is what sweeps through the window.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

from windcam.clips.spec import ClipSpec
from windcam.config import load_config
from windcam.estimate.run import tree_frames
from windcam.features.flow import FlowParams, flow_magnitude
from windcam.sim.build import build_scene
from windcam.sim.config import SimConfig
from windcam.sim.run import campaign
from windcam.sim.scene import Scene, project, render, truth_table

SPEC = ClipSpec().model_copy(update={"out_size": 112})
CAP = FlowParams().cap_px  # the channel back to px per step
THIRD = SPEC.out_size // 3  # the window's central third: [THIRD, out_size - THIRD)


def calm_config(speed_mps: float, days: int) -> SimConfig:
    """sim_vehicle.yaml at 1.5-2 km/h, from a vehicle or (0 m/s) a tripod."""
    drive = load_config(Path(__file__).with_name("sim_vehicle.yaml"), SimConfig)
    return SimConfig(**drive.model_dump() | {"days": days, "minutes": 0.15, "seed": 41, "vehicle_speed_mps": speed_mps,
                                              "start_date": "2021-03-01", "end_date": "2021-03-31",
                                              "day_mean_range_kmh": (1.5, 2.0)})


def plain(scene: Scene) -> None:
    """A plain grey background with no waving ground."""
    scene.background.fill = lambda out, **_: out.fill(128)  # type: ignore[method-assign]
    scene.wave = None


def centre_flow(scene: Scene, camera: str) -> list[float]:
    """The central-third flow of every crown in view through a whole segment (its true boxes)."""
    proj = project(scene)
    if not proj.visible.any():
        return []
    truth = truth_table(scene, proj)
    frames = [cv2.cvtColor(f, cv2.COLOR_RGB2GRAY) for f in render(scene, proj)]
    t = np.arange(len(frames)) / scene.fps
    n = int(np.ceil(SPEC.clip_s * scene.fps)) + 1
    k = np.round(SPEC.sample_offsets_s() * scene.fps).astype(int)
    out = []
    for a in range(0, len(frames) - n + 1, n):
        seg = truth[truth.frame.isin(a + k)]
        for _, g in seg.groupby("tree_id"):
            box = g.sort_values("frame")[["x1", "y1", "x2", "y2"]].to_numpy()
            whole = box[:, 0].min() >= 1 and box[:, 2].max() <= scene.width - 1 and box[:, 1].min() >= 0
            if len(g) < k.size or not whole:
                continue
            crops, _ = tree_frames(frames[a:a + n], t[a + k], box, t[a:a + n], spec=SPEC, camera=camera, order=2)
            m = flow_magnitude(crops[k]) * CAP
            out.append(float(m[THIRD:-THIRD, THIRD:-THIRD].mean()))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--days", type=int, default=4)
    ap.add_argument("--every", type=int, default=5, help="read every n-th tree alone (each is one render)")
    args = ap.parse_args()
    print("| camera | as rendered | plain background | each crown alone, plain background |")
    print("| --- | --- | --- | --- |")
    for name, speed, camera in (("tripod", 0.0, "fixed"), ("vehicle 6 m/s", 6.0, "moving")):
        cfg = calm_config(speed, args.days)
        plans, syn, _ = campaign(cfg)
        rows: dict[str, list[float]] = {"as": [], "plain": [], "alone": []}
        for plan in plans:
            rows["as"] += centre_flow(build_scene(cfg, plan, syn)[0], camera)
            scene = build_scene(cfg, plan, syn)[0]
            plain(scene)
            rows["plain"] += centre_flow(scene, camera)
            for i in range(0, len(scene.trees), args.every):
                alone = build_scene(cfg, plan, syn)[0]
                plain(alone)
                alone.trees = [alone.trees[i]]
                rows["alone"] += centre_flow(alone, camera)
        cells = [f"{np.mean(v):.2f} ({len(v)})" if v else "–" for v in rows.values()]
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
