"""What every command group shares: consoles, error rendering, progress display, small parsers."""

from __future__ import annotations

import re
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Optional

import typer
from rich.console import Console

from windcam.errors import ConfigError, WindcamError
from windcam.progress import Progress, ProgressUpdate

if TYPE_CHECKING:
    from rich.progress import TaskID


def config_help(model: type[Any], name: str) -> str:
    """An option's help text from its config field: the field's description and default
    (the config class owns both; the CLI never restates them)."""
    field = model.model_fields[name]
    return f"{(field.description or '').rstrip('.')} (default {field.default})."


def _console(*, stderr: bool = False) -> Console:
    """A rich console; outside a terminal (a pipe, a log file) its lines are never wrapped."""
    found = Console(stderr=stderr)
    return found if found.is_terminal else Console(stderr=stderr, soft_wrap=True, width=100_000)


console = _console()
err_console = _console(stderr=True)


def print_table(table: Any) -> None:
    """A rich table on stdout: boxed on a terminal, plain aligned columns elsewhere."""
    if not console.is_terminal:
        table.box = None
        table.expand = False
        if table.title:
            console.print(table.title, highlight=False)
            table.title = None
    console.print(table)
state = {"debug": False}

#: Library setting names → the command-line flag a user types for them.
SETTING_FLAGS = {
    "lst_offset_h": "--lst-offset",
    "base_url": "--base-url",
    "climate_id": "--climate-id",
    "station_id": "--station-id",
    "start": "--start",
    "end": "--end",
    "out": "--out",
    "resume": "--resume",
    "overwrite": "--overwrite",
    "workers": "--workers",
    "scheduler": "--scheduler",
    "crop": "--crop",
    "start_utc": "--start-utc",
    "backend": "--backend",
    "device": "--device",
    "images_dir": "--images",
    "crowns": "--crowns",
    "retry_forever": "--retry-forever",
    "fusion": "--fusion",
}


def render_error(exc: WindcamError) -> str:
    """The one-line message of ``exc`` with each setting it names in parentheses, e.g.
    ``(lst_offset_h)``, shown as the CLI flag a user types, ``(--lst-offset)``."""
    text = str(exc)
    for setting in exc.settings:
        flag = SETTING_FLAGS.get(setting)
        if flag:
            text = re.sub(rf"\({re.escape(setting)}([);])", rf"({flag}\1", text)
    return " ".join(text.split())  # one line, whatever the library wrote


def pair(text: str, name: str, cast: type = float) -> tuple:
    """``"A,B"`` or ``"AxB"`` → (A, B), or a ConfigError naming the option."""
    parts = [p for p in text.replace("x", ",").split(",") if p.strip()]
    if len(parts) != 2:
        raise ConfigError(f"{name} {text!r}: expected two values like 'A,B'")
    try:
        return tuple(cast(p) for p in parts)
    except ValueError:
        raise ConfigError(f"{name} {text!r}: expected two numbers") from None


@contextmanager
def progress_display(title: str, *, transient: bool = False, line_every_s: float = 10.0) -> Iterator[Progress]:
    """A :data:`~windcam.progress.Progress` callback shown as rich bars on a terminal, or as
    a plain line per item (and every ``line_every_s``) when stderr is not a terminal."""
    if not err_console.is_terminal:
        last_t = [0.0]
        last_task: list[str | None] = [None]

        def plain(u: ProgressUpdate) -> None:
            now = time.monotonic()
            finished = u.total is not None and u.done >= u.total
            if u.task != last_task[0] or finished or now - last_t[0] >= line_every_s:
                extra = "".join(f", {k} {v}" for k, v in u.info.items())
                total = f"/{u.total}" if u.total else ""
                print(f"{title}: {u.task} {u.done}{total}{extra}", file=sys.stderr, flush=True)
                last_t[0], last_task[0] = now, u.task

        yield plain
        return
    from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeRemainingColumn
    from rich.progress import Progress as Bars

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Bars(*columns, console=err_console, transient=transient) as bars:
        tasks: dict[str, TaskID] = {}
        item: list[str] = []

        def show(u: ProgressUpdate) -> None:
            if u.task not in tasks:
                if not u.overall:  # one item bar at a time
                    for old in item:
                        bars.remove_task(tasks.pop(old))
                    item[:] = [u.task]
                tasks[u.task] = bars.add_task(u.task if not u.overall else title, total=u.total)
            extra = ", ".join(f"{k} {v}" for k, v in u.info.items())
            desc = (title if u.overall else u.task) + (f" ({extra})" if extra else "")
            bars.update(tasks[u.task], completed=u.done, total=u.total, description=desc)

        yield show


#: The options of a command that scores its estimates against a weather station.
StationOption = Annotated[Optional[list[Path]], typer.Option(
    "--station", help="Station file(s), several after one flag (--station eccc/*.csv) or the flag repeated: labels, "
                      "metrics and plots against them.")]


def _check_lst_offset(value: float | None) -> float | None:
    """``--lst-offset`` checked against :class:`~windcam.weather.config.WeatherConfig`'s
    range (its one owner) when given, before any file is read."""
    if value is not None:
        from windcam.config import validate_config
        from windcam.weather.config import WeatherConfig

        validate_config(WeatherConfig, {"lst_offset_h": value}, source="--lst-offset")
    return value


LstOffsetOption = Annotated[Optional[float], typer.Option("--lst-offset", help="LST offset of the station files, h "
                                                                               "(-12 to +14).",
                                                          callback=_check_lst_offset)]
