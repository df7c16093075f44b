"""The estimate's plots and its self-contained HTML report (``report.html``)."""

from __future__ import annotations

import html
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from windcam._io import pyplot, save_figure_atomic
from windcam.evaluate.report import CSS, embed_png, interval_table

__all__ = ["plot_series", "render_estimate_report"]


def plot_series(segments: pd.DataFrame, trees: pd.DataFrame, path: Path, *, title: str) -> Path:
    """The fused series with its interval, each tree's estimate, and the station if present."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10, 3.8), constrained_layout=True)
    t = segments["t_start_s"].to_numpy() + segments["clip_s"].to_numpy() / 2
    ok = np.isfinite(segments["wind_kmh"].to_numpy())
    ax.fill_between(t, segments["lo_kmh"], segments["hi_kmh"], color="tab:green", alpha=0.2, lw=0,
                    label="95 % interval (tree spread)")
    ax.plot(t[ok], segments["wind_kmh"].to_numpy()[ok], "o-", color="tab:green", ms=3, lw=1.2, label="fused")
    if len(trees):
        mid = dict(zip(segments["segment"], t, strict=True))
        tt = trees["segment"].map(mid).to_numpy()
        used = trees["used"].to_numpy(bool)
        ax.plot(tt[used], trees["wind_kmh"].to_numpy()[used], ".", color="0.45", ms=3, label="per tree")
        if (~used).any():
            ax.plot(tt[~used], trees["wind_kmh"].to_numpy()[~used], "x", color="0.7", ms=3,
                    label="per tree, below c_min")
    if "station_wind_kmh" in segments:
        ax.plot(t, segments["station_wind_kmh"], "-", color="k", lw=1.5, label="station")
    ax.set(xlabel="time from video start, s", ylabel="wind, km/h", title=title)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=3)
    return save_figure_atomic(fig, path)


def render_estimate_report(meta: dict[str, Any], segments: pd.DataFrame, figures: list[Path],
                           metrics: dict[str, Any] | None) -> str:
    """HTML text: what ran, a summary table, the metrics against the station, the figures."""
    n = len(segments)
    have = int((segments["n_trees"] > 0).sum())
    reasons = segments.loc[segments["n_trees"] == 0, "reason"].value_counts()
    head = (f"<h1>windcam estimate</h1><p><code>{html.escape(meta['video'])}</code>: {n} segments of "
            f"{meta['clip_s']} s ({meta['n_frames']} sampled frames each), {have} with an estimate. Model "
            f"<code>{html.escape(meta['model'])}</code>, detector <code>{html.escape(meta['detector'])}</code>, "
            f"fusion <b>{html.escape(meta['fusion'])}</b>, c_min {meta['c_min']}, tracks kept when seen in "
            f"{meta['keep_share']:.0%} of a segment.</p>")
    w = segments["wind_kmh"].to_numpy()
    fin = w[np.isfinite(w)]
    summary = ("<table><tr><th>segments</th><th>with an estimate</th><th>mean wind, km/h</th>"
               "<th>min – max</th><th>trees per segment</th></tr>"
               f"<tr><td>{n}</td><td>{have}</td><td>{fin.mean() if fin.size else math.nan:.1f}</td>"
               f"<td>{fin.min() if fin.size else math.nan:.1f} – {fin.max() if fin.size else math.nan:.1f}</td>"
               f"<td>{segments['n_trees'].mean():.1f}</td></tr></table>")
    if len(reasons):
        summary += "<p>Without an estimate: " + ", ".join(
            f"{html.escape(str(r))} ({c})" for r, c in reasons.items()) + ".</p>"
    body = summary
    if meta.get("moving_share", 0) > 0 and meta.get("shipped_model") and not meta.get("moving_model"):
        body += (f'<p class="warn"><b>Moving camera:</b> {meta["moving_share"]:.0%} of the trees read here were '
                 "seen from a moving camera (their windows follow the box). The shipped motion model was "
                 "trained on tripod footage and reads such trees far too high (on simulated drives about 5× "
                 "the fixed camera's error, docs/results.md); treat these estimates as unvalidated.</p>")
    if metrics is not None:
        body += (f"<h2>Against the station</h2><p>{metrics['segments']} segments with a station label; "
                 f"intervals: bootstrap over {html.escape(metrics['resampling'])}.</p>"
                 + _station_table(metrics["regression"], segments["station_wind_kmh"].to_numpy()))
    note = ('<p class="note">The interval of a segment comes from the spread of its trees (weighted mean ± '
            "t·s/√n_eff); with one tree there is none. It is not yet calibrated against stations.</p>")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>windcam estimate</title>"
            f"<style>{CSS}</style></head><body>{head}{body}{note}"
            + "".join(embed_png(f) for f in figures) + "</body></html>\n")


#: Below this range of the station labels (km/h) over the scored segments, metrics that
#: compare variation — R², Pearson r, the station-mean baseline — say nothing.
FLAT_LABEL_RANGE_KMH = 2.0
_NEEDS_SPREAD = ("r2", "pearson_r", "baseline_mae_kmh", "baseline_rmse_kmh", "mae_minus_baseline_kmh",
                 "mae_over_baseline")


def _station_table(regression: dict[str, Any], labels_kmh: np.ndarray) -> str:
    """The metrics table; with a nearly constant station series (a short video inside one
    hour) the metrics of variation are left out, and the report says why."""
    lab = labels_kmh[np.isfinite(labels_kmh)]
    spread = float(lab.max() - lab.min()) if lab.size else 0.0
    if spread >= FLAT_LABEL_RANGE_KMH:
        return interval_table(regression)
    kept = {k: v for k, v in regression.items() if k not in _NEEDS_SPREAD}
    return (interval_table(kept) + f'<p class="note">The station barely changes over these segments (range '
            f"{spread:.2f} km/h): R², Pearson r and the comparison with the station's own mean are left out, as "
            "they measure how well the estimates follow changes the labels do not have.</p>")
