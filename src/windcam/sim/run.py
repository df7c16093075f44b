"""Run a synthetic recording campaign: plan the days, simulate wind, trees and station,
render and encode each session, and write truth, station files, the floor and previews.

Output layout (``DIR``)::

    videos/<UTC start>.mp4                      H.264 yuv420p, e.g. 20240501T093512Z.mp4
    station/en_climate_hourly_<PR>_<id>_<MM>-<YYYY>_P1H.csv   ECCC bulk hourly, header V4
    station/wind_10min.csv                      plain CSV of 10-minute means (UTC, interval end)
    truth/<video stem>.csv.gz                   one row per frame and visible tree (read_truth)
    floor.json                                  error of an ideal local-wind estimator vs the labels
    scene.json                                  every parameter, the seed, the windcam version
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import logging
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pandas as pd

from windcam import __version__
from windcam.clips import SPLITS, ClipSpec, split_days
from windcam.errors import ConfigError
from windcam.io import (
    check_image_path,
    check_out_folder,
    save_figure_atomic,
    write_bytes_atomic,
    write_json_atomic,
    write_text_atomic,
)
from windcam.progress import Progress, ProgressUpdate
from windcam.sim.build import build_scene, rng_for, session_look
from windcam.sim.capture import CaptureCamera
from windcam.sim.config import SimConfig
from windcam.sim.scene import project, render, truth_table
from windcam.sim.truth import read_truth, window_truth, write_truth
from windcam.sim.wind import turbulence
from windcam.video.writer import VideoWriter
from windcam.weather.eccc import write_bulk_hourly_v4
from windcam.weather.lst import lst_offset_from_coords
from windcam.weather.plain import write_plain_csv
from windcam.weather.series import StationInfo, WindSeries

logger = logging.getLogger(__name__)

__all__ = ["DayPlan", "SimResult", "Synoptic", "build_scene", "compute_floor", "plan_days", "read_truth", "run_sim",
           "window_truth", "write_truth"]


@dataclass(frozen=True)
class DayPlan:
    """One recording session: its index (every session's own), its day's date, mean wind
    and leaf density, and its start (UTC)."""

    index: int
    date: dt.date
    mean_kmh: float
    leaf_density: float
    start_utc: pd.Timestamp


def plan_days(cfg: SimConfig) -> list[DayPlan]:
    """Non-consecutive days across the season, means spanning the configured range; each
    day's ``sessions_per_day`` sessions start at distinct hours of 09–16 UTC, in order."""
    rng = rng_for(cfg.seed, 1)
    n = cfg.days
    span = (cfg.end_date - cfg.start_date).days + 1
    if n == 1:
        offsets = np.array([span // 2])
    else:
        spacing = (span - 1) / (n - 1)
        base = np.linspace(0, span - 1, n)
        jitter = rng.uniform(-0.3, 0.3, n) * spacing if spacing >= 3 else np.zeros(n)
        offsets = np.unique(np.clip(np.round(base + jitter), 0, span - 1).astype(int))
        while offsets.size < n:  # tiny spans: fill with any free days
            free = np.setdiff1d(np.arange(span), offsets)
            offsets = np.sort(np.append(offsets, free[: n - offsets.size]))
    lo, hi = cfg.day_mean_range_kmh
    means = np.linspace(lo, hi, n) if n > 1 else np.array([(lo + hi) / 2])
    means = rng.permutation(means) * rng.uniform(0.95, 1.05, n)
    d0, d1 = cfg.leaf_density_range
    dens = np.linspace(d0, d1, n) if n > 1 else np.array([d1])
    plans: list[DayPlan] = []
    per_day = cfg.sessions_per_day
    for k in range(n):
        day = cfg.start_date + dt.timedelta(days=int(offsets[k]))
        hours = [int(rng.integers(9, 17))] if per_day == 1 else sorted(rng.choice(8, per_day, replace=False) + 9)
        for hour in hours:
            # started near the top of the hour, as in the seed's protocol (§3.2.1)
            start = pd.Timestamp(dt.datetime(day.year, day.month, day.day, int(hour)), tz="UTC") + pd.Timedelta(
                seconds=int(rng.integers(0, 240)))
            plans.append(DayPlan(len(plans), day, float(means[k]), float(dens[k]), start))
    return plans


class Synoptic:
    """The large-scale wind shared by trees and station: daily means (interpolated between
    noons) modulated by a smooth drift with periods of 3–12 h, km/h."""

    def __init__(self, cfg: SimConfig, plans: list[DayPlan], first: dt.date, last: dt.date) -> None:
        rng = rng_for(cfg.seed, 2)
        days = pd.date_range(first, last, freq="D")
        means = rng.gamma(2.2, 7.0, days.size)  # ordinary days around the recording days
        by_date = {p.date: p.mean_kmh for p in plans}
        for i, d in enumerate(days):
            if d.date() in by_date:
                means[i] = by_date[d.date()]
        self.noon_s = ((days + pd.Timedelta(hours=12)).tz_localize("UTC").as_unit("s").asi8).astype(float)
        self.means = means
        k = 4
        self.periods = rng.uniform(3 * 3600, 12 * 3600, k)
        self.phases = rng.uniform(0, 2 * np.pi, k)
        self.weights = rng.dirichlet(np.ones(k))
        self.drift = 0.15

    def at(self, t_s: np.ndarray) -> np.ndarray:
        """Synoptic wind at UTC instants given as float seconds since the epoch."""
        base = np.interp(t_s, self.noon_s, self.means)
        shape = sum(w * np.sin(2 * np.pi * t_s / p + ph)
                    for w, p, ph in zip(self.weights, self.periods, self.phases, strict=True))
        return np.maximum(base * (1.0 + self.drift * np.sqrt(2.0) * shape), 0.3)


def _station_factor(cfg: SimConfig, t_s: np.ndarray) -> np.ndarray:
    """The station's wind ÷ the trees': its ``exposure`` times a slowly varying relative
    offset (±10–20 %)."""
    rng = rng_for(cfg.seed, 3)
    lo, hi = cfg.station.offset_range
    amp = rng.uniform(lo, hi)
    period = rng.uniform(8 * 3600, 30 * 3600)
    phase = rng.uniform(0, 2 * np.pi)
    bias = rng.choice([-1.0, 1.0]) * rng.uniform(0.0, 0.5) * amp
    return cfg.station.exposure * (1.0 + bias + amp * np.sin(2 * np.pi * t_s / period + phase))


@dataclass(frozen=True)
class StationRecord:
    """What the simulated station measured.

    Attributes
    ----------
    hourly : dict of (year, month) -> WindSeries
        Per LST month, the mean of the minutes before each hour rounded to whole km/h
        (NaN where an hour was made missing), as written to the ECCC files.
    hourly_raw : pandas.Series
        The same means before rounding (UTC index), km/h.
    ten_minute : WindSeries
        10-minute means of the recording days (stamped at the interval end), 0.1 km/h.
    """

    hourly: dict[tuple[int, int], WindSeries]
    hourly_raw: pd.Series
    ten_minute: WindSeries


def station_record(cfg: SimConfig, plans: list[DayPlan], syn: Synoptic, offset_h: float) -> StationRecord:
    """Simulate the station: hourly means per LST month and the recording days' 10-minute means."""
    st = cfg.station
    avg_s = st.averaging_min * 60
    months = sorted({(p.date.year, p.date.month) for p in plans})
    info = StationInfo(name=st.name, climate_id=st.climate_id, lat=st.lat, lon=st.lon, lst_offset_h=offset_h,
                       source_format="windcam-sim")
    ti = st.turbulence_intensity
    hourly: dict[tuple[int, int], WindSeries] = {}
    # continuous 1 Hz records for the recording days (UTC days)
    day_records: dict[dt.date, tuple[np.ndarray, np.ndarray]] = {}
    first_of_day: dict[dt.date, DayPlan] = {}
    for p in plans:
        first_of_day.setdefault(p.date, p)
    for p in first_of_day.values():  # each day once, its turbulence drawn by its first session
        t0 = pd.Timestamp(p.date, tz="UTC").value // 10**9
        t = t0 + np.arange(86400, dtype=float)
        u = syn.at(t) * _station_factor(cfg, t)
        unit = turbulence(rng_for(cfg.seed, 4, p.index), t.size, 1.0, mean_kmh=20.0, sigma_kmh=1.0)
        day_records[p.date] = (t, np.maximum(u * (1 + ti * unit), 0.0))
    rng = rng_for(cfg.seed, 5)
    raw_parts = []
    for year, month in months:
        start_lst = pd.Timestamp(year, month, 1)
        end_lst = start_lst + pd.offsets.MonthBegin(1)
        hours = pd.date_range(start_lst, end_lst, freq="1h", inclusive="left") - pd.Timedelta(hours=offset_h)
        hours = hours.tz_localize("UTC")
        hs = hours.as_unit("s").asi8.astype(float)
        # windows [H - avg, H) at 1 Hz
        grid = hs[:, None] - avg_s + np.arange(avg_s)[None, :]
        u = syn.at(grid) * _station_factor(cfg, grid)
        unit = turbulence(rng_for(cfg.seed, 6, year, month), avg_s, 1.0, mean_kmh=20.0, sigma_kmh=1.0,
                          count=hs.size)
        values = np.maximum(u * (1 + ti * unit), 0.0).mean(axis=1)
        for i, h in enumerate(hours):
            d = (h - pd.Timedelta(seconds=1)).date()
            if d in day_records:  # use the continuous record, consistent with the 10-minute file
                t, rec = day_records[d]
                j = int(h.value // 10**9 - t[0])
                if j - avg_s >= 0:
                    values[i] = rec[j - avg_s: j].mean()
        raw_parts.append(pd.Series(values, index=hours))
        wind = np.rint(values)
        if st.missing_hours_frac > 0:
            wind[rng.random(wind.size) < st.missing_hours_frac] = np.nan
        direction = (250 + 40 * np.sin(hs / 20000.0) + rng.normal(0, 15, hs.size)) % 360
        direction[direction == 0] = 360
        data = pd.DataFrame({"wind_kmh": wind, "gust_kmh": np.nan, "dir_deg": direction,
                             "flag": np.full(wind.size, "", dtype=object)},
                            index=pd.DatetimeIndex(hours, name="time_utc").as_unit("ns"))
        hourly[(year, month)] = WindSeries(data=data, station=info)
    frames = []
    for day, (_, rec) in day_records.items():
        means = rec.reshape(-1, 600).mean(axis=1)
        ends = pd.Timestamp(day, tz="UTC") + pd.to_timedelta(np.arange(1, means.size + 1) * 600, unit="s")
        frames.append(pd.DataFrame({"wind_kmh": np.round(means, 1), "gust_kmh": np.nan, "dir_deg": np.nan,
                                    "flag": np.full(means.size, "", dtype=object)},
                                   index=pd.DatetimeIndex(ends, name="time_utc").as_unit("ns")))
    ten = WindSeries(data=pd.concat(frames).sort_index(), station=info, cadence=pd.Timedelta(minutes=10))
    return StationRecord(hourly, pd.concat(raw_parts).sort_index(), ten)


def _metrics(label: np.ndarray, truth: np.ndarray) -> dict[str, object]:
    ok = np.isfinite(label) & np.isfinite(truth)
    lab, tru = label[ok], truth[ok]
    if lab.size == 0:
        return {"n": 0}
    err = lab - tru
    out: dict[str, object] = {"n": int(lab.size), "mae_kmh": float(np.mean(np.abs(err))),
                              "rmse_kmh": float(np.sqrt(np.mean(err**2))), "bias_kmh": float(np.mean(err))}
    if lab.size >= 2 and np.ptp(lab) > 0:
        slope, intercept = np.polyfit(lab, tru, 1)
        res = slope * lab + intercept - tru
        out["fit"] = {"slope": float(slope), "intercept_kmh": float(intercept),
                      "mae_kmh": float(np.mean(np.abs(res))), "rmse_kmh": float(np.sqrt(np.mean(res**2)))}
    return out


def compute_floor(windows: pd.DataFrame, hourly: WindSeries, ten_min: WindSeries, *,
                  clip: ClipSpec | None = None) -> dict[str, object]:
    """MAE/RMSE between station labels (interpolated at window middles) and the true window
    means, raw and after the best linear fit of the truth on the label.

    ``windows`` comes from :func:`window_truth` (plus ``mid_utc``) for the same ``clip``."""
    clip = clip or ClipSpec()
    mid = pd.DatetimeIndex(windows["mid_utc"])
    truth = windows["true_wind_kmh"].to_numpy(float)
    return {"clip_s": clip.clip_s, "stride_s": clip.stride_s, "n_windows": len(windows),
            "hourly": _metrics(hourly.at(mid), truth), "ten_minute": _metrics(ten_min.at(mid), truth)}


@dataclass(frozen=True)
class SimResult:
    """What a run wrote."""

    out: Path
    videos: list[Path]
    truth: list[Path]
    station_files: list[Path]
    floor: dict[str, Any]


def campaign(cfg: SimConfig) -> tuple[list[DayPlan], Synoptic, float]:
    """The recording days, the synoptic wind covering their months, the station's LST offset."""
    plans = plan_days(cfg)
    first = min(p.date for p in plans).replace(day=1) - dt.timedelta(days=1)
    last = max(p.date for p in plans).replace(day=28) + dt.timedelta(days=8)
    return plans, Synoptic(cfg, plans, first, last), lst_offset_from_coords(cfg.station.lat, cfg.station.lon)


#: What a run writes in its output folder (and what ``overwrite`` removes); YOLO export likewise.
_SIM_ENTRIES = ("videos", "station", "truth", "floor.json", "scene.json", ".windcam-sim.json")
_YOLO_ENTRIES = ("images", "labels", "data.yaml", ".windcam-sim.json")


def _run_digest(cfg: SimConfig) -> str:
    doc = {"config": cfg.model_dump(mode="json"), "windcam_version": __version__}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def _prepare_folder(folder: Path, entries: tuple[str, ...], digest: str, *, overwrite: bool, what: str) -> None:
    """Make ``folder`` ready for this run: new, empty, an interrupted or finished run of the
    same config (redone from scratch), or — with ``overwrite`` — any earlier run of ours.
    Anything else is refused, so results of two runs are never mixed."""
    check_out_folder(folder, what=what)
    present = sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []
    if present:
        marker = folder / ".windcam-sim.json"
        same = marker.is_file() and json.loads(marker.read_text() or "{}").get("run_sha256") == digest
        ours = set(present) <= set(entries)
        if not ours:
            raise ConfigError(f"{folder}: not empty and not a windcam sim {what} (holds {', '.join(present[:5])}); "
                              "choose an empty or new folder")
        if not (same or overwrite):
            raise ConfigError(f"{folder}: holds the {what} of another simulation; choose another folder, or "
                              "replace it (overwrite)", settings=("overwrite",))
        for name in present:
            target = folder / name
            shutil.rmtree(target) if target.is_dir() else target.unlink()
    folder.mkdir(parents=True, exist_ok=True)
    write_json_atomic(folder / ".windcam-sim.json", {"run_sha256": digest})


def run_sim(cfg: SimConfig, out: str | Path, *, export_yolo: str | Path | None = None,
            yolo_every_s: float = 2.0, preview: str | Path | None = None, overwrite: bool = False,
            progress: Progress | None = None) -> SimResult:
    """Simulate a campaign into ``out`` (see the module docstring for the layout).

    ``out`` (and ``export_yolo``) must be new, empty, or hold a run of the same config
    (which is redone); ``overwrite=True`` replaces an earlier run of another config.
    """
    from windcam.weather.readers import read_station_files

    out = Path(out)
    if preview is not None:
        check_image_path(preview, what="preview")
    digest = _run_digest(cfg)
    _prepare_folder(out, _SIM_ENTRIES, digest, overwrite=overwrite, what="output")
    if export_yolo:
        _prepare_folder(Path(export_yolo), _YOLO_ENTRIES, digest, overwrite=overwrite, what="YOLO export")
    for sub in ("videos", "station", "truth"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    plans, syn, offset_h = campaign(cfg)
    st = cfg.station
    record = station_record(cfg, plans, syn, offset_h)
    station_files = []
    for (year, month), series in sorted(record.hourly.items()):
        path = out / "station" / f"en_climate_hourly_{st.province}_{st.climate_id}_{month:02d}-{year}_P1H.csv"
        station_files.append(write_bulk_hourly_v4(series, path))
    write_plain_csv(record.ten_minute, out / "station" / "wind_10min.csv")
    hourly_read = read_station_files(station_files)  # labels as a user's reader sees them
    ten_read = read_station_files([out / "station" / "wind_10min.csv"])

    yolo = _YoloExport(Path(export_yolo), plans, cfg.split) if export_yolo else None
    previews: list[tuple[np.ndarray, pd.DataFrame]] = []
    videos, truths, sessions, windows = [], [], [], []
    day_of = {d: i for i, d in enumerate(dict.fromkeys(p.date for p in plans))}  # the recording day's ordinal
    total = sum(int(round(cfg.minutes * 60 * session_look(cfg, p).fps)) for p in plans)
    done = 0
    for plan in plans:
        scene, spec = build_scene(cfg, plan, syn)
        proj = project(scene)
        truth = truth_table(scene, proj)
        video_path = out / "videos" / spec.video
        every = max(int(round(yolo_every_s * scene.fps)), 1)
        want_preview = preview is not None and not previews
        preview_at = set(np.linspace(0, scene.n_frames - 1, 6).astype(int)) if want_preview else set()
        by_frame = truth.groupby("frame") if (yolo or want_preview) else None
        look = spec.look
        with VideoWriter(video_path, width=scene.width, height=scene.height, fps=scene.fps, crf=int(look["crf"]),
                         preset=str(look["x264_preset"]), threads=cfg.threads,
                         x264_options=cfg.x264_options()) as writer:
            cheap = session_look(cfg, plan).capture
            camera = CaptureCamera(cheap, scene.fps) if cheap is not None else None
            for i, frame in enumerate(render(scene, proj)):
                if camera is not None:
                    frame = camera(frame)
                writer.write(frame)
                if yolo and i % every == 0:
                    yolo.add(plan, spec.video, i, frame, _frame_rows(by_frame, i))
                if i in preview_at:
                    previews.append((frame.copy(), _frame_rows(by_frame, i)))
                done += 1
                if progress and (i % 30 == 0 or i == scene.n_frames - 1):
                    progress(ProgressUpdate(spec.video, done, total))
        truth_path = out / "truth" / (video_path.stem + ".csv.gz")
        write_truth(truth_path, truth)
        if cfg.preset == "phase1" and cfg.crop_sidecar:
            _write_crop_sidecar(video_path, plan, truth, (scene.width, scene.height), cfg.clip.crop_margin)
        w = window_truth(truth, scene.fps, scene.n_frames, clip=cfg.clip)
        w.insert(0, "video", spec.video)
        w["mid_utc"] = plan.start_utc + pd.to_timedelta(w["mid_s"], unit="s")
        windows.append(w)
        videos.append(video_path)
        truths.append(truth_path)
        sessions.append(spec.__dict__ | {"session": plan.index, "day": day_of[plan.date], "date": plan.date.isoformat(),
                                         "day_mean_kmh": round(plan.mean_kmh, 4),
                                         "leaf_density": round(plan.leaf_density, 4)})
        logger.info("%s: %d frames, %d trees", spec.video, scene.n_frames, len(scene.trees))
    all_windows = pd.concat(windows, ignore_index=True)
    floor = compute_floor(all_windows, hourly_read, ten_read, clip=cfg.clip)
    write_json_atomic(out / "floor.json", floor)
    write_json_atomic(out / "scene.json", {
        "windcam_version": __version__, "seed": cfg.seed, "config": cfg.model_dump(mode="json"),
        "station_lst_offset_h": offset_h, "sessions": sessions,
        "station_files": [p.name for p in station_files]})
    if yolo:
        yolo.finish()
    if preview is not None and previews:
        _write_preview(Path(preview), previews, all_windows, hourly_read, plans[0])
    return SimResult(out, videos, truths, station_files, floor)


def _write_crop_sidecar(video: Path, plan: DayPlan, truth: pd.DataFrame, frame_wh: tuple[int, int],
                        margin: float) -> None:
    """``<video>.json``: the start time and the crop a per-tree model sees — the crown's
    median box over the session, padded by ``margin`` (the estimate's window for a tree
    seen from a fixed camera)."""
    from windcam.features.transform import padded_boxes

    box = truth[["x1", "y1", "x2", "y2"]].median().to_numpy()
    crop = padded_boxes((box[:2] + box[2:])[None] / 2, (box[2:] - box[:2])[None], margin, frame_wh)[0]
    write_json_atomic(video.with_suffix(".json"), {"start_utc": plan.start_utc.isoformat().replace("+00:00", "Z"),
                                                   "crop_xyxy": [int(v) for v in crop]})


def _frame_rows(by_frame: Any, i: int) -> pd.DataFrame:
    try:
        return by_frame.get_group(i)
    except KeyError:
        return pd.DataFrame(columns=["x1", "y1", "x2", "y2", "visible_frac", "tree_id", "wind_kmh"])


class _YoloExport:
    """Frames as JPEG plus YOLO labels (class 0 ``tree``), split by recording day with the
    dataset build's own :func:`~windcam.clips.split_days`: the detector trains on the
    dataset's train days, validates on its val days, and its test days go to
    ``images/test`` only, so no wind-model test day is ever seen by the detector."""

    def __init__(self, root: Path, plans: list[DayPlan], split: tuple[float, float, float]) -> None:
        self.root = root
        self.split_of = split_days([p.start_utc.strftime("%Y-%m-%d") for p in plans], split)
        self.count = dict.fromkeys(SPLITS, 0)
        for name in SPLITS:
            (root / "images" / name).mkdir(parents=True, exist_ok=True)
            (root / "labels" / name).mkdir(parents=True, exist_ok=True)

    def add(self, plan: DayPlan, video: str, i: int, frame: np.ndarray, rows: pd.DataFrame) -> None:
        split = self.split_of[plan.start_utc.strftime("%Y-%m-%d")]
        h, w = frame.shape[:2]
        stem = f"{Path(video).stem}_{i:06d}"
        lines = []
        for r in rows.itertuples():
            if r.visible_frac < 0.5:
                continue
            x1, y1, x2, y2 = max(r.x1, 0), max(r.y1, 0), min(r.x2, w), min(r.y2, h)
            if x2 - x1 < 4 or y2 - y1 < 4:
                continue
            lines.append(f"0 {(x1 + x2) / 2 / w:.6f} {(y1 + y2) / 2 / h:.6f} {(x2 - x1) / w:.6f} {(y2 - y1) / h:.6f}")
        ok, jpg = cv2.imencode(".jpg", cv2.cvtColor(frame, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 92])
        write_bytes_atomic(self.root / "images" / split / f"{stem}.jpg", jpg.tobytes())
        write_text_atomic(self.root / "labels" / split / f"{stem}.txt", "\n".join(lines) + ("\n" if lines else ""))
        self.count[split] += 1

    def finish(self) -> None:
        """Write ``data.yaml`` (paths relative to it, so the folder can be moved)."""
        val = "images/val" if self.count["val"] else "images/train"  # too few days for a val day
        text = f"train: images/train\nval: {val}\ntest: images/test\nnames:\n  0: tree\n"
        write_text_atomic(self.root / "data.yaml", text)


def _write_preview(path: Path, previews: list[tuple[np.ndarray, pd.DataFrame]], windows: pd.DataFrame,
                   hourly: WindSeries, plan: DayPlan) -> None:
    """Contact sheet of frames with crown boxes, and the wind series under it."""
    from windcam.io import pyplot

    plt = pyplot()

    tiles = []
    for frame, rows in previews:
        img = frame.copy()
        for r in rows.itertuples():
            cv2.rectangle(img, (int(r.x1), int(r.y1)), (int(r.x2), int(r.y2)), (40, 220, 40), 2)
            cv2.putText(img, f"{r.wind_kmh:.0f} km/h", (int(r.x1) + 4, max(int(r.y1) + 22, 22)),
                        cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 2, cv2.LINE_AA)
        tiles.append(img)
    fig = plt.figure(figsize=(12, 8.5), dpi=100)
    grid = fig.add_gridspec(3, 3, height_ratios=[1, 1, 0.8])
    for k, img in enumerate(tiles[:6]):
        ax = fig.add_subplot(grid[k // 3, k % 3])
        ax.imshow(img)
        ax.set_axis_off()
    ax = fig.add_subplot(grid[2, :])
    first = windows[windows["video"] == windows["video"].iloc[0]]
    ax.plot(first["mid_utc"].dt.tz_convert(None), first["true_wind_kmh"], lw=1, label="true local wind (2.7 s windows)")
    t = pd.DatetimeIndex(first["mid_utc"])
    ax.plot(t.tz_convert(None), hourly.at(t), lw=1.5, label="station label (hourly, interpolated)")
    ax.set_ylabel("km/h")
    ax.set_title(f"{first['video'].iloc[0]} — day mean {plan.mean_kmh:.1f} km/h, leaf density {plan.leaf_density:.2f}")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure_atomic(fig, path)
