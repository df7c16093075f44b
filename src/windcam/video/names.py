"""Start times of recordings: from a sidecar JSON, an explicit value, or the file name."""

from __future__ import annotations

import datetime as dt
import json
import re
from collections.abc import Mapping
from pathlib import Path

import pandas as pd

from windcam.errors import ConfigError, VideoError

__all__ = ["PATTERNS", "explicit_key_for", "parse_start_utc", "sidecar_crop", "start_or_none", "start_time_for",
           "unmatched_keys"]

#: Built-in file-name patterns (the time is UTC), tried in order.
PATTERNS: tuple[tuple[str, str, str], ...] = (
    ("YYYYMMDDTHHMMSSZ", r"(?<!\d)(\d{8})T(\d{6})Z?(?!\d)", "%Y%m%d%H%M%S"),
    ("YYYY-MM-DD_HH-MM-SS", r"(?<!\d)(\d{4}-\d{2}-\d{2})[_T ](\d{2}[-:]\d{2}[-:]\d{2})(?!\d)", "%Y-%m-%d%H-%M-%S"),
    ("YYYYMMDD_HHMMSS", r"(?<!\d)(\d{8})[_-](\d{6})(?!\d)", "%Y%m%d%H%M%S"),
    ("YYYYMMDDHHMMSS", r"(?<!\d)(\d{8})(\d{6})(?!\d)", "%Y%m%d%H%M%S"),
)


def parse_start_utc(name: str, *, pattern: str | None = None) -> pd.Timestamp:
    """UTC start time from a file name.

    Parameters
    ----------
    name : str
        File name (a path is fine; only the stem is read).
    pattern : str, optional
        A ``strftime`` pattern matching the whole stem, e.g. ``"cam1_%Y-%m-%d_%H-%M-%S"``;
        without it the built-in :data:`PATTERNS` are tried.

    Raises
    ------
    VideoError
        Nothing matched; the message names the file and the patterns tried.
    """
    stem = Path(name).stem
    if pattern is not None:
        try:
            when = dt.datetime.strptime(stem, pattern)
        except ValueError:
            raise VideoError(f"{name}: file name does not match name_pattern {pattern!r}") from None
        return pd.Timestamp(when).tz_localize("UTC") if when.tzinfo is None else pd.Timestamp(when).tz_convert("UTC")
    for _, regex, fmt in PATTERNS:
        m = re.search(regex, stem)
        if m:
            text = m.group(1) + m.group(2).replace(":", "-")
            try:
                return pd.Timestamp(dt.datetime.strptime(text, fmt)).tz_localize("UTC")
            except ValueError:
                continue
    tried = ", ".join(p[0] for p in PATTERNS)
    raise VideoError(
        f"{name}: no UTC start time in the file name (tried {tried}); give name_pattern, "
        f"start_times in the config, or a sidecar {stem}.json with {{\"start_utc\": \"...\"}}"
    )


def explicit_key_for(path: str | Path, explicit: Mapping[str, str], *, base_dir: str | Path = ".") -> str | None:
    """The key of ``explicit`` naming ``path`` (a path as it exists from here): its file
    name, or a path relative to ``base_dir`` (or absolute) that resolves to the same file;
    None if no key does."""
    path = Path(path)
    target = path.resolve()
    for key in explicit:
        if key == path.name or (Path(base_dir) / key).resolve() == target:
            return key
    return None


def unmatched_keys(paths: list[Path], explicit: Mapping[str, str], *, base_dir: str | Path = ".") -> list[str]:
    """Keys of ``explicit`` that name none of ``paths`` (typos a user wants to hear about)."""
    used = {explicit_key_for(p, explicit, base_dir=base_dir) for p in paths}
    return [k for k in explicit if k not in used]


def _as_utc(ts: pd.Timestamp, what: str) -> pd.Timestamp:
    """``ts`` in UTC; one without a time zone is taken as UTC, with a warning that says so."""
    if ts.tzinfo is not None:
        return ts.tz_convert("UTC")
    import logging

    logging.getLogger(__name__).warning("%s has no time zone; taken as UTC (write it with Z or an offset, e.g. "
                                        "2024-05-01T09:35:12Z or 2024-05-01T05:35:12-04:00)", what)
    return ts.tz_localize("UTC")


def start_time_for(path: str | Path, *, explicit: Mapping[str, str] | None = None,
                   pattern: str | None = None, base_dir: str | Path = ".") -> pd.Timestamp:
    """A video's UTC start: ``explicit[key]`` (key = its file name, or its path relative to
    ``base_dir``), else a sidecar JSON, else its name."""
    path = Path(path)
    key = explicit_key_for(path, explicit or {}, base_dir=base_dir)
    if key is not None:
        value = (explicit or {})[key]
        try:
            ts = pd.Timestamp(value)
        except ValueError:
            raise VideoError(f"{path}: start time {value!r} is not an ISO-8601 instant") from None
        return _as_utc(ts, f"{path}: start time {value!r}")
    sidecar = path.with_suffix(".json")
    if sidecar.is_file():
        try:
            value = json.loads(sidecar.read_text(encoding="utf-8"))["start_utc"]
            ts = pd.Timestamp(value)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise VideoError(f"{sidecar}: expected {{\"start_utc\": \"<ISO-8601>\"}} ({exc})") from None
        return _as_utc(ts, f"{sidecar}: start_utc {value!r}")
    return parse_start_utc(path.name, pattern=pattern)


def start_or_none(path: str | Path, start_utc: str | None = None) -> pd.Timestamp | None:
    """A video's UTC start: ``start_utc`` if given, else as :func:`start_time_for` finds it;
    ``None`` (logged) when nothing tells, so per-clip times can stay relative."""
    import logging

    if start_utc is not None:
        try:
            ts = pd.Timestamp(start_utc)
        except (ValueError, TypeError):  # pandas' DateParseError is a ValueError
            raise ConfigError(f"start_utc {start_utc!r} is not an ISO-8601 time (e.g. 2024-05-01T09:35:12Z)",
                              settings=("start_utc",)) from None
        if pd.isna(ts):
            raise ConfigError(f"start_utc {start_utc!r} is not a time (e.g. 2024-05-01T09:35:12Z)",
                              settings=("start_utc",))
        return _as_utc(ts, f"start_utc {start_utc!r}")
    try:
        return start_time_for(path)
    except VideoError:
        logging.getLogger(__name__).info("%s: no start time in its name or a sidecar; UTC times left empty "
                                         "(start_utc)", path)
        return None


def sidecar_crop(path: str | Path) -> tuple[int, int, int, int] | None:
    """The video's own crop box ``x1,y1,x2,y2`` (source px) from its JSON sidecar's
    ``crop_xyxy``, when it has one (the simulator writes the crown's padded box there)."""
    sidecar = Path(path).with_suffix(".json")
    if not sidecar.is_file():
        return None
    try:
        value = json.loads(sidecar.read_text(encoding="utf-8")).get("crop_xyxy")
    except (OSError, ValueError, AttributeError) as exc:
        raise VideoError(f"{sidecar}: not a JSON object ({exc})") from None
    if value is None:
        return None
    if not (isinstance(value, list) and len(value) == 4 and all(isinstance(v, int) for v in value)):
        raise VideoError(f"{sidecar}: crop_xyxy must be four whole pixel numbers [x1, y1, x2, y2], got {value!r}")
    return (value[0], value[1], value[2], value[3])
