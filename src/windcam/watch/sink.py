"""``segments.csv`` of a watch, written durably: each row is one ``write`` of a whole line on
an append-only file, then ``fsync``; a torn last line (power cut mid-write) is cut off when
the file is opened again; at each new UTC day the file is rotated to
``segments-YYYY-MM-DD.csv`` (the day its rows hold)."""

from __future__ import annotations

import csv
import io
import logging
import math
import os
from pathlib import Path

logger = logging.getLogger(__name__)

__all__ = ["COLUMNS", "SegmentLog", "csv_line"]

#: The columns of a watch's ``segments.csv`` and of each JSON line.
COLUMNS = ("t_start_utc", "t_end_utc", "wind_kmh", "lo_kmh", "hi_kmh", "n_trees", "reason")


def csv_line(row: dict) -> str:
    """One CSV line (with its newline) of ``row``'s :data:`COLUMNS`; NaN is written empty."""
    buf = io.StringIO()
    values = ["" if isinstance(v, float) and not math.isfinite(v) else v for v in (row[c] for c in COLUMNS)]
    csv.writer(buf, lineterminator="\n").writerow(values)
    return buf.getvalue()


def _repair(path: Path) -> None:
    """Cut a torn last line (no newline at the end) off ``path``."""
    size = path.stat().st_size
    if size == 0:
        return
    with path.open("rb+") as f:
        f.seek(max(0, size - 1))
        if f.read(1) == b"\n":
            return
        keep = 0
        block = 65536
        pos = size
        while pos > 0 and not keep:
            start = max(0, pos - block)
            f.seek(start)
            data = f.read(pos - start)
            cut = data.rfind(b"\n")
            if cut >= 0:
                keep = start + cut + 1
            pos = start
        f.truncate(keep)
        f.flush()
        os.fsync(f.fileno())
    logger.warning("%s: its last line was torn (a crash while writing it); cut off", path)


class SegmentLog:
    """Append rows to ``folder/segments.csv`` durably, rotating at each new UTC day."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.path = self.folder / "segments.csv"
        self._fd: int | None = None
        self._day: str | None = None
        self._open()

    def _open(self) -> None:
        exists = self.path.is_file()
        if exists:
            _repair(self.path)
            self._day = self._last_day()
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        if not exists or os.fstat(self._fd).st_size == 0:
            self._write(",".join(COLUMNS) + "\n")

    def _last_day(self) -> str | None:
        with self.path.open("rb") as f:
            f.seek(max(0, self.path.stat().st_size - 4096))
            lines = [ln for ln in f.read().decode("utf-8", "replace").splitlines() if ln[:4].isdigit()]
        return lines[-1][:10] if lines else None

    def _write(self, text: str) -> None:
        assert self._fd is not None
        data = text.encode("utf-8")
        while data:  # one write almost always; a short write is finished, never left torn
            n = os.write(self._fd, data)
            data = data[n:]
        os.fsync(self._fd)

    def append(self, row: dict) -> None:
        """Write ``row`` (its :data:`COLUMNS`) as one line, on disk before this returns."""
        day = str(row["t_start_utc"])[:10] or None
        if day and self._day and day != self._day:
            self._rotate()
        if day:
            self._day = day
        self._write(csv_line(row))

    def _rotate(self) -> None:
        self.close()
        target = self.folder / f"segments-{self._day}.csv"
        k = 1
        while target.exists():
            k += 1
            target = self.folder / f"segments-{self._day}.{k}.csv"
        os.replace(self.path, target)
        logger.info("rotated %s to %s", self.path, target.name)
        self._day = None
        self._open()

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
