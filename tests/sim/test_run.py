"""A whole run: files and names, station file vs simulated means, floor recomputed, determinism,
YOLO export trained for one epoch with Ultralytics."""

from __future__ import annotations

import hashlib
import json

import av
import numpy as np
import pandas as pd
import pytest

from windcam.clips import ClipSpec
from windcam.sim import SimConfig, read_truth, run_sim
from windcam.sim.run import campaign, station_record, window_truth
from windcam.weather import read_station_files

CFG = dict(preset="phase1", days=3, minutes=0.2, seed=11, width=192, height=108, fps=30, occluders_per_min=4,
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
    names = sorted(p.name for p in (out / "a" / "videos").glob("*.mp4"))
    assert len(names) == 3 and all(n.endswith("Z.mp4") and n[8] == "T" and len(n) == 20 for n in names)
    assert not any((out / "a" / "videos").glob("*.json"))  # no crop sidecars unless asked
    assert sorted(p.stem for p in (out / "a" / "truth").iterdir()) == [n[:-4] + ".csv" for n in names]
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


def test_crop_sidecars_hold_the_crowns_padded_box(tmp_path):
    from windcam.dataset import DatasetConfig, build_dataset

    cfg = SimConfig(preset="phase1", days=2, minutes=0.06, seed=3, width=192, height=108, crop_sidecar=True)
    result = run_sim(cfg, tmp_path / "s")
    for video, truth_path in zip(result.videos, result.truth, strict=True):
        side = json.loads(video.with_suffix(".json").read_text())
        assert side["start_utc"].replace("-", "").replace(":", "")[:15] == video.stem[:15]
        x1, y1, x2, y2 = side["crop_xyxy"]
        box = read_truth(truth_path)[["x1", "y1", "x2", "y2"]].median()
        assert 0 <= x1 < box["x1"] and box["x2"] < x2 <= 192 and 0 <= y1 <= box["y1"] and box["y2"] <= y2 <= 108
    # the dataset build takes each video's own crop from its sidecar: other pixels, same clips
    from windcam.dataset import data_file_digests

    def build(out):
        build_dataset(DatasetConfig(videos=[str(v) for v in result.videos],
                                    station=[str(s) for s in result.station_files], clip={"out_size": 32},
                                    blur_threshold=0), out)
        return pd.read_csv(out / "clips_metadata.csv"), data_file_digests(out)

    meta_crop, digest_crop = build(tmp_path / "ds_crop")
    for video in result.videos:
        video.with_suffix(".json").unlink()
    meta_full, digest_full = build(tmp_path / "ds_full")
    assert len(meta_crop) == len(meta_full) > 0
    assert digest_crop != digest_full



def test_truth_columns(run):
    result, _ = run
    t = read_truth(result.truth[0])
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


def test_window_truth_on_a_known_truth_table():
    """300 frames at 30 fps; tree 0 blows at frame-index km/h, tree 1 ten more, tree 2 is
    mostly out of view (ignored); window k spans frames [30k, 30k + 81)."""
    frames = np.arange(300)
    rows = [pd.DataFrame({"frame": frames, "tree_id": 0, "wind_kmh": frames.astype(float), "visible_frac": 1.0}),
            pd.DataFrame({"frame": frames, "tree_id": 1, "wind_kmh": frames + 10.0, "visible_frac": 0.6}),
            pd.DataFrame({"frame": frames, "tree_id": 2, "wind_kmh": 1000.0, "visible_frac": 0.3})]
    truth = pd.concat(rows).sort_values(["frame", "tree_id"])
    w = window_truth(truth, 30.0, 300)
    assert len(w) == 8  # floor((10 - 2.7) / 1) + 1
    np.testing.assert_allclose(w["start_s"], np.arange(8.0))
    np.testing.assert_allclose(w["mid_s"], np.arange(8.0) + 1.35)
    np.testing.assert_allclose(w["true_wind_kmh"], 30 * np.arange(8) + 40 + 5)  # mean of 30k..30k+80, +5
    disjoint = window_truth(truth, 30.0, 300, clip=ClipSpec(stride_s=2.7))
    assert disjoint["start_s"].tolist() == pytest.approx([0.0, 2.7, 5.4])
    gone = truth.assign(visible_frac=np.where(truth["frame"] < 100, 0.0, truth["visible_frac"]))
    assert window_truth(gone, 30.0, 300)["true_wind_kmh"].isna().tolist() == [True] * 1 + [False] * 7


def test_floor_against_the_station_files(run):
    result, out = run
    floor = json.loads((out / "a" / "floor.json").read_text())
    assert floor["n_windows"] == 3 * ClipSpec().count(0.2 * 60) == 30
    assert (floor["clip_s"], floor["stride_s"]) == (2.7, 1.0)
    hourly = read_station_files(result.station_files)
    t_hours = hourly.time_utc.as_unit("ns").asi8.astype(float)
    labels, truths = [], []
    for tp, video in zip(result.truth, result.videos, strict=True):
        start = pd.Timestamp(video.stem)
        w = window_truth(read_truth(tp), 30.0, round(0.2 * 60 * 30))
        labels += [np.interp(float((start + pd.Timedelta(seconds=m)).value), t_hours, hourly.wind_kmh)
                   for m in w["mid_s"]]
        truths += w["true_wind_kmh"].tolist()
    err = np.array(labels) - np.array(truths)
    assert floor["hourly"]["n"] == 30
    assert floor["hourly"]["mae_kmh"] == pytest.approx(np.mean(np.abs(err)), rel=1e-9)
    assert floor["hourly"]["bias_kmh"] == pytest.approx(np.mean(err), rel=1e-9)
    assert np.isfinite(floor["hourly"]["fit"]["slope"]) and floor["ten_minute"]["n"] == 30


def test_yolo_export_never_uses_the_datasets_test_days(run, tmp_path):
    """The detector's train and val frames come from the dataset build's train and val days
    (one split function); the dataset's test days appear only in images/test."""
    from windcam.config import validate_config
    from windcam.dataset import DatasetConfig, build_dataset

    _, out = run
    cfg = validate_config(DatasetConfig, {"videos": ["videos/*.mp4"], "station": ["station/en_*.csv"],
                                          "blur_threshold": 0})  # tiny frames: keep every clip
    build_dataset(cfg, tmp_path / "ds", base_dir=out / "a")
    import re

    log = (tmp_path / "ds" / "build.log").read_text()
    placed = re.findall(r"^  (\d{8})T\d{6}Z\.mp4: start .*? -> (train|val|test),", log, flags=re.M)
    assert len(placed) == 3
    days_of = {s: {d for d, sp in placed if sp == s} for s in ("train", "val", "test")}
    yolo_days = {s: {p.name[:8] for p in (out / "yolo" / "images" / s).glob("*.jpg")} for s in ("train", "val", "test")}
    assert days_of["test"] and yolo_days["test"] == days_of["test"]
    assert not (yolo_days["train"] | yolo_days["val"]) & days_of["test"]
    assert yolo_days["train"] == days_of["train"] and yolo_days["val"] == days_of["val"]
    assert "path:" not in (out / "yolo" / "data.yaml").read_text()  # relative: the folder can move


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
    truth = read_truth(result.truth[0])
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
    code = main(["sim", "--config", str(cfg), "--size", "128x72", "--sessions-per-day", "2", "--out",
                 str(tmp_path / "o"), "--preview", str(tmp_path / "p.png")])
    assert code == 0
    scene = json.loads((tmp_path / "o" / "scene.json").read_text())
    assert scene["config"]["width"] == 128 and scene["config"]["minutes"] == 0.05
    assert [s["day"] for s in scene["sessions"]] == [0, 0]
    assert (tmp_path / "p.png").is_file()
    cfg.write_text("preset: phase1\nminuts: 1\n")
    assert main(["sim", "--config", str(cfg), "--out", str(tmp_path / "x")]) == 2
    assert "did you mean 'minutes'" in capsys.readouterr().err


def test_output_folder_same_run_redone_other_run_refused_unless_overwrite(tmp_path):
    from windcam.errors import ConfigError

    small = dict(preset="phase1", days=1, minutes=0.02, width=96, height=64)
    run_sim(SimConfig(**small, seed=1), tmp_path / "o")
    first = sorted(p.name for p in (tmp_path / "o" / "videos").glob("*.mp4"))
    run_sim(SimConfig(**small, seed=1), tmp_path / "o")  # the same run: redone in place
    with pytest.raises(ConfigError, match=r"holds the output of another simulation.*\(overwrite\)"):
        run_sim(SimConfig(**small, seed=2), tmp_path / "o")
    run_sim(SimConfig(**small, seed=2), tmp_path / "o", overwrite=True)
    second = sorted(p.name for p in (tmp_path / "o" / "videos").glob("*.mp4"))
    assert len(first) == len(second) == 1 and first != second  # replaced, not mixed
    scene = json.loads((tmp_path / "o" / "scene.json").read_text())
    assert scene["seed"] == 2 and len(scene["sessions"]) == 1
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    with pytest.raises(ConfigError, match="not empty and not a windcam sim output"):
        run_sim(SimConfig(**small, seed=1), tmp_path / "mine", overwrite=True)
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep"


@pytest.mark.parametrize("same_tree", [True, False])
def test_same_tree_keeps_one_tree_and_tripod_spot_for_the_campaign(tmp_path, same_tree):
    cfg = SimConfig(preset="phase1", days=4, minutes=0.02, seed=4, width=192, height=108, same_tree=same_tree,
                    leaf_density_range=(1.0, 1.0), occluders_per_min=0, defocus_per_min=0)
    result = run_sim(cfg, tmp_path / "s")
    scene = json.loads((result.out / "scene.json").read_text())
    placements = {(t["x_m"], t["depth_m"]) for s in scene["sessions"] for t in s["trees"]}
    widths = [read_truth(p).iloc[0][["x1", "x2"]].to_numpy(float) for p in sorted((result.out / "truth").glob("*.gz"))]
    widths = np.array([b - a for a, b in widths])  # crown width at frame 0, px (zoom varies by ±8 % per session)
    if same_tree:
        assert len(placements) == 1 and np.ptp(widths) / widths.mean() < 0.2
    else:
        assert len(placements) == 4


def test_a_stations_exposure_scales_what_it_measures_and_nothing_else():
    """An open station above sheltered trees (exposure 1.4) reads 1.4× the same campaign's
    station, hour by hour; the trees' wind is the same campaign's."""
    cfg = SimConfig(**CFG)
    exposed = SimConfig(**CFG, station={"exposure": 1.4})
    plans, syn, offset = campaign(cfg)
    plans2, syn2, _ = campaign(exposed)
    assert plans == plans2
    a, b = station_record(cfg, plans, syn, offset), station_record(exposed, plans2, syn2, offset)
    np.testing.assert_allclose(b.hourly_raw.to_numpy(), 1.4 * a.hourly_raw.to_numpy(), rtol=1e-12)


def test_sessions_per_day_film_one_day_at_distinct_hours(tmp_path):
    cfg = SimConfig(preset="phase2", days=2, sessions_per_day=3, minutes=0.02, seed=5, width=192, height=108, fps=10,
                    n_trees=2, vehicle_speed_mps=0, occluders_per_min=0, defocus_per_min=0)
    result = run_sim(cfg, tmp_path / "s")
    sessions = json.loads((result.out / "scene.json").read_text())["sessions"]
    starts = [pd.Timestamp(v.name[:16]) for v in sorted(result.videos)]
    assert len(starts) == 6 and len({s.date() for s in starts}) == 2
    for day in {s.date() for s in starts}:
        hours = [s.hour for s in starts if s.date() == day]
        assert len(set(hours)) == 3 and all(9 <= h <= 16 for h in hours)
    assert [s["session"] for s in sessions] == list(range(6)) and [s["day"] for s in sessions] == [0, 0, 0, 1, 1, 1]
    # one station record per day, whatever the sessions: 144 ten-minute means each, every session's hour labelled
    ten = read_station_files([result.out / "station" / "wind_10min.csv"]).data
    assert len(ten) == 2 * 144 and ten.index.is_unique
    hourly = read_station_files(result.station_files)
    assert np.isfinite(hourly.at(pd.DatetimeIndex(starts))).all()
