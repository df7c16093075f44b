"""Start times of recordings: from a sidecar JSON, an explicit value, or the file name."""

from __future__ import annotations

import datetime as dt
import json
import re
from collections.abc import Mapping
from pathlib import Path

import pandas as pd

from windcam.errors import VideoError

__all__ = ["PATTERNS", "parse_start_utc", "start_time_for"]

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


def start_time_for(path: str | Path, *, explicit: Mapping[str, str] | None = None,
                   pattern: str | None = None) -> pd.Timestamp:
    """A video's UTC start: ``explicit[name or path]``, else a sidecar JSON, else its name."""
    path = Path(path)
    explicit = explicit or {}
    for key in (str(path), path.name):
        if key in explicit:
            try:
                ts = pd.Timestamp(explicit[key])
            except ValueError:
                raise VideoError(f"{path}: start time {explicit[key]!r} is not an ISO-8601 instant") from None
            return ts.tz_localize("UTC") if ts.tzinfo is None else ts.tz_convert("UTC")
    sidecar = path.with_suffix(".json")
    if sidecar.is_file():
        try:
            value = json.loads(sidecar.read_text(encoding="utf-8"))["start_utc"]
            ts = pd.Timestamp(value)
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise VideoError(f"{sidecar}: expected {{\"start_utc\": \"<ISO-8601>\"}} ({exc})") from None
        return ts.tz_localize("UTC") if ts.tzinfo is None else ts.tz_convert("UTC")
    return parse_start_utc(path.name, pattern=pattern)
