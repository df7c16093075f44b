"""Dataset build on a simulated campaign: counts, labels, filters vs truth, split, stats,
determinism, resume after SIGKILL, Dask, real footage, bad input."""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from tests.conftest import write_plain_station
from tests.dataset.conftest import filter_scores, write_config
from windcam.clips import ClipSpec
from windcam.config import load_config
from windcam.dataset import DatasetConfig, build_dataset, data_file_digests
from windcam.errors import ConfigError, DatasetError, VideoError

FPS = 30


def build(cfg_path, out, **kw):
    return build_dataset(load_config(cfg_path, DatasetConfig), out, base_dir=cfg_path.parent,
                         cfg_text=cfg_path.read_text(), **kw)


def all_clips(out):
    meta = pd.read_csv(out / "clips_metadata.csv")
    dropped = pd.read_csv(out / "clips_dropped.csv")
    return meta, dropped


def test_layout_and_counts(built, sim_run):
    summary, out, cfg_path = built
    result, sim = sim_run
    meta, dropped = all_clips(out)
    for name in ("clips_metadata.csv", "stats.json", "build.log", "cfg.yaml", "timings.json"):
        assert (out / name).is_file()
    assert (out / "cfg.yaml").read_text() == cfg_path.read_text()  # verbatim
    assert not (out / ".work").exists()
    assert list(meta.columns[:10]) == ["filename", "split", "t_mid_utc", "wind_kmh", "class_id", "video",
                                       "start_pts_s", "start_frame", "blur_var", "occlusion_frac"]
    assert "day" in meta.columns
    for row in meta.itertuples():
        arr = np.load(out / row.split / row.filename)
        assert arr.dtype == np.uint8 and arr.shape == (20, 224, 224)
        break
    n_files = sum(len(list((out / s).glob("*.npy"))) for s in ("train", "val", "test"))
    assert n_files == len(meta) == summary.kept
    # per video: floor((duration - 2.7) / 1) + 1 windows = kept + dropped
    duration = 0.4 * 60
    for video in result.videos:
        kept = int((meta["video"] == video.name).sum())
        drops = int((dropped["video"] == video.name).sum())
        assert kept + drops == ClipSpec().count(duration) == 22
    assert summary.windows == 14 * 22
    assert set(dropped["reason"]) <= {"blur", "occlusion", "unlabelled"}
    assert meta["filename"].str.match(r"^clip_\d{8}_\d{6}(_\d+)?\.npy$").all()
    assert meta["filename"].is_unique


def test_labels_equal_independent_interpolation(built, sim_run):
    _, out, _ = built
    result, _ = sim_run
    # read the ECCC files with the csv module: LST (UTC-5 for the station) -> UTC seconds
    times, winds = [], []
    for path in result.station_files:
        with open(path, encoding="utf-8-sig", newline="") as f:
            for row in csv.DictReader(f):
                if row["Wind Spd (km/h)"] == "":
                    continue
                lst = pd.Timestamp(row["Date/Time (LST)"])
                times.append((lst + pd.Timedelta(hours=5)).tz_localize("UTC").value / 1e9)
                winds.append(float(row["Wind Spd (km/h)"]))
    order = np.argsort(times)
    t, w = np.array(times)[order], np.array(winds)[order]
    meta, _ = all_clips(out)
    mids = pd.to_datetime(meta["t_mid_utc"]).map(lambda x: x.value / 1e9).to_numpy()
    np.testing.assert_allclose(meta["wind_kmh"].to_numpy(), np.interp(mids, t, w), rtol=1e-9, atol=1e-9)
    # t_mid = t_start + 1.35 s, class ids from the bins
    starts = pd.to_datetime(meta["t_start_utc"])
    assert ((pd.to_datetime(meta["t_mid_utc"]) - starts) == pd.Timedelta(seconds=1.35)).all()
    expect = np.minimum((meta["wind_kmh"] // 5).astype(int), 7)
    assert (meta["class_id"] == expect).all()


def test_filters_against_simulator_truth(built, sim_run):
    _, out, _ = built
    _, sim = sim_run
    for name, (n_truth, _, precision, recall) in filter_scores(out, sim).items():
        assert n_truth >= 10, name
        assert precision >= 0.9 and recall >= 0.9, (name, precision, recall)


def test_split_by_day_in_order(built):
    _, out, _ = built
    meta, _ = all_clips(out)
    days = meta.groupby("split")["day"].agg(["min", "max", "nunique"])
    assert days.loc["train", "nunique"] == 9 and days.loc["val", "nunique"] == 2 and days.loc["test", "nunique"] == 3
    assert days.loc["train", "max"] < days.loc["val", "min"] <= days.loc["val", "max"] < days.loc["test", "min"]
    assert meta.groupby("day")["split"].nunique().max() == 1
    log = (out / "build.log").read_text()
    assert "per-bin counts and shares" in log and "share check" in log and "frames/s" in log


def test_stats_match_recomputation(built):
    _, out, _ = built
    meta, _ = all_clips(out)
    total = total_sq = 0.0
    n = 0
    for name in meta[meta["split"] == "train"]["filename"]:
        a = np.load(out / "train" / name).astype(np.float64) / 255.0
        total += a.sum()
        total_sq += (a**2).sum()
        n += a.size
    mean = total / n
    std = np.sqrt(total_sq / n - mean**2)
    stats = json.loads((out / "stats.json").read_text())
    assert stats["mean"] == pytest.approx(mean, rel=1e-9) and stats["std"] == pytest.approx(std, rel=1e-7)


def test_build_twice_identical(built, sim_run, tmp_path):
    _, out, cfg_path = built
    build(cfg_path, tmp_path / "again")
    a, b = data_file_digests(out), data_file_digests(tmp_path / "again")
    assert len(a) > 50 and a == b


def test_dask_two_workers_identical(built, tmp_path):
    _, out, cfg_path = built
    build(cfg_path, tmp_path / "dask", workers=2)
    assert data_file_digests(tmp_path / "dask") == data_file_digests(out)


def test_sigkill_then_resume_identical(built, tmp_path):
    _, out, cfg_path = built
    target = tmp_path / "killed"
    cmd = [sys.executable, "-m", "windcam.cli", "dataset", "build", str(cfg_path), "--out", str(target)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while time.time() < deadline:
        done = list((target / ".work").glob("*/result.json")) if (target / ".work").exists() else []
        if len(done) >= 3:
            break
        if proc.poll() is not None:
            pytest.fail("the build finished before it could be interrupted")
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert not (target / "clips_metadata.csv").exists()
    with pytest.raises(DatasetError, match=r"resuming \(resume\)"):
        build(cfg_path, target)
    build(cfg_path, target, resume=True)
    assert data_file_digests(target) == data_file_digests(out)


def test_finished_dir_with_other_config_refused(built, sim_run, tmp_path):
    _, out, _ = built
    _, sim = sim_run
    other = write_config(sim, blur_threshold=50)
    with pytest.raises(DatasetError, match="different config"):
        build(other, out)
    same = build(built[2], out)  # same config: already built, nothing redone
    assert same.kept == built[0].kept


def test_config_errors_before_any_work(sim_run, tmp_path):
    _, sim = sim_run
    bad = sim / "bad.yaml"
    bad.write_text("videos: [videos/*.mp4]\nstation: [station/*.csv]\nclip:\n  clip_len: 3\n")
    with pytest.raises(ConfigError, match=r"clip\.clip_len'; did you mean 'clip_s'"):
        load_config(bad, DatasetConfig)
    bad.write_text("videos: [videos/*.mp4]\nstation: [station/*.csv]\noccluson_frac: 0.4\n")
    with pytest.raises(ConfigError, match="occlusion_frac"):
        load_config(bad, DatasetConfig)
    bad.write_text("videos: [videos/*.mp4]\nstation: [station/*.csv]\nclip:\n  n_frames: 1\n")
    with pytest.raises(ConfigError, match=r"clip\.n_frames = 1.*\[2, 256\]"):
        load_config(bad, DatasetConfig)
    bad.write_text("videos: [videos/*.mp4]\nstation: [station/*.csv]\nseed: 42\n")  # the build has no randomness
    with pytest.raises(ConfigError, match="unknown key 'seed'"):
        load_config(bad, DatasetConfig)


def test_phase2_disjoint_segments(sim_run, tmp_path):
    _, sim = sim_run
    out = tmp_path / "p2"
    build(write_config(sim, clip={"stride_s": 2.7}, blur_threshold=0, occlusion_frac=1.0), out)
    meta, dropped = all_clips(out)
    assert dropped.empty
    for _, g in meta.groupby("video"):
        assert np.allclose(np.diff(g["start_pts_s"]), 2.7)
        assert len(g) == ClipSpec(stride_s=2.7).count(24.0) == 8


def test_flat_clip_keys_of_the_first_release_still_read():
    cfg = DatasetConfig.model_validate({"videos": ["v"], "station": ["s"], "stride_s": 2.7, "frames": 10})
    assert cfg.clip == ClipSpec(stride_s=2.7, n_frames=10)
    with pytest.raises(ValueError, match="given twice"):
        DatasetConfig.model_validate({"videos": ["v"], "station": ["s"], "stride_s": 2.7, "clip": {"stride_s": 1}})


def test_real_footage(tree_video, tmp_path):
    src = tree_video
    folder = tmp_path / "real"
    folder.mkdir()
    shutil.copy(src, folder / "tree_window.mp4")
    start = pd.Timestamp("2024-05-01T12:00:00Z")
    write_plain_station(folder / "wind.csv", str(start), [-1, 0, 1], [4.0, 8.0, 12.0])
    cfg = folder / "real.yaml"
    cfg.write_text("videos: [tree_window.mp4]\nstation: [wind.csv]\n"
                   "start_times:\n  tree_window.mp4: '2024-05-01T12:00:00Z'\n")
    summary = build(cfg, folder / "ds")
    meta, dropped = all_clips(folder / "ds")
    assert summary.errors == []
    assert len(meta) + len(dropped) == ClipSpec().count(68 / 15) == 2
    assert len(meta) == 2  # sharp, unoccluded
    arr = np.load(folder / "ds" / meta["split"][0] / meta["filename"][0])
    assert arr.shape == (20, 224, 224)
    assert meta["wind_kmh"][0] == pytest.approx(8.0 + 4.0 * 1.35 / 3600)
    assert meta["filename"][0] == "clip_20240501_120000.npy"


def test_bad_inputs_reported_and_skipped(sim_run, tree_video, tmp_path):
    result, sim = sim_run
    folder = tmp_path / "bad"
    (folder / "videos").mkdir(parents=True)
    good = result.videos[0]
    shutil.copy(good, folder / "videos" / good.name)
    shutil.copytree(sim / "station", folder / "station")
    raw = good.read_bytes()
    (folder / "videos" / "20240115T100000Z.mp4").write_bytes(raw[: len(raw) // 2])  # truncated copy
    (folder / "videos" / "20240115T110000Z.mp4").write_bytes(np.random.default_rng(1).bytes(5000))  # corrupt
    real = tree_video.read_bytes()
    (folder / "videos" / "tree_window.mp4").write_bytes(real)  # no time in the name
    (folder / "videos" / "20300101T000000Z.mp4").write_bytes(real)  # not covered by the station
    (folder / "videos" / "20240115T120000Z.mp4").write_bytes(real[: len(real) // 2])  # truncated real MP4
    from windcam.sim import SimConfig, run_sim

    short = run_sim(SimConfig(preset="phase1", days=1, minutes=0.03, seed=2, width=160, height=96,
                              start_date="2024-01-10", end_date="2024-01-20"), tmp_path / "short")
    shutil.copy(short.videos[0], folder / "videos" / short.videos[0].name)  # 1.8 s: shorter than a clip
    cfg = folder / "bad.yaml"
    cfg.write_text("videos: ['videos/*.mp4']\nstation: ['station/en_climate_hourly_*.csv']\n")
    summary = build(cfg, folder / "ds")
    errors = " | ".join(summary.errors)
    for name in ("20240115T100000Z.mp4", "20240115T110000Z.mp4", "20240115T120000Z.mp4"):
        assert f"{name}: cannot open video" in errors
    assert "tree_window.mp4: no UTC start time" in errors
    assert "does not cover" in errors and "shorter than one 2.7 s clip" in errors
    assert summary.kept > 0  # the good video still built
    log = (folder / "ds" / "build.log").read_text()
    assert "errors:" in log and "does not cover" in log
    with pytest.raises(VideoError):
        build(cfg, folder / "strict", strict=True)


def test_existing_scheduler_identical(built, tmp_path):
    from dask.distributed import LocalCluster

    _, out, cfg_path = built
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        build(cfg_path, tmp_path / "sched", scheduler=cluster.scheduler_address)
    assert data_file_digests(tmp_path / "sched") == data_file_digests(out)


def test_cli_build_and_errors(sim_run, tmp_path, capsys):
    from windcam.cli import main

    _, sim = sim_run
    cfg = write_config(sim, clip={"stride_s": 2.7})
    assert main(["dataset", "build", str(cfg), "--out", str(tmp_path / "cli")]) == 0
    assert "clips kept of" in capsys.readouterr().out
    bad = sim / "bad_cli.yaml"
    bad.write_text("videos: [videos/*.mp4]\nstation: [station/*.csv]\nclip:\n  strde_s: 2\n")
    assert main(["dataset", "build", str(bad), "--out", str(tmp_path / "never")]) == 2
    assert "did you mean 'stride_s'" in capsys.readouterr().err
    assert not (tmp_path / "never").exists()


def test_dask_tasks_share_one_copy_of_the_station_series(tmp_path):
    """Passed to ``client.map`` as a plain argument, the series was copied into every task
    and kept by the worker while the build ran: 2026-12-18, 14,266 videos and five years of
    hourly data took each worker to 9 GB after half of them."""
    import psutil
    from dask.distributed import Client, LocalCluster, wait

    from windcam.dataset.build import VideoJob, _submit
    from windcam.weather import WindSeries

    t = pd.date_range("2000-01-01", periods=20 * 8760, freq="h", tz="UTC", unit="ns")
    rng = np.random.default_rng(3)
    data = pd.DataFrame({"wind_kmh": rng.uniform(0, 40, len(t)), "gust_kmh": np.nan, "dir_deg": 0.0,
                         "flag": ""}, index=pd.Index(t, name="time_utc"))
    series = WindSeries(data=data)  # ~7 MB pickled
    work, jobs = tmp_path / "work", []
    for i in range(60):  # finished videos: each task reads its marker and returns
        (work / f"v{i}").mkdir(parents=True)
        (work / f"v{i}" / "result.json").write_text(json.dumps({"key": f"v{i}", "rows": []}))
        jobs.append(VideoJob(path=f"v{i}.mp4", key=f"v{i}", start_utc_ns=0, day="2000-01-01"))

    def rss_mb():
        return psutil.Process().memory_info().rss / 2**20

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as client:
        before = next(iter(client.run(rss_mb).values()))
        futures = _submit(client, jobs, DatasetConfig(videos=["*.mp4"], station=["s.csv"]), series, work, False)
        wait(futures)
        assert [f.result()["key"] for f in futures] == [j.key for j in jobs]
        grown = next(iter(client.run(rss_mb).values())) - before
    assert grown < 120, f"worker grew {grown:.0f} MB for 60 tasks (a copy of the series each: ~400 MB)"
