"""Build a labelled clip dataset from raw videos and station records (SPEC §2, seed §4.2).

Each video is decoded once, in stream order; a sliding :class:`~windcam.clips.ClipAssembler`
hands out overlapping clips as soon as their frames have been seen, so memory holds a few
clips, never the video. Work happens per video (one Dask task each when scaled out) in
``OUT/.work/<video>/``: clips are written under temporary names, then a ``result.json``
marks the video done. A final step names the clips, moves them into ``train/ val/ test/``,
and writes ``stats.json``, ``build.json``, ``build.log``, ``timings.json`` and, last,
``clips_metadata.csv``. An interrupted build resumes from the finished videos, and the
result is byte-identical to an uninterrupted build.
"""

from __future__ import annotations

import collections
import glob
import hashlib
import json
import logging
import math
import os
import shutil
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import av
import cv2
import numpy as np
import pandas as pd
import yaml

from windcam import __version__
from windcam.clips.windows import ClipAssembler, ClipWindow, class_ids, expected_clip_count
from windcam.dataset.config import DatasetConfig
from windcam.errors import DatasetError, VideoError
from windcam.features.quality import blur_variance, occlusion_fraction
from windcam.features.transform import crop_box, preprocess
from windcam.video.names import start_time_for
from windcam.video.reader import iter_frames, luma, probe
from windcam.weather.readers import read_station_files
from windcam.weather.series import WindSeries

logger = logging.getLogger(__name__)

__all__ = ["DATA_FILES", "BuildSummary", "VideoJob", "build_dataset", "data_file_digests", "process_video",
           "split_days"]

SPLITS = ("train", "val", "test")
DROP_REASONS = ("unlabelled", "blur", "occlusion")
#: Files whose bytes are deterministic (the build log and timings are not).
DATA_FILES = ("clips_metadata.csv", "clips_dropped.csv", "stats.json", "build.json", "cfg.yaml")
METADATA_COLUMNS = ["filename", "split", "t_mid_utc", "wind_kmh", "class_id", "video", "start_pts_s",
                    "start_frame", "blur_var", "occlusion_frac", "day", "t_start_utc"]

Progress = Callable[[str, dict[str, object]], None]


@dataclass(frozen=True)
class VideoJob:
    """One video to cut into clips."""

    path: str
    key: str  # unique folder name under .work
    start_utc_ns: int
    day: str
    split: str


def _iso(ns: int) -> str:
    return pd.Timestamp(ns, tz="UTC").isoformat().replace("+00:00", "Z")


def _atomic_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _atomic_npy(path: Path, array: np.ndarray) -> None:
    tmp = path.with_name(f".{path.stem}.tmp.npy")
    np.save(tmp, array, allow_pickle=False)
    os.replace(tmp, path)


def split_days(days: list[str], split: tuple[float, float, float]) -> dict[str, str]:
    """Assign recording days (sorted) to train/val/test in chronological order.

    ``split`` holds day counts when they add up to the number of days, else proportions
    (largest remainders; val and test get at least one day when there are three or more).
    """
    days = sorted(set(days))
    n = len(days)
    if n == 0:
        return {}
    values = np.asarray(split, float)
    if np.allclose(values, np.round(values)) and int(round(values.sum())) == n:
        counts = np.round(values).astype(int)
    else:
        raw = values / values.sum() * n
        counts = np.floor(raw).astype(int)
        for i in np.argsort(-(raw - counts), kind="stable")[: n - counts.sum()]:
            counts[i] += 1
        if n >= 3:
            for i in (1, 2):
                if counts[i] == 0 and values[i] > 0:
                    counts[i] = 1
                    counts[int(np.argmax(counts))] -= 1
    out = {}
    k = 0
    for name, c in zip(SPLITS, counts, strict=True):
        for d in days[k: k + c]:
            out[d] = name
        k += c
    return out


def process_video(job: VideoJob, cfg: DatasetConfig, series: WindSeries, work: str,
                  progress: Callable[[int], None] | None = None) -> dict[str, object]:
    """Cut one video into clips under ``work/<job.key>/`` and return its result (JSON-able).

    A finished video (its ``result.json`` exists) is not decoded again.
    """
    folder = Path(work) / job.key
    marker = folder / "result.json"
    if marker.is_file():
        return json.loads(marker.read_text(encoding="utf-8"))
    folder.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    result: dict[str, object] = {"video": job.path, "key": job.key, "start_utc": _iso(job.start_utc_ns),
                                 "day": job.day, "split": job.split, "rows": [], "dropped": [],
                                 "drops": dict.fromkeys(DROP_REASONS, 0), "frames": 0, "duration_s": 0.0,
                                 "windows": 0, "error": None, "hist": [0] * 256}
    rows: list[dict[str, object]] = result["rows"]  # type: ignore[assignment]
    dropped: list[dict[str, object]] = result["dropped"]  # type: ignore[assignment]
    drops: dict[str, int] = result["drops"]  # type: ignore[assignment]
    hist = np.zeros(256, np.int64)
    max_gap = pd.Timedelta(seconds=cfg.max_gap_s) if cfg.max_gap_s else None
    try:
        info = probe(job.path)
        if math.isfinite(info.duration_s) and info.duration_s + 1e-6 < cfg.clip_s:
            raise VideoError(f"{job.path}: {info.duration_s:.2f} s long, shorter than one {cfg.clip_s} s clip")
        valid = series.time_utc[~np.isnan(series.wind_kmh)]
        dur_ns = int((info.duration_s if math.isfinite(info.duration_s) else 0.0) * 1e9)
        if len(valid) == 0 or job.start_utc_ns > valid[-1].value or job.start_utc_ns + dur_ns < valid[0].value:
            span = f"{_iso(valid[0].value)} .. {_iso(valid[-1].value)}" if len(valid) else "no valid data"
            raise VideoError(f"{job.path}: the station series ({span}) does not cover the video "
                             f"({_iso(job.start_utc_ns)} + {info.duration_s:.0f} s)")
        box = crop_box(info.width, info.height, crop_xyxy=cfg.crop_xyxy, size=cfg.crop_size)
        asm = ClipAssembler(clip_s=cfg.clip_s, stride_s=cfg.stride_s, n=cfg.frames)
        clip_ns = int(round(cfg.clip_s * 1e9))

        def getter(frame: av.VideoFrame) -> Callable[[], np.ndarray]:
            return lambda: preprocess(luma(frame), box, cfg.out_size)

        def emit(clip: ClipWindow) -> None:
            frames = clip.stack()
            start_ns = job.start_utc_ns + int(round((clip.start_s - (asm.first_pts or 0.0)) * 1e9))
            mid_ns = start_ns + clip_ns // 2
            wind = float(series.at(np.array([mid_ns], dtype="datetime64[ns]"), max_gap=max_gap)[0])
            blur = blur_variance(frames[0])
            occ = occlusion_fraction(frames, delta=cfg.occlusion_delta)
            reason = None
            if not math.isfinite(wind):
                reason = "unlabelled"
            elif blur < cfg.blur_threshold:
                reason = "blur"
            elif occ > cfg.occlusion_frac:
                reason = "occlusion"
            record = {"index": int(clip.index), "t_start_ns": start_ns, "t_mid_ns": mid_ns,
                      "wind_kmh": wind if math.isfinite(wind) else None,
                      "start_pts_s": float(clip.start_s), "start_frame": int(clip.frame_index[0]),
                      "blur_var": round(blur, 6), "occlusion_frac": round(occ, 6)}
            if reason:
                drops[reason] += 1
                dropped.append(record | {"reason": reason})
                return
            _atomic_npy(folder / f"{clip.index:06d}.npy", frames)
            counts = cv2.calcHist([frames.reshape(-1, frames.shape[-1])], [0], None, [256], [0, 256])
            hist[:] += np.rint(counts.ravel()).astype(np.int64)  # exact: < 2**24 pixels per clip
            rows.append(record)

        n = 0
        try:
            for pts, frame in iter_frames(job.path, threads=cfg.decode_threads, prefetch=16):
                for clip in asm.push(pts, getter(frame)):
                    emit(clip)
                n += 1
                if progress and n % 64 == 0:
                    progress(n)
            for clip in asm.finish():
                emit(clip)
            if progress:
                progress(n)
        finally:
            result["frames"] = asm.frames_seen
            result["duration_s"] = asm.duration_s()
        result["windows"] = expected_clip_count(asm.duration_s(), clip_s=cfg.clip_s, stride_s=cfg.stride_s)
        if result["windows"] == 0:
            raise VideoError(f"{job.path}: {asm.duration_s():.2f} s long, shorter than one {cfg.clip_s} s clip")
    except VideoError as exc:
        result["error"] = str(exc)
        result["windows"] = len(rows) + sum(drops.values())
    except ValueError as exc:  # e.g. a crop box outside the frame
        result["error"] = f"{job.path}: {exc}"
    result["hist"] = hist.tolist()
    result["seconds"] = time.perf_counter() - t0
    _atomic_bytes(marker, json.dumps(result).encode())
    return result


@dataclass(frozen=True)
class BuildSummary:
    """What a build produced."""

    out: Path
    kept: int
    windows: int
    drops: dict[str, int]
    errors: list[str]
    frames: int
    wall_s: float
    per_split: dict[str, int]


def _resolve(patterns: Iterable[str], base: Path, what: str) -> list[Path]:
    files: list[Path] = []
    for pat in patterns:
        p = Path(pat) if Path(pat).is_absolute() else base / pat
        matches = sorted(Path(m) for m in glob.glob(str(p))) if glob.has_magic(str(p)) else [p]
        if not matches or not all(m.exists() for m in matches):
            raise DatasetError(f"{what} {pat!r}: no such file (looked in {base})")
        files.extend(matches)
    return sorted(dict.fromkeys(files))


def _config_hash(cfg: DatasetConfig, videos: list[Path], stations: list[Path]) -> str:
    doc = {"config": cfg.model_dump(mode="json"),
           "videos": [[p.name, p.stat().st_size] for p in videos],
           "station": [[p.name, p.stat().st_size] for p in stations]}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def _check_out(out: Path, digest: str, resume: bool) -> str:
    """'new', 'resume' or 'done'; refuses folders holding something else."""
    build = out / "build.json"
    work_info = out / ".work" / "build.json"
    if (out / "clips_metadata.csv").is_file():
        old = json.loads(build.read_text()).get("config_sha256") if build.is_file() else None
        if old != digest:
            raise DatasetError(f"{out}: holds a finished dataset built from a different config or inputs; "
                               "choose another --out or delete it")
        return "done"
    if work_info.is_file():
        old = json.loads(work_info.read_text()).get("config_sha256")
        if old != digest:
            raise DatasetError(f"{out}: holds an interrupted build of a different config or inputs; "
                               "choose another --out or delete it")
        if not resume:
            raise DatasetError(f"{out}: holds an interrupted build; finish it with --resume (or delete it)")
        return "resume"
    if out.exists() and any(p.name not in (".work",) for p in out.iterdir()):
        raise DatasetError(f"{out}: not empty and not a windcam dataset; choose an empty or new folder")
    return "new"


def _bin_table(meta: pd.DataFrame, n_bins: int) -> tuple[list[str], list[str]]:
    """Per-bin counts per split and shares against the whole; flags > 3 percentage points."""
    lines, flags = [], []
    total = meta["class_id"].value_counts().reindex(range(n_bins), fill_value=0)
    header = f"{'bin':>4} {'all':>7} {'all%':>6}" + "".join(f" {s:>7} {s + '%':>7}" for s in SPLITS)
    lines.append(header)
    shares = {}
    for s in SPLITS:
        sub = meta[meta["split"] == s]["class_id"].value_counts().reindex(range(n_bins), fill_value=0)
        shares[s] = (sub, 100 * sub / max(int(sub.sum()), 1))
    all_pct = 100 * total / max(int(total.sum()), 1)
    for b in range(n_bins):
        line = f"{b:>4} {int(total[b]):>7} {all_pct[b]:>6.1f}"
        for s in SPLITS:
            count, pct = shares[s]
            mark = ""
            if count.sum() and abs(pct[b] - all_pct[b]) > 3.0:
                mark = "!"
                flags.append(f"bin {b} in {s}: {pct[b]:.1f} % vs {all_pct[b]:.1f} % overall (> 3 pp)")
            line += f" {int(count[b]):>7} {pct[b]:>6.1f}{mark or ' '}"
        lines.append(line)
    return lines, flags


def build_dataset(cfg: DatasetConfig, out: str | Path, *, base_dir: str | Path = ".", cfg_text: str | None = None,
                  workers: int | None = None, scheduler: str | None = None, resume: bool = False,
                  strict: bool = False, progress: Progress | None = None) -> BuildSummary:
    """Build the dataset described by ``cfg`` into ``out`` (see the module docstring)."""
    t_wall = time.perf_counter()
    out = Path(out)
    base = Path(base_dir)
    videos = _resolve(cfg.videos, base, "video")
    stations = _resolve(cfg.station, base, "station file")
    digest = _config_hash(cfg, videos, stations)
    state = _check_out(out, digest, resume)
    if state == "done":
        meta = pd.read_csv(out / "clips_metadata.csv")
        dropped = pd.read_csv(out / "clips_dropped.csv") if (out / "clips_dropped.csv").is_file() else pd.DataFrame()
        drops = {k: int((dropped["reason"] == k).sum()) for k in DROP_REASONS} if len(dropped) else {}
        logger.info("%s: already built from this config", out)
        return BuildSummary(out, len(meta), len(meta) + len(dropped), drops, [], 0, 0.0,
                            meta["split"].value_counts().to_dict())
    series = read_station_files(stations, lst_offset_h=cfg.lst_offset_h)
    work = out / ".work"
    work.mkdir(parents=True, exist_ok=True)
    _atomic_bytes(work / "build.json", json.dumps({"config_sha256": digest}).encode())

    errors: list[str] = []
    jobs: list[VideoJob] = []
    starts: dict[Path, pd.Timestamp] = {}
    for v in videos:
        try:
            starts[v] = start_time_for(v, explicit=cfg.start_times, pattern=cfg.name_pattern)
        except VideoError as exc:
            if strict:
                raise
            errors.append(str(exc))
            logger.error("%s", exc)
    days = split_days([t.strftime("%Y-%m-%d") for t in starts.values()], cfg.split)
    keys = collections.Counter()
    for v, t in starts.items():
        keys[v.stem] += 1
        key = v.stem if keys[v.stem] == 1 else f"{v.stem}__{keys[v.stem]}"
        day = t.strftime("%Y-%m-%d")
        jobs.append(VideoJob(str(v), key, t.value, day, days[day]))

    results = _run_jobs(jobs, cfg, series, work, workers=workers, scheduler=scheduler, progress=progress)
    for r in results:
        if r["error"]:
            if strict:
                raise VideoError(str(r["error"]))
            errors.append(str(r["error"]))
            logger.error("%s", r["error"])
    summary = _finalize(out, cfg, cfg_text, digest, jobs, results, errors, series, stations, t_wall)
    return summary


def _run_jobs(jobs: list[VideoJob], cfg: DatasetConfig, series: WindSeries, work: Path, *,
              workers: int | None, scheduler: str | None, progress: Progress | None) -> list[dict[str, object]]:
    totals = {"videos": 0, "n_videos": len(jobs), "kept": 0, "dropped": 0}

    def report(r: dict[str, object]) -> None:
        totals["videos"] += 1
        totals["kept"] += len(r["rows"])  # type: ignore[arg-type]
        totals["dropped"] += sum(r["drops"].values())  # type: ignore[union-attr]
        if progress:
            progress("overall", dict(totals))

    if not workers and not scheduler:
        results = []
        for job in jobs:
            try:
                frames = probe(job.path).frames
            except VideoError:
                frames = 0
            if progress:
                progress("video", {"name": Path(job.path).name, "done": 0, "total": frames})
            cb = (lambda n, _j=job, _f=frames: progress("video", {"name": Path(_j.path).name, "done": n,
                                                                  "total": _f})) if progress else None
            r = process_video(job, cfg, series, str(work), progress=cb)
            results.append(r)
            report(r)
        return results
    from dask.distributed import Client, LocalCluster, as_completed

    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None)
        client = Client(cluster)
    try:
        futures = client.map(process_video, jobs, cfg=cfg, series=series, work=str(work), pure=False)
        by_key: dict[str, dict[str, object]] = {}
        for fut in as_completed(futures):
            r = fut.result()
            by_key[str(r["key"])] = r
            report(r)
        return [by_key[j.key] for j in jobs]
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _finalize(out: Path, cfg: DatasetConfig, cfg_text: str | None, digest: str, jobs: list[VideoJob],
              results: list[dict[str, object]], errors: list[str], series: WindSeries, stations: list[Path],
              t_wall: float) -> BuildSummary:
    work = out / ".work"
    for s in SPLITS:
        (out / s).mkdir(parents=True, exist_ok=True)
    # names: clip_YYYYMMDD_HHMMSS, then _1, _2 … for later clips in the same second
    seen: collections.Counter[str] = collections.Counter()
    meta_rows, drop_rows = [], []
    bins = cfg.bins_kmh
    hist = np.zeros(256, np.int64)
    for job, r in sorted(zip(jobs, results, strict=True), key=lambda jr: (jr[0].path, jr[0].key)):
        for row in sorted(r["rows"], key=lambda x: x["index"]):  # type: ignore[arg-type, index]
            base = "clip_" + pd.Timestamp(row["t_start_ns"], tz="UTC").strftime("%Y%m%d_%H%M%S")
            name = base if seen[base] == 0 else f"{base}_{seen[base]}"
            seen[base] += 1
            src = work / job.key / f"{row['index']:06d}.npy"
            dst = out / job.split / f"{name}.npy"
            if src.is_file():
                os.replace(src, dst)
            elif not dst.is_file():
                raise DatasetError(f"{src}: clip file missing; delete {out} and build again")
            meta_rows.append({
                "filename": f"{name}.npy", "split": job.split, "t_mid_utc": _iso(row["t_mid_ns"]),
                "wind_kmh": row["wind_kmh"], "class_id": int(class_ids(np.array([row["wind_kmh"]]), bins)[0]),
                "video": Path(job.path).name, "start_pts_s": row["start_pts_s"], "start_frame": row["start_frame"],
                "blur_var": row["blur_var"], "occlusion_frac": row["occlusion_frac"], "day": job.day,
                "t_start_utc": _iso(row["t_start_ns"])})
        for row in sorted(r["dropped"], key=lambda x: x["index"]):  # type: ignore[arg-type, index]
            drop_rows.append({"video": Path(job.path).name, "t_start_utc": _iso(row["t_start_ns"]),
                              "t_mid_utc": _iso(row["t_mid_ns"]), "start_pts_s": row["start_pts_s"],
                              "start_frame": row["start_frame"], "reason": row["reason"],
                              "wind_kmh": row["wind_kmh"], "blur_var": row["blur_var"],
                              "occlusion_frac": row["occlusion_frac"]})
        if job.split == "train":
            hist += np.asarray(r["hist"], np.int64)
    meta = pd.DataFrame(meta_rows, columns=METADATA_COLUMNS)
    dropped = pd.DataFrame(drop_rows, columns=["video", "t_start_utc", "t_mid_utc", "start_pts_s", "start_frame",
                                               "reason", "wind_kmh", "blur_var", "occlusion_frac"])
    # statistics of the training split in [0, 1] units, exact (integer histogram)
    values = np.arange(256, dtype=np.float64) / 255.0
    npix = int(hist.sum())
    mean = float((hist * values).sum() / npix) if npix else float("nan")
    var = float((hist * (values - mean) ** 2).sum() / npix) if npix else float("nan")
    stats = {"mean": mean, "std": math.sqrt(var) if npix else float("nan"), "pixels": npix,
             "clips": int((meta["split"] == "train").sum()), "units": "[0, 1] = uint8 / 255", "split": "train"}
    drops = {k: int(sum(r["drops"][k] for r in results)) for k in DROP_REASONS}  # type: ignore[index]
    windows = int(sum(int(r["windows"]) for r in results))  # type: ignore[arg-type]
    frames = int(sum(int(r["frames"]) for r in results))  # type: ignore[arg-type]
    wall = time.perf_counter() - t_wall

    _atomic_bytes(out / "cfg.yaml", (cfg_text if cfg_text is not None else
                                     yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False)).encode())
    _atomic_bytes(out / "stats.json", (json.dumps(stats, indent=2, sort_keys=True) + "\n").encode())
    _atomic_bytes(out / "build.json", (json.dumps({"config_sha256": digest, "windcam_version": __version__,
                                                   "videos": [Path(j.path).name for j in jobs]},
                                                  indent=2, sort_keys=True) + "\n").encode())
    n_bins = len(cfg.bins_kmh) + 1
    table, flags = _bin_table(meta, n_bins)
    log = [f"windcam {__version__} dataset build", "", "settings:",
           *("  " + line for line in yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False).splitlines()),
           "", f"station: {len(stations)} file(s), {series.summary()['first_utc']} .. "
           f"{series.summary()['last_utc']}, cadence {series.cadence.total_seconds():g} s", "", "videos:"]
    for job, r in zip(jobs, results, strict=True):
        d = r["drops"]
        log.append(f"  {Path(job.path).name}: start {_iso(job.start_utc_ns)}, day {job.day} -> {job.split}, "
                   f"{float(r['duration_s']):.2f} s, {r['frames']} frames, {r['windows']} windows, "
                   f"{len(r['rows'])} kept, dropped {d}" + (f", ERROR: {r['error']}" if r["error"] else ""))  # type: ignore[arg-type]
    accept = len(meta) / windows if windows else 0.0
    log += ["", f"windows: {windows}, kept: {len(meta)}, acceptance: {100 * accept:.1f} %",
            "dropped: " + ", ".join(f"{k} {v}" for k, v in drops.items()),
            "per split: " + ", ".join(f"{s} {int((meta['split'] == s).sum())} clips / "
                                      f"{len({j.day for j in jobs if j.split == s})} days" for s in SPLITS),
            "", "per-bin counts and shares (bins: " + ", ".join(
                [f"[{a:g},{b:g})" for a, b in zip((0.0, *cfg.bins_kmh), cfg.bins_kmh, strict=False)]
                + [f">={cfg.bins_kmh[-1]:g}"]) + " km/h):", *table]
    if flags:
        shown = "; ".join(flags[:4]) + (f"; … ({len(flags) - 4} more)" if len(flags) > 4 else "")
        log += ["", f"share check: {len(flags)} split/bin shares differ from the whole by more than 3 "
                f"percentage points (marked ! above): {shown}"]
    else:
        log += ["", "share check: every split's bin shares are within 3 percentage points of the whole"]
    log += ["", f"throughput: {frames / wall if wall else 0:.1f} frames/s, {len(meta) / wall if wall else 0:.1f} "
            f"clips/s ({wall:.1f} s wall)"]
    if errors:
        log += ["", "errors:", *("  " + e for e in errors)]
    _atomic_bytes(out / "build.log", ("\n".join(log) + "\n").encode())
    timings = {"wall_s": wall, "frames": frames, "frames_per_s": frames / wall if wall else None,
               "clips_per_s": len(meta) / wall if wall else None,
               "videos": {Path(j.path).name: r.get("seconds") for j, r in zip(jobs, results, strict=True)}}
    _atomic_bytes(out / "timings.json", (json.dumps(timings, indent=2) + "\n").encode())
    _atomic_bytes(out / "clips_dropped.csv", dropped.to_csv(index=False, lineterminator="\n").encode())
    _atomic_bytes(out / "clips_metadata.csv", meta.to_csv(index=False, lineterminator="\n").encode())  # last
    shutil.rmtree(work, ignore_errors=True)
    return BuildSummary(out, len(meta), windows, drops, errors, frames, wall,
                        {s: int((meta["split"] == s).sum()) for s in SPLITS})


def data_file_digests(out: str | Path) -> dict[str, str]:
    """sha256 of every deterministic file of a dataset (clips included), by relative path."""
    out = Path(out)
    files = [out / f for f in DATA_FILES if (out / f).is_file()]
    for s in SPLITS:
        files += sorted((out / s).glob("*.npy"))
    return {str(p.relative_to(out)): hashlib.sha256(p.read_bytes()).hexdigest() for p in files}
