"""The watch's durable log and its source kinds."""

from __future__ import annotations

import pandas as pd
import pytest

from windcam.errors import VideoError
from windcam.watch.sink import COLUMNS, SegmentLog
from windcam.watch.sources import classify_source


def _row(t: str, wind: float = 5.0) -> dict:
    return {"t_start_utc": t, "t_end_utc": t, "wind_kmh": wind, "lo_kmh": float("nan"), "hi_kmh": float("nan"),
            "n_trees": 1, "reason": ""}


def test_rows_are_appended_and_a_torn_last_line_is_cut_off(tmp_path):
    log = SegmentLog(tmp_path)
    log.append(_row("2024-06-01T12:00:00Z", 4.0))
    log.append(_row("2024-06-01T12:00:02.7Z", 6.0))
    log.close()
    with (tmp_path / "segments.csv").open("a") as f:
        f.write("2024-06-01T12:00:05.4Z,2024-06-01T12:00:0")  # a crash in the middle of a write
    log = SegmentLog(tmp_path)  # a restarted watch appends after the last whole line
    log.append(_row("2024-06-01T12:10:00Z", 8.0))
    log.close()
    table = pd.read_csv(tmp_path / "segments.csv")
    assert list(table.columns) == list(COLUMNS)
    assert table["wind_kmh"].tolist() == [4.0, 6.0, 8.0] and table["lo_kmh"].isna().all()


def test_the_log_rotates_at_each_new_utc_day(tmp_path):
    log = SegmentLog(tmp_path)
    log.append(_row("2024-06-01T23:59:58Z"))
    log.append(_row("2024-06-02T00:00:01Z"))
    log.close()
    log = SegmentLog(tmp_path)  # the day is read back from the file after a restart
    log.append(_row("2024-06-03T00:00:01Z"))
    log.close()
    assert pd.read_csv(tmp_path / "segments-2024-06-01.csv")["t_start_utc"].tolist() == ["2024-06-01T23:59:58Z"]
    assert pd.read_csv(tmp_path / "segments-2024-06-02.csv")["t_start_utc"].tolist() == ["2024-06-02T00:00:01Z"]
    assert pd.read_csv(tmp_path / "segments.csv")["t_start_utc"].tolist() == ["2024-06-03T00:00:01Z"]


@pytest.mark.parametrize(("source", "kind"), [("rtsp://cam.local:554/stream", "stream"),
                                              ("HTTP://127.0.0.1:8000/live.ts", "stream"),
                                              ("udp://239.0.0.1:1234", "stream")])
def test_source_kinds(source, kind):
    assert classify_source(source).kind == kind


def test_files_folders_and_nothing(tmp_path):
    (tmp_path / "a.ts").write_bytes(b"x")
    assert classify_source(str(tmp_path)).kind == "folder"
    assert classify_source(str(tmp_path / "a.ts")).kind == "file"
    with pytest.raises(VideoError, match="not a stream URL"):
        classify_source(str(tmp_path / "nothing.mp4"))
