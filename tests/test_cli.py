"""The CLI: one red line and exit codes for errors, the weather sub-commands."""

from __future__ import annotations

import json
import subprocess
import sys

import pandas as pd
import pytest

from windcam.cli import main

PG = "en_climate_hourly_BC_1096453_01-2022_P1H.csv"


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_show_json(capsys, eccc_dir):
    code, out, _ = run(capsys, "weather", "show", str(eccc_dir / PG), "--json")
    assert code == 0
    info = json.loads(out)
    assert info["rows"] == 744 and info["calm"] == 72 and info["first_utc"] == "2022-01-01T08:00:00Z"
    assert info["station"] == "PRINCE GEORGE AIRPORT AUTO" and info["cadence_s"] == 3600


def test_show_table_and_plot(capsys, eccc_dir, tmp_path):
    png = tmp_path / "w.png"
    code, out, _ = run(capsys, "weather", "show", str(eccc_dir / "hourly_data_2019.csv"), "--plot", str(png))
    assert code == 0 and "OTTAWA CDA RCS" in out and "325" in out and "UTC-5" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_parse_writes_exact_columns(capsys, eccc_dir, tmp_path):
    out_csv = tmp_path / "s.csv"
    code, _, _ = run(capsys, "weather", "parse", str(eccc_dir / "test_climate_data.csv"),
                     "--lst-offset", "-5", "--out", str(out_csv))
    assert code == 0
    frame = pd.read_csv(out_csv)
    assert list(frame.columns) == ["time_utc", "wind_kmh", "gust_kmh", "dir_deg", "flag"]
    assert frame["time_utc"].iloc[0] == "2013-01-01T05:00:00Z" and len(frame) == 2160


def test_data_error_is_one_red_line_exit_1(capsys, eccc_dir):
    code, out, err = run(capsys, "weather", "show", str(eccc_dir / "en_climate_daily_ON_6106001_2019_P1D.csv"))
    assert code == 1 and "daily data" in err and "Traceback" not in err
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and out == ""


def test_missing_offset_error_names_the_flag_library_names_the_setting(capsys, eccc_dir):
    from windcam.errors import StationDataError
    from windcam.weather import read_station_file

    code, _, err = run(capsys, "weather", "show", str(eccc_dir / "test_climate_data.csv"))
    assert code == 1 and "(--lst-offset)" in err and "lst_offset_h" not in err and len(err.splitlines()) == 1
    with pytest.raises(StationDataError) as info:
        read_station_file(eccc_dir / "test_climate_data.csv")
    assert "(lst_offset_h)" in str(info.value) and "--" not in str(info.value)


def test_library_messages_name_no_cli_flags():
    """Flags belong to the CLI: no library module spells one in a message."""
    import re
    from pathlib import Path

    import windcam

    root = Path(windcam.__file__).parent
    flag = re.compile(r"""["'][^"'\n]*(?<![\w-])--[a-z][a-z-]+""")
    offenders = [f"{p.relative_to(root)}:{i}" for p in root.rglob("*.py") if "cli" not in p.parts
                 for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
                 if flag.search(line) and ("Error(" in line or "warning(" in line or "f\"" in line)]
    assert offenders == []


def test_config_error_exit_2(capsys, eccc_dir, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("weather:\n  lst_ofset_h: -5\n")
    code, _, err = run(capsys, "weather", "show", str(eccc_dir / PG), "--config", str(cfg))
    assert code == 2 and "did you mean 'lst_offset_h'" in err
    code, _, err = run(capsys, "weather", "show", str(eccc_dir / PG), "--lst-offset", "-30")
    assert code == 2 and "[-12, 14]" in err


def test_usage_error_exit_2(capsys):
    code, _, err = run(capsys, "weather", "show")
    assert code == 2
    code, _, err = run(capsys, "weather", "fetch", "--out", "x", "--start", "2024-01-01", "--end", "2024-01-02")
    assert code == 2 and "--climate-id" in err
    code, _, err = run(capsys, "weather", "fetch", "--out", "x", "--climate-id", "1", "--start", "2024-02-01",
                       "--end", "2024-01-02")
    assert code == 2 and "ends (--end) on 2024-01-02, before it starts (--start) on 2024-02-01" in err


def test_show_counts_absent_months_and_lists_gaps(capsys, eccc_dir, tmp_path):
    """January and March of one station, February absent: absent hours are missing, the
    gap is listed, and max_gap_s (weather config) decides what counts as a gap."""
    from windcam.weather import read_station_file, write_plain_csv

    jan = read_station_file(eccc_dir / PG)
    mar = jan.data.copy()
    mar.index = mar.index + pd.Timedelta(days=59)
    write_plain_csv(jan, tmp_path / "jan.csv")
    write_plain_csv(type(jan)(data=mar, station=jan.station), tmp_path / "mar.csv")
    code, out, _ = run(capsys, "weather", "show", str(tmp_path / "jan.csv"), str(tmp_path / "mar.csv"), "--json")
    info = json.loads(out)
    assert code == 0 and info["rows"] == 2 * 744 and info["absent_rows"] == 59 * 24 - 744
    assert info["missing"] == info["expected_rows"] - info["valid"] and info["gaps"] == 1
    assert info["gap_list"][0] == ["2022-02-01T07:00:00Z", "2022-03-01T08:00:00Z"]
    cfg = tmp_path / "w.yaml"
    cfg.write_text(f"weather:\n  max_gap_s: {40 * 86400}\n")
    code, out, _ = run(capsys, "weather", "show", str(tmp_path / "jan.csv"), str(tmp_path / "mar.csv"), "--json",
                       "--config", str(cfg))
    assert code == 0 and json.loads(out)["gaps"] == 0 and json.loads(out)["max_gap_s"] == 40 * 86400


def test_fetch_cli(capsys, http_server, eccc_dir, tmp_path):
    from tests.conftest import Reply

    http_server.script("/climate_data/bulk_data_e.html", Reply(body=(eccc_dir / PG).read_bytes()))
    code, out, _ = run(capsys, "weather", "fetch", "--climate-id", "1096453", "--start", "2022-01-01",
                       "--end", "2022-01-31", "--out", str(tmp_path), "--base-url", http_server.url)
    assert code == 0 and "en_climate_hourly_1096453_01-2022_P1H.csv" in out


def test_console_script_debug_shows_traceback(eccc_dir):
    bad = str(eccc_dir / "en_climate_daily_ON_6106001_2019_P1D.csv")
    plain = subprocess.run([sys.executable, "-m", "windcam.cli", "weather", "show", bad],
                           capture_output=True, text=True, check=False)
    assert plain.returncode == 1 and "Traceback" not in plain.stderr
    debug = subprocess.run([sys.executable, "-m", "windcam.cli", "--debug", "weather", "show", bad],
                           capture_output=True, text=True, check=False)
    assert debug.returncode != 0 and "Traceback" in debug.stderr


@pytest.mark.parametrize(("args", "expanded"), [
    (["estimate", "v.mp4", "--station", "a.csv", "b.csv", "--out", "e"],
     ["estimate", "v.mp4", "--station", "a.csv", "--station", "b.csv", "--out", "e"]),
    (["estimate", "--station", "a.csv", "b.XML", "v.mp4", "w.mp4", "--out", "e"],  # videos after keep their place
     ["estimate", "--station", "a.csv", "--station", "b.XML", "v.mp4", "w.mp4", "--out", "e"]),
    (["calibrate", "runs/a", "--station", "s", "b.csv", "runs/b"],  # the flag's own value may have any name
     ["calibrate", "runs/a", "--station", "s", "--station", "b.csv", "runs/b"]),
    (["estimate", "--station", "a.csv", "--station", "b.csv"],
     ["estimate", "--station", "a.csv", "--station", "b.csv"]),
    (["track", "--", "--station", "a.csv", "b.csv"], ["track", "--", "--station", "a.csv", "b.csv"]),
    (["estimate", "--station"], ["estimate", "--station"]),
])
def test_several_station_files_after_one_flag(args, expanded):
    from windcam.cli import expand_multi_value

    assert expand_multi_value(args) == expanded


def test_station_glob_after_one_flag_reaches_the_command(capsys, eccc_dir, tmp_path):
    """`estimate VIDEO --station jan.csv feb.csv`: both months are read (the label at 07:30 UTC
    on 1 February lies between the last hour of one file and the first of the other)."""
    from tests.conftest import TREE_VIDEO, fixture_path

    files = [str(eccc_dir / f"en_climate_hourly_BC_1096453_0{m}-2022_P1H.csv") for m in (1, 2)]
    code, _, err = run(capsys, "estimate", str(fixture_path(TREE_VIDEO)), "--station", *files, "--start-utc",
                       "2022-02-01T07:30:00Z", "--no-video", "--out", str(tmp_path / "e"))
    assert code == 0, err
    seg = pd.read_csv(tmp_path / "e" / "segments.csv")
    assert seg["station_wind_kmh"].notna().all()


def test_tables_off_a_terminal_are_plain_full_lines(capsys, eccc_dir):
    code, out, _ = run(capsys, "weather", "show", str(eccc_dir / PG))
    assert code == 0 and not any(ch in out for ch in "│┃━─╭╰")
    line = next(li for li in out.splitlines() if li.lstrip().startswith("UTC range"))
    assert "2022-01-01T08:00:00Z → 2022-02-01T07:00:00Z" in line


def test_a_train_only_module_on_the_core_install_names_the_extra(capsys, monkeypatch, tmp_path):
    import windcam.estimate.pipeline as pipeline

    def missing(*args, **kwargs):
        raise ModuleNotFoundError("No module named 'ultralytics'", name="ultralytics")

    monkeypatch.setattr(pipeline, "open_estimate_detector", missing)
    monkeypatch.setattr("windcam.estimate.video.open_estimate_detector", missing)
    from tests.conftest import TREE_VIDEO, fixture_path

    code, _, err = run(capsys, "estimate", str(fixture_path(TREE_VIDEO)), "--detector", "yolo", "--out",
                       str(tmp_path / "e"))
    assert code == 1 and "[train] extra" in err and "ultralytics" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "e").exists()
