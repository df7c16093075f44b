"""Start times from file names (property test over the built-in patterns), sidecars, errors."""

from __future__ import annotations

import datetime as dt
import json

import pandas as pd
import pytest
from hypothesis import given
from hypothesis import strategies as st

from windcam.errors import VideoError
from windcam.video.names import parse_start_utc, start_time_for

moments = st.datetimes(min_value=dt.datetime(1990, 1, 1), max_value=dt.datetime(2090, 1, 1)).map(
    lambda d: d.replace(microsecond=0))


@given(moments, st.sampled_from(["{:%Y%m%dT%H%M%SZ}", "cam1_{:%Y-%m-%d_%H-%M-%S}", "VID_{:%Y%m%d_%H%M%S}",
                                 "{:%Y%m%d%H%M%S}_front", "run {:%Y-%m-%dT%H:%M:%S}"]))
def test_builtin_patterns_round_trip(when, fmt):
    assert parse_start_utc(fmt.format(when) + ".mp4") == pd.Timestamp(when, tz="UTC")


def test_user_pattern_and_errors(tmp_path):
    assert parse_start_utc("site3-01.05.2024-0935.mp4", pattern="site3-%d.%m.%Y-%H%M") == pd.Timestamp(
        "2024-05-01T09:35Z")
    with pytest.raises(VideoError, match=r"tree_window.mp4.*tried YYYYMMDDTHHMMSSZ"):
        parse_start_utc("tree_window.mp4")
    with pytest.raises(VideoError, match="name_pattern"):
        parse_start_utc("x.mp4", pattern="%Y")


def test_explicit_and_sidecar(tmp_path):
    v = tmp_path / "tree_window.mp4"
    v.write_bytes(b"")
    assert start_time_for(v, explicit={"tree_window.mp4": "2024-05-01T12:00:00Z"}) == pd.Timestamp("2024-05-01T12:00Z")
    (tmp_path / "tree_window.json").write_text(json.dumps({"start_utc": "2024-05-02T01:02:03+01:00"}))
    assert start_time_for(v) == pd.Timestamp("2024-05-02T00:02:03Z")
    (tmp_path / "tree_window.json").write_text("{}")
    with pytest.raises(VideoError, match="start_utc"):
        start_time_for(v)


def test_sidecar_crop(tmp_path):
    import json

    from windcam.errors import VideoError
    from windcam.video.names import sidecar_crop

    video = tmp_path / "20240601T120000Z.mp4"
    assert sidecar_crop(video) is None
    video.with_suffix(".json").write_text(json.dumps({"start_utc": "2024-06-01T12:00:00Z"}))
    assert sidecar_crop(video) is None
    video.with_suffix(".json").write_text(json.dumps({"crop_xyxy": [10, 20, 110, 220]}))
    assert sidecar_crop(video) == (10, 20, 110, 220)
    video.with_suffix(".json").write_text(json.dumps({"crop_xyxy": [10, 20.5, 110]}))
    with pytest.raises(VideoError, match="four whole pixel numbers"):
        sidecar_crop(video)
