"""Every bad input we know of, as a command a user would type, with the exit code and the
message they must see. ``tests/test_reliability.py`` runs each one (in a subprocess, under
a timeout: a hang fails); run this file to regenerate the table in ``docs/reliability.md``:

    .venv/bin/python -m tests.reliability_cases      (from the repository root)
"""

from __future__ import annotations

import os
import random
import shutil
import socket
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from tests.conftest import write_plain_station

ROOT = Path(__file__).resolve().parents[1]

DATA = ROOT / "tests" / "data"
PG = DATA / "eccc" / "en_climate_hourly_BC_1096453_01-2022_P1H.csv"
TREE = DATA / "video" / "tree_window.mp4"
TIMEOUT_S = 120
#: A failed start (a bad option, an unreadable source, a port in use) ends within this, s.
FAILED_START_S = 5.0
START = "2024-06-01T12:00:00Z"
AT_LEAST_ONE = "Input should be greater than or equal to 1"


@dataclass(frozen=True)
class Case:
    """One bad input: how to set it up, the command, and what must happen."""

    group: str
    what: str
    setup: Callable[[Path], list[str]]  # makes files under the folder, returns the windcam arguments
    code: int
    expect: str  # a fragment of the message (stdout or stderr)
    absent: tuple[str, ...] = ()  # paths (relative to the folder) that must not exist afterwards
    core: bool = False  # run on the core install (torch, torchvision, Ultralytics, onnx cannot be imported)
    within_s: float = TIMEOUT_S  # the command ends within this many seconds (a failed start: 5)


def _station(folder: Path) -> Path:
    return write_plain_station(folder / "wind.csv", "2024-05-01T12:00:00Z", [-1, 0, 1], [8.0, 9.0, 10.0])


def _dataset(folder: Path, extra: str = "", *, start: str = "2024-05-01T12:00:00Z") -> Path:
    """tree_window.mp4 (real, 4.5 s) and a station series around ``start``."""
    shutil.copy(TREE, folder / "tree_window.mp4")
    _station(folder)
    cfg = folder / "ds.yaml"
    cfg.write_text(f"videos: [tree_window.mp4]\nstation: [wind.csv]\nstart_times:\n  tree_window.mp4: '{start}'\n"
                   + extra)
    return cfg


def _write(folder: Path, name: str, text: str) -> Path:
    (folder / name).write_text(text)
    return folder / name


def _earlier_sim(folder: Path) -> list[str]:
    _run(folder, ["sim", "--days", "1", "--minutes", "0.02", "--size", "96x64", "--seed", "1", "--out", "sim"])
    return ["sim", "--days", "1", "--minutes", "0.02", "--size", "96x64", "--seed", "2", "--out", "sim"]


def _two_months_one_absent(folder: Path) -> list[str]:
    import pandas as pd

    sys.path.insert(0, str(ROOT / "src"))
    from windcam.weather import read_station_file, write_plain_csv

    jan = read_station_file(PG)
    mar = jan.data.copy()
    mar.index = mar.index + pd.Timedelta(days=59)
    write_plain_csv(jan, folder / "jan.csv")
    write_plain_csv(type(jan)(data=mar, station=jan.station), folder / "mar.csv")
    return ["weather", "show", "jan.csv", "mar.csv"]


def _write_bytes(folder: Path, name: str, data: bytes) -> Path:
    (folder / name).write_bytes(data)
    return folder / name


def _mkdir(folder: Path, name: str) -> Path:
    (folder / name).mkdir()
    return folder / name


CASES: list[Case] = [
    # ---- hangs: every command ends, with a message
    Case("hang", "`--days` more than the date span holds", lambda d: ["sim", "--days", "300", "--out", "s"], 2,
         "holds only 158 days", ("s",)),
    Case("hang", "config with `start_date: 2024-06-01`, `end_date: 2024-06-02`, `days: 5`",
         lambda d: ["sim", "--config", str(_write(d, "s.yaml", "start_date: 2024-06-01\nend_date: 2024-06-02\n"
                                                              "days: 5\n")), "--out", "s"], 2, "holds only 2 days",
         ("s",)),
    Case("hang", "`dataset build --workers -1`", lambda d: ["dataset", "build", str(_dataset(d)), "--workers", "-1",
                                                            "--out", "ds"], 2, AT_LEAST_ONE, ("ds",)),
    Case("hang", "`dataset build --workers 0`", lambda d: ["dataset", "build", str(_dataset(d)), "--workers", "0",
                                                           "--out", "ds"], 2, AT_LEAST_ONE, ("ds",)),
    Case("hang", "`--scheduler` that nobody listens on", lambda d: ["dataset", "build", str(_dataset(d)),
                                                                     "--scheduler", "tcp://127.0.0.1:1", "--out", "ds"],
         1, "cannot reach the Dask scheduler at tcp://127.0.0.1:1 (--scheduler;", ("ds",)),
    # ---- silent success: no exit 0 on an empty or mixed result
    Case("silent", "`sim --out` a folder holding another simulation", _earlier_sim, 2,
         "holds the output of another simulation; choose another folder, or replace it (--overwrite)"),
    Case("silent", "dataset whose station series does not cover the video",
         lambda d: ["dataset", "build", str(_dataset(d, start="2030-01-01T00:00:00Z")), "--out", "ds"], 1,
         "kept no clip of 1 video(s)", ("ds",)),
    Case("silent", "dataset of one corrupt video", lambda d: (
        (d / "20240501T120000Z.mp4").write_bytes(random.Random(1).randbytes(4000)), _station(d),
        ["dataset", "build", str(_write(d, "c.yaml", "videos: ['*.mp4']\nstation: [wind.csv]\n")), "--out", "ds"])[-1],
         1, "kept no clip", ("ds",)),
    Case("silent", "`weather show` on two months with the month between them absent", _two_months_one_absent, 0,
         "1 longer than 2.0 h"),
    Case("silent", "`--season -1,5` (leaf density outside 0–1)", lambda d: ["sim", "--season=-1,5", "--out", "s"], 2,
         "leaf densities must lie in [0, 1]", ("s",)),
    Case("silent", "`--trees 3` with the phase1 preset", lambda d: ["sim", "--trees", "3", "--out", "s"], 2,
         "phase1 films one tree", ("s",)),
    Case("silent", "`crop_xyxy: [0, 0, 5000, 5000]` (larger than the frame)",
         lambda d: ["dataset", "build", str(_dataset(d, "clip:\n  crop_xyxy: [0, 0, 5000, 5000]\n")), "--out", "ds"],
         1, "crop_xyxy [0, 0, 5000, 5000] is not inside the 320x240 frame", ("ds",)),
    Case("silent", "fetch period 1800–2100", lambda d: ["weather", "fetch", "--climate-id", "6106001", "--start",
                                                        "1800-01-01", "--end", "2100-12-31", "--out", "f"], 2,
         "spans 3612 months, more than the 240", ("f",)),
    Case("silent", "`--size 641x361`", lambda d: ["sim", "--size", "641x361", "--out", "s"], 2,
         "frame sizes must be even numbers", ("s",)),
    # ---- tracebacks where one line belongs
    Case("traceback", "`weather parse --out` an existing folder",
         lambda d: ["weather", "parse", str(PG), "--out", str(_mkdir(d, "here"))], 2, "is a folder; give a file name"),
    Case("traceback", "`weather show --plot w.txt`", lambda d: ["weather", "show", str(PG), "--plot", "w.txt"], 2,
         "cannot write a plot as 'txt'", ("w.txt",)),
    Case("traceback", "`sim --preview p.txt`", lambda d: ["sim", "--preview", "p.txt", "--out", "s"], 2,
         "cannot write a preview as 'txt'", ("s",)),
    Case("traceback", "`sim --out` a file", lambda d: ["sim", "--out", str(_write(d, "f", "x"))], 2,
         "is a file, not a folder"),
    Case("traceback", "`dataset build --out` a file",
         lambda d: ["dataset", "build", str(_dataset(d)), "--out", str(_write(d, "f", "x"))], 1,
         "is a file, not a folder"),
    Case("traceback", "`x264_preset: bogus` in a sim config",
         lambda d: ["sim", "--config", str(_write(d, "s.yaml", "x264_preset: bogus\n")), "--out", "s"], 2,
         "x264_preset = 'bogus'", ("s",)),
    Case("traceback", "`weather fetch --base-url notaurl`",
         lambda d: ["weather", "fetch", "--climate-id", "1", "--start", "2024-01-01", "--end", "2024-01-31",
                    "--base-url", "notaurl", "--out", "f"], 2, "expected an http:// or https:// address", ("f",)),
    Case("traceback", "`weather fetch` with `--end` before `--start`",
         lambda d: ["weather", "fetch", "--climate-id", "1", "--start", "2024-02-01", "--end", "2024-01-01",
                    "--out", "f"], 2, "ends (--end) on 2024-01-01, before it starts (--start)", ("f",)),
    # ---- handled since the first build (kept here so they stay handled)
    Case("first build", "ECCC daily file where hourly data is needed",
         lambda d: ["weather", "show", str(DATA / "eccc" / "en_climate_daily_ON_6106001_2019_P1D.csv")], 1,
         "this is ECCC daily data"),
    Case("first build", "station file without coordinates and no `--lst-offset`",
         lambda d: ["weather", "show", str(DATA / "eccc" / "test_climate_data.csv")], 1, "(--lst-offset)"),
    Case("first build", "`--lst-offset -30`", lambda d: ["weather", "show", str(PG), "--lst-offset", "-30"], 2,
         "allowed range is [-12, 14]"),
    Case("first build", "random bytes as a station file",
         lambda d: ["weather", "show", str(_write_bytes(d, "r.csv", random.Random(2).randbytes(300)))], 1, "r.csv"),
    Case("first build", "station file that does not exist", lambda d: ["weather", "show", "nope.csv"], 1,
         "nope.csv: cannot read"),
    Case("first build", "unknown key in a config, with a close match",
         lambda d: ["dataset", "build", str(_dataset(d, "blur_treshold: 50\n"))], 2,
         "did you mean 'blur_threshold'"),
    Case("first build", "config that is not YAML", lambda d: ["sim", "--config", str(_write(d, "b.yaml", "a: [1,\n")),
                                                              "--out", "s"], 2, "not valid YAML"),
    Case("first build", "config file that does not exist", lambda d: ["sim", "--config", "none.yaml", "--out", "s"], 2,
         "cannot read config file"),
    Case("first build", "dataset with a video whose name has no time (and no `start_times`)", lambda d: (
        shutil.copy(TREE, d / "tree_window.mp4"), shutil.copy(TREE, d / "20240501T120000Z.mp4"), _station(d),
        ["dataset", "build", str(_write(d, "c.yaml", "videos: ['*.mp4']\nstation: [wind.csv]\n")), "--out", "ds"])[-1],
         0, "skipped: tree_window.mp4: no UTC start time in the file name"),
    # ---- models (issue #10): checkpoints are never unpickled
    Case("models", "a pickle (e.g. a `torch.save` .pt) given as a checkpoint",
         lambda d: (shutil.copy(TREE, d / "tree.mp4"),
                    ["predict", str(_write_bytes(d, "model.pt", b"\x80\x04K\x01.")), "tree.mp4", "--out", "p"])[-1], 1,
         "is a pickle: windcam loads only its own safetensors checkpoints", ("p",)),
    Case("models", "a zip archive (`torch.save`'s format) given as a checkpoint",
         lambda d: ["export", str(_write_bytes(d, "m.safetensors", b"PK\x03\x04" + bytes(40))), "--onnx"], 1,
         "is a zip archive (torch.save)"),
    Case("models", "a checkpoint that does not exist",
         lambda d: ["evaluate", "none.safetensors", ".", "--out", "e"], 1,
         "checkpoint none.safetensors does not exist"),
    Case("models", "training config with a misspelt key",
         lambda d: ["train", str(_write(d, "t.yaml", "dataset: ds\nlearning_rate: 0.001\n")), "--out", "r"], 2,
         "learning_rate"),
    # ---- detection and tracking (issues #11, #12): no downloads, no guessing
    Case("detection", "detector weights that do not exist (a hub name such as yolov8n.pt)",
         lambda d: ["detector", "run", "yolov8n.pt", str(TREE), "--out", "det"], 1,
         "windcam never downloads weights", ("det/annotated.mp4",)),
    Case("detection", "a CVAT export whose classes include no `tree`",
         lambda d: (_write(d, "obj.names", "car\nperson\n"), _write(d, "f.txt", "0 0.5 0.5 0.1 0.1\n"),
                    shutil.copy(TREE, d / "f.mp4"),
                    ["detector", "import", str(d), "--out", "ds"])[-1], 1, "none is 'tree'", ("ds",)),
    Case("detection", "a detections file for `track` that is not MOT text",
         lambda d: ["track", str(_write(d, "det.txt", "frame x y\n1 2 3\n")), "--out", "t.txt"], 1,
         "expected MOT rows", ("t.txt",)),
    # ---- estimate (issue #12): a reason per segment, or one clear error
    Case("estimate", "a corrupt video", lambda d: ["estimate", str(_write(d, "20240601T120000Z.mp4", "not a video")),
                                                   "--out", "e"], 1, "20240601T120000Z.mp4", ("e/segments.csv",)),
    Case("estimate", "a video shorter than one 2.7 s segment",
         lambda d: ["estimate", str(_short_video(d)), "--out", "e"], 1, "shorter than one 2.7 s segment",
         ("e/segments.csv", "e/annotated.mp4")),
    Case("estimate", "no tree in view (a clear sky)", lambda d: ["estimate", str(_sky_video(d)), "--out", "e"], 0,
         "0 with an estimate"),
    Case("estimate", "--crowns that is not a box (issue #29)",
         lambda d: ["estimate", str(TREE), "--crowns", "10,20,30", "--out", "e"], 2,
         "'10,20,30' is not a box (--crowns): expected x1,y1,x2,y2", ("e",)),
    Case("estimate", "--crowns outside the frame",
         lambda d: ["estimate", str(TREE), "--crowns", "5000,10,5100,90", "--out", "e"], 2,
         "lies outside the", ("e",)),
    Case("estimate", "--detector vegetation on a 160×120 frame filled with leaves",
         lambda d: ["estimate", str(_leaves_video(d)), "--detector", "vegetation", "--no-video", "--out", "e"], 0,
         "2 segments, 2 with an estimate"),
    Case("estimate", "a motion model that does not exist",
         lambda d: ["estimate", str(TREE), "--model", "motion.onnx", "--out", "e"], 1, "motion.onnx does not exist",
         ("e",)),
    Case("estimate", "--c-min outside [0, 1] (issue #33)",
         lambda d: ["estimate", str(TREE), "--c-min", "2", "--out", "e"], 2,
         "c_min = 2.0 is out of range; allowed range is [0, 1]", ("e",)),
    Case("estimate", "an unknown --fusion",
         lambda d: ["estimate", str(TREE), "--fusion", "median", "--out", "e"], 2,
         "fusion = 'median': Input should be 'weighted', 'expected', 'mean' or 'max'", ("e",)),
    Case("estimate", "--start-utc that is not a time",
         lambda d: ["estimate", str(TREE), "--start-utc", "yesterday-ish", "--out", "e"], 2,
         "start_utc 'yesterday-ish' is not an ISO-8601 time", ("e",)),
    Case("estimate", "--start-utc on a day that does not exist",
         lambda d: ["estimate", str(TREE), "--start-utc", "2024-02-30T12:00:00Z", "--out", "e"], 2,
         "start_utc '2024-02-30T12:00:00Z' is not an ISO-8601 time", ("e",)),
    Case("calibrate", "a folder that is not an estimate run (issue #31)",
         lambda d: ["calibrate", str(d), "--station", str(_station(d)), "--out", "cal.json"], 1,
         "is not a windcam estimate folder (no segments.json)", ("cal.json",)),
    Case("calibrate", "--calibration that is not a calibration file",
         lambda d: ["estimate", str(TREE), "--calibration", str(_write(d, "cal.json", "{\"a\": 1}")), "--out", "e"],
         1, "cal.json is not a calibration file: expected format 'windcam-calibration/1'", ("e",)),
    Case("estimate", "--out that is a file", lambda d: (_write(d, "e", "x"), ["estimate", str(TREE), "--out", "e"])[-1],
         2, "e: is a file, not a folder; choose another output folder (--out)"),
    Case("estimate", "--out under a file",
         lambda d: (_write(d, "f", "x"), ["estimate", str(TREE), "--out", "f/e"])[-1], 2,
         "f/e: f is a file, so no folder can be made under it"),
    Case("estimate", "a station of another year (found before the video is read)",
         lambda d: ["estimate", str(TREE), "--start-utc", "2023-05-01T12:00:00Z", "--station", str(_station(d)),
                    "--out", "e"], 1, "hold 2024-05-01T11:00:00Z to 2024-05-01T13:00:00Z", ("e",)),
    Case("track", "--iou-threshold above 1 (issue #33)",
         lambda d: ["track", str(_write(d, "det.txt", "1,-1,10,10,20,20,0.9,-1,-1,-1\n")), "--iou-threshold", "2",
                    "--out", "t.txt"], 2, "iou_threshold = 2.0 is out of range; allowed range is [0, 1]", ("t.txt",)),
    Case("bench", "--out that is a file", lambda d: (_write(d, "b", "x"), ["bench", "--out", "b"])[-1], 2,
         "b: is a file, not a folder; choose another bench folder (--out)"),
    Case("bench", "an unknown size", lambda d: ["bench", "--size", "huge", "--out", "b"], 2,
         "bench size must be one of tiny, cpu, full, got 'huge'", ("b",)),
    Case("bench", "an unknown stage", lambda d: ["bench", "--stages", "trian", "--out", "b"], 2,
         "unknown bench stage(s) trian; the stages are sim-phase1", ("b",)),
    Case("bench", "a misspelt key in bench.yaml",
         lambda d: ["bench", "--config", str(_write(d, "bench.yaml", "phase2:\n  c_min_swep: [0.3]\n")), "--out",
                    "b"], 2, "did you mean 'c_min_sweep'", ("b",)),
    # ---- issue #33, second round: one owner per output folder, plausibility at each boundary
    Case("estimate", "a folder holding an earlier estimate (its scatter.png would stay)",
         lambda d: (_mkdir(d, "e"), _write(d, "e/segments.csv", "x"), _write(d, "e/scatter.png", "x"),
                    ["estimate", str(TREE), "--out", "e"])[-1], 2,
         "holds an earlier estimate run (segments.csv, scatter.png); choose another folder, or replace that run "
         "whole (--overwrite)"),
    Case("estimate", "--camera sideways", lambda d: ["estimate", str(TREE), "--camera", "sideways", "--out", "e"], 2,
         "camera = 'sideways': Input should be 'auto', 'fixed' or 'moving'", ("e",)),
    Case("estimate", "--c-min -1", lambda d: ["estimate", str(TREE), "--c-min", "-1", "--out", "e"], 2,
         "c_min = -1.0 is out of range", ("e",)),
    Case("estimate", "--start-utc without a time zone (taken as UTC, and said so)",
         lambda d: ["estimate", str(TREE), "--start-utc", "2024-06-01T12:00:00", "--no-video", "--out", "e"], 0,
         "start_utc '2024-06-01T12:00:00' has no time zone; taken as UTC"),
    Case("estimate", "a JPEG renamed to .mp4",
         lambda d: ["estimate", str(_jpeg_as_mp4(d)), "--out", "e"], 1, "is a still image (jpeg_pipe), not a video",
         ("e",)),
    Case("estimate", "an MP4 cut to half its size, its index at the front",
         lambda d: ["estimate", str(_truncated_video(d)), "--crowns", "10,10,150,110", "--no-video", "--out", "e"], 0,
         "(not in the file: the video ends after 5.4 s (truncated or damaged): 2)"),
    Case("estimate", "a station file with 9999 km/h (excluded, and counted)",
         lambda d: ["estimate", str(TREE), "--start-utc", "2024-05-01T12:00:00Z", "--no-video", "--station",
                    str(_implausible_station(d)), "--out", "e"], 0,
         "3 rows hold physically implausible values"),
    Case("estimate", "two station files after one --station (a shell glob)",
         lambda d: ["estimate", str(TREE), "--start-utc", "2022-02-01T07:30:00Z", "--no-video", "--station",
                    str(DATA / "eccc" / "en_climate_hourly_BC_1096453_01-2022_P1H.csv"),
                    str(DATA / "eccc" / "en_climate_hourly_BC_1096453_02-2022_P1H.csv"), "--out", "e"], 0,
         "vs station MAE"),
    Case("estimate", "a --station that is not a station file (found before the video is read)",
         lambda d: ["estimate", str(TREE), "--start-utc", "2024-05-01T12:00:00Z", "--station",
                    str(_write(d, "notes.csv", "a,b\n1,2\n")), "--out", "e"], 1,
         "notes.csv: not a station file windcam knows", ("e",)),
    Case("estimate", "a daily station file (found before the video is read)",
         lambda d: ["estimate", str(TREE), "--start-utc", "2022-05-01T12:00:00Z", "--station",
                    str(DATA / "eccc" / "en_climate_daily_BC_1096453_2022_P1D.csv"), "--out", "e"], 1,
         "daily data", ("e",)),
    Case("estimate", "--out under /proc (nothing can be written there)",
         lambda d: ["estimate", str(TREE), "--out", "/proc/windcam-e"], 1,
         "/proc/windcam-e: No such file or directory"),
    Case("estimate", "--detector yolo", lambda d: ["estimate", str(TREE), "--detector", "yolo", "--out", "e"], 1,
         "this needs ultralytics, which comes with the [train] extra", ("e",), core=True),
    Case("weather", "a station file with 9999 km/h, a direction of 400° and −3 km/h",
         lambda d: ["weather", "show", str(_implausible_station(d))], 0,
         "implausible 3 rows excluded (speeds outside 0-408 km/h, directions outside 0-360°)"),
    Case("weather", "`weather parse --out` under a file",
         lambda d: (_write(d, "f", "x"), ["weather", "parse", str(PG), "--out", "f/w.csv"])[-1], 2,
         "f/w.csv: f is a file, so no folder can be made under it; choose another CSV file (--out)"),
    Case("weather", "`weather parse --out` under /proc",
         lambda d: ["weather", "parse", str(PG), "--out", "/proc/w.csv"], 1, "error: /proc/w.csv: No such file"),
    Case("detection", "`detector run --out` a file",
         lambda d: (_write(d, "f", "x"), ["detector", "run", "default", str(TREE), "--out", "f"])[-1], 2,
         "f: is a file, not a folder"),
    Case("detection", "`detector frames --every 0`",
         lambda d: ["detector", "frames", str(TREE), "--every", "0", "--out", "fr"], 2,
         "--every must be positive, got 0",
         ("fr",)),
    Case("track", "MOT rows with NaN or negative width or height",
         lambda d: ["track", str(_write(d, "det.txt", "1,-1,10,10,nan,20,0.9,-1,-1,-1\n1,-1,10,10,-5,20,0.9,-1,-1,-1"
                                                      "\n1,-1,10,10,30,20,0.9,-1,-1,-1\n")), "--out", "t.txt"], 0,
         "2 of 3 rows left out: a box needs finite x, y, confidence and a width and height above 0"),
    Case("track", "--max-age -1",
         lambda d: ["track", str(_write(d, "det.txt", "1,-1,10,10,20,20,0.9,-1,-1,-1\n")), "--max-age", "-1",
                    "--out", "t.txt"], 2, "max_age = -1 is out of range", ("t.txt",)),
    Case("models", "`train` on a dataset whose .npy files are missing",
         lambda d: ["train", str(_gutted_dataset(d)), "--out", "r"], 1,
         "clips it lists are missing (first: train/", ("r",)),
    Case("models", "`evaluate` on a folder that is not a dataset",
         lambda d: ["evaluate", str(ROOT / "src" / "windcam" / "assets" / "motion" / "motion-cnn.safetensors"),
                    str(_mkdir(d, "notds")), "--out", "ev"], 1,
         "notds is not a windcam dataset (no clips_metadata.csv)", ("ev",)),
    Case("models", "`train`",
         lambda d: ["train", str(_gutted_dataset(d)), "--out", "r"], 1,
         "this needs torch, which comes with the [train] extra", ("r",), core=True),
    # ---- issue #44: no confident number from a bad box or a frozen feed, nothing left by a failed start
    Case("estimate", "a tiny crown box (2×2 px)",
         lambda d: ["estimate", str(TREE), "--start-utc", START, "--crowns", "0,0,2,2", "--out", "e"], 2,
         "crown box 0,0,2,2 is 2×2 px; the motion reader needs a crown at least 16 px on its smaller side",
         ("e",), within_s=FAILED_START_S),
    Case("estimate", "a crown box partly outside the frame",
         lambda d: ["estimate", str(TREE), "--start-utc", START, "--crowns", "250,200,400,300", "--out", "e"], 2,
         "crown box 250,200,400,300 reaches outside the 320×240 frame (--crowns): give a box inside it", ("e",),
         within_s=FAILED_START_S),
    Case("estimate", "a crown box with negative corners",
         lambda d: ["estimate", str(TREE), "--start-utc", START, "--crowns=-50,-50,100,100", "--out", "e"], 2,
         "crown box -50,-50,100,100 reaches outside the 320×240 frame", ("e",), within_s=FAILED_START_S),
    Case("estimate", "a frozen feed (one frame repeated for 11 s)",
         lambda d: ["estimate", str(_frozen_video(d)), "--no-video", "--out", "e"], 0,
         "4 segments, 0 with an estimate (frozen view (the frames do not change: a stuck camera or a frozen "
         "stream, or one sending fewer than 2 frames/s): 4)"),
    Case("estimate", "`--lst-offset 99`",
         lambda d: ["estimate", str(TREE), "--start-utc", START, "--station", str(_station(d)), "--lst-offset", "99",
                    "--out", "e"], 2, "--lst-offset: lst_offset_h = 99.0 is out of range; allowed range is [-12, 14]",
         ("e",), within_s=FAILED_START_S),
    Case("estimate", "no start time and no station (times left blank, and said so)",
         lambda d: ["estimate", str(TREE), "--no-video", "--out", "e"], 0,
         "its UTC start is unknown (no time in its name, no start_utc given, no sidecar tree_window.json), so "
         "segments.csv has no UTC times"),
    Case("detection", "`detector frames --max 0`",
         lambda d: ["detector", "frames", str(TREE), "--max", "0", "--out", "fr"], 2,
         "--max must be at least 1 frame, got 0", ("fr",)),
    Case("watch", "--crowns that is not a box",
         lambda d: ["watch", str(TREE), "--crowns", "abc", "--out", "o"], 2, "crown 'abc' is not a box (--crowns)",
         ("o",), within_s=FAILED_START_S),
    Case("watch", "a tiny crown box",
         lambda d: ["watch", str(TREE), "--crowns", "10,10,14,14", "--out", "o"], 2,
         "crown box 10,10,14,14 is 4×4 px; the motion reader needs a crown at least 16 px", ("o",),
         within_s=FAILED_START_S),
    Case("watch", "a folder's crowns outside the frame of the videos already in it",
         lambda d: (_mkdir(d, "drop"), shutil.copy(TREE, d / "drop" / "20240601T120000Z.mp4"),
                    ["watch", "drop", "--crowns", "5000,10,5100,90", "--out", "o"])[-1], 2,
         "crown box 5000,10,5100,90 lies outside the 320×240 frame (--crowns)", ("o",), within_s=FAILED_START_S),
    Case("watch", "an empty file",
         lambda d: ["watch", str(_write(d, "cam.ts", "")), "--out", "o"], 1, "cam.ts: the file is empty", ("o",),
         within_s=FAILED_START_S),
    Case("watch", "an audio-only file",
         lambda d: ["watch", str(_audio_file(d)), "--out", "o"], 1,
         "no video stream (read as QuickTime / MOV: 1 audio stream)", ("o",), within_s=FAILED_START_S),
    Case("watch", "an RTSP URL that nobody serves",
         lambda d: ["watch", "rtsp://127.0.0.1:1/none", "--out", "o"], 1,
         "rtsp://127.0.0.1:1/none: cannot open ([Errno 111] Connection refused", ("o",), within_s=FAILED_START_S),
    Case("watch", "a camera device that does not exist",
         lambda d: ["watch", "/dev/video9", "--out", "o"], 1, "/dev/video9: cannot open ([Errno 2] No such file",
         ("o",), within_s=FAILED_START_S),
    Case("watch", "--serve on a port in use",
         lambda d: ["watch", str(TREE), "--serve", f"127.0.0.1:{_held_port()}", "--out", "o"], 2,
         "cannot listen there (Address already in use)", ("o",), within_s=FAILED_START_S),
    Case("watch", "--serve on an address that is not this machine's",
         lambda d: ["watch", str(TREE), "--serve", "192.0.2.1:8000", "--out", "o"], 2,
         "serve 192.0.2.1:8000: cannot listen there (Cannot assign requested address)", ("o",),
         within_s=FAILED_START_S),
]


#: Sockets the cases hold open while their command runs (a port in use).
_HELD: list[socket.socket] = []


def _held_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(1)
    _HELD.append(s)
    return int(s.getsockname()[1])


def _frozen_video(folder: Path) -> Path:
    """tree_window.mp4's first frame repeated for 11 s at 30 fps (a stuck webcam), H.264."""
    import av

    from windcam.video.writer import VideoWriter

    with av.open(str(TREE)) as c:
        first = next(c.decode(video=0)).to_ndarray(format="rgb24")
    path = folder / "20240601T120000Z.mp4"
    with VideoWriter(path, width=first.shape[1], height=first.shape[0], fps=30) as w:
        for _ in range(330):
            w.write(first)
    return path


def _audio_file(folder: Path) -> Path:
    """3 s of a 440 Hz tone in an MP4 with no video stream."""
    import av
    import numpy as np

    path = folder / "20240601T120000Z.mp4"
    with av.open(str(path), "w") as c:
        s = c.add_stream("aac", rate=44100)
        t = np.arange(44100 * 3) / 44100
        tone = (0.2 * np.sin(2 * np.pi * 440 * t)).astype(np.float32)[None, :]
        frame = av.AudioFrame.from_ndarray(tone, format="flt", layout="mono")
        frame.sample_rate = 44100
        for packet in [*s.encode(frame), *s.encode()]:
            c.mux(packet)
    return path


def _plain_video(path: Path, seconds: float, bgr: tuple[int, int, int]) -> Path:
    import numpy as np

    from windcam.video.writer import VideoWriter

    with VideoWriter(path, width=160, height=96, fps=10) as w:
        for _ in range(round(seconds * 10)):
            w.write(np.full((96, 160, 3), bgr, np.uint8), bgr=True)
    return path


def _leaves_video(folder: Path) -> Path:
    """6 s of 160×120 foliage to every edge (a webcam on one crown), at 10 fps."""
    import numpy as np

    from windcam.video.writer import VideoWriter

    rng = np.random.default_rng(29)
    path = folder / "20240601T120000Z.mp4"
    with VideoWriter(path, width=160, height=120, fps=10) as w:
        for _ in range(60):
            leaves = np.array([50, 140, 60]) + rng.integers(0, 60, (120, 160, 1))
            w.write(leaves.clip(0, 255).astype(np.uint8), bgr=True)
    return path


def _jpeg_as_mp4(folder: Path) -> Path:
    import cv2
    import numpy as np

    ok, data = cv2.imencode(".jpg", np.full((64, 64, 3), 90, np.uint8))
    path = folder / "20240601T120000Z.mp4"
    path.write_bytes(data.tobytes())
    return path


def _truncated_video(folder: Path) -> Path:
    """12 s of 160×120 texture at 15 fps with its index at the front (faststart), cut to half
    its bytes: the container promises 4 segments, the stream holds about 2."""
    import av
    import numpy as np

    rng = np.random.default_rng(33)
    full = folder / "full.mp4"
    with av.open(str(full), "w", options={"movflags": "faststart"}) as c:
        s = c.add_stream("libx264", rate=15)
        s.width, s.height, s.pix_fmt = 160, 120, "yuv420p"
        for _ in range(15 * 12):
            frame = av.VideoFrame.from_ndarray(rng.integers(0, 255, (120, 160, 3)).astype(np.uint8), format="rgb24")
            for packet in s.encode(frame):
                c.mux(packet)
        for packet in s.encode():
            c.mux(packet)
    data = full.read_bytes()
    full.unlink()
    path = folder / "20240601T130000Z.mp4"
    path.write_bytes(data[: len(data) // 2])
    return path


def _implausible_station(folder: Path) -> Path:
    return _write(folder, "bad.csv", "time_utc,wind_kmh,gust_kmh,dir_deg\n2024-05-01T11:00:00Z,10,,90\n"
                                     "2024-05-01T12:00:00Z,9999,,90\n2024-05-01T13:00:00Z,12,,400\n"
                                     "2024-05-01T14:00:00Z,-3,,90\n")


def _gutted_dataset(folder: Path) -> Path:
    """A training config over a built dataset whose clip files were deleted afterwards."""
    from tests.tiny_dataset import make_dataset

    root = make_dataset(folder / "ds", days=4, per_day=3)
    for clip in (root / "train").glob("*.npy"):
        clip.unlink()
    return _write(folder, "t.yaml", f"dataset: {root}\nmodel: phase1-cnn\nmax_epochs: 1\n")


def _short_video(folder: Path) -> Path:
    return _plain_video(folder / "20240601T120000Z.mp4", 1.2, (60, 120, 60))


def _sky_video(folder: Path) -> Path:
    return _plain_video(folder / "20240601T120000Z.mp4", 6.0, (230, 180, 150))


#: A process on the core install: the [train] extra's modules cannot be imported.
CORE_INSTALL = """import importlib.abc, sys
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("torch", "torchvision", "ultralytics", "onnx"):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
sys.meta_path.insert(0, Block())
from windcam.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _run(folder: Path, args: list[str], *, core: bool = False) -> subprocess.CompletedProcess:
    env = {**os.environ, "COLUMNS": "250", "TERM": "dumb"}
    head = ["-c", CORE_INSTALL] if core else ["-m", "windcam.cli"]
    return subprocess.run([sys.executable, *head, *args], cwd=folder, capture_output=True, text=True,
                          timeout=TIMEOUT_S, check=False, env=env)


def run_case(case: Case, folder: Path) -> tuple[subprocess.CompletedProcess, str]:
    """Set up and run one case in ``folder``; (the process, what the user saw in one string).
    The process's wall time, s, is ``proc.wall_s``; ``proc.new_out`` is the ``--out`` it was
    asked to make where none was there before (None otherwise)."""
    import time

    args = case.setup(folder)
    out = folder / args[args.index("--out") + 1] if "--out" in args else None
    try:
        existed = out is not None and out.exists()
        t0 = time.perf_counter()
        proc = _run(folder, args, core=case.core)
        proc.wall_s = time.perf_counter() - t0  # type: ignore[attr-defined]
        # what a failed start must not leave: the --out it was asked to make
        proc.new_out = out if out is not None and not existed else None  # type: ignore[attr-defined]
    finally:
        while _HELD:
            _HELD.pop().close()
    text = (proc.stderr + " " + proc.stdout).translate({ord(c): " " for c in "╭─╮│╰╯┌┐└┘├┤┬┴┼"})
    return proc, " ".join(text.split())


#: Cases that need a server, a browser or a long stream, tested where those are at hand:
#: (kind, bad input, what the user sees, exit code, the test).
ELSEWHERE = [
    ("watch", "an HTTP camera that answers 404 at start",
     "error: http://…/cam.ts: cannot open (… Server returned 404 Not Found …); check the address and that the camera "
     "serves it, or keep trying (--retry-forever); nothing written", 1,
     "tests/watch/test_outcomes.py::test_an_http_404_at_start_ends_at_once_and_leaves_nothing"),
    ("watch", "a stream read once whose server then answers 404",
     "error: …: the server refuses it (… 404 …); not retried: a wrong address does not start working; or keep "
     "trying (--retry-forever); the rows read stay", 1,
     "tests/watch/test_outcomes.py::test_a_server_that_refuses_after_a_drop_ends_the_watch"),
    ("watch", "a stream lost for 6 s and back",
     "rows `stream lost` from the end of the last segment to the new connection's first frame; WARNING: …: the "
     "stream is back after 6.4 s lost (3 segment row(s) 'stream lost')", 0,
     "tests/watch/test_watch.py::test_a_lost_stream_is_reconnected_and_the_gap_logged"),
    ("watch", "a camera file that freezes halfway",
     "rows `frozen view (the frames do not change: …)`; `4 segments, 2 with an estimate, 0 skipped (behind), 0 lost, "
     "0 not read (--every), 2 without an estimate (frozen view …: 2)`", 0,
     "tests/watch/test_outcomes.py::test_a_feed_that_freezes_halfway_is_counted_frozen"),
    ("watch", "segments without a reading on the live page",
     "a gap in the line (not a line across it), the axis in km/h, every outcome counted (they add up to the "
     "segments) with the reasons", 0,
     "tests/watch/test_outcomes.py::test_the_live_page_shows_unread_segments_as_gaps_with_its_unit"),
    ("estimate", "a video that freezes halfway",
     "segments after the freeze: `frozen view (…)`, no number; the summary counts them", 0,
     "tests/estimate/test_video.py::test_a_feed_that_freezes_halfway_is_reported_frozen_from_then_on"),
    ("estimate", "a detected crown smaller than 16 px",
     "read, left out of the fusion (`trees.csv`: `small`); alone: `every tree smaller than the 16 px the reader "
     "needs (min_crown_px)`; with other causes: `no tree to fuse: 1 smaller than …, 1 below c_min 0.4`", 0,
     "tests/estimate/test_crowns.py::test_a_detected_crown_too_small_to_read_is_left_out_with_its_reason"),
    ("estimate", "a report of one segment, with a calm reading read as 0",
     "`1 segment of 2.7 s`; the plot keeps its axes and the point clear of them; metrics named in words, `–` "
     "once for a missing interval; `Read as calm: 1 fused tree reading …`", 0,
     "tests/estimate/test_report.py"),
    ("benchmarks", "a benchmark script that no longer runs (bench_estimate.py crashed a whole round)",
     "the smoke test of that script fails; a script without a smoke test fails the guard", 1,
     "tests/test_benchmarks_smoke.py"),
    ("docs", "a page naming a path of the development machine (the shared folder beside the clone, a work tree)",
     "the docs test fails, naming the page and the path", 1,
     "tests/test_docs.py::test_docs_name_no_path_of_the_development_machine"),
]


def write_table(path: Path) -> None:
    import tempfile

    rows = []
    for k, case in enumerate(CASES, 1):
        with tempfile.TemporaryDirectory() as tmp:
            proc, seen = run_case(case, Path(tmp))
            shown = (seen.replace(tmp + "/", "").replace(tmp, ".").replace(f"{ROOT}/", "")
                     .replace("|", "\\|"))  # no path of the machine it ran on
            args = " ".join(Path(a).name if a.startswith(tmp) else a.replace(f"{ROOT}/", "") for a in proc.args[3:])
        what = case.what + (" (core install)" if case.core else "")
        rows.append(f"| {k} | {case.group} | {what} | `windcam {args}` | {proc.returncode} | {shown[:420]} |")
    text = ("# Reliability: every bad input we know of\n\n"
            "Generated by `tests/reliability_cases.py` (regenerate it with `python -m tests.reliability_cases`); "
            "`tests/test_reliability.py` runs the same cases and fails if any exit code, message, hang "
            "(120 s timeout), traceback or left-over file changes. Exit codes: 0 success, 1 bad data, 2 usage or "
            "configuration; 130 after Ctrl-C and 143 after SIGTERM (both remove temporary files; a rerun or "
            "`--resume` completes).\n\n"
            "| # | kind | bad input | command | exit | what the user sees |\n| --- | --- | --- | --- | --- | --- |\n"
            + "\n".join(rows) + "\n\n## Tested elsewhere\n\nCases that need a server, a browser or a long stream, "
            "each with the test that checks it.\n\n| kind | bad input | what the user sees | exit | test |\n"
            "| --- | --- | --- | --- | --- |\n"
            + "\n".join(f"| {k} | {what} | {seen} | {code} | `{test}` |" for k, what, seen, code, test in ELSEWHERE)
            + "\n")
    path.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    write_table(ROOT / "docs" / "reliability.md")
    print(f"wrote {ROOT / 'docs' / 'reliability.md'} ({len(CASES)} cases)")
