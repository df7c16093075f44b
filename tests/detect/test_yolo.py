"""YOLO training, evaluation, export and the two YOLO backends, all with the network blocked."""

import json

import numpy as np
import pytest

from windcam.detect import DetectConfig, open_detector
from windcam.detect.dataset import read_split
from windcam.errors import DetectorError


@pytest.fixture(scope="module")
def sim_yolo(tmp_path_factory):
    from windcam.sim.config import SimConfig
    from windcam.sim.run import run_sim

    root = tmp_path_factory.mktemp("simyolo")
    cfg = SimConfig(preset="phase2", days=3, minutes=0.05, fps=10, width=320, height=180, seed=5,
                    start_date="2024-05-01", end_date="2024-05-20")
    run_sim(cfg, root / "sim", export_yolo=root / "yolo", yolo_every_s=0.5)
    return root / "yolo" / "data.yaml"


@pytest.fixture(scope="module")
def trained(sim_yolo, tmp_path_factory):
    """One epoch at 320 px from the yolov8n architecture (no weights anywhere)."""
    from windcam.detect.train import train_detector

    out = tmp_path_factory.mktemp("det") / "run"
    best = train_detector(sim_yolo, out, epochs=1, imgsz=320, batch=4, threads=2, plots=True)
    return best


def test_training_is_offline(sim_yolo, tmp_path, network_attempts):
    from windcam.detect.train import train_detector

    best = train_detector(sim_yolo, tmp_path / "run", epochs=1, imgsz=320, batch=4, threads=1, plots=True)
    assert best.is_file() and (tmp_path / "run" / "results.csv").is_file()
    # plots were drawn (the font Ultralytics wants was there) and nothing reached out
    assert (tmp_path / "run" / "results.png").is_file()
    assert network_attempts == []
    from windcam.detect.yolo import YoloDetector

    frames = [np.full((180, 320, 3), 128, np.uint8)]
    YoloDetector(best, DetectConfig(imgsz=320)).detect(frames)
    assert network_attempts == []


def test_eval_cli_writes_json(trained, sim_yolo, tmp_path, capsys):
    from windcam.cli import main

    out = tmp_path / "m.json"
    assert main(["detector", "eval", str(trained), str(sim_yolo), "--imgsz", "320", "--out", str(out)]) == 0
    printed = json.loads(capsys.readouterr().out)
    saved = json.loads(out.read_text())
    assert printed == saved
    assert {"map50", "map50_95", "precision", "recall"} <= set(saved)
    assert 0 <= saved["map50_95"] <= saved["map50"] <= 1
    assert saved["frames"] == len(read_split(sim_yolo, "val"))


def test_export_and_reload_match_pytorch_outputs(trained, sim_yolo):
    import cv2
    import torch

    from windcam.detect import export_detector
    from windcam.detect.boxes import letterbox, rect_shape
    from windcam.detect.onnx import OnnxDetector
    from windcam.detect.yolo import load_yolo

    onnx = export_detector(trained, imgsz=320)
    assert onnx.suffix == ".onnx" and onnx.is_file()
    frame = cv2.imread(str(read_split(sim_yolo, "train")[0].image))
    img, _ = letterbox(frame, rect_shape(*frame.shape[:2], 320))  # dynamic axes: 192x320, not 320x320
    x = np.ascontiguousarray(img[None, :, :, ::-1].transpose(0, 3, 1, 2), np.float32) / 255
    detector = OnnxDetector(onnx, DetectConfig(imgsz=320))
    got = detector.session.run(None, {detector.input_name: x})[0]
    net = load_yolo(trained).model.float().eval()
    with torch.inference_mode():
        want = net(torch.from_numpy(x))[0].numpy()
    assert got.shape == want.shape == (1, 5, 192 * 320 // 64 + 192 * 320 // 256 + 192 * 320 // 1024)
    np.testing.assert_allclose(got, want, rtol=1e-3, atol=1e-3)


def test_weights_are_never_downloaded(tmp_path):
    with pytest.raises(DetectorError, match="never downloads"):
        open_detector(tmp_path / "yolov8n.pt")
    with pytest.raises(DetectorError, match="expected 'default', 'vegetation'"):
        open_detector("yolov8n")


def test_exporting_the_shipped_detector_leaves_its_files_alone(tmp_path, monkeypatch):
    import hashlib

    from windcam.detect import DEFAULT_DETECTOR, export_detector

    shipped = DEFAULT_DETECTOR.with_suffix(".onnx")
    before = hashlib.sha256(shipped.read_bytes()).hexdigest()
    monkeypatch.chdir(tmp_path)
    onnx = export_detector("default", imgsz=160)
    assert onnx == tmp_path / "tree-yolov8n.onnx" and onnx.is_file()
    assert hashlib.sha256(shipped.read_bytes()).hexdigest() == before  # the old code traced over it
    assert sorted(p.name for p in DEFAULT_DETECTOR.parent.iterdir()) == sorted(
        f"tree-yolov8n.{s}" for s in ("onnx", "onnx.provenance.json", "pt", "pt.provenance.json"))
