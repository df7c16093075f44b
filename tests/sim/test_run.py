"""A whole run: files and names, station file vs simulated means, floor recomputed, determinism,
YOLO export trained for one epoch with Ultralytics."""

from __future__ import annotations

import hashlib
import json

import av
import numpy as np
import pandas as pd
import pytest

from windcam.sim import SimConfig, run_sim
from windcam.sim.run import campaign, station_record
from windcam.weather import read_station_files

CFG = dict(preset="phase1", days=3, minutes=0.2, seed=11, width=192, height=108, occluders_per_min=4,
           defocus_per_min=4)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim")
    result = run_sim(SimConfig(**CFG), out / "a", export_yolo=out / "yolo", preview=out / "preview.png")
    return result, out


def sha(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_layout_and_names(run):
    result, out = run
    names = sorted(p.name for p in (out / "a" / "videos").iterdir())
    assert len(names) == 3 and all(n.endswith("Z.mp4") and n[8] == "T" and len(n) == 20 for n in names)
    assert sorted(p.stem for p in (out / "a" / "truth").iterdir()) == [n[:-4] for n in names]
    with av.open(str(result.videos[0])) as c:
        s = c.streams.video[0]
        assert s.codec_context.name == "h264" and s.format.name == "yuv420p"
        assert (s.width, s.height) == (192, 108)
        assert sum(1 for _ in c.decode(video=0)) == round(0.2 * 60 * 30)
    scene = json.loads((out / "a" / "scene.json").read_text())
    assert scene["seed"] == 11 and scene["config"]["preset"] == "phase1" and len(scene["sessions"]) == 3
    days = [pd.Timestamp(s["date"]) for s in scene["sessions"]]
    assert all((b - a).days >= 2 for a, b in zip(days, days[1:], strict=False))  # non-consecutive
    assert (out / "preview.png").read_bytes()[:4] == b"\x89PNG"


def test_truth_columns(run):
    result, _ = run
    t = pd.read_parquet(result.truth[0])
    for col in ("time_utc", "frame", "tree_id", "wind_kmh", "x1", "y1", "x2", "y2", "tip_dx_px",
                "occluded", "defocus"):
        assert col in t.columns
    assert str(t["time_utc"].dt.tz) == "UTC"
    assert t["frame"].is_monotonic_increasing and t["frame"].iloc[-1] == round(0.2 * 60 * 30) - 1
    assert (t["x2"] > t["x1"]).all() and (t["wind_kmh"] >= 0).all()
    assert t["defocus"].any() or t["occluded"].any()


def test_station_files_parse_and_equal_rounded_means(run):
    result, out = run
    cfg = SimConfig(**CFG)
    plans, syn, offset = campaign(cfg)
    record = station_record(cfg, plans, syn, offset)
    series = read_station_files(result.station_files)
    assert series.station.lst_offset_h == -5.0 and series.station.climate_id == "7099999"
    raw = record.hourly_raw.reindex(series.time_utc)
    assert raw.notna().all()
    np.testing.assert_array_equal(series.wind_kmh, np.rint(raw.to_numpy()))
    # every hour of each LST month is present
    assert len(series) == sum(len(s) for s in record.hourly.values())
    ten = read_station_files([out / "a" / "station" / "wind_10min.csv"])
    assert ten.cadence == pd.Timedelta(minutes=10) and len(ten) == 3 * 144


def test_floor_recomputed_from_truth_and_station_files(run):
    result, out = run
    floor = json.loads((out / "a" / "floor.json").read_text())
    hourly = read_station_files(result.station_files)
    t_hours = hourly.time_utc.as_unit("ns").asi8.astype(float)
    labels, truths = [], []
    for tp in result.truth:
        t = pd.read_parquet(tp)
        t = t[t["visible_frac"] >= 0.5]
        per_frame = t.groupby("frame")["wind_kmh"].mean()
        start = t["time_utc"].iloc[0] - pd.to_timedelta(t["t_ns"].iloc[0], unit="ns")
        n = int(t["frame"].max()) + 1
        for s in np.arange(0.0, n / 30 - 2.7 + 1e-9, 1.0):
            a, b = round(s * 30), round((s + 2.7) * 30)
            truths.append(per_frame.loc[a: b - 1].mean())
            mid = (start + pd.Timedelta(seconds=s + 1.35)).value
            labels.append(np.interp(float(mid), t_hours, hourly.wind_kmh))
    err = np.array(labels) - np.array(truths)
    assert floor["n_windows"] == len(err)
    assert floor["hourly"]["mae_kmh"] == pytest.approx(np.mean(np.abs(err)), rel=1e-9)
    assert floor["hourly"]["rmse_kmh"] == pytest.approx(np.sqrt(np.mean(err**2)), rel=1e-9)
    slope, icpt = np.polyfit(labels, truths, 1)
    res = slope * np.array(labels) + icpt - np.array(truths)
    assert floor["hourly"]["fit"]["rmse_kmh"] == pytest.approx(np.sqrt(np.mean(res**2)), rel=1e-6)
    assert floor["hourly"]["fit"]["rmse_kmh"] <= floor["hourly"]["rmse_kmh"] + 1e-12


def test_deterministic(run, tmp_path):
    result, out = run
    again = run_sim(SimConfig(**CFG), tmp_path / "b")
    a, b = out / "a", tmp_path / "b"
    for rel in ["floor.json", "scene.json", "station/wind_10min.csv",
                *[f"station/{p.name}" for p in result.station_files],
                *[f"truth/{p.name}" for p in result.truth]]:
        assert sha(a / rel) == sha(b / rel), rel
    for va, vb in zip(result.videos, again.videos, strict=True):
        with av.open(str(va)) as ca, av.open(str(vb)) as cb:
            fa = [f.to_ndarray(format="rgb24") for f in ca.decode(video=0)]
            fb = [f.to_ndarray(format="rgb24") for f in cb.decode(video=0)]
        assert len(fa) == len(fb)
        assert all(np.array_equal(x, y) for x, y in zip(fa, fb, strict=True))


def test_yolo_export_trains_one_epoch(run, tmp_path):
    _, out = run
    yolo = out / "yolo"
    assert (yolo / "data.yaml").is_file()
    train = sorted((yolo / "images" / "train").glob("*.jpg"))
    val = sorted((yolo / "images" / "val").glob("*.jpg"))
    assert train and val
    label = (yolo / "labels" / "train" / (train[0].stem + ".txt")).read_text().split()
    assert label[0] == "0" and all(0 <= float(v) <= 1 for v in label[1:5])
    from windcam._offline import ultralytics_offline

    ultralytics_offline(tmp_path / "ucfg")
    from ultralytics import YOLO

    model = YOLO("yolov8n.yaml")
    model.train(data=str(yolo / "data.yaml"), epochs=1, imgsz=320, batch=4, workers=0, device="cpu",
                plots=False, amp=False, project=str(tmp_path / "runs"), name="t", exist_ok=True, verbose=False)
    assert (tmp_path / "runs" / "t" / "weights" / "last.pt").is_file()


def test_vehicle_turns_and_missing_hours(tmp_path):
    cfg = SimConfig(preset="vehicle-turns", days=1, minutes=0.1, seed=4, width=192, height=108,
                    station={"missing_hours_frac": 0.2}, start_date="2024-03-01", end_date="2024-03-10")
    result = run_sim(cfg, tmp_path / "turns")
    truth = pd.read_parquet(result.truth[0])
    assert truth["tree_id"].nunique() >= 3
    # turning changes each tree's distance, so its image size changes along the track
    heights = truth.groupby("tree_id").apply(lambda g: (g["y2"] - g["y1"]).max() / (g["y2"] - g["y1"]).min())
    assert heights.max() > 1.02
    series = read_station_files(result.station_files)
    assert 0.1 < series.n_missing / len(series) < 0.3
    text = result.station_files[0].read_text(encoding="utf-8-sig")
    assert '"","M"' in text  # missing speeds are written blank with flag M, as ECCC does


def test_sim_cli_config_and_flags(tmp_path, capsys):
    from windcam.cli import main

    cfg = tmp_path / "sim.yaml"
    cfg.write_text("preset: phase1\ndays: 1\nminutes: 0.05\nwidth: 160\nheight: 96\nseed: 3\n")
    code = main(["sim", "--config", str(cfg), "--size", "128x72", "--out", str(tmp_path / "o"),
                 "--preview", str(tmp_path / "p.png")])
    assert code == 0
    scene = json.loads((tmp_path / "o" / "scene.json").read_text())
    assert scene["config"]["width"] == 128 and scene["config"]["minutes"] == 0.05
    assert (tmp_path / "p.png").is_file()
    cfg.write_text("preset: phase1\nminuts: 1\n")
    assert main(["sim", "--config", str(cfg), "--out", str(tmp_path / "x")]) == 2
    assert "did you mean 'minutes'" in capsys.readouterr().err
