"""The label maps behind benchmarks/detector/vegetation_ceiling.py line up with the rendered trees."""

import dataclasses

import numpy as np

from windcam.sim.build import build_scene
from windcam.sim.config import SimConfig
from windcam.sim.run import campaign
from windcam.sim.scene import render

CFG = SimConfig(preset="phase2", days=1, minutes=0.01, fps=10, width=320, height=180, seed=5,
                start_date="2024-06-01", end_date="2024-06-02")


def _scene():
    plans, syn, _ = campaign(CFG)
    return build_scene(CFG, plans[0], syn)[0]


def test_tree_labels_are_where_the_rendered_frame_shows_trees(bench_script):
    mod = bench_script("detector/vegetation_ceiling.py")
    scene = _scene()
    labels = list(mod.tree_labels(scene))
    frames = [f.copy() for f in render(scene)]
    # the same scene without its trees (same sky, ground, camera path and sensor noise)
    bare = [f.copy() for f in render(dataclasses.replace(scene, trees=[], placement=None))]
    assert len(labels) == len(frames) == scene.n_frames
    for label, frame, empty in zip(labels, frames, bare, strict=True):
        change = np.abs(frame.astype(int) - empty.astype(int)).max(axis=2)
        tree = label >= 0
        # every labelled pixel shows a tree there (a label 2 px off: 0.91), and the pixels a
        # tree clearly changed are labelled (but for its half-transparent rim)
        assert (change[tree] > 8).mean() > 0.98
        assert tree[change > 40].mean() > 0.88


def test_crown_labels_keep_the_crowns_of_the_exported_frames(bench_script):
    mod = bench_script("detector/vegetation_ceiling.py")
    labels = mod.crown_labels(CFG, every_s=0.5)
    assert sorted(i for _, i in labels) == [0, 5]
    for crown in labels.values():
        assert len(np.unique(crown[crown >= 0])) > 3
