"""The self-contained HTML report of an evaluation (tables, embedded PNGs)."""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path
from typing import Any

__all__ = ["CSS", "METRIC_LABELS", "embed_png", "interval_table", "metric_label", "render_report"]

CSS = """body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}
th{background:#f0f0f0}td:first-child,th:first-child{text-align:left}img{max-width:100%}
.note{color:#555;font-size:0.9em}.warn{background:#fff3cd;border:1px solid #e0c36a;padding:6px 10px}"""


def _fmt(v: Any) -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        return "–" if math.isnan(v) else f"{v:.4g}"
    return html.escape(str(v))


#: What a person reads for each metric key of :mod:`windcam.evaluate.metrics` (a key not
#: named here is shown with its underscores as spaces).
METRIC_LABELS = {
    "mae_kmh": "mean absolute error, km/h", "rmse_kmh": "root mean square error, km/h", "r2": "R²",
    "mape_pct": "mean absolute percentage error, %", "pearson_r": "Pearson r",
    "bin_accuracy": "share in the right 5 km/h class", "baseline_mae_kmh": "baseline's mean absolute error, km/h",
    "baseline_rmse_kmh": "baseline's root mean square error, km/h",
    "mae_minus_baseline_kmh": "mean absolute error − the baseline's, km/h",
    "mae_over_baseline": "mean absolute error ÷ the baseline's", "mae_0_10_kmh": "mean absolute error at 0–10 km/h",
    "mae_10_20_kmh": "mean absolute error at 10–20 km/h", "mae_20_35_kmh": "mean absolute error at 20–35 km/h",
    "mae_over_35_kmh": "mean absolute error above 35 km/h", "accuracy": "accuracy", "macro_f1": "macro F1",
    "random_baseline_accuracy": "random classifier's accuracy",
    "accuracy_minus_baseline": "accuracy − the random classifier's",
}


def metric_label(name: str) -> str:
    """A metric key as a person reads it (:data:`METRIC_LABELS`)."""
    return METRIC_LABELS.get(name, name.replace("_", " "))


def interval_table(metrics: dict[str, Any]) -> str:
    """Each metric with a value, its interval where there is one: ``–`` once where it has no
    value or no interval (too few days or segments to resample)."""
    rows = []
    for name, v in metrics.items():
        if isinstance(v, dict) and "value" in v:
            lo, hi = v.get("ci95_low"), v.get("ci95_high")
            known = all(isinstance(x, (int, float)) and math.isfinite(x) for x in (lo, hi))
            interval = f"{_fmt(lo)} – {_fmt(hi)}" if known and lo != hi else "–"
            rows.append(f"<tr><td>{html.escape(metric_label(name))}</td><td>{_fmt(v['value'])}</td>"
                        f"<td>{interval}</td></tr>")
    return "<table><tr><th>metric</th><th>value</th><th>95 % interval</th></tr>" + "".join(rows) + "</table>"


def _per_class(metrics: dict[str, Any], names: list[str]) -> str:
    rows = "".join(f"<tr><td>{html.escape(names[r['class_id']])}</td><td>{r['precision']:.3f}</td>"
                   f"<td>{r['recall']:.3f}</td><td>{r['f1']:.3f}</td><td>{r['support']}</td></tr>"
                   for r in metrics["per_class"])
    return ("<table><tr><th>class, km/h</th><th>precision</th><th>recall</th><th>F1</th><th>support</th></tr>"
            + rows + "</table>")


def embed_png(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    return f'<p><img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}"></p>'


def render_report(result: dict[str, Any], figures: list[Path], names: list[str]) -> str:
    """HTML text of one evaluation (``metrics.json`` contents and its figures)."""
    m = result["metrics"]
    head = (f"<h1>windcam evaluation</h1><p>checkpoint <code>{html.escape(result['checkpoint'])}</code> "
            f"({html.escape(result['model'])}, {html.escape(result['task'])}) on "
            f"<code>{html.escape(result['dataset'])}</code>, split <b>{html.escape(result['split'])}</b>: "
            f"{m['n']} clips; intervals: bootstrap over {html.escape(result['resampling'])}, "
            f"{result['n_boot']} resamples.</p>")
    body = interval_table(m)
    if result["task"] == "classification":
        body += "<h2>Per class</h2>" + _per_class(m, names)
    source = result.get("baselines_from", "train")
    whose = ("the training split's" if source == "train" else
             f"the {html.escape(source)} split's own (the dataset has no training split: an optimistic reference)")
    note = (f'<p class="note">Baselines: classification — a guess drawn with {whose} class '
            f"frequencies (its accuracy computed from them); regression — always {whose} mean wind. "
            "'minus baseline' rows are paired: the same resampled days for model and baseline.</p>")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>windcam evaluation</title>"
            f"<style>{CSS}</style></head><body>{head}{body}{note}"
            + "".join(embed_png(f) for f in figures) + "</body></html>\n")
