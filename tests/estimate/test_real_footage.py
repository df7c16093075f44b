"""The estimate on real footage (tests/data/video/tree_window.mp4), with the training-free
and the shipped detectors: every output written, the tree found."""

import json

import pandas as pd
import pytest

from tests.conftest import TREE_VIDEO, fixture_path
from windcam.estimate.video import estimate_video


@pytest.mark.parametrize(("detector", "backend"), [("vegetation", "auto"), ("default", "yolo"),
                                                    ("default", "onnx")])
def test_estimate_on_the_real_tree(tiny_motion_model, tmp_path, detector, backend):
    out = tmp_path / "e"
    result = estimate_video(fixture_path(TREE_VIDEO), out, model=tiny_motion_model, detector=detector,
                            detector_backend=backend, backend="torch", start_utc="2024-06-01T12:00:00Z")
    for name in ("segments.csv", "trees.csv", "segments.json", "annotated.mp4", "report.html", "series.png"):
        assert (out / name).stat().st_size > 0, name
    seg = pd.read_csv(out / "segments.csv")
    assert len(seg) == 1 and seg["n_trees"][0] >= 1  # 4.5 s: one segment, the tree tracked through it
    assert seg["t_start_utc"][0] == "2024-06-01T12:00:00Z"
    assert set(result.seconds) >= {"survey", "decode", "crop", "flow", "cnn", "write"}  # the crown map route
    assert json.loads((out / "crowns.json").read_text())["route"] == "map"


@pytest.mark.parametrize("detector", ["yolo", "onnx", "vegetation"])
def test_shipped_models_read_the_calm_real_tree_as_calm(tmp_path, detector):
    """The shipped motion-cnn on the real tree (a calm day behind a window) through the CLI
    as a user types it: a light-air reading, Beaufort 0-2 (below 12 km/h)."""
    from windcam.cli import main

    out = tmp_path / "e"
    assert main(["estimate", str(fixture_path(TREE_VIDEO)), "--detector", detector, "--start-utc",
                 "2024-06-01T12:00:00Z", "--no-video", "--out", str(out)]) == 0
    seg = pd.read_csv(out / "segments.csv")
    assert seg["n_trees"][0] == 1 and 0 <= seg["wind_kmh"][0] < 12


def test_readings_above_the_shipped_models_range_are_called_a_lower_bound(tmp_path, monkeypatch, caplog,
                                                                          tiny_motion_model):
    """The default reader reads a lower bound above the strongest wind it was trained on
    (its header's label_max_kmh), the shipped CNN above SHIPPED_LOWER_BOUND_KMH (it reads
    storms at ~45 km/h): a segment above it is said to be a lower bound (log, segments.json,
    report); a model of your own makes no claim."""
    import windcam.models.shipped as shipped
    from windcam.models.checkpoint import read_header

    video = fixture_path(TREE_VIDEO)
    estimate_video(video, tmp_path / "calm", start_utc="2024-06-01T12:00:00Z", annotate=False)
    doc = json.loads((tmp_path / "calm" / "segments.json").read_text())
    trained_to = read_header(shipped.resolve_motion_model("default")[1])["label_max_kmh"]
    assert doc["lower_bound_kmh"] == doc["trained_to_kmh"] == trained_to >= 100
    assert doc["segments_above_lower_bound"] == 0
    assert "Strong wind" not in (tmp_path / "calm" / "report.html").read_text()
    monkeypatch.setattr(shipped, "SHIPPED_LOWER_BOUND_KMH", -1.0)  # the calm tree's reading is then "above" it
    with caplog.at_level("WARNING"):
        cnn = estimate_video(video, tmp_path / "strong", model="default-cnn", start_utc="2024-06-01T12:00:00Z",
                             annotate=False)
    doc = json.loads((tmp_path / "strong" / "segments.json").read_text())
    assert doc["segments_above_lower_bound"] == int(cnn.segments["wind_kmh"].notna().sum()) == 1
    assert "read these as 'at least'" in caplog.text
    report = (tmp_path / "strong" / "report.html").read_text()
    assert "Strong wind:</b> 1 segment(s) read above -1 km/h" in report and "about 45 km/h" in report
    estimate_video(video, tmp_path / "own", model=tiny_motion_model, backend="torch",
                   start_utc="2024-06-01T12:00:00Z", annotate=False)
    doc = json.loads((tmp_path / "own" / "segments.json").read_text())
    assert doc["lower_bound_kmh"] is None and doc["segments_above_lower_bound"] == 0
