"""The atomic-write helper, the UTC formatter and error rendering."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from windcam._io import atomic_path, write_bytes_atomic, write_json_atomic
from windcam.cli._common import render_error
from windcam.errors import StationDataError
from windcam.timeutil import iso_utc


def test_atomic_write_replaces_and_leaves_no_temp(tmp_path):
    target = tmp_path / "a.json"
    write_json_atomic(target, {"b": 1, "a": [1, 2]})
    assert target.read_text() == '{\n  "a": [\n    1,\n    2\n  ],\n  "b": 1\n}\n'
    write_bytes_atomic(target, b"new")
    assert target.read_bytes() == b"new" and [p.name for p in tmp_path.iterdir()] == ["a.json"]


@pytest.mark.parametrize("error", [RuntimeError("disk on fire"), KeyboardInterrupt()])
def test_failure_keeps_the_old_file_and_removes_the_temp(tmp_path, error):
    target = tmp_path / "clip.npy"
    target.write_bytes(b"old")
    with pytest.raises(type(error)), atomic_path(target) as tmp:
        np.save(tmp, np.zeros(3))
        assert tmp.parent == tmp_path and tmp.suffix == ".npy" and tmp.name.startswith(".clip.")
        raise error
    assert target.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["clip.npy"]


def test_iso_utc_forms():
    assert iso_utc(pd.Timestamp("2024-05-01T09:35:12Z")) == "2024-05-01T09:35:12Z"
    assert iso_utc(pd.Timestamp("2024-05-01T04:35:12-05:00")) == "2024-05-01T09:35:12Z"
    assert iso_utc(np.datetime64("2024-05-01T09:35:12.350")) == "2024-05-01T09:35:12.35Z"
    assert iso_utc(1714556112_000_000_001) == "2024-05-01T09:35:12.000000001Z"
    assert iso_utc(1714556112_000_000_000) == "2024-05-01T09:35:12Z"


def test_render_error_maps_named_settings_to_flags_only():
    exc = StationDataError("f.csv: give the offset in hours (lst_offset_h); my_lst_offset_h stays",
                           settings=("lst_offset_h",))
    assert render_error(exc) == "f.csv: give the offset in hours (--lst-offset); my_lst_offset_h stays"
    assert render_error(StationDataError("two\nlines  here")) == "two lines here"
