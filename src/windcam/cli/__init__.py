"""The ``windcam`` command line: parses arguments, loads configs, calls the library.

One module per command group (``weather``, ``sim``, ``dataset``, ``inspect``, ``models``: the
CNN stages); this module holds the root app and the entry point. Any
:class:`~windcam.errors.WindcamError` becomes one red line on stderr and exit code 1 (data)
or 2 (usage/config); ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import contextlib
import logging
import signal
import sys
import threading
from collections.abc import Iterator
from typing import Annotated, Optional

import typer
from rich.markup import escape

from windcam import __version__
from windcam.cli._common import console, err_console, render_error, state
from windcam.errors import WindcamError

app = typer.Typer(name="windcam", help="Visual anemometry: wind speed from video of trees.",
                  no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)


def _version(value: bool) -> None:
    if value:
        console.print(f"windcam {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks and debug logs.")] = False,
    verbose: Annotated[bool, typer.Option("--verbose", "-v", help="Show info logs.")] = False,
    version: Annotated[Optional[bool], typer.Option("--version", callback=_version, is_eager=True,
                                                    help="Print the version.")] = None,
) -> None:
    state["debug"] = debug
    level = logging.DEBUG if debug else logging.INFO if verbose else logging.WARNING
    if err_console.is_terminal:
        from rich.logging import RichHandler

        handler: logging.Handler = RichHandler(console=err_console, show_path=False, show_time=False)
        logging.basicConfig(level=level, format="%(message)s", force=True, handlers=[handler])
    else:  # a log file or a pipe: one full line per message, never wrapped
        logging.basicConfig(level=level, format="%(levelname)s: %(message)s", force=True, stream=sys.stderr)


def _register() -> None:
    from windcam.cli import bench, calibrate, dataset, detector, estimate, inspect, models, sim, track, watch, weather

    app.add_typer(weather.app, name="weather")
    app.add_typer(dataset.app, name="dataset")
    app.add_typer(inspect.app, name="inspect")
    app.add_typer(detector.app, name="detector")
    app.command("sim")(sim.sim)
    app.command("track")(track.track)
    app.command("estimate")(estimate.estimate)
    app.command("watch")(watch.watch)
    app.command("bench")(bench.bench)
    app.command("calibrate")(calibrate.calibrate)
    for command in (models.models, models.train, models.grid, models.evaluate, models.predict, models.export):
        app.command(command.__name__)(command)


_register()


_signals = {"terminated": False, "interrupted": False}


def _on_sigterm(signum: int, frame: object) -> None:
    _signals["terminated"] = True
    raise KeyboardInterrupt  # unwinds like Ctrl-C: every finally and cleanup runs


def _on_sigint(signum: int, frame: object) -> None:
    _signals["interrupted"] = True
    raise KeyboardInterrupt


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """While a command runs in the main thread, SIGTERM (``timeout``, a scheduler's kill)
    unwinds it like Ctrl-C, so temporary files are removed and a rerun can complete."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    previous_int = signal.signal(signal.SIGINT, _on_sigint)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, previous_int)


#: Top-level modules of the ``[train]`` extra (pyproject.toml): a command that needs one on
#: the core install says which install brings it.
TRAIN_EXTRA = ("torch", "torchvision", "ultralytics", "onnx")


#: Options that take several values after one flag (``--station a.csv b.csv``, a shell glob),
#: each with the file suffixes its values may have: the values run up to the next option or
#: to the first argument of another kind (a video, a folder), so positional arguments after
#: them keep their place.
MULTI_VALUE_OPTIONS = {"--station": (".csv", ".xml", ".geojson", ".json", ".txt")}


def expand_multi_value(args: list[str]) -> list[str]:
    """``--station a.csv b.csv`` → ``--station a.csv --station b.csv`` (see :data:`MULTI_VALUE_OPTIONS`);
    everything after ``--`` is left alone."""
    out: list[str] = []
    k = 0
    while k < len(args):
        arg = args[k]
        if arg == "--":
            return out + args[k:]
        out.append(arg)
        k += 1
        suffixes = MULTI_VALUE_OPTIONS.get(arg)
        if suffixes is None:
            continue
        if k < len(args):  # the flag's own value, whatever its name
            out.append(args[k])
            k += 1
        while k < len(args) and not args[k].startswith("-") and args[k].lower().endswith(suffixes):
            out += [arg, args[k]]
            k += 1
    return out


def main(argv: list[str] | None = None) -> int:
    """Console-script entry point; returns the exit code (130 after Ctrl-C, 143 after SIGTERM).

    Every error a user can meet ends in one line on stderr: a :class:`WindcamError` with its
    exit code, a file-system refusal (``OSError``: a read-only disk, a full one, a path under
    ``/proc``) with exit 1, Ctrl-C and SIGTERM with what became of the run's files."""
    args = expand_multi_value(sys.argv[1:] if argv is None else list(argv))
    command = typer.main.get_command(app)
    _signals.update(terminated=False, interrupted=False)
    try:
        with _sigterm_as_interrupt():
            code = command.main(args=args, prog_name="windcam", standalone_mode=False)
        return _after_signal() or (code if isinstance(code, int) else 0)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        return _after_signal() or code
    except KeyboardInterrupt:
        return _after_signal() or 130
    except typer.Abort:
        return _after_signal() or 1
    except typer.TyperException as exc:  # a usage mistake (click's UsageError and kin): one line, exit 2
        return _usage_error(exc)
    except WindcamError as exc:
        if state["debug"] or "--debug" in args:
            raise
        _error_line(render_error(exc))
        return exc.exit_code
    except ModuleNotFoundError as exc:
        if (exc.name or "").split(".")[0] not in TRAIN_EXTRA or state["debug"] or "--debug" in args:
            raise
        _error_line(f"this needs {exc.name.split('.')[0]}, which comes with the [train] extra: "  # type: ignore[union-attr]
                    "pip install -c constraints.txt -e '.[train]' in a clone, or pip install 'windcam[train]'")
        return 1
    except OSError as exc:
        if state["debug"] or "--debug" in args:
            raise
        from windcam.io import target_of_temp

        where = " -> ".join(str(target_of_temp(f)) for f in (exc.filename, exc.filename2) if f is not None)
        _error_line(f"{where}: {exc.strerror or exc}" if where else str(exc))
        return 1
    return 0


def _usage_error(exc: Exception) -> int:
    ctx = getattr(exc, "ctx", None)
    if type(exc).__name__ == "NoArgsIsHelpError":  # `windcam` or a group alone: its help was shown
        return int(getattr(exc, "exit_code", 2))
    message = exc.format_message() if hasattr(exc, "format_message") else str(exc)
    where = f" (see {ctx.command_path} --help)" if ctx is not None else ""
    _error_line(f"{message}{where}")
    return int(getattr(exc, "exit_code", 2))


def _error_line(text: str) -> None:
    err_console.print(f"[red]error:[/red] {escape(' '.join(text.split()))}", highlight=False, soft_wrap=True)


def _after_signal() -> int:
    """The exit code and one line after SIGTERM (143) or Ctrl-C (130); 0 when neither came."""
    if _signals["terminated"]:
        err_console.print("terminated (SIGTERM); temporary files were removed", highlight=False)
        return 143
    if _signals["interrupted"]:
        err_console.print("interrupted (Ctrl-C); temporary files were removed", highlight=False)
        return 130
    return 0


def entry() -> None:  # pragma: no cover - thin wrapper for the console script
    sys.exit(main())


__all__ = ["app", "entry", "main"]
