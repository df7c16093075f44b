"""Tables and figures of docs/results.md from a finished `benchmarks/phase1/run.sh OUT` run.

    python benchmarks/phase1/summarise.py OUT [--figures docs/img/results]
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import pandas as pd


def fmt(iv: dict, digits: int = 3) -> str:
    return f"{iv['value']:.{digits}g} ({iv['ci95_low']:.{digits}g} – {iv['ci95_high']:.{digits}g})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("out", type=Path)
    parser.add_argument("--figures", type=Path, default=Path("docs/img/results"))
    args = parser.parse_args()
    out = args.out
    meta = pd.read_csv(out / "ds" / "clips_metadata.csv")
    print("## Dataset\n")
    print("| split | days | clips | wind mean / min / max, km/h |\n| --- | --- | --- | --- |")
    for split, g in meta.groupby("split", sort=False):
        print(f"| {split} | {g['day'].nunique()} | {len(g)} | {g['wind_kmh'].mean():.1f} / {g['wind_kmh'].min():.1f}"
              f" / {g['wind_kmh'].max():.1f} |")
    clf = json.loads((out / "eval" / "classification" / "metrics.json").read_text())
    reg = json.loads((out / "eval" / "regression" / "metrics.json").read_text())
    c, r = clf["metrics"], reg["metrics"]
    print(f"\n## Classification (test, {c['n']} clips; intervals: {clf['resampling']})\n")
    print("| metric | value (95 % interval) |\n| --- | --- |")
    for k in ("accuracy", "random_baseline_accuracy", "accuracy_minus_baseline", "macro_f1"):
        print(f"| {k} | {fmt(c[k])} |")
    acc, base = c["accuracy"]["value"], c["random_baseline_accuracy"]["value"]
    print(f"| accuracy ÷ baseline | {acc / base:.2f} |" if base else "| accuracy ÷ baseline | – (the baseline is 0) |")
    print(f"\n## Regression (test, {r['n']} clips; intervals: {reg['resampling']})\n")
    print("| metric | value (95 % interval) |\n| --- | --- |")
    for k in ("mae_kmh", "baseline_mae_kmh", "mae_minus_baseline_kmh", "mae_over_baseline", "rmse_kmh", "r2",
              "pearson_r", "mape_pct", "bin_accuracy", "mae_0_10_kmh", "mae_10_20_kmh", "mae_20_35_kmh",
              "mae_over_35_kmh"):
        print(f"| {k} | {fmt(r[k])} |")
    floor = reg.get("floor", {})
    if floor:
        print(f"| label-noise floor MAE (same clips) | {floor['mae_kmh']:.3g} |")
        print(f"| MAE ÷ floor | {r['mae_kmh']['value'] / floor['mae_kmh']:.2f} |")
        print(f"| MAE against the true local wind | {reg['mae_vs_true_local_wind_kmh']:.3g} |")
    args.figures.mkdir(parents=True, exist_ok=True)
    for task, name in (("classification", "confusion.png"), ("regression", "scatter.png")):
        shutil.copy(out / "eval" / task / name, args.figures / f"phase1_{task}_{name}")
        shutil.copy(out / "runs" / task / "training_curves.png", args.figures / f"phase1_{task}_curves.png")
    for task in ("classification", "regression"):
        h = pd.read_csv(out / "runs" / task / "history.csv")
        print(f"\n{task}: {len(h)} epochs, best epoch {int(h['val_loss'].idxmin()) + 1}, "
              f"{h['seconds'].sum() / 60:.0f} min, {h['train_clips_per_s'].median():.0f} clips/s")


if __name__ == "__main__":
    main()
