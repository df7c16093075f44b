"""The table of ``run.sh``: on the new site's 15 test days, the shipped default as is, after
``windcam calibrate`` on the 10 fit days, and after fine-tuning on them, against the
station, with whole test days resampled for the intervals (paired over the same segments).

    python benchmarks/site/summarise.py OUT_DIR      # prints the table, writes OUT_DIR/results.{md,json}
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd

from windcam.calibrate import load_calibration
from windcam.evaluate.metrics import block_groups, bootstrap, paired_difference

ROUTES = [("shipped default, as is", "shipped"), ("after `windcam calibrate` (10 fit days)", "calibrated"),
          ("after `windcam calibrate --kind scale` (10 fit days)", "scaled"),
          ("after fine-tuning (10 fit days, 5 val)", "finetuned")]
TARGETS = {"shipped": "X", "calibrated": "≤ 0.8·X", "scaled": "≤ 0.8·X", "finetuned": "≤ 0.7·X"}


def _segments(folder: Path, stems: list[str]) -> pd.DataFrame:
    rows = []
    for stem in stems:
        s = pd.read_csv(folder / stem / "segments.csv")
        rows.append(s.assign(video=stem, segment=np.arange(len(s))))
    return pd.concat(rows, ignore_index=True)


def summarise(out: Path) -> dict:
    stems = sorted(p.name for p in (out / "finetuned").iterdir() if p.is_dir())  # the test days
    tables = {key: _segments(out / key, stems) for _, key in routes(out)}
    keys = ["video", "segment"]
    both = tables["shipped"][keys + ["station_wind_kmh", "t_start_utc"]].copy()
    for key, t in tables.items():
        both[key] = t.set_index(keys).reindex(pd.MultiIndex.from_frame(both[keys]))["wind_kmh"].to_numpy()
    ok = np.isfinite(both[["station_wind_kmh"] + list(tables)]).all(axis=1)
    both = both[ok]
    groups, how = block_groups(both["t_start_utc"].str[:10].to_numpy())
    err = {k: np.abs(both[k] - both["station_wind_kmh"]).to_numpy() for k in tables}
    mae = {k: bootstrap(np.column_stack([e, np.ones_like(e)]), groups, {"mae": lambda s: s[0] / s[1]})["mae"]
           for k, e in err.items()}
    ratio = {k: bootstrap(np.column_stack([err[k], err["shipped"]]), groups, {"r": lambda s: s[0] / s[1]})["r"]
             for k in err}
    diff = {k: paired_difference(err[k], err["shipped"], groups) for k in err if k != "shipped"}
    result = {"segments": int(len(both)), "days": int(both["t_start_utc"].str[:10].nunique()), "resampling": how,
              "mae_kmh": {k: v.to_dict() for k, v in mae.items()}, "ratio_to_shipped": {k: v.to_dict()
                                                                                       for k, v in ratio.items()},
              "minus_shipped_kmh": diff,
              "cal": json.loads((out / "cal.json").read_text()).get("held_out")}
    if (out / "cal_scale.json").is_file():
        cal = load_calibration(out / "cal_scale.json")
        result["cal_scale"] = {"held_out": cal.info.get("held_out"), "scale": cal.scale}
    return result


def routes(out: Path) -> list[tuple[str, str]]:
    """The routes whose estimate runs are in ``out`` (the scale calibration is a later step)."""
    return [(label, key) for label, key in ROUTES if (out / key).is_dir()]


def _fmt(iv: dict, sign: bool = False) -> str:
    f = "{:+.2f}" if sign else "{:.2f}"
    return f"{f.format(iv['value'])} ({f.format(iv['ci95_low'])} to {f.format(iv['ci95_high'])})"


def table(r: dict) -> str:
    lines = [f"{r['segments']} test segments over {r['days']} days (resampled by {r['resampling']}), MAE against "
             "the station, km/h:", "", "| route | MAE | ÷ shipped | − shipped (paired) | target |",
             "| --- | --- | --- | --- | --- |"]
    for label, key in ROUTES:
        if key not in r["mae_kmh"]:
            continue
        d = r["minus_shipped_kmh"].get(key)
        lines.append(f"| {label} | {_fmt(r['mae_kmh'][key])} | "
                     + (f"{_fmt(r['ratio_to_shipped'][key])} | {_fmt(d, sign=True)}" if d else "1 | –")
                     + f" | {TARGETS[key]} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path)
    args = ap.parse_args()
    r = summarise(args.out)
    (args.out / "results.json").write_text(json.dumps(r, indent=2) + "\n")
    text = table(r)
    (args.out / "results.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
