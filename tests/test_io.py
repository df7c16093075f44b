"""The atomic-write helper, the UTC formatter and error rendering."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from windcam.cli._common import render_error
from windcam.errors import StationDataError
from windcam.io import atomic_path, write_bytes_atomic, write_json_atomic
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


def test_owned_folder_refuses_a_second_run_while_the_first_holds_it(tmp_path):
    from windcam.errors import ConfigError
    from windcam.io import owned_folder

    with owned_folder(tmp_path / "out", outputs=("a.csv",), command="estimate") as stage:
        with pytest.raises(ConfigError, match=r"another windcam run \(windcam estimate, pid \d+\)"), \
                owned_folder(tmp_path / "out", outputs=("a.csv",), command="estimate"):
            pass
        (stage / "a.csv").write_text("first")
    assert (tmp_path / "out" / "a.csv").read_text() == "first"
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["a.csv"]  # no lock, no stage left


def test_owned_folder_refuses_an_earlier_run_unless_overwrite_then_replaces_it_whole(tmp_path):
    from windcam.errors import ConfigError
    from windcam.io import owned_folder

    out = tmp_path / "out"
    out.mkdir()
    (out / "a.csv").write_text("old")
    (out / "scatter.png").write_text("old plot")
    (out / "mine.txt").write_text("the user's")
    with pytest.raises(ConfigError, match=r"holds an earlier estimate run \(a.csv, scatter.png\).*\(overwrite\)"), \
            owned_folder(out, outputs=("a.csv", "scatter.png"), command="estimate"):
        pass
    with owned_folder(out, outputs=("a.csv", "scatter.png"), overwrite=True, command="estimate") as stage:
        (stage / "a.csv").write_text("new")
        assert (out / "scatter.png").exists()  # the earlier run stays until this one completes
    assert (out / "a.csv").read_text() == "new" and not (out / "scatter.png").exists()
    assert (out / "mine.txt").read_text() == "the user's"


def test_a_failed_run_leaves_nothing(tmp_path):
    from windcam.io import owned_folder

    with pytest.raises(RuntimeError), \
            owned_folder(tmp_path / "new" / "out", outputs=("a.csv",), command="estimate") as stage:
        (stage / "a.csv").write_text("half")
        raise RuntimeError
    assert not (tmp_path / "new" / "out").exists()
    (tmp_path / "kept").mkdir()
    (tmp_path / "kept" / "a.csv").write_text("old")
    with pytest.raises(KeyboardInterrupt), \
            owned_folder(tmp_path / "kept", outputs=("a.csv",), overwrite=True, command="estimate") as stage:
        (stage / "a.csv").write_text("half")
        raise KeyboardInterrupt
    assert sorted(p.name for p in (tmp_path / "kept").iterdir()) == ["a.csv"]
    assert (tmp_path / "kept" / "a.csv").read_text() == "old"


def test_check_out_file(tmp_path):
    from windcam.errors import ConfigError
    from windcam.io import check_out_file

    (tmp_path / "f").write_text("x")
    assert check_out_file(tmp_path / "new" / "w.csv") == tmp_path / "new" / "w.csv"
    with pytest.raises(ConfigError, match="is a folder"):
        check_out_file(tmp_path)
    with pytest.raises(ConfigError, match="f is a file, so no folder"):
        check_out_file(tmp_path / "f" / "w.csv")
