"""``windcam calibrate``: a site calibration from earlier ``estimate`` runs and the station."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from windcam.cli._common import LstOffsetOption, console
from windcam.errors import ConfigError


def calibrate(
    runs: Annotated[list[Path], typer.Argument(help="Folders of earlier `windcam estimate` runs (uncalibrated, "
                                                    "with UTC times) of one site and one motion model.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="The calibration file to write (JSON).")],
    station: Annotated[Optional[list[Path]], typer.Option(
        "--station", help="Station file(s) of the site, several after one flag or the flag repeated.")] = None,
    fit_days: Annotated[Optional[int], typer.Option("--fit-days", min=1, help="Fit on the first N recording days "
                                                                             "(chronological) and score on the "
                                                                             "rest; default: the first half.")
                        ] = None,
    lst_offset: LstOffsetOption = None,
    kind: Annotated[str, typer.Option("--kind", help="isotonic (any monotone curve; needs many station hours) or "
                                                     "scale (station = k x reading; for a few fit days).")
                    ] = "isotonic",
) -> None:
    """Fit a monotone map from the runs' per-tree readings to the station (isotonic, or a
    scale), and score it on the days it did not see; apply it with `windcam estimate
    --calibration`."""
    from windcam.calibrate import calibrate_runs
    from windcam.calibrate.map import KINDS
    from windcam.io import write_json_atomic

    if out.is_dir():
        raise ConfigError(f"--out {out} is a folder; name the calibration file to write (e.g. {out / 'cal.json'})")
    if not station:
        raise ConfigError("calibrate needs the site's station file(s): --station FILE...")
    if kind not in KINDS:
        raise ConfigError(f"--kind {kind!r}: expected one of {', '.join(KINDS)}")
    result = calibrate_runs(list(runs), [str(p) for p in station], fit_days=fit_days, lst_offset_h=lst_offset,
                            kind=kind)
    write_json_atomic(out, result.calibration.to_dict())
    info, held = result.calibration.info, result.held_out
    cal = result.calibration
    shape = f"scale {cal.scale:.3f}" if cal.scale is not None else f"{len(cal.reading_kmh)} knots"
    console.print(f"fitted on {len(info['fit_days'])} days ({info['fit_readings']} tree readings, {shape}); {out}")
    if held:
        b, a, d = held["mae_before_kmh"], held["mae_after_kmh"], held["mae_after_minus_before_kmh"]
        console.print(f"held-out {held['days']} days, {held['segments']} segments: MAE {b['value']:.2f} "
                      f"({b['ci95_low']:.2f}–{b['ci95_high']:.2f}) → {a['value']:.2f} ({a['ci95_low']:.2f}–"
                      f"{a['ci95_high']:.2f}) km/h; after − before {d['value']:+.2f} ({d['ci95_low']:+.2f} to "
                      f"{d['ci95_high']:+.2f})")
        if a["value"] >= b["value"]:
            console.print("the calibration does not lower the error on the days it did not see: keep the model's "
                          "own readings" + (", or try --kind scale (one number, for few days of labels)"
                                            if cal.kind == "isotonic" else ""))
    else:
        console.print("no held-out day left to score it on (every day fitted it)")
