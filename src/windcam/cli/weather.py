"""``windcam weather``: read, inspect, convert and download station data."""

from __future__ import annotations

import datetime as dt
import json
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.table import Table

from windcam.cli._common import console, err_console, print_table, progress_display
from windcam.errors import ConfigError

app = typer.Typer(help="Weather-station data: read, inspect, convert, download.", no_args_is_help=True)

FilesArg = Annotated[list[Path], typer.Argument(help="Station files (any supported format).", show_default=False)]
LstOpt = Annotated[Optional[float], typer.Option(
    "--lst-offset", help="LST offset from UTC in hours, for files without coordinates (e.g. -5 for Ottawa).")]
ConfigOpt = Annotated[Optional[Path], typer.Option("--config", "-c", help="YAML config with a 'weather:' section.")]


def _weather_config(config: Path | None, lst_offset: float | None):
    from windcam.config import load_config, validate_config
    from windcam.weather.config import WeatherConfig

    cfg = load_config(config, WeatherConfig, section="weather") if config else WeatherConfig()
    if lst_offset is not None:
        cfg = validate_config(WeatherConfig, {**cfg.model_dump(), "lst_offset_h": lst_offset}, source="--lst-offset")
    return cfg


def _fmt(v: object, unit: str = "") -> str:
    return "—" if v is None else (f"{v:.1f}{unit}" if isinstance(v, float) else f"{v}{unit}")


def _duration(seconds: float) -> str:
    return f"{seconds / 86400:.1f} days" if seconds >= 2 * 86400 else f"{seconds / 3600:.1f} h"


def _summary_table(summary: dict[str, object]) -> Table:
    table = Table(title=f"{summary['station'] or 'station'} ({summary['climate_id'] or 'no id'})", show_header=False)
    table.add_column(style="bold")
    table.add_column()
    table.add_row("format", str(summary["source_format"]))
    table.add_row("files", str(len(summary["files"])))  # type: ignore[arg-type]
    lst = summary["lst_offset_h"]
    table.add_row("LST offset", "times are UTC" if lst is None else f"UTC{lst:+g} h")
    table.add_row("UTC range", f"{summary['first_utc']} → {summary['last_utc']}")
    table.add_row("cadence", f"{summary['cadence_s']:g} s")
    absent = int(summary["absent_rows"])  # type: ignore[call-overload]
    table.add_row("rows", f"{summary['rows']} ({summary['valid']} valid" + (f", {absent} absent" if absent else "")
                  + ")")
    table.add_row("missing", f"{summary['missing']} ({summary['missing_pct']:.1f} % of the span)")
    gaps = int(summary["gaps"])  # type: ignore[call-overload]
    limit = _duration(float(summary["max_gap_s"]))  # type: ignore[arg-type]
    table.add_row("gaps", f"none longer than {limit}" if not gaps else
                  f"{gaps} longer than {limit} (longest {_duration(float(summary['longest_gap_s']))}, "  # type: ignore[arg-type]
                  f"first {summary['gap_list'][0][0]} → {summary['gap_list'][0][1]})")  # type: ignore[index]
    table.add_row("calm", f"{summary['calm']} ({summary['calm_pct']:.1f} % of valid)")
    if summary.get("implausible"):
        from windcam.weather.series import MAX_WIND_KMH

        table.add_row("implausible", f"{summary['implausible']} rows excluded (speeds outside 0-{MAX_WIND_KMH:g} "
                      "km/h, directions outside 0-360°)")
    table.add_row("mean wind", _fmt(summary["mean_wind_kmh"], " km/h"))
    table.add_row("max wind", _fmt(summary["max_wind_kmh"], " km/h"))
    if "plot" in summary:
        table.add_row("plot", str(summary["plot"]))
    return table


@app.command("show")
def weather_show(
    files: FilesArg,
    lst_offset: LstOpt = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Write a PNG plot here.")] = None,
    config: ConfigOpt = None,
) -> None:
    """Summarise station files: station, UTC range, cadence, rows, missing, gaps, calm, wind."""
    from windcam.weather import read_station_files

    cfg = _weather_config(config, lst_offset)
    series = read_station_files(files, lst_offset_h=cfg.lst_offset_h)
    max_gap = f"{cfg.max_gap_s}s" if cfg.max_gap_s else None
    summary = series.summary(max_gap=max_gap)
    if plot is not None:
        from windcam.weather.plot import plot_series

        summary["plot"] = str(plot_series(series, plot, max_gap=max_gap))
    if as_json:
        console.print_json(json.dumps(summary))
        return
    print_table(_summary_table(summary))


@app.command("parse")
def weather_parse(
    files: FilesArg,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output CSV.")],
    lst_offset: LstOpt = None,
    config: ConfigOpt = None,
) -> None:
    """Write the normalised UTC series as time_utc,wind_kmh,gust_kmh,dir_deg,flag."""
    from windcam.io import check_out_file
    from windcam.weather import read_station_files, write_plain_csv

    cfg = _weather_config(config, lst_offset)
    check_out_file(out, what="CSV")
    series = read_station_files(files, lst_offset_h=cfg.lst_offset_h)
    write_plain_csv(series, out)
    err_console.print(f"wrote {len(series)} rows to {out}")


@app.command("fetch")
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
    from windcam.config import load_config, validate_config
    from windcam.weather.config import FetchConfig
    from windcam.weather.fetch import fetch_bulk_hourly, fetch_geomet_hourly

    cfg = load_config(config, FetchConfig, section="fetch") if config else FetchConfig()
    given = {"timeout_s": timeout, "retries": retries}
    overrides: dict[str, object] = {k: v for k, v in given.items() if v is not None}
    if base_url is not None:
        overrides["base_url" if source == "bulk" else "geomet_url"] = base_url
    if overrides:
        cfg = validate_config(FetchConfig, {**cfg.model_dump(), **overrides}, source="options")
    if source not in ("bulk", "geomet"):
        raise ConfigError(f"--source {source!r}: expected 'bulk' or 'geomet'")
    if (climate_id is None) == (station_id is None):
        raise ConfigError("give exactly one of --climate-id or --station-id")
    if source == "geomet" and climate_id is None:
        raise ConfigError("--source geomet needs --climate-id")
    with progress_display("fetching", transient=True) as progress:
        if source == "bulk":
            paths = fetch_bulk_hourly(out, start=start.date(), end=end.date(), climate_id=climate_id,
                                      station_id=station_id, config=cfg, progress=progress)
        else:
            paths = fetch_geomet_hourly(out, climate_id=climate_id, start=start.date(),  # type: ignore[arg-type]
                                        end=end.date(), config=cfg, progress=progress)
    for p in paths:
        typer.echo(str(p))
