"""The shipped detector (package assets): present, small, finds the real tree, and its
ONNX and PyTorch forms agree."""

import json

import av
import numpy as np
import pytest

from tests.conftest import DATA, fixture_path
from windcam.detect import DEFAULT_DETECTOR, DetectConfig, open_detector, resolve_weights
from windcam.detect.boxes import iou_matrix


@pytest.fixture(scope="module")
def tree_frames():
    with av.open(str(fixture_path(DATA / "video" / "tree_window.mp4"))) as c:
        return [f.to_ndarray(format="bgr24") for f in c.decode(video=0)]


@pytest.fixture(scope="module")
def sim_frames(tmp_path_factory):
    from windcam.sim.config import SimConfig
    from windcam.sim.run import run_sim

    cfg = SimConfig(preset="phase2", days=2, minutes=0.02, fps=10, width=1280, height=720, seed=77,
                    start_date="2025-03-01", end_date="2025-09-30")
    result = run_sim(cfg, tmp_path_factory.mktemp("shipped") / "sim")
    frames = []
    for video in result.videos:
        with av.open(str(video)) as c:
            frames += [f.to_ndarray(format="bgr24") for f in c.decode(video=0)][::4]
    return frames


def test_shipped_files_are_small_and_named_default():
    pt, onnx = DEFAULT_DETECTOR.with_suffix(".pt"), DEFAULT_DETECTOR.with_suffix(".onnx")
    assert (pt.stat().st_size + onnx.stat().st_size) <= 20e6
    assert resolve_weights("default") == ("onnx", onnx)
    assert resolve_weights("default", "yolo") == ("yolo", pt)
    assert resolve_weights("yolo") == ("yolo", pt) and resolve_weights("onnx") == ("onnx", onnx)


@pytest.mark.parametrize("backend", ["yolo", "onnx"])
def test_shipped_model_finds_the_real_tree(tree_frames, backend):
    box = np.array([json.loads(fixture_path(DATA / "video" / "tree_window_box.json").read_text())["xyxy"]], float)
    found = open_detector("default", backend=backend).detect(tree_frames)
    hits = [len(d) > 0 and iou_matrix(d.xyxy, box).max() >= 0.5 for d in found]
    assert np.mean(hits) >= 0.9


def test_onnx_and_pytorch_agree(sim_frames, tree_frames):
    frames = sim_frames + tree_frames[::10]
    cfg = DetectConfig()
    a = open_detector("default", backend="yolo", cfg=cfg).detect(frames)
    b = open_detector("default", backend="onnx", cfg=cfg).detect(frames)
    boxes = 0
    for da, db in zip(a, b, strict=True):
        assert len(da) == len(db)
        if len(da):
            assert iou_matrix(da.xyxy, db.xyxy).max(axis=1).min() >= 0.98
            np.testing.assert_allclose(np.sort(da.confidence), np.sort(db.confidence), atol=0.01)
            boxes += len(da)
    assert boxes >= 20
