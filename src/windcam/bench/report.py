"""``results.md`` and ``report.html`` of ``windcam bench``: Chapter 5's tables with 95 %
day-bootstrap intervals beside the seed's numbers, the baselines in every comparison,
the simulator's floor and the figures (embedded in the HTML page)."""

from __future__ import annotations

import html
import json
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from windcam.bench import seed_numbers as seed
from windcam.bench.phase2 import KEYS, ablation, coverage, paired_ratio, resampling_groups, segment_table, sweep
from windcam.clips.labels import BINS_KMH, bin_names, class_ids
from windcam.evaluate.metrics import block_groups, paired_difference
from windcam.evaluate.report import CSS, embed_png
from windcam.io import save_figure_atomic, write_json_atomic, write_text_atomic

__all__ = ["Table", "write_report"]

#: Phase-2 rows (Table 5.4 and ours): title, kind, model column, fusion.
ROWS = [("per tree, flow baseline (isotonic)", "tree", "flowbase_kmh", ""),
        ("per tree, grey only", "tree", "grey_kmh", ""),
        ("per tree, + flow", "tree", "flow_kmh", ""),
        ("per tree, + flow, seed's min-max flow", "tree", "seed_kmh", ""),
        ("central crown only, + flow", "central", "flow_kmh", ""),
        ("segment mean, + flow", "segment", "flow_kmh", "mean"),
        ("segment weighted, + flow", "segment", "flow_kmh", "weighted"),
        ("segment max, + flow", "segment", "flow_kmh", "max"),
        ("segment weighted, grey only", "segment", "grey_kmh", "weighted"),
        ("segment weighted, seed's min-max flow", "segment", "seed_kmh", "weighted"),
        ("segment weighted, flow baseline (isotonic)", "segment", "flowbase_kmh", "weighted"),
        ("per tree, shipped reader", "tree", "shipped_kmh", ""),
        ("segment weighted, shipped reader", "segment", "shipped_kmh", "weighted"),
        ("segment expected, shipped reader", "segment", "shipped_kmh", "expected")]
MAIN_ROW = "segment weighted, + flow"
REGIMES = [("0–10", "mae_0_10_kmh", "n_0_10"), ("10–20", "mae_10_20_kmh", "n_10_20"),
           ("20–35", "mae_20_35_kmh", "n_20_35"), ("> 35", "mae_over_35_kmh", "n_35_inf")]


@dataclass
class Table:
    """One table of the report, rendered to Markdown and HTML alike."""

    title: str
    header: list[str]
    rows: list[list[str]] = field(default_factory=list)
    note: str = ""

    def markdown(self) -> str:
        lines = [f"### {self.title}", "", "| " + " | ".join(self.header) + " |",
                 "|" + " --- |" * len(self.header)]
        lines += ["| " + " | ".join(r) + " |" for r in self.rows]
        return "\n".join(lines + ([""] + [self.note] if self.note else []) + [""])

    def html(self) -> str:
        head = "".join(f"<th>{html.escape(h)}</th>" for h in self.header)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in self.rows)
        note = f'<p class="note">{html.escape(self.note)}</p>' if self.note else ""
        return f"<h3>{html.escape(self.title)}</h3><table><tr>{head}</tr>{body}</table>{note}"


def iv(d: dict[str, Any] | None, digits: int = 2, scale: float = 1.0) -> str:
    """``value (low–high)`` of an interval dict; ``–`` when missing."""
    if not d or d.get("value") is None or not math.isfinite(d["value"]):
        return "–"
    lo, hi = d.get("ci95_low", math.nan), d.get("ci95_high", math.nan)
    text = f"{d['value'] * scale:.{digits}f}"
    return text + (f" ({lo * scale:.{digits}f}–{hi * scale:.{digits}f})" if math.isfinite(lo) else "")


def num(v: Any, digits: int = 2) -> str:
    return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{digits}f}"


def _json(path: Path) -> Any:
    return json.loads(path.read_text(encoding="utf-8"))


# ------------------------------------------------------------------ Phase 1
def _eval(out: Path, stage: str) -> dict[str, Any]:
    return _json(out / stage / "eval" / "metrics.json")


def _with_flow_baseline(out: Path, stage: str) -> tuple[pd.DataFrame, np.ndarray]:
    """A stage's test predictions joined with the flow baseline's on the same clips, and the
    bootstrap groups (days)."""
    model = pd.read_csv(out / stage / "eval" / "predictions.csv")
    base = pd.read_csv(out / "baseline-flow" / "predictions.csv")
    both = model.merge(base[["filename", "pred_wind_kmh"]].rename(columns={"pred_wind_kmh": "base_kmh"}),
                       on="filename")
    return both, block_groups(both["day"].to_numpy())[0]


#: The Phase-1 regression stages scored against the flow baseline (Table 5.2, findings).
PHASE1_REGRESSORS = ("train-regressor", "train-motion", "train-motion-grey", "train-motion-seed")


def _gain_over_flow(out: Path, stage: str, n_boot: int) -> dict[str, float]:
    """Paired MAE (model − flow baseline) on the same test clips, days resampled."""
    both, groups = _with_flow_baseline(out, stage)
    return paired_difference((both["pred_wind_kmh"] - both["wind_kmh"]).abs(),
                             (both["base_kmh"] - both["wind_kmh"]).abs(), groups, n_boot=n_boot)


def _classifier_gain(out: Path, n_boot: int) -> dict[str, float]:
    """Paired accuracy (classifier − flow baseline's bin) on the same test clips."""
    both, groups = _with_flow_baseline(out, "train-classifier")
    hit_model = (both["pred_class_id"] == both["class_id"]).astype(float)
    hit_base = (class_ids(both["base_kmh"].to_numpy(), BINS_KMH) == both["class_id"]).astype(float)
    return paired_difference(hit_model, hit_base, groups, n_boot=n_boot)


def table_5_1(out: Path) -> Table:
    m = _eval(out, "train-classifier")["metrics"]
    names = bin_names(BINS_KMH)
    t = Table("Table 5.1 — Phase-1 classifier per class (test)",
              ["bin km/h", "precision", "recall", "F1", "support", "seed P / R / F1 (support)"])
    for r, s in zip(m["per_class"], seed.TABLE_5_1, strict=True):
        def cell(k: str, r: dict = r) -> str:
            lo, hi = r[f"{k}_ci95"]
            return f"{r[k]:.2f} ({lo:.2f}–{hi:.2f})" if math.isfinite(lo) else f"{r[k]:.2f}"
        t.rows.append([names[r["class_id"]], cell("precision"), cell("recall"), cell("f1"), str(r["support"]),
                       f"{s[1]:.2f} / {s[2]:.2f} / {s[3]:.2f} ({s[4]})"])
    mp, mr, mf, n = seed.TABLE_5_1_MACRO
    t.rows.append(["macro F1", "", "", iv(m["macro_f1"]), str(m["n"]), f"{mp:.2f} / {mr:.2f} / {mf:.2f} ({n})"])
    return t


def table_5_2(out: Path, n_boot: int, gains: dict[str, dict[str, float]]) -> Table:
    clf, reg = _eval(out, "train-classifier"), _eval(out, "train-regressor")
    base = _json(out / "baseline-flow" / "metrics.json")["metrics"]
    t = Table("Table 5.2 — Phase 1, test clips",
              ["model", "accuracy %", "MAE km/h", "RMSE km/h", "R²", "MAE − flow baseline, km/h (paired)",
               "seed"],
              note="Intervals: 95 % bootstrap over recording days. Accuracy for regressors: the bin of the "
                   "estimate (8 bins). The paired column resamples the same days for the model and the "
                   "flow baseline; below 0 = better than the baseline.")
    s = seed.TABLE_5_2
    cm = clf["metrics"]
    t.rows.append(["random classifier (training frequencies)", iv(cm["random_baseline_accuracy"], 1, 100),
                   "", "", "", "", f"{s['random classifier']['accuracy']:.1f} %"])
    rm = reg["metrics"]
    t.rows.append(["training mean", "", iv(rm["baseline_mae_kmh"]), iv(rm["baseline_rmse_kmh"]), "", "", ""])
    t.rows.append(["flow magnitude + isotonic (classical)", iv(base["bin_accuracy"], 1, 100), iv(base["mae_kmh"]),
                   iv(base["rmse_kmh"]), iv(base["r2"]), "0", ""])
    gain = _classifier_gain(out, n_boot)
    t.rows.append(["phase1-cnn classifier", iv(cm["accuracy"], 1, 100), "", "", "",
                   f"accuracy {iv(gain, 1, 100)} points",
                   f"{s['phase1-cnn']['accuracy']:.1f} %"])
    sp = s["phase1-cnn"]
    for stage, name, seed_cell in (("train-regressor", "phase1-cnn regressor",
                                    f"MAE {sp['mae_kmh']}, RMSE {sp['rmse_kmh']}, R² {sp['r2']}"),
                                   ("train-motion", "motion-cnn (+ flow)", ""),
                                   ("train-motion-grey", "motion-cnn-grey", ""),
                                   ("train-motion-seed", "motion-cnn, seed's min-max flow", "")):
        m = _eval(out, stage)["metrics"]
        t.rows.append([name, iv(m["bin_accuracy"], 1, 100), iv(m["mae_kmh"]), iv(m["rmse_kmh"]), iv(m["r2"]),
                       iv(gains[stage]), seed_cell])
    floor = _eval(out, "train-regressor").get("floor")
    if floor:
        t.rows.append(["label-noise floor (station vs true wind, same clips)", "", num(floor.get("mae_kmh")),
                       num(floor.get("rmse_kmh")), "", "", ""])
    return t


def table_a_3(out: Path) -> Table:
    rows = _json(out / "grid" / "grid.json")
    base = _json(out / "baseline-flow" / "metrics_val.json")["metrics"]
    t = Table("Table A.3 — (lr, batch) grid, Phase-1 regressor, validation MAE km/h",
              ["lr", "batch", "epochs (best)", "val MAE km/h", "seed val MAE"],
              note="Runs ordered by validation MAE. The flow baseline's validation MAE is the last row.")
    for r in sorted(rows, key=lambda r: r["val_mae_kmh"]["value"]):
        ref = seed.TABLE_A_3.get((float(r["lr"]), int(r["batch"])))
        t.rows.append([f"{r['lr']:g}", str(r["batch"]), f"{r['epochs']} ({r['best_epoch']})", iv(r["val_mae_kmh"]),
                       num(ref)])
    t.rows.append(["flow baseline", "", "", iv(base["mae_kmh"]), ""])
    return t


# ------------------------------------------------------------------ Phase 2
def _by_row(campaign: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """One campaign's ablation rows by title."""
    return {a["row"]: a for a in campaign["ablation"]}


def choose_c_min(trees: pd.DataFrame, values: list[float], n_boot: int) -> tuple[float, list[dict]]:
    """The c_min with the lowest weighted-fusion MAE on the validation days (as the seed chose its
    detection threshold on its validation set), and the validation sweep."""
    val = trees[trees["split"] == "val"]
    rows = sweep(val, "station_kmh", "flow_kmh", values, n_boot=n_boot) if len(val) else []
    scored = [r for r in rows if r["mae_kmh"] is not None and math.isfinite(r["mae_kmh"]["value"])]
    best = min(scored, key=lambda r: r["mae_kmh"]["value"])["c_min"] if scored else float(values[0])
    return best, rows


def _gain(seg: pd.DataFrame, base: pd.DataFrame, *, n_boot: int) -> dict[str, Any] | None:
    """The paired difference of two fusions' absolute errors against the station on the same
    segments (``seg`` − ``base``, km/h, day-block bootstrap), and the ratio of their MAEs."""
    both = seg.merge(base[KEYS + ["wind_kmh"]], on=KEYS, suffixes=("", "_base"))
    both = both[np.isfinite(both["wind_kmh"]) & np.isfinite(both["wind_kmh_base"])]
    if not len(both):
        return None
    a, b = (both["wind_kmh"] - both["station_kmh"]).abs(), (both["wind_kmh_base"] - both["station_kmh"]).abs()
    diff = paired_difference(a, b, resampling_groups(both["day"].to_numpy()), n_boot=n_boot)
    return {**diff, "mae_ratio": float(a.mean() / b.mean()) if b.mean() else None}


def phase2_results(trees: pd.DataFrame, *, fusion: str, c_min_sweep: list[float], n_boot: int) -> dict[str, Any]:
    """Per camera: c_min chosen on the validation days; on the test days every ablation row,
    the paired fused ÷ per-tree ratio, the gain over the flow baseline and the interval coverage."""
    res: dict[str, Any] = {}
    for camp, t in trees.groupby("campaign", sort=False):
        c_min, val_sweep = choose_c_min(t, c_min_sweep, n_boot)
        test = t[t["split"] == "test"]
        seg = segment_table(test, "flow_kmh", method=fusion, c_min=c_min)
        base = segment_table(test, "flowbase_kmh", method=fusion, c_min=c_min)
        gain = _gain(seg, base, n_boot=n_boot)
        shipped = (_gain(segment_table(test, "shipped_kmh", method=fusion, c_min=c_min), base, n_boot=n_boot)
                   if "shipped_kmh" in test else None)
        res[str(camp)] = {"shipped_over_flow_baseline": shipped,
            "c_min": c_min, "val_sweep": val_sweep,
            "test_sweep": sweep(test, "station_kmh", "flow_kmh", c_min_sweep, n_boot=n_boot),
            "ablation": ablation(test, "station_kmh", ROWS, c_min=c_min, n_boot=n_boot),
            "ablation_true_wind": ablation(test, "true_kmh", ROWS, c_min=c_min, n_boot=n_boot),
            "fused_over_per_tree": paired_ratio(test, seg, "flow_kmh", "station_kmh", c_min=c_min, n_boot=n_boot),
            "gain_over_flow_baseline_kmh": gain, "interval_coverage": coverage(seg, "station_kmh"),
            "segments": int(len(seg)), "without_estimate": int((~np.isfinite(seg["wind_kmh"])).sum())}
    return res


def table_5_3(p2: dict[str, Any]) -> Table:
    s = seed.TABLE_5_3
    t = Table("Table 5.3 — Phase 2, test days, segment weighted fusion vs station",
              ["camera", "MAE km/h", "RMSE km/h", "MAPE %", "Pearson r", "bin accuracy %", "N segments",
               "flow baseline MAE"],
              note=f"Seed: MAE {s['mae_kmh']}, RMSE {s['rmse_kmh']}, MAPE {s['mape_pct']} %, r {s['pearson_r']}, "
                   f"bin accuracy {s['bin_accuracy']:.0%}, N {s['n']} (real footage, NRC vehicle).")
    for camp, r in p2.items():
        rows = _by_row(r)
        m, b = rows[MAIN_ROW], rows["segment weighted, flow baseline (isotonic)"]
        if not m.get("n"):
            t.rows.append([camp, "–", "–", "–", "–", "–", "0", "–"])
            continue
        t.rows.append([camp, iv(m["mae_kmh"]), iv(m["rmse_kmh"]), iv(m["mape_pct"], 1), iv(m["pearson_r"]),
                       iv(m["bin_accuracy"], 1, 100), str(m["n"]), iv(b.get("mae_kmh"))])
    return t


def table_5_4(p2: dict[str, Any]) -> Table:
    t = Table("Table 5.4 — Phase 2 ablation, test days, MAE km/h vs station",
              ["configuration"] + [f"{c} MAE" for c in p2] + [f"{c} bias" for c in p2] + ["seed MAE"],
              note="Per-tree rows score every kept tree; segment rows the fused segment. "
                   + " ".join(f"{c}: fused ÷ per-tree (paired) {iv(r['fused_over_per_tree'])}; "
                              f"fused − flow baseline (paired) {iv(r['gain_over_flow_baseline_kmh'])} km/h; "
                              f"c_min {r['c_min']:.2f} (chosen on the validation days)."
                              for c, r in p2.items())
                   + f" Seed: the maximum operator's bias +{seed.MAX_BIAS_KMH} km/h.")
    per = {c: _by_row(r) for c, r in p2.items()}
    for title, *_ in ROWS:
        cells = [iv(per[c][title].get("mae_kmh")) for c in p2]
        bias = [f"{per[c][title]['bias_kmh']:+.2f}" if per[c][title].get("n") else "–" for c in p2]
        t.rows.append([title] + cells + bias + [num(seed.TABLE_5_4.get(title))])
    return t


def table_5_5(p2: dict[str, Any]) -> Table:
    t = Table("Table 5.5 — Phase 2 test MAE by wind regime (segment weighted), km/h",
              ["regime km/h"] + [f"{c} (segments)" for c in p2] + [f"{c} flow baseline" for c in p2]
              + ["seed (segments)"])
    per = {c: _by_row(r) for c, r in p2.items()}
    for name, key, count in REGIMES + [("overall", "mae_kmh", "")]:
        cells, bases = [], []
        for c in p2:
            m, b = per[c][MAIN_ROW], per[c]["segment weighted, flow baseline (isotonic)"]
            n = m.get("regime_counts", {}).get(count, m.get("n", 0)) if count else m.get("n", 0)
            cells.append(f"{iv(m.get(key))} ({n})")
            bases.append(iv(b.get(key)))
        ref = seed.TABLE_5_5[name]
        t.rows.append([name] + cells + bases + [f"{ref[0]} ({ref[1]})"])
    return t


def table_sweep(p2: dict[str, Any]) -> Table:
    t = Table("c_min sweep — weighted fusion MAE vs station, km/h",
              ["c_min"] + [f"{c} {part}" for c in p2 for part in ("val MAE", "test MAE", "test coverage")])
    values = [r["c_min"] for r in next(iter(p2.values()))["test_sweep"]]
    for i, c_min in enumerate(values):
        row = [f"{c_min:.2f}"]
        for r in p2.values():
            val = r["val_sweep"][i] if i < len(r["val_sweep"]) else {}
            row += [iv(val.get("mae_kmh")), iv(r["test_sweep"][i]["mae_kmh"]), f"{r['test_sweep'][i]['coverage']:.0%}"]
        t.rows.append(row)
    return t


def table_4_5(out: Path) -> Table:
    days = pd.read_csv(out / "dataset-phase2" / "days.csv")
    t = Table("Table 4.5 — Phase-2 days (chronological)", ["partition", "days", "segments per camera", "seed"])
    for split, g in days.groupby("split", sort=False):
        ref = seed.TABLE_4_5.get(str(split))
        t.rows.append([str(split), str(g["day"].nunique()), str(int(g["segments"].sum())),
                       f"{ref[0]}, {ref[1]} segments" if ref else "earlier days (detector frames)"])
    return t


def table_detector(out: Path) -> Table:
    d = _json(out / "detector" / "detector.json")
    t = Table("Detector — validation days", ["", "mAP@50", "mAP@50-95", "precision", "recall", "seed mAP@50"])
    t.rows.append(["YOLOv8n fine-tuned", num(d["map50"], 3), num(d["map50_95"], 3), num(d["precision"], 3),
                   num(d["recall"], 3), num(seed.DETECTOR_MAP50, 3)])
    return t


def table_floor(out: Path) -> Table:
    t = Table("Simulator floor — station labels against the true wind at the trees",
              ["campaign", "hourly label MAE km/h", "hourly label RMSE km/h", "10-min label MAE km/h"],
              note="No model can beat the floor on average: it is how far the station's hourly value is from the "
                   "wind the trees felt (floor.json).")
    for stage in ("sim-phase1", "sim-phase2-fixed"):
        f = _json(out / stage / "sim" / "floor.json")
        t.rows.append([stage.removeprefix("sim-"), num(f["hourly"].get("mae_kmh")), num(f["hourly"].get("rmse_kmh")),
                       num(f.get("ten_minute", {}).get("mae_kmh"))])
    return t


# ------------------------------------------------------------------ figures
def _plot_phase2(trees: pd.DataFrame, p2: dict[str, Any], fusion: str, folder: Path) -> list[Path]:
    from windcam.io import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, len(p2), figsize=(5 * len(p2), 4.5), squeeze=False)
    for ax, (camp, r) in zip(axes[0], p2.items(), strict=True):
        test = trees[(trees["campaign"] == camp) & (trees["split"] == "test")]
        seg = segment_table(test, "flow_kmh", method=fusion, c_min=r["c_min"])
        ax.scatter(seg["station_kmh"], seg["wind_kmh"], s=10, color="tab:green", label="fused (weighted)")
        top = float(np.nanmax([seg["station_kmh"].max(), seg["wind_kmh"].max(), 1.0])) * 1.05
        ax.plot([0, top], [0, top], "k--", lw=1)
        ax.set(xlabel="station wind, km/h", ylabel="estimate, km/h", title=f"Phase 2 test, {camp}")
        ax.legend(loc="upper left")
    fig.tight_layout()
    paths = [save_figure_atomic(fig, folder / "phase2_scatter.png")]
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4))
    for camp, r in p2.items():
        for part, rows, style in (("val", r["val_sweep"], "--"), ("test", r["test_sweep"], "-")):
            pts = [(s["c_min"], s["mae_kmh"]["value"]) for s in rows if s["mae_kmh"]]
            if pts:
                ax.plot(*zip(*pts, strict=True), style, marker="o", label=f"{camp}, {part}")
    ax.set(xlabel="c_min (mean detection confidence)", ylabel="weighted fusion MAE, km/h", title="c_min sweep")
    ax.legend()
    fig.tight_layout()
    paths.append(save_figure_atomic(fig, folder / "cmin_sweep.png"))
    plt.close(fig)
    return paths


def _figures(out: Path, folder: Path) -> list[tuple[str, Path]]:
    picks = [("Phase-1 confusion matrix (classifier, test)", out / "train-classifier" / "eval" / "confusion.png"),
             ("Phase-1 scatter (phase1-cnn regressor, test)", out / "train-regressor" / "eval" / "scatter.png"),
             ("Phase-1 scatter (motion-cnn, test)", out / "train-motion" / "eval" / "scatter.png"),
             ("Training curves, classifier", out / "train-classifier" / "run" / "training_curves.png"),
             ("Training curves, regressor", out / "train-regressor" / "run" / "training_curves.png"),
             ("Training curves, motion-cnn", out / "train-motion" / "run" / "training_curves.png"),
             ("A Phase-2 test frame: tracked crowns, per-tree and fused estimates (Fig. 4.7)",
              out / "phase2" / "frame.png")]
    figs = folder / "figures"
    figs.mkdir(exist_ok=True)
    kept = []
    for title, src in picks:
        if src.is_file():
            dst = figs / f"{src.parent.parent.name}_{src.name}" if src.parent.name in ("eval", "run") else \
                figs / src.name
            shutil.copyfile(src, dst)
            kept.append((title, dst))
    return kept


# ------------------------------------------------------------------ the page
DISCUSSION = (
    "These are results on windcam's simulator, not on real footage: the simulated station, trees, camera and "
    "encoder are models, and a network can learn their regularities. The floor row says how far the station "
    "label is from the wind the trees felt; our errors above it are the models', not the labels'. The seed's "
    "numbers come from real video (one tree on a tripod; an NRC vehicle with 3–12 trees) and are printed for "
    "orientation, not as a like-for-like comparison. A model that beats the flow baseline here has learned "
    "something beyond the amount of motion; whether it transfers to real trees is judged on real footage "
    "(docs/results.md).")


def _verdict(d: dict[str, float] | None) -> str:
    """How a paired difference (model − baseline) reads: better, worse or indistinguishable."""
    if not d or d.get("value") is None or not math.isfinite(d.get("ci95_high", math.nan)):
        return "not measurable"
    if d["ci95_high"] < 0:
        return "better than"
    return "worse than" if d["ci95_low"] > 0 else "indistinguishable from"


def findings(out: Path, p2: dict[str, Any], gains: dict[str, dict[str, float]]) -> list[str]:
    """The run's main comparisons in words: against the seed, the floor and the flow baseline."""
    reg = _eval(out, "train-regressor")
    floor = (reg.get("floor") or {}).get("mae_kmh", math.nan)
    clf = _eval(out, "train-classifier")["metrics"]
    acc, chance = clf["accuracy"]["value"], clf["random_baseline_accuracy"]["value"]
    lines = [f"Phase 1: the classifier's accuracy is {acc:.1%}, {acc / chance:.1f}× the frequency-proportional "
             f"random guess ({chance:.1%}); the seed reports 68.1 %, 5.4× its 12.5 % chance."]
    for stage, name in (("train-regressor", "phase1-cnn regressor"), ("train-motion", "motion-cnn")):
        m = _eval(out, stage)["metrics"]["mae_kmh"]["value"]
        gain = gains[stage]
        lines.append(f"Phase 1: the {name} has MAE {m:.2f} km/h (seed's CNN: 9.54), {m / floor:.1f}× the label "
                     f"floor ({floor:.2f}); it is {_verdict(gain)} the flow baseline (paired difference "
                     f"{iv(gain)} km/h).")
    for camp, r in p2.items():
        rows = _by_row(r)
        main = rows[MAIN_ROW]
        if not main.get("n"):
            continue
        m = main["mae_kmh"]["value"]
        lines.append(f"Phase 2, {camp}: fused MAE {m:.2f} km/h against the station (seed: 1.56); it is "
                     f"{_verdict(r['gain_over_flow_baseline_kmh'])} the flow baseline (paired "
                     f"{iv(r['gain_over_flow_baseline_kmh'])} km/h); fused ÷ per tree {iv(r['fused_over_per_tree'])} "
                     f"(seed: 1.56 / 2.34 = 0.67).")
        shipped = r.get("shipped_over_flow_baseline")
        if shipped and shipped.get("mae_ratio") is not None:
            lines.append(f"Phase 2, {camp}: the shipped reader, on the same crowns, reads {shipped['mae_ratio']:.2f}× "
                         f"the flow baseline's MAE; it is {_verdict(shipped)} it (paired {iv(shipped)} km/h).")
    if len(p2) == 2 and all(_by_row(r)[MAIN_ROW].get("n") for r in p2.values()):
        fixed, moving = (_by_row(r)[MAIN_ROW]["mae_kmh"]["value"] for r in p2.values())
        lines.append(f"Phase 2: the vehicle's fused MAE is {moving / fixed:.1f}× the fixed camera's on the same wind.")
    return lines


def _departures(cfg: Any) -> Table:
    d = cfg.phase1_data.clip
    t = Table("Departures from the seed in this run", ["setting", "seed", "this run", "effect measured"])
    t.rows += [
        ["flow-channel normalisation", "per-clip min-max", "fixed cap (keeps the amount of motion)",
         "yes: the 'seed's min-max flow' rows"],
        ["clip size", "224 px", f"{d.out_size} px", "no"],
        ["epoch", "one pass (26,800 clips)", f"{cfg.train.epoch_clips or 'one pass'} clips", "no"],
        ["epochs at most", "50 / 120", f"{cfg.train.max_epochs_phase1} / {cfg.train.max_epochs_motion}", "no"],
        ["detector", "YOLOv8-s from COCO, 100 epochs, 640 px",
         f"{cfg.detector.start} → {cfg.detector.epochs} epochs, {cfg.detector.imgsz} px", "no"],
        ["c_min", "chosen on validation", "chosen on validation from the sweep", "yes: c_min sweep"],
        ["fusion", "confidence-weighted mean", cfg.phase2.estimate.fusion, "yes: Table 5.4"],
    ]
    return t


def write_report(ctx: Any, folder: Path) -> dict[str, Any]:
    """Compute every table from the stages' outputs; write ``results.md``, ``report.html``,
    ``results.json`` and the figures into ``folder`` and the two pages into the run folder."""
    out, cfg = ctx.out, ctx.cfg
    n_boot = cfg.n_boot
    trees = pd.read_csv(out / "phase2" / "trees.csv")
    p2 = phase2_results(trees, fusion=cfg.phase2.estimate.fusion, c_min_sweep=cfg.phase2.c_min_sweep, n_boot=n_boot)
    write_json_atomic(folder / "results.json", {"phase2": p2})
    gains = {stage: _gain_over_flow(out, stage, n_boot) for stage in PHASE1_REGRESSORS}
    tables = [table_4_5(out), table_5_1(out), table_5_2(out, n_boot, gains), table_a_3(out), table_detector(out),
              table_5_3(p2), table_5_4(p2), table_5_5(p2), table_sweep(p2), table_floor(out), _departures(cfg)]
    figures = _figures(out, folder) + [(p.stem.replace("_", " "), p) for p in
                                       _plot_phase2(trees, p2, cfg.phase2.estimate.fusion, folder)]
    from windcam.bench.stages import STAGES

    records = [out / ".stages" / f"{s.name}.json" for s in STAGES if s.name != "report"]
    timing = Table("Stages (wall seconds of the run that made each one)", ["stage", "seconds"],
                   [[p.stem, num(_json(p)["seconds"], 0)] for p in records if p.is_file()])
    found = findings(out, p2, gains)
    head = (f"windcam bench, size {ctx.size}: every table of Chapter 5 on the simulator, the seed's numbers beside "
            f"ours. Intervals: 95 % percentile bootstrap ({n_boot} resamples) over recording days, or over blocks "
            "of consecutive clips or segments where a split has fewer than 8 days.")
    md = "\n".join([f"# windcam bench ({ctx.size})", "", head, "", *[t.markdown() for t in tables],
                    "## Findings", "", *[f"- {f}" for f in found], "", "## Discussion", "", DISCUSSION, "",
                    timing.markdown(), "## Figures", ""]
                   + [f"![{title}](report/{p.relative_to(folder)})" for title, p in figures]) + "\n"
    page = (f"<!doctype html><html><head><meta charset='utf-8'><title>windcam bench ({ctx.size})</title>"
            f"<style>{CSS}</style></head><body><h1>windcam bench ({html.escape(ctx.size)})</h1>"
            f"<p>{html.escape(head)}</p>" + "".join(t.html() for t in tables)
            + "<h2>Findings</h2><ul>" + "".join(f"<li>{html.escape(f)}</li>" for f in found) + "</ul>"
            + f"<h2>Discussion</h2><p>{html.escape(DISCUSSION)}</p>" + timing.html() + "<h2>Figures</h2>"
            + "".join(f"<h3>{html.escape(title)}</h3>{embed_png(p)}" for title, p in figures)
            + "</body></html>\n")
    write_text_atomic(folder / "results.md", md)
    write_text_atomic(folder / "report.html", page)
    write_text_atomic(out / "results.md", md)
    write_text_atomic(out / "report.html", page)
    for stage in ("sim-phase1", "sim-phase2-fixed"):
        shutil.copyfile(out / stage / "sim" / "floor.json", folder / f"floor_{stage.removeprefix('sim-')}.json")
    return {"tables": len(tables), "figures": len(figures), "findings": found}
