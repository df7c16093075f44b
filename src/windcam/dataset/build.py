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
import dataclasses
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
from typing import Any

import cv2
import numpy as np
import pandas as pd
import yaml

from windcam import __version__
from windcam._dask import dask_client
from windcam.clips import SPLITS, ClipAssembler, ClipWindow, bin_names, class_ids, split_days
from windcam.clips.stream import iter_clips
from windcam.dataset.config import DatasetConfig
from windcam.errors import DatasetError, VideoError
from windcam.features.quality import blur_variance, occlusion_fraction
from windcam.features.transform import crop_box
from windcam.io import atomic_path, write_bytes_atomic, write_json_atomic, write_text_atomic
from windcam.progress import Progress, ProgressUpdate
from windcam.timeutil import iso_utc
from windcam.video.names import sidecar_crop, start_time_for, unmatched_keys
from windcam.video.reader import VideoInfo, probe
from windcam.weather.readers import read_station_files
from windcam.weather.series import WindSeries

logger = logging.getLogger(__name__)

__all__ = ["DATA_FILES", "BuildSummary", "VideoJob", "build_dataset", "data_file_digests", "process_video"]

DROP_REASONS = ("unlabelled", "blur", "occlusion", "below c_min", "occluded")
#: Files whose bytes are deterministic (the build log and timings are not).
DATA_FILES = ("clips_metadata.csv", "clips_dropped.csv", "stats.json", "build.json", "cfg.yaml")
METADATA_COLUMNS = ["filename", "split", "t_mid_utc", "wind_kmh", "class_id", "video", "start_pts_s",
                    "start_frame", "blur_var", "occlusion_frac", "day", "t_start_utc"]
DROPPED_COLUMNS = ["video", "t_start_utc", "t_mid_utc", "start_pts_s", "start_frame", "reason", "wind_kmh",
                   "blur_var", "occlusion_frac"]
#: What a per-crown clip adds to its metadata row (``crowns`` other than ``box``): the crown's
#: id in its video, the estimate's segment, the crop window (median over the frames, px),
#: its mean detection confidence, camera and occluder share.
CROWN_COLUMNS = ["crown_id", "segment", "crop_xyxy", "confidence", "camera", "occluder_share"]


@dataclass(frozen=True)
class VideoJob:
    """One video to cut into clips."""

    path: str
    key: str  # unique folder name under .work
    start_utc_ns: int
    day: str
    split: str = ""  # assigned after processing, among the videos that gave at least one window


# ---------------------------------------------------------------------------- one video
def _new_result(job: VideoJob) -> dict[str, Any]:
    return {"video": job.path, "key": job.key, "start_utc": iso_utc(job.start_utc_ns), "day": job.day,
            "rows": [], "dropped": [], "drops": dict.fromkeys(DROP_REASONS, 0), "frames": 0,
            "duration_s": 0.0, "windows": 0, "error": None, "hist": [0] * 256}


def _check_video(job: VideoJob, cfg: DatasetConfig,
                 series: WindSeries) -> tuple[VideoInfo, tuple[int, int, int, int] | None]:
    """The video's facts and crop box (None when clips are cut per crown), after the checks
    that need no decoding."""
    info = probe(job.path)
    clip_s = cfg.clip.clip_s
    if math.isfinite(info.duration_s) and info.duration_s + 1e-6 < clip_s:
        raise VideoError(f"{job.path}: {info.duration_s:.2f} s long, shorter than one {clip_s} s clip")
    valid = series.time_utc[~np.isnan(series.wind_kmh)]
    dur_ns = int((info.duration_s if math.isfinite(info.duration_s) else 0.0) * 1e9)
    if len(valid) == 0 or job.start_utc_ns > valid[-1].value or job.start_utc_ns + dur_ns < valid[0].value:
        span = f"{iso_utc(valid[0])} .. {iso_utc(valid[-1])}" if len(valid) else "no valid data"
        raise VideoError(f"{job.path}: the station series ({span}) does not cover the video "
                         f"({iso_utc(job.start_utc_ns)} + {info.duration_s:.0f} s)")
    if cfg.per_crown:
        return info, None
    try:
        own = sidecar_crop(job.path)  # a video's own crop (its sidecar) wins over the dataset's
        box = crop_box(info.width, info.height, crop_xyxy=own or cfg.clip.crop_xyxy, size=cfg.clip.crop_size)
    except ValueError as exc:
        raise VideoError(f"{job.path}: {exc}") from None
    return info, box


class _ClipSink:
    """Labels, filters and writes the clips of one video as they come out of the assembler."""

    def __init__(self, job: VideoJob, cfg: DatasetConfig, series: WindSeries, folder: Path,
                 result: dict[str, Any]) -> None:
        self.job, self.cfg, self.series, self.folder = job, cfg, series, folder
        self.rows: list[dict[str, Any]] = result["rows"]
        self.dropped: list[dict[str, Any]] = result["dropped"]
        self.drops: dict[str, int] = result["drops"]
        self.hist = np.zeros(256, np.int64)
        self.max_gap = pd.Timedelta(seconds=cfg.max_gap_s) if cfg.max_gap_s else None
        self.first_pts = 0.0

    def _reason(self, wind: float, blur: float, occ: float) -> str | None:
        if not math.isfinite(wind):
            return "unlabelled"
        if blur < self.cfg.blur_threshold and not self.cfg.per_crown:  # the estimate reads blurry crowns too
            return "blur"
        if occ > self.cfg.occlusion_frac:
            return "occlusion"
        return None

    def __call__(self, clip: ClipWindow) -> None:
        self.add(clip.stack(), start_s=clip.start_s, index=int(clip.index), start_frame=int(clip.frame_index[0]))

    def add(self, frames: np.ndarray, *, start_s: float, index: int, start_frame: int | None,
            extra: dict[str, Any] | None = None, reason: str | None = None) -> None:
        """Label one clip (n, S, S) uint8 starting at ``start_s`` (the video's timestamps),
        then drop it (``reason``, or the build's own rules) or write it."""
        start_ns = self.job.start_utc_ns + int(round((start_s - self.first_pts) * 1e9))
        mid_ns = start_ns + int(round(self.cfg.clip.t_mid_offset_s * 1e9))
        wind = float(self.series.at(np.array([mid_ns], dtype="datetime64[ns]"), max_gap=self.max_gap)[0])
        blur = blur_variance(frames[0])
        occ = occlusion_fraction(frames, delta=self.cfg.occlusion_delta)
        record = {"index": index, "t_start_ns": start_ns, "t_mid_ns": mid_ns,
                  "wind_kmh": wind if math.isfinite(wind) else None, "start_pts_s": float(start_s),
                  "start_frame": start_frame, "blur_var": round(blur, 6), "occlusion_frac": round(occ, 6),
                  **(extra or {})}
        reason = self._reason(wind, blur, occ) or reason
        if reason:
            self.drops[reason] += 1
            self.dropped.append(record | {"reason": reason})
            return
        with atomic_path(self.folder / f"{index:06d}.npy", fsync=False) as tmp, open(tmp, "wb") as f:
            np.save(f, frames, allow_pickle=False)
        for frame in frames:  # exact: a frame has far fewer than 2**24 pixels (out_size <= 1024)
            self.hist += np.rint(cv2.calcHist([frame], [0], None, [256], [0, 256]).ravel()).astype(np.int64)
        self.rows.append(record)


def _decode_into(job: VideoJob, cfg: DatasetConfig, box: tuple[int, int, int, int], sink: _ClipSink,
                 asm: ClipAssembler, progress: Callable[[int], None] | None) -> None:
    """Decode the video once and feed every clip into ``sink``."""

    def on_frame(n: int, pts: float) -> None:
        if n == 1:
            sink.first_pts = pts
        if progress and n % 64 == 0:
            progress(n)

    for clip in iter_clips(job.path, cfg.clip, box, threads=cfg.decode_threads,
                           assembler=asm, on_frame=on_frame):
        sink(clip)
    if progress:
        progress(asm.frames_seen)


def _cut_crowns(job: VideoJob, cfg: DatasetConfig, info: VideoInfo, sink: _ClipSink,
                progress: Callable[[int], None] | None) -> tuple[int, float]:
    """Every crown the estimate reads, in every segment, into ``sink`` — cut by the
    estimate's own code (:func:`windcam.estimate.pipeline.iter_crown_clips`); crowns below
    ``estimate.c_min`` or occluded (as the estimate leaves them out of its fusion) are
    dropped with that reason. Returns (segments' frames sampled, duration read, s)."""
    from windcam.estimate.pipeline import iter_crown_clips, open_crowns, open_estimate_detector, uses_crown_map
    from windcam.estimate.segments import segment_spec

    est, spec = cfg.estimate, segment_spec(cfg.clip)
    given = None if cfg.crowns == "detect" else cfg.crowns
    det = open_estimate_detector(cfg.detector, cfg=est, surveying=given is None and uses_crown_map(est))
    found = open_crowns(job.path, spec, det, est, given=given, frame_wh=(info.width, info.height))
    n, last = 0, -1
    for k, c in enumerate(iter_crown_clips(job.path, det, spec, est, crowns=found)):
        seg = c.segment
        if seg.index != last:
            sink.first_pts = seg.first_pts_s
            last, n = seg.index, n + len(seg.grey)
            if progress:
                progress(n)
        conf = float(c.track.mean_confidence)
        reason = ("below c_min" if conf < est.c_min else
                  "occluded" if c.occluder_share > est.crowns.occlusion_frac else None)
        x1, y1, x2, y2 = (int(v) for v in np.median(c.windows, axis=0))
        sink.add(c.frames, start_s=seg.start_s, index=k, start_frame=None, reason=reason,
                 extra={"crown_id": int(c.track.track_id), "segment": int(seg.index),
                        "crop_xyxy": f"{x1} {y1} {x2} {y2}", "confidence": round(conf, 4), "camera": c.camera,
                        "occluder_share": round(float(c.occluder_share), 4)})
    return n, (last + 1) * spec.clip_s


def process_video(job: VideoJob, cfg: DatasetConfig, series: WindSeries, work: str,
                  progress: Callable[[int], None] | None = None, strict: bool = False) -> dict[str, Any]:
    """Cut one video into clips under ``work/<job.key>/`` and return its result (JSON-able).

    A finished video (its ``result.json`` exists) is not decoded again. A video that is
    unreadable, too short or not covered by the station series is reported in
    ``result["error"]`` (and not marked finished, so a resumed build tries it again), or
    with ``strict`` raises its :class:`VideoError`; other exceptions are bugs and propagate.
    """
    folder = Path(work) / job.key
    marker = folder / "result.json"
    if marker.is_file():
        return json.loads(marker.read_text(encoding="utf-8"))
    folder.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    result = _new_result(job)
    sink = _ClipSink(job, cfg, series, folder, result)
    asm = ClipAssembler(cfg.clip)
    try:
        info, box = _check_video(job, cfg, series)
        if box is None:
            result["frames"], result["duration_s"] = _cut_crowns(job, cfg, info, sink, progress)
            result["windows"] = len(sink.rows) + sum(sink.drops.values())
        else:
            try:
                _decode_into(job, cfg, box, sink, asm, progress)
            finally:
                result["frames"] = asm.frames_seen
                result["duration_s"] = asm.duration_s()
            result["windows"] = cfg.clip.count(asm.duration_s())
        if result["windows"] == 0 and box is None:
            raise VideoError(f"{job.path}: no crown found in any {cfg.clip.clip_s} s segment; give the crowns "
                             "(crowns: x1,y1,x2,y2) or try the other detector (default / vegetation)")
        if result["windows"] == 0:
            raise VideoError(f"{job.path}: {asm.duration_s():.2f} s long, shorter than one {cfg.clip.clip_s} s clip")
    except VideoError as exc:
        if strict:
            raise
        result["error"] = str(exc)
        result["windows"] = len(sink.rows) + sum(sink.drops.values())
    result["hist"] = sink.hist.tolist()
    result["seconds"] = time.perf_counter() - t0
    if result["error"] is None:
        write_bytes_atomic(marker, json.dumps(result).encode())
    return result


# ---------------------------------------------------------------------------- the build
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
    rebuilt: bool = True  # False: the folder already held this dataset
    warnings: tuple[str, ...] = ()  # e.g. an empty val or test split


def _resolve(patterns: Iterable[str], base: Path, what: str) -> list[Path]:
    files: list[Path] = []
    for pat in patterns:
        p = Path(pat) if Path(pat).is_absolute() else base / pat
        matches = sorted(Path(m) for m in glob.glob(str(p))) if glob.has_magic(str(p)) else [p]
        if not matches or not all(m.exists() for m in matches):
            raise DatasetError(f"{what} {pat!r}: no such file (looked in {base})")
        files.extend(matches)
    return sorted(dict.fromkeys(files))


def _relative_to(cfg: DatasetConfig, base: Path) -> DatasetConfig:
    """The config with its crowns file and detector file, if any, found from ``base``."""
    update = {}
    for key in ("crowns", "detector"):
        value = getattr(cfg, key)
        path = Path(value) if Path(value).is_absolute() else base / value
        if cfg.per_crown and value not in ("box", "detect") and path.is_file():
            update[key] = str(path.resolve())
    return cfg.model_copy(update=update) if update else cfg


def _config_hash(cfg: DatasetConfig, videos: list[Path], stations: list[Path]) -> str:
    # the flow step does not change the clips: adding it to a config does not rebuild them
    # nor do the per-crown settings while clips are cut from one box (datasets built before them keep their hash)
    unused = set() if cfg.per_crown else {"crowns", "detector", "estimate"}
    doc = {"config": cfg.model_dump(mode="json", exclude={"flow", "flow_params"} | unused),
           "videos": [[p.name, p.stat().st_size] for p in videos],
           "station": [[p.name, p.stat().st_size] for p in stations]}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


def _check_out(out: Path, digest: str, resume: bool) -> str:
    """'new', 'resume' or 'done'; refuses folders holding something else."""
    build = out / "build.json"
    work_info = out / ".work" / "build.json"
    if out.exists() and not out.is_dir():
        raise DatasetError(f"{out}: is a file, not a folder; choose another output folder (out)", settings=("out",))
    if (out / "clips_metadata.csv").is_file():
        old = json.loads(build.read_text()).get("config_sha256") if build.is_file() else None
        if old != digest:
            raise DatasetError(f"{out}: holds a finished dataset built from a different config or inputs; "
                               "choose another output folder (out) or delete it", settings=("out",))
        return "done"
    if work_info.is_file():
        old = json.loads(work_info.read_text()).get("config_sha256")
        if old != digest:
            raise DatasetError(f"{out}: holds an interrupted build of a different config or inputs; "
                               "choose another output folder (out) or delete it", settings=("out",))
        if not resume:
            raise DatasetError(f"{out}: holds an interrupted build; finish it by resuming (resume) or delete it",
                               settings=("resume",))
        return "resume"
    if out.exists() and any(p.name != ".work" for p in out.iterdir()):
        raise DatasetError(f"{out}: not empty and not a windcam dataset; choose an empty or new output folder (out)",
                           settings=("out",))
    return "new"


def _already_built(out: Path) -> BuildSummary:
    meta = pd.read_csv(out / "clips_metadata.csv")
    dropped = pd.read_csv(out / "clips_dropped.csv") if (out / "clips_dropped.csv").is_file() else pd.DataFrame()
    drops = {k: int((dropped["reason"] == k).sum()) for k in DROP_REASONS} if len(dropped) else {}
    logger.info("%s: already built from this config; nothing rebuilt", out)
    return BuildSummary(out, len(meta), len(meta) + len(dropped), drops, [], 0, 0.0,
                        meta["split"].value_counts().to_dict(), rebuilt=False)


def _plan_jobs(cfg: DatasetConfig, videos: list[Path], base: Path, strict: bool,
               errors: list[str]) -> list[VideoJob]:
    """Start time and recording day of every video (unparseable names are errors)."""
    unknown = unmatched_keys(videos, cfg.start_times, base_dir=base)
    if unknown:
        raise DatasetError(f"start_times names {unknown}, which match no video (give file names, or paths "
                           f"relative to the config folder {base})")
    starts: dict[Path, pd.Timestamp] = {}
    for v in videos:
        try:
            starts[v] = start_time_for(v, explicit=cfg.start_times, pattern=cfg.name_pattern, base_dir=base)
        except VideoError as exc:
            if strict:
                raise
            errors.append(str(exc))
            logger.info("skipped: %s", exc)
    keys: collections.Counter[str] = collections.Counter()
    jobs = []
    for v, t in starts.items():
        keys[v.stem] += 1
        key = v.stem if keys[v.stem] == 1 else f"{v.stem}__{keys[v.stem]}"
        jobs.append(VideoJob(str(v), key, t.value, t.strftime("%Y-%m-%d")))
    return jobs


def _assign_splits(cfg: DatasetConfig, jobs: list[VideoJob], results: list[dict[str, Any]]) -> list[VideoJob]:
    """Split the recording days of the videos that gave at least one window (kept or
    dropped); a video that gave none takes no day (its split is ``""``)."""
    days = split_days([j.day for j, r in zip(jobs, results, strict=True) if int(r["windows"]) > 0], cfg.split)
    return [dataclasses.replace(j, split=days.get(j.day, "")) for j in jobs]


def _check_splits(out: Path, jobs: list[VideoJob], results: list[dict[str, Any]],
                  errors: list[str], *, want: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> list[str]:
    """Refuse a build with no clip, or no training clip where ``want`` (the configured split
    shares) asks for some; warn about an empty val or test split that was asked for."""
    kept = {s: sum(len(r["rows"]) for j, r in zip(jobs, results, strict=True) if j.split == s)
            for s in SPLITS}
    if sum(kept.values()) == 0 or (kept["train"] == 0 and want[0] > 0):
        drops: collections.Counter[str] = collections.Counter()
        for r in results:
            drops.update(r["drops"])
        why = ", ".join(f"{k} {v}" for k, v in drops.items() if v) or "no windows"
        first = f"; first error: {errors[0]}" if errors else ""
        what = "no clip" if sum(kept.values()) == 0 else "no training clip (the train split is empty)"
        raise DatasetError(f"{out}: the build kept {what} of {len(jobs)} video(s) (dropped: {why}; "
                           f"{len(errors)} video(s) failed{first})")
    return [f"the {s} split is empty: no clip from its recording days passed the filters"
            for s, share in (("val", want[1]), ("test", want[2])) if kept[s] == 0 and share > 0]


def build_dataset(cfg: DatasetConfig, out: str | Path, *, base_dir: str | Path = ".", cfg_text: str | None = None,
                  workers: int | None = None, scheduler: str | None = None, resume: bool = False,
                  strict: bool = False, progress: Progress | None = None) -> BuildSummary:
    """Build the dataset described by ``cfg`` into ``out`` (see the module docstring); with
    ``cfg.flow``, then store the flow channel (:func:`windcam.dataset.flow.add_flow`, which
    also completes an interrupted flow step on a rerun)."""
    summary = _build(cfg, out, base_dir=base_dir, cfg_text=cfg_text, workers=workers, scheduler=scheduler,
                     resume=resume, strict=strict, progress=progress)
    if cfg.flow:
        from windcam.dataset.flow import add_flow

        add_flow(out, cfg.flow_params)
    return summary


def _build(cfg: DatasetConfig, out: str | Path, *, base_dir: str | Path, cfg_text: str | None,
           workers: int | None, scheduler: str | None, resume: bool, strict: bool,
           progress: Progress | None) -> BuildSummary:
    t_wall = time.perf_counter()
    out, base = Path(out), Path(base_dir)
    videos = _resolve(cfg.videos, base, "video")
    stations = _resolve(cfg.station, base, "station file")
    digest = _config_hash(cfg, videos, stations)
    if _check_out(out, digest, resume) == "done":
        return _already_built(out)
    series = read_station_files(stations, lst_offset_h=cfg.lst_offset_h)
    cfg = _relative_to(cfg, base)
    errors: list[str] = []
    jobs = _plan_jobs(cfg, videos, base, strict, errors)
    work = out / ".work"
    with dask_client(workers, scheduler, error=DatasetError, what="build", tasks=len(jobs)) as client:
        fresh = not out.exists()
        work.mkdir(parents=True, exist_ok=True)
        write_bytes_atomic(work / "build.json", json.dumps({"config_sha256": digest}).encode())
        results = _run_jobs(jobs, cfg, series, work, client=client, strict=strict, progress=progress)
    for r in results:
        if r["error"]:
            errors.append(str(r["error"]))
            logger.info("skipped: %s", r["error"])
    jobs = _assign_splits(cfg, jobs, results)
    try:
        warnings = _check_splits(out, jobs, results, errors, want=cfg.split)
    except DatasetError:
        shutil.rmtree(work, ignore_errors=True)  # nothing worth resuming: the inputs must change
        if fresh:
            shutil.rmtree(out, ignore_errors=True)
        raise
    for w in warnings:
        logger.info("%s", w)
    inputs = _BuildInputs(cfg, cfg_text, digest, jobs, results, errors, series, stations, tuple(warnings))
    return _finalize(out, inputs, t_wall)


def _run_local(jobs: list[VideoJob], cfg: DatasetConfig, series: WindSeries, work: Path, strict: bool,
               progress: Progress | None, report: Callable[[dict[str, Any]], None]) -> list[dict[str, Any]]:
    results = []
    for job in jobs:
        name = Path(job.path).name
        try:
            frames: int | None = probe(job.path).frames or None
        except VideoError:
            frames = None
        if progress:
            progress(ProgressUpdate(name, 0, frames))
        cb = (lambda n, _name=name, _f=frames: progress(ProgressUpdate(_name, n, _f))) if progress else None
        r = process_video(job, cfg, series, str(work), progress=cb, strict=strict)
        results.append(r)
        report(r)
    return results


def _submit(client: Any, jobs: list[VideoJob], cfg: DatasetConfig, series: WindSeries, work: Path,
            strict: bool) -> list[object]:
    """One Dask task per video. The config and the station series go to every worker once
    (scattered): as plain arguments each task would carry its own copy, which the worker
    keeps while the task's future lives — the size of the series per video (5 years of
    hourly data: ~2.5 MB; 9 GB per worker after 7,000 videos)."""
    shared = client.scatter({"cfg": cfg, "series": series}, broadcast=True, hash=False)
    return client.map(process_video, jobs, cfg=shared["cfg"], series=shared["series"],
                      work=str(work), strict=strict, pure=False)


def _run_dask(jobs: list[VideoJob], cfg: DatasetConfig, series: WindSeries, work: Path, client: object,
              strict: bool, report: Callable[[dict[str, Any]], None]) -> list[dict[str, Any]]:
    from dask.distributed import as_completed

    futures = _submit(client, jobs, cfg, series, work, strict)
    by_key: dict[str, dict[str, Any]] = {}
    for fut in as_completed(futures):
        r = fut.result()
        by_key[str(r["key"])] = r
        report(r)
    return [by_key[j.key] for j in jobs]


def _run_jobs(jobs: list[VideoJob], cfg: DatasetConfig, series: WindSeries, work: Path, *, client: object | None,
              strict: bool, progress: Progress | None) -> list[dict[str, Any]]:
    totals = {"kept": 0, "dropped": 0}
    finished = [0]

    def report(r: dict[str, Any]) -> None:
        finished[0] += 1
        totals["kept"] += len(r["rows"])
        totals["dropped"] += sum(r["drops"].values())
        if progress:
            progress(ProgressUpdate("overall", finished[0], len(jobs), dict(totals)))

    if client is None:
        return _run_local(jobs, cfg, series, work, strict, progress, report)
    return _run_dask(jobs, cfg, series, work, client, strict, report)


# ---------------------------------------------------------------------------- finishing
@dataclass(frozen=True)
class _BuildInputs:
    """Everything the final step needs besides the output folder."""

    cfg: DatasetConfig
    cfg_text: str | None
    digest: str
    jobs: list[VideoJob]
    results: list[dict[str, Any]]
    errors: list[str]
    series: WindSeries
    stations: list[Path]
    warnings: tuple[str, ...] = ()


def _place_clips(out: Path, job: VideoJob, rows: list[dict[str, Any]], seen: collections.Counter[str],
                 bins: tuple[float, ...]) -> list[dict[str, Any]]:
    """Move one video's clips to their split folder under their final names; their metadata rows.

    Names are ``clip_YYYYMMDD_HHMMSS``, then ``_1``, ``_2`` … for later clips in the same second.
    """
    meta = []
    for row in sorted(rows, key=lambda x: x["index"]):
        base = "clip_" + pd.Timestamp(row["t_start_ns"], tz="UTC").strftime("%Y%m%d_%H%M%S")
        name = base if seen[base] == 0 else f"{base}_{seen[base]}"
        seen[base] += 1
        src = out / ".work" / job.key / f"{row['index']:06d}.npy"
        dst = out / job.split / f"{name}.npy"
        if src.is_file():
            os.replace(src, dst)
        elif not dst.is_file():
            raise DatasetError(f"{src}: clip file missing; delete {out} and build again")
        meta.append({
            "filename": f"{name}.npy", "split": job.split, "t_mid_utc": iso_utc(row["t_mid_ns"]),
            "wind_kmh": row["wind_kmh"], "class_id": int(class_ids(np.array([row["wind_kmh"]]), bins)[0]),
            "video": Path(job.path).name, "start_pts_s": row["start_pts_s"], "start_frame": row["start_frame"],
            "blur_var": row["blur_var"], "occlusion_frac": row["occlusion_frac"], "day": job.day,
            "t_start_utc": iso_utc(row["t_start_ns"]),
            **{k: row[k] for k in CROWN_COLUMNS if k in row}})
    return meta


def _drop_rows(job: VideoJob, dropped: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [{"video": Path(job.path).name, "t_start_utc": iso_utc(row["t_start_ns"]),
             "t_mid_utc": iso_utc(row["t_mid_ns"]), "start_pts_s": row["start_pts_s"],
             "start_frame": row["start_frame"], "reason": row["reason"], "wind_kmh": row["wind_kmh"],
             "blur_var": row["blur_var"], "occlusion_frac": row["occlusion_frac"],
             **{k: row[k] for k in CROWN_COLUMNS if k in row}}
            for row in sorted(dropped, key=lambda x: x["index"])]


def _train_stats(hist: np.ndarray, n_clips: int) -> dict[str, Any]:
    """Mean and std of the training split in [0, 1] units, exact (from an integer histogram)."""
    values = np.arange(256, dtype=np.float64) / 255.0
    npix = int(hist.sum())
    mean = float((hist * values).sum() / npix) if npix else float("nan")
    var = float((hist * (values - mean) ** 2).sum() / npix) if npix else float("nan")
    return {"mean": mean, "std": math.sqrt(var) if npix else float("nan"), "pixels": npix, "clips": n_clips,
            "units": "[0, 1] = uint8 / 255", "split": "train"}


def _bin_table(meta: pd.DataFrame, n_bins: int) -> tuple[list[str], list[str]]:
    """Per-bin counts per split and shares against the whole; flags > 3 percentage points."""
    lines, flags = [], []
    total = meta["class_id"].value_counts().reindex(range(n_bins), fill_value=0)
    lines.append(f"{'bin':>4} {'all':>7} {'all%':>6}" + "".join(f" {s:>7} {s + '%':>7}" for s in SPLITS))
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


def _build_log(inp: _BuildInputs, meta: pd.DataFrame, drops: dict[str, int], windows: int, frames: int,
               wall: float) -> str:
    """The human-readable account of a build (settings, videos, acceptance, shares, timings)."""
    cfg = inp.cfg
    summary = inp.series.summary()
    log = [f"windcam {__version__} dataset build", "", "settings:",
           *("  " + line for line in yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False).splitlines()),
           "", f"station: {len(inp.stations)} file(s), {summary['first_utc']} .. {summary['last_utc']}, "
           f"cadence {inp.series.cadence.total_seconds():g} s", "", "videos:"]
    for job, r in zip(inp.jobs, inp.results, strict=True):
        split = job.split or "no split (no window)"
        log.append(f"  {Path(job.path).name}: start {iso_utc(job.start_utc_ns)}, day {job.day} -> {split}, "
                   f"{float(r['duration_s']):.2f} s, {r['frames']} frames, {r['windows']} windows, "
                   f"{len(r['rows'])} kept, dropped {r['drops']}" + (f", ERROR: {r['error']}" if r["error"] else ""))
    accept = len(meta) / windows if windows else 0.0
    log += ["", f"windows: {windows}, kept: {len(meta)}, acceptance: {100 * accept:.1f} %",
            "dropped: " + ", ".join(f"{k} {v}" for k, v in drops.items()),
            "per split: " + ", ".join(f"{s} {int((meta['split'] == s).sum())} clips / "
                                      f"{len({j.day for j in inp.jobs if j.split == s})} days" for s in SPLITS),
            "", "per-bin counts and shares (bins: " + ", ".join(bin_names(cfg.bins_kmh)) + " km/h):"]
    table, flags = _bin_table(meta, len(cfg.bins_kmh) + 1)
    log += table
    if flags:
        shown = "; ".join(flags[:4]) + (f"; … ({len(flags) - 4} more)" if len(flags) > 4 else "")
        log += ["", f"share check: {len(flags)} split/bin shares differ from the whole by more than 3 "
                f"percentage points (marked ! above): {shown}"]
    else:
        log += ["", "share check: every split's bin shares are within 3 percentage points of the whole"]
    log += ["", f"throughput: {frames / wall if wall else 0:.1f} frames/s, {len(meta) / wall if wall else 0:.1f} "
            f"clips/s ({wall:.1f} s wall)"]
    if inp.warnings:
        log += ["", "warnings:", *("  " + w for w in inp.warnings)]
    if inp.errors:
        log += ["", "errors:", *("  " + e for e in inp.errors)]
    return "\n".join(log) + "\n"


def _finalize(out: Path, inp: _BuildInputs, t_wall: float) -> BuildSummary:
    """Name and place the clips, then write stats, build.json, the log, timings and, last,
    the manifest (its presence marks a finished dataset)."""
    for s in SPLITS:
        (out / s).mkdir(parents=True, exist_ok=True)
    seen: collections.Counter[str] = collections.Counter()
    meta_rows, drop_rows = [], []
    hist = np.zeros(256, np.int64)
    for job, r in sorted(zip(inp.jobs, inp.results, strict=True), key=lambda jr: (jr[0].path, jr[0].key)):
        if not job.split:
            continue  # gave no window
        meta_rows += _place_clips(out, job, r["rows"], seen, inp.cfg.bins_kmh)
        drop_rows += _drop_rows(job, r["dropped"])
        if job.split == "train":
            hist += np.asarray(r["hist"], np.int64)
    extra = CROWN_COLUMNS if inp.cfg.per_crown else []
    meta = pd.DataFrame(meta_rows, columns=METADATA_COLUMNS + extra)
    dropped = pd.DataFrame(drop_rows, columns=DROPPED_COLUMNS + extra)
    drops = {k: int(sum(r["drops"][k] for r in inp.results)) for k in DROP_REASONS}
    windows = int(sum(int(r["windows"]) for r in inp.results))
    frames = int(sum(int(r["frames"]) for r in inp.results))
    wall = time.perf_counter() - t_wall
    cfg_text = inp.cfg_text if inp.cfg_text is not None else yaml.safe_dump(inp.cfg.model_dump(mode="json"),
                                                                              sort_keys=False)
    write_text_atomic(out / "cfg.yaml", cfg_text)
    write_json_atomic(out / "stats.json", _train_stats(hist, int((meta["split"] == "train").sum())))
    write_json_atomic(out / "build.json", {"config_sha256": inp.digest, "windcam_version": __version__,
                                           "videos": [Path(j.path).name for j in inp.jobs]})
    write_text_atomic(out / "build.log", _build_log(inp, meta, drops, windows, frames, wall))
    write_text_atomic(out / "timings.json", json.dumps({
        "wall_s": wall, "frames": frames, "frames_per_s": frames / wall if wall else None,
        "clips_per_s": len(meta) / wall if wall else None,
        "videos": {Path(j.path).name: r.get("seconds") for j, r in zip(inp.jobs, inp.results, strict=True)}},
        indent=2) + "\n")
    write_text_atomic(out / "clips_dropped.csv", dropped.to_csv(index=False, lineterminator="\n"))
    write_text_atomic(out / "clips_metadata.csv", meta.to_csv(index=False, lineterminator="\n"))  # last
    shutil.rmtree(out / ".work", ignore_errors=True)
    return BuildSummary(out, len(meta), windows, drops, inp.errors, frames, wall,
                        {s: int((meta["split"] == s).sum()) for s in SPLITS}, warnings=inp.warnings)


def data_file_digests(out: str | Path) -> dict[str, str]:
    """sha256 of every deterministic file of a dataset (clips included), by relative path."""
    out = Path(out)
    files = [out / f for f in DATA_FILES if (out / f).is_file()]
    for s in SPLITS:
        files += sorted((out / s).glob("*.npy"))
    return {str(p.relative_to(out)): hashlib.sha256(p.read_bytes()).hexdigest() for p in files}
