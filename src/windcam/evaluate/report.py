"""The self-contained HTML report of an evaluation (tables, embedded PNGs)."""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path
from typing import Any

__all__ = ["CSS", "embed_png", "interval_table", "render_report"]

CSS = """body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}
th{background:#f0f0f0}td:first-child,th:first-child{text-align:left}img{max-width:100%}
.note{color:#555;font-size:0.9em}.warn{background:#fff3cd;border:1px solid #e0c36a;padding:6px 10px}"""


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return "–" if math.isnan(v) else f"{v:.4g}"
    return html.escape(str(v))


def interval_table(metrics: dict[str, Any]) -> str:
    rows = []
    for name, v in metrics.items():
        if isinstance(v, dict) and "value" in v:
            rows.append(f"<tr><td>{html.escape(name)}</td><td>{_fmt(v['value'])}</td>"
                        f"<td>{_fmt(v['ci95_low'])} – {_fmt(v['ci95_high'])}</td></tr>")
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
