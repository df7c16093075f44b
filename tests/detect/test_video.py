import json

import av
import numpy as np
import pandas as pd
import pytest

from tests.conftest import TREE_VIDEO, fixture_path
from windcam.detect.video import frame_name, sample_frames, sample_times


def test_sample_times_spread_over_all_videos():
    plan = sample_times([9.9, 30.0], every_s=5.0, max_frames=None)
    assert plan == [[0, 5], [0, 5, 10, 15, 20, 25, 30]]
    capped = sample_times([10.0, 30.0], every_s=1.0, max_frames=8)
    assert sum(map(len, capped)) == 8
    assert len(capped[1]) > len(capped[0]) > 0  # in proportion to length


def test_frames_are_named_by_utc_time_with_sidecars(tmp_path):
    video = fixture_path(TREE_VIDEO)
    start = pd.Timestamp("2024-06-01T12:00:00Z")
    written = sample_frames([video], tmp_path, starts_utc=[start], every_s=1.0, size=(640, 480))
    assert [p.name for p in written] == [f"2024060{1}T12000{s}.000Z_tree_window.jpg" for s in range(5)]
    import cv2

    assert cv2.imread(str(written[2])).shape == (480, 640, 3)
    meta = json.loads(written[2].with_suffix(".json").read_text())
    assert meta["time_utc"] == "2024-06-01T12:00:02Z"
    assert meta["video"] == str(video) and meta["pts_s"] == pytest.approx(2.0, abs=1 / 15)
    assert frame_name(pd.Timestamp("2024-06-01T12:00:02.25Z"), video) == "20240601T120002.250Z_tree_window"


def test_cli_frames_then_run_vegetation(tmp_path):
    from windcam.cli import main

    video = fixture_path(TREE_VIDEO)
    assert main(["detector", "frames", str(video), "--out", str(tmp_path / "f"), "--fps", "2", "--max", "4",
                 "--start-utc", "2024-06-01T12:00:00Z"]) == 0
    assert len(list((tmp_path / "f").glob("*.jpg"))) == 4
    assert main(["detector", "run", "vegetation", str(video), "--out", str(tmp_path / "r")]) == 0
    rows = np.loadtxt(tmp_path / "r" / "detections.txt", delimiter=",", ndmin=2)
    assert rows.shape[1] == 10 and set(rows[:, 1]) == {-1}
    frames = np.unique(rows[:, 0])
    assert len(frames) >= 0.9 * 68 and frames.min() >= 1 and frames.max() <= 68
    with av.open(str(tmp_path / "r" / "annotated.mp4")) as c:
        decoded = [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]
    assert len(decoded) == 68 and decoded[0].shape == (240, 320, 3)
    # the green box edge is drawn: some pixels are much greener than the source ever is
    g = decoded[10].astype(int)
    assert ((g[..., 1] > 180) & (g[..., 0] < 110) & (g[..., 2] < 110)).sum() > 200


def test_cli_errors_are_one_line(tmp_path, capsys):
    from windcam.cli import main

    assert main(["detector", "run", str(tmp_path / "nope.pt"), str(fixture_path(TREE_VIDEO)),
                 "--out", str(tmp_path / "r")]) != 0
    err = capsys.readouterr().err
    assert "never downloads" in err and "Traceback" not in err
