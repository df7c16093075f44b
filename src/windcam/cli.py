"""The ``windcam`` command line: parses arguments, loads configs, calls the library.

Any :class:`~windcam.errors.WindcamError` becomes one red line on stderr and exit code 1
(data) or 2 (usage/config); ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import datetime as dt
import json
import logging
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from windcam import __version__
from windcam.errors import ConfigError, WindcamError

app = typer.Typer(name="windcam", help="Visual anemometry: wind speed from video of trees.",
                  no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False)
weather_app = typer.Typer(help="Weather-station data: read, inspect, convert, download.",
                          no_args_is_help=True)
app.add_typer(weather_app, name="weather")
dataset_app = typer.Typer(help="Labelled clip datasets from videos and station records.", no_args_is_help=True)
app.add_typer(dataset_app, name="dataset")

console = Console()
err_console = Console(stderr=True)
_state = {"debug": False}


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
    _state["debug"] = debug
    from rich.logging import RichHandler

    level = logging.DEBUG if debug else logging.INFO if verbose else logging.WARNING
    logging.basicConfig(level=level, format="%(message)s", force=True,
                        handlers=[RichHandler(console=err_console, show_path=False, show_time=False)])


def _weather_config(config: Path | None, lst_offset: float | None):
    from windcam.config import load_config, validate_config
    from windcam.weather.config import WeatherConfig

    cfg = load_config(config, WeatherConfig, section="weather") if config else WeatherConfig()
    if lst_offset is not None:
        cfg = validate_config(WeatherConfig, {**cfg.model_dump(), "lst_offset_h": lst_offset},
                              source="--lst-offset")
    return cfg


FilesArg = Annotated[list[Path], typer.Argument(help="Station files (any supported format).",
                                                 show_default=False)]
LstOpt = Annotated[Optional[float], typer.Option(
    "--lst-offset", help="LST offset from UTC in hours, for files without coordinates "
                         "(e.g. -5 for Ottawa).")]
ConfigOpt = Annotated[Optional[Path], typer.Option("--config", "-c",
                                                   help="YAML config with a 'weather:' section.")]


@weather_app.command("show")
def weather_show(
    files: FilesArg,
    lst_offset: LstOpt = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Write a PNG plot here.")] = None,
    config: ConfigOpt = None,
) -> None:
    """Summarise station files: station, UTC range, cadence, rows, missing, calm, wind."""
    from windcam.weather import read_station_files

    cfg = _weather_config(config, lst_offset)
    series = read_station_files(files, lst_offset_h=cfg.lst_offset_h)
    summary = series.summary()
    if plot is not None:
        from windcam.weather.plot import plot_series

        summary["plot"] = str(plot_series(series, plot))
    if as_json:
        console.print_json(json.dumps(summary))
        return
    table = Table(title=f"{summary['station'] or 'station'} ({summary['climate_id'] or 'no id'})",
                  show_header=False)
    table.add_column(style="bold")
    table.add_column()

    def f(v: object, unit: str = "") -> str:
        return "—" if v is None else (f"{v:.1f}{unit}" if isinstance(v, float) else f"{v}{unit}")

    table.add_row("format", str(summary["source_format"]))
    table.add_row("files", str(len(summary["files"])))  # type: ignore[arg-type]
    lst = summary["lst_offset_h"]
    table.add_row("LST offset", "times are UTC" if lst is None else f"UTC{lst:+g} h")
    table.add_row("UTC range", f"{summary['first_utc']} → {summary['last_utc']}")
    table.add_row("cadence", f"{summary['cadence_s']:g} s")
    table.add_row("rows", f"{summary['rows']} ({summary['valid']} valid)")
    table.add_row("missing", f"{summary['missing']} ({summary['missing_pct']:.1f} %)")
    table.add_row("calm", f"{summary['calm']} ({summary['calm_pct']:.1f} % of valid)")
    table.add_row("mean wind", f(summary["mean_wind_kmh"], " km/h"))
    table.add_row("max wind", f(summary["max_wind_kmh"], " km/h"))
    if plot is not None:
        table.add_row("plot", str(summary["plot"]))
    console.print(table)


@weather_app.command("parse")
def weather_parse(
    files: FilesArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output CSV.")],
    lst_offset: LstOpt = None,
    config: ConfigOpt = None,
) -> None:
    """Write the normalised UTC series as time_utc,wind_kmh,gust_kmh,dir_deg,flag."""
    from windcam.weather import read_station_files, write_plain_csv

    cfg = _weather_config(config, lst_offset)
    series = read_station_files(files, lst_offset_h=cfg.lst_offset_h)
    write_plain_csv(series, out)
    err_console.print(f"wrote {len(series)} rows to {out}")


@weather_app.command("fetch")
def weather_fetch(
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for the downloaded files.")],
    start: Annotated[dt.datetime, typer.Option("--start", formats=["%Y-%m-%d"], help="First day.")],
    end: Annotated[dt.datetime, typer.Option("--end", formats=["%Y-%m-%d"], help="Last day.")],
    climate_id: Annotated[Optional[str], typer.Option("--climate-id", help="MSC climate id, e.g. 6106001.")] = None,
    station_id: Annotated[Optional[str], typer.Option("--station-id", help="ECCC stationID, e.g. 49568.")] = None,
    source: Annotated[str, typer.Option("--source", help="'bulk' (hourly CSV per month) or 'geomet'.")] = "bulk",
    base_url: Annotated[Optional[str], typer.Option("--base-url", help="Server to download from.")] = None,
    timeout: Annotated[Optional[float], typer.Option("--timeout", help="Per-request timeout, s.")] = None,
    retries: Annotated[Optional[int], typer.Option("--retries", help="Retries per file.")] = None,
    config: Annotated[Optional[Path], typer.Option("--config", "-c", help="YAML with a 'fetch:' section.")] = None,
) -> None:
    """Download hourly station data (cached: an existing valid file is never re-fetched)."""
    from rich.progress import Progress

    from windcam.config import load_config, validate_config
    from windcam.weather.config import FetchConfig
    from windcam.weather.fetch import fetch_bulk_hourly, fetch_geomet_hourly

    cfg = load_config(config, FetchConfig, section="fetch") if config else FetchConfig()
    overrides = {k: v for k, v in {"timeout_s": timeout, "retries": retries}.items() if v is not None}
    if base_url is not None:
        overrides["base_url" if source == "bulk" else "geomet_url"] = base_url
    if overrides:
        cfg = validate_config(FetchConfig, {**cfg.model_dump(), **overrides}, source="options")
    if source not in ("bulk", "geomet"):
        raise ConfigError(f"--source {source!r}: expected 'bulk' or 'geomet'")
    if (climate_id is None) == (station_id is None):
        raise ConfigError("give exactly one of --climate-id or --station-id")
    with Progress(console=err_console, transient=True) as bar:
        task = bar.add_task("fetching", total=None)

        def progress(name: str, done: int, total: int) -> None:
            bar.update(task, completed=done, total=total or None, description=name)

        if source == "bulk":
            paths = fetch_bulk_hourly(out, start=start.date(), end=end.date(), climate_id=climate_id,
                                      station_id=station_id, config=cfg, progress=progress)
        else:
            if climate_id is None:
                raise ConfigError("--source geomet needs --climate-id")
            paths = fetch_geomet_hourly(out, climate_id=climate_id, start=start.date(),
                                        end=end.date(), config=cfg, progress=progress)
    for p in paths:
        typer.echo(str(p))


def _pair(text: str, name: str, cast: type = float) -> tuple:
    parts = [p for p in text.replace("x", ",").split(",") if p.strip()]
    if len(parts) != 2:
        raise ConfigError(f"{name} {text!r}: expected two values like 'A,B'")
    try:
        return tuple(cast(p) for p in parts)
    except ValueError:
        raise ConfigError(f"{name} {text!r}: expected two numbers") from None


@app.command("sim")
def sim(
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")],
    preset: Annotated[Optional[str], typer.Option("--preset", help="phase1 | phase2 | vehicle-turns.")] = None,
    days: Annotated[Optional[int], typer.Option("--days", help="Recording days.")] = None,
    minutes: Annotated[Optional[float], typer.Option("--minutes", help="Minutes per session.")] = None,
    seed: Annotated[Optional[int], typer.Option("--seed", help="Random seed.")] = None,
    fps: Annotated[Optional[float], typer.Option("--fps", help="Frame rate (default 30 / 60).")] = None,
    size: Annotated[Optional[str], typer.Option("--size", help="WIDTHxHEIGHT, e.g. 1280x720.")] = None,
    species: Annotated[Optional[str], typer.Option("--species", help="Comma list: broadleaf,conifer,slender.")] = None,
    season: Annotated[Optional[str], typer.Option("--season", help="Leaf density first,last day, e.g. 0,1.")] = None,
    ti: Annotated[Optional[float], typer.Option("--ti", help="Turbulence intensity at the trees.")] = None,
    trees: Annotated[Optional[int], typer.Option("--trees", help="Trees in view (phase2).")] = None,
    start_date: Annotated[Optional[str], typer.Option("--start-date", help="First possible day, YYYY-MM-DD.")] = None,
    config: Annotated[Optional[Path], typer.Option("--config", "-c", help="YAML with any SimConfig field.")] = None,
    export_yolo: Annotated[Optional[Path], typer.Option("--export-yolo", help="Also write a YOLO dataset.")] = None,
    preview: Annotated[Optional[Path], typer.Option("--preview", help="Write a contact-sheet PNG here.")] = None,
) -> None:
    """Render synthetic tree scenes with known wind: videos, station files, truth, floor."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from windcam.config import load_config, validate_config
    from windcam.sim import SimConfig, run_sim

    cfg = load_config(config, SimConfig) if config else SimConfig()
    flags: dict[str, object] = {"preset": preset, "days": days, "minutes": minutes, "seed": seed, "fps": fps,
                                "turbulence_intensity": ti, "n_trees": trees, "start_date": start_date}
    if size is not None:
        flags["width"], flags["height"] = _pair(size, "--size", int)
    if species is not None:
        flags["species"] = [s.strip() for s in species.split(",") if s.strip()]
    if season is not None:
        flags["leaf_density_range"] = _pair(season, "--season")
    overrides = {k: v for k, v in flags.items() if v is not None}
    if overrides:
        cfg = validate_config(SimConfig, {**cfg.model_dump(), **overrides}, source="options")
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=err_console) as bar:
        task = bar.add_task("rendering", total=None)

        def progress(name: str, done: int, total: int) -> None:
            bar.update(task, completed=done, total=total, description=name)

        result = run_sim(cfg, out, export_yolo=export_yolo, preview=preview, progress=progress)
    floor = result.floor["hourly"]
    console.print(f"{len(result.videos)} videos, {len(result.station_files)} station files in {out}")
    if isinstance(floor, dict) and floor.get("n"):
        console.print(f"floor vs hourly labels: MAE {floor['mae_kmh']:.2f} km/h, RMSE {floor['rmse_kmh']:.2f} km/h "
                      f"over {floor['n']} windows")


@dataset_app.command("build")
def dataset_build(
    config: Annotated[Path, typer.Argument(help="Dataset YAML (videos, station, parameters).")],
    out: Annotated[Optional[Path], typer.Option("--out", "-o", help="Output folder (<config>_dataset).")] = None,
    workers: Annotated[Optional[int], typer.Option("--workers", help="Local Dask workers, one video each.")] = None,
    scheduler: Annotated[Optional[str], typer.Option("--scheduler", help="Running Dask scheduler address.")] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Finish an interrupted build in --out.")] = False,
    strict: Annotated[bool, typer.Option("--strict", help="Stop at the first bad video.")] = False,
) -> None:
    """Cut videos into labelled, filtered, chronologically split clips (SPEC §2)."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from windcam.config import load_config
    from windcam.dataset import DatasetConfig, build_dataset

    cfg = load_config(config, DatasetConfig)
    out = out or config.with_name(f"{config.stem}_dataset")
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn())
    with Progress(*columns, console=err_console) as bar:
        overall = bar.add_task("videos", total=None)
        per_video: dict[str, int] = {}

        def progress(kind: str, info: dict[str, object]) -> None:
            if kind == "overall":
                bar.update(overall, completed=info["videos"], total=info["n_videos"],
                           description=f"videos (kept {info['kept']}, dropped {info['dropped']})")
                return
            name = str(info["name"])
            if name not in per_video:
                for old in per_video.values():
                    bar.remove_task(old)
                per_video.clear()
                per_video[name] = bar.add_task(name, total=int(info["total"]) or None)  # type: ignore[arg-type]
            bar.update(per_video[name], completed=info["done"])

        summary = build_dataset(cfg, out, base_dir=config.parent, cfg_text=config.read_text(encoding="utf-8"),
                                workers=workers, scheduler=scheduler, resume=resume, strict=strict,
                                progress=progress)
    for e in summary.errors:
        err_console.print(f"[yellow]skipped:[/yellow] {escape(e)}", highlight=False, soft_wrap=True)
    splits = ", ".join(f"{k} {v}" for k, v in summary.per_split.items())
    drops = ", ".join(f"{k} {v}" for k, v in summary.drops.items())
    console.print(f"{summary.kept} clips kept of {summary.windows} ({splits}); dropped: {drops or 'none'}")
    if summary.wall_s:
        console.print(f"{summary.frames / summary.wall_s:.0f} frames/s; dataset in {out} (see build.log)")


def main(argv: list[str] | None = None) -> int:
    """Console-script entry point; returns the exit code."""
    args = sys.argv[1:] if argv is None else argv
    command = typer.main.get_command(app)
    try:
        # standalone mode: typer/click print usage errors themselves and exit 2
        command.main(args=args, prog_name="windcam", standalone_mode=True)
    except SystemExit as exc:
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except WindcamError as exc:
        if _state["debug"] or "--debug" in args:
            raise
        err_console.print(f"[red]error:[/red] {escape(str(exc))}", highlight=False, soft_wrap=True)
        return exc.exit_code
    return 0


def entry() -> None:  # pragma: no cover - thin wrapper for the console script
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    entry()
