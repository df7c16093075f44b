"""The estimate's plots and its self-contained HTML report (``report.html``)."""

from __future__ import annotations

import html
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from windcam.evaluate.report import CSS, embed_png, interval_table
from windcam.io import pyplot, save_figure_atomic
from windcam.text import plural

__all__ = ["draw_crown_map", "interval_label", "plot_series", "render_estimate_report"]


def draw_crown_map(frame_bgr: np.ndarray, crowns: list[dict], path: Path, *, c_min: float = 0.0,
                   width_px: tuple[int, int] = (480, 960)) -> Path:
    """The crowns read drawn on a frame (green; grey below ``c_min``), saved as a PNG.

    Parameters
    ----------
    frame_bgr : ndarray, shape (H, W, 3), uint8
        The frame.
    crowns : list of dict
        ``crowns.json`` entries: ``crown_id``, ``xyxy`` (px), ``confidence``.
    path : Path
        The PNG to write (atomically).
    c_min : float, optional
        Crowns below it are drawn grey. Default 0.
    width_px : tuple of 2 int, optional
        The picture's width is scaled into (min, max), px. Default (480, 960).

    Returns
    -------
    Path
        ``path``.
    """
    from windcam.io import write_bytes_atomic

    return write_bytes_atomic(path, draw_crown_image(frame_bgr, crowns, c_min=c_min, width_px=width_px))


def draw_crown_image(frame_bgr: np.ndarray, crowns: list[dict], *, c_min: float = 0.0,
                     width_px: tuple[int, int] = (480, 960)) -> bytes:
    """:func:`draw_crown_map`'s picture as PNG bytes (the live page of ``windcam watch``).

    Parameters
    ----------
    frame_bgr : ndarray, shape (H, W, 3), uint8
        The frame.
    crowns : list of dict
        ``crowns.json`` entries: ``crown_id``, ``xyxy`` (px), ``confidence``.
    c_min : float, optional
        Crowns below it are drawn grey. Default 0.
    width_px : tuple of 2 int, optional
        The picture's width is scaled into (min, max), px. Default (480, 960).

    Returns
    -------
    bytes
        The PNG.
    """
    import cv2

    w = frame_bgr.shape[1]
    scale = float(np.clip(w, *width_px)) / w
    img = cv2.resize(frame_bgr, None, fx=scale, fy=scale,
                     interpolation=cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR)
    thick = max(1, round(img.shape[1] / 400))
    for c in crowns:
        x1, y1, x2, y2 = (int(round(v * scale)) for v in c["xyxy"])
        colour = (0, 200, 0) if c["confidence"] >= c_min else (160, 160, 160)
        cv2.rectangle(img, (x1, y1), (max(x1, x2 - 1), max(y1, y2 - 1)), colour, thick)
        label = f"{c['crown_id']}: {c['confidence']:.2f}"
        size = max(0.35, img.shape[1] / 1400)
        (tw, th), _ = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, size, 1)
        ty = max(th + 2, y1 + th + 2)
        cv2.rectangle(img, (x1, ty - th - 2), (x1 + tw + 2, ty + 2), (0, 0, 0), -1)
        cv2.putText(img, label, (x1 + 1, ty), cv2.FONT_HERSHEY_SIMPLEX, size, colour, 1, cv2.LINE_AA)
    ok, png = cv2.imencode(".png", img)
    if not ok:
        raise ValueError("could not encode the crown map as PNG")
    return png.tobytes()


def interval_label(meta: dict[str, Any]) -> str:
    """What a segment's interval is, in a few words: the reader's calibrated interval, or
    the trees' spread (``meta["interval"]``: the reader's calibration, None without one).

    Parameters
    ----------
    meta : dict
        ``segments.json``'s ``meta``.

    Returns
    -------
    str
    """
    cal = meta.get("interval")
    if cal and meta.get("interval_calibrated"):
        return f"{cal['level']:.0%} interval (expected error, calibrated)"
    return "spread of the trees (not calibrated)"


def _interval_line(meta: dict[str, Any]) -> str:
    cal = meta.get("interval")
    if cal and meta.get("interval_calibrated"):
        cover = f", where it contained the station in {cal['coverage']:.0%}" if cal.get("coverage") is not None else ""
        return (f"<p><b>Intervals:</b> each segment's {cal['level']:.0%} interval is its fused reading ± "
                f"{cal['q']:.2f} × its expected error, calibrated (split-conformal) on "
                f"{cal.get('segments', '?')} segments of simulated days nobody trained on{cover}; on footage "
                "unlike those days it is a guide, not a guarantee.</p>")
    return ("<p><b>Intervals:</b> the spread of the trees (their weighted mean ± t · s / √n; none with one tree): "
            "how much the trees disagree, not the error they share. It is not a calibrated interval (the shipped "
            "default reader's is).</p>")


def plot_series(segments: pd.DataFrame, trees: pd.DataFrame, path: Path, *, title: str,
                interval: str = "spread of the trees (not calibrated)") -> Path:
    """The fused series with its interval, each tree's estimate, and the station if present.

    Parameters
    ----------
    segments : DataFrame
        ``segments.csv``'s rows (``segment``, ``t_start_s``, ``clip_s``, ``wind_kmh``, ``lo_kmh``,
        ``hi_kmh``, and ``station_wind_kmh`` with a station).
    trees : DataFrame
        ``trees.csv``'s rows (``segment``, ``wind_kmh``, ``used``).
    path : Path
        The PNG to write.
    title : str
        The plot's title.
    interval : str, optional
        What the shaded interval is (:func:`interval_label`).

    Returns
    -------
    Path
        ``path``.
    """
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10, 3.8), constrained_layout=True)
    t = segments["t_start_s"].to_numpy() + segments["clip_s"].to_numpy() / 2
    ok = np.isfinite(segments["wind_kmh"].to_numpy())
    ax.fill_between(t, segments["lo_kmh"], segments["hi_kmh"], color="tab:green", alpha=0.2, lw=0,
                    label=interval)
    ax.plot(t[ok], segments["wind_kmh"].to_numpy()[ok], "o-", color="tab:green", ms=7 if ok.sum() < 30 else 3,
            lw=1.2, label="fused", zorder=4)
    if len(trees):
        mid = dict(zip(segments["segment"], t, strict=True))
        tt = trees["segment"].map(mid).to_numpy()
        used = trees["used"].to_numpy(bool)
        ax.plot(tt[used], trees["wind_kmh"].to_numpy()[used], ".", color="0.45", ms=3, label="per tree")
        if (~used).any():
            ax.plot(tt[~used], trees["wind_kmh"].to_numpy()[~used], "x", color="0.7", ms=3,
                    label="per tree, below c_min")
    if "station_wind_kmh" in segments:
        ax.plot(t, segments["station_wind_kmh"], "s-" if len(t) < 30 else "-", color="k", lw=1.5, ms=5,
                label="station", zorder=3)
    ax.set(xlabel="time from video start, s", ylabel="wind, km/h", title=title)
    clip_s = float(segments["clip_s"].max()) if len(segments) else 1.0
    if len(t):
        ax.set_xlim(float(t.min()) - clip_s / 2, float(t.max()) + clip_s / 2)
    values = [segments[c].to_numpy(float) for c in ("wind_kmh", "hi_kmh", "station_wind_kmh") if c in segments]
    if len(trees):
        values.append(trees["wind_kmh"].to_numpy(float))
    finite = np.concatenate(values) if values else np.zeros(0)
    finite = finite[np.isfinite(finite)]
    top = max(10.0, 1.15 * float(finite.max(initial=0.0)))
    ax.set_ylim(-0.03 * top, top)  # a flat or single series keeps its axes; a calm 0 stands clear of the axis
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=3)
    return save_figure_atomic(fig, path)


def _calibration_line(meta: dict[str, Any]) -> str:
    cal = meta.get("calibration")
    if not cal:
        return "<p>No site calibration: the model's own readings.</p>"
    return (f"<p><b>Site calibration applied</b> (<code>{html.escape(str(cal.get('path')))}</code>): each tree's "
            f"reading was mapped to the station by a monotone fit "
            f"({'a scale' if cal.get('kind') == 'scale' else 'isotonic'}) on {cal.get('fit_days')} earlier days "
            f"({html.escape(str(cal.get('first_day')))} to {html.escape(str(cal.get('last_day')))}) before "
            "fusion.</p>")


def render_estimate_report(meta: dict[str, Any], segments: pd.DataFrame, figures: list[Path],
                           metrics: dict[str, Any] | None) -> str:
    """``report.html``: what ran, a summary table, the metrics against the station, the figures.

    Parameters
    ----------
    meta : dict
        The run's description (``estimate.json``'s ``meta``).
    segments : DataFrame
        ``segments.csv``'s rows.
    figures : list of Path
        PNGs to embed, in order.
    metrics : dict or None
        Scores against the station (:func:`~windcam.evaluate.station.score_against_station`), if any.

    Returns
    -------
    str
        A self-contained HTML page.
    """
    n = len(segments)
    read = segments["n_trees"] > 0
    have = int(read.sum())
    reasons = segments.loc[~read, "reason"].value_counts()
    head = (f"<h1>windcam estimate</h1><p><code>{html.escape(meta['video'])}</code>: {plural(n, 'segment')} of "
            f"{meta['clip_s']} s ({meta['n_frames']} sampled frames each), {have} with an estimate. Model "
            f"<code>{html.escape(meta['model'])}</code>, detector <code>{html.escape(meta['detector'])}</code>, "
            f"fusion <b>{html.escape(meta['fusion'])}</b>, c_min {meta['c_min']}, tracks kept when seen in "
            f"{meta['keep_share']:.0%} of a segment.</p>" + _crowns_line(meta) + _calibration_line(meta)
            + _interval_line(meta))
    w = segments["wind_kmh"].to_numpy()
    fin = w[np.isfinite(w)]
    summary = ("<table><tr><th>segments</th><th>with an estimate</th><th>mean wind, km/h</th>"
               "<th>min – max</th><th>trees per segment</th></tr>"
               f"<tr><td>{n}</td><td>{have}</td><td>{fin.mean() if fin.size else math.nan:.1f}</td>"
               f"<td>{fin.min() if fin.size else math.nan:.1f} – {fin.max() if fin.size else math.nan:.1f}</td>"
               f"<td>{segments.loc[read, 'n_trees'].mean() if have else math.nan:.1f}</td></tr></table>"
               '<p class="note">Trees per segment: over the segments with an estimate.</p>')
    if len(reasons):
        summary += "<p>Without an estimate: " + ", ".join(
            f"{html.escape(str(r))} ({c})" for r, c in reasons.items()) + ".</p>"
    body = summary
    if not meta.get("start_utc"):
        body += ('<p class="warn"><b>No times:</b> the video\'s UTC start is unknown (not in its file name, no '
                 "<code>--start-utc</code>, no sidecar), so <code>segments.csv</code> has no UTC times; each "
                 "segment is placed by its seconds from the first frame (<code>t_start_s</code>).</p>")
    clipped = int(meta.get("clipped_trees") or 0)
    if clipped:
        body += (f'<p class="warn"><b>Read as calm:</b> {plural(clipped, "fused tree reading")} came out below '
                 f"0 km/h and {'was' if clipped == 1 else 'were'} read as 0 (calmer than the model's calmest "
                 "training clips; <code>trees.csv</code>: <code>clipped</code>).</p>")
    if meta.get("moving_share", 0) > 0 and meta.get("shipped_model") and not meta.get("moving_model"):
        body += (f'<p class="warn"><b>Moving camera:</b> {meta["moving_share"]:.0%} of the trees read here were '
                 "seen from a moving camera (their windows follow the box). The shipped motion model was "
                 "trained on tripod footage and reads such trees far too high (on simulated drives about 5× "
                 "the fixed camera's error, docs/results.md); treat these estimates as unvalidated.</p>")
    if meta.get("segments_above_lower_bound"):
        body += (f'<p class="warn"><b>Strong wind:</b> {meta["segments_above_lower_bound"]} segment(s) read above '
                 f'{meta["lower_bound_kmh"]:.0f} km/h. ' + _bound_why(meta) + " These readings are a lower bound: "
                 "the wind was at least this strong, perhaps far stronger.</p>")
    if metrics is not None:
        body += (f"<h2>Against the station</h2><p>{plural(metrics['segments'], 'segment')} with a station label; "
                 f"intervals: bootstrap over {html.escape(metrics['resampling'])}.</p>"
                 + _station_table(metrics["regression"], segments["station_wind_kmh"].to_numpy()))
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>windcam estimate</title>"
            f"<style>{CSS}</style></head><body>{head}{body}"
            + "".join(embed_png(f) for f in figures) + "</body></html>\n")


def _bound_why(meta: dict[str, Any]) -> str:
    """Why the readings above the lower bound are one: what the model was trained on."""
    if meta.get("trained_to_kmh") is not None:
        return (f"The motion model was trained on winds up to {meta['trained_to_kmh']:.0f} km/h and cannot read "
                "beyond what it saw.")
    return ("The shipped motion model was trained on winds up to about 60 km/h and reads a storm at about 45 km/h "
            "whatever its strength (on simulated storms of 45–100 km/h: 30–55).")


def _crowns_line(meta: dict[str, Any]) -> str:
    route = meta.get("crowns_route")
    if route == "given":
        return f"<p>Crowns: {meta['crowns']} given by the user, read in every segment.</p>"
    if route == "map":
        return (f"<p>Crowns: a crown map gathered over the video (windows of {meta['crown_window_s']:g} s; a crown "
                f"is kept where it is found in {meta['crown_min_share']:.0%} of a window's surveyed frames); "
                f"{meta['crowns']} in the map drawn below (<code>crowns.json</code>).</p>")
    if route == "sort":
        return "<p>Crowns: SORT tracks within each segment (moving camera, or crown mode <code>sort</code>).</p>"
    return ""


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
