"""report.html's words and plots for the cases a person stumbles on (issue #44): one
segment, metrics without intervals, calm readings shown as 0, unread segments."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from windcam.estimate.report import interval_label, plot_series, render_estimate_report

META = {"video": "v.mp4", "clip_s": 2.7, "n_frames": 20, "model": "m", "detector": "default", "fusion": "weighted",
        "c_min": 0.4, "keep_share": 0.75, "crowns_route": "given", "crowns": 1, "start_utc": "2024-06-01T12:00:00Z"}


def _segments(winds: list[float], n_trees: list[int]) -> pd.DataFrame:
    n = len(winds)
    return pd.DataFrame({"segment": range(n), "t_start_s": np.arange(n) * 2.7, "wind_kmh": winds,
                         "lo_kmh": [math.nan] * n, "hi_kmh": [math.nan] * n, "n_trees": n_trees,
                         "reason": ["" if k else "frozen view" for k in n_trees]})


def test_one_segment_keeps_its_axes_and_its_calm_point_in_view(tmp_path):
    import matplotlib.image

    seg = _segments([0.0], [1]).assign(clip_s=2.7, station_wind_kmh=[9.0])
    trees = pd.DataFrame({"segment": [0], "wind_kmh": [0.0], "used": [True]})
    captured = {}
    import matplotlib.figure

    save = matplotlib.figure.Figure.savefig

    def spy(fig, *args, **kwargs):
        ax = fig.axes[0]
        captured["x"], captured["y"] = ax.get_xlim(), ax.get_ylim()
        return save(fig, *args, **kwargs)

    matplotlib.figure.Figure.savefig = spy
    try:
        plot_series(seg, trees, tmp_path / "s.png", title="t")
    finally:
        matplotlib.figure.Figure.savefig = save
    (x0, x1), (y0, y1) = captured["x"], captured["y"]
    assert x1 - x0 >= 2.7 and x0 < 1.35 < x1  # the segment sits inside a real time axis
    assert y0 < 0 < 9.0 < y1 and y1 >= 10  # the 0 km/h point stands clear of the axis line; the station shows
    assert matplotlib.image.imread(tmp_path / "s.png").shape[0] > 100


def test_the_report_reads_as_sentences_and_counts_what_it_says():
    seg = _segments([0.0, math.nan, 12.0], [1, 0, 3])
    metrics = {"segments": 1, "resampling": "single clips (1 clip)",
               "regression": {"mae_kmh": {"value": 9.0, "ci95_low": 9.0, "ci95_high": 9.0},
                              "r2": {"value": None, "ci95_low": None, "ci95_high": None},
                              "mape_pct": {"value": 100.0, "ci95_low": 100.0, "ci95_high": 100.0}}}
    html = render_estimate_report({**META, "clipped_trees": 1}, seg.assign(station_wind_kmh=[9.0, 15.0, 20.0]), [],
                                  metrics)
    assert "3 segments of 2.7 s" in html and "1 segment with a station label" in html
    assert "mean absolute error, km/h" in html and "mae_kmh" not in html and "mape_pct" not in html
    assert "– – –" not in html and "<td>–</td><td>–</td>" in html  # R²: no value, no interval, said once each
    assert "<b>Read as calm:</b> 1 fused tree reading came out below 0 km/h and was read as 0" in html
    assert "<td>2.0</td></tr></table>" in html  # trees per segment over the 2 segments read, not 4/3
    assert "No times" not in html
    one = render_estimate_report({**META, "start_utc": None}, _segments([5.0], [1]), [], None)
    assert "1 segment of 2.7 s" in one and "<b>No times:</b>" in one


def test_the_interval_says_whether_it_is_calibrated_and_on_what():
    seg = _segments([5.0, 9.0], [3, 2])
    cal = {"level": 0.9, "q": 1.92, "segments": 128, "coverage": 0.914}
    html = render_estimate_report({**META, "interval": cal, "interval_calibrated": True}, seg, [], None)
    assert "90% interval is its fused reading ± 1.92 × its expected error" in html
    assert "128 segments" in html and "contained the station in 91%" in html
    spread = render_estimate_report({**META, "interval": None, "interval_calibrated": False}, seg, [], None)
    assert "the spread of the trees" in spread and "not a calibrated interval" in spread
    assert interval_label({"interval": cal, "interval_calibrated": True}) == "90% interval (expected error, calibrated)"
    assert interval_label({"interval": cal, "interval_calibrated": False}).startswith("spread of the trees")
