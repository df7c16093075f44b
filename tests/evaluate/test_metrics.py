"""Metrics equal scikit-learn / SciPy; block-bootstrap intervals behave."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import pearsonr
from sklearn.metrics import (
    accuracy_score,
    confusion_matrix,
    f1_score,
    mean_absolute_error,
    mean_absolute_percentage_error,
    precision_recall_fscore_support,
    r2_score,
    root_mean_squared_error,
)

from windcam.clips import BINS_KMH, class_ids
from windcam.evaluate.metrics import block_groups, classification_report, regression_report


@pytest.fixture
def reg():
    rng = np.random.default_rng(3)
    y = rng.uniform(0, 45, 400)
    y[:5] = 0.0
    p = y + rng.normal(0, 4, 400)
    days = np.repeat(np.arange(10), 40)
    return y, p, days


def test_regression_metrics_equal_sklearn_and_scipy(reg):
    y, p, days = reg
    groups, how = block_groups(days)
    assert how.startswith("day")
    r = regression_report(y, p, groups, train_mean_kmh=21.0, bins_kmh=BINS_KMH, n_boot=200)
    assert r["mae_kmh"]["value"] == pytest.approx(mean_absolute_error(y, p), rel=1e-12)
    assert r["rmse_kmh"]["value"] == pytest.approx(root_mean_squared_error(y, p), rel=1e-12)
    assert r["r2"]["value"] == pytest.approx(r2_score(y, p), rel=1e-9)
    assert r["pearson_r"]["value"] == pytest.approx(pearsonr(y, p)[0], rel=1e-9)
    nz = y > 0
    assert r["mape_pct"]["value"] == pytest.approx(100 * mean_absolute_percentage_error(y[nz], p[nz]), rel=1e-9)
    assert r["bin_accuracy"]["value"] == pytest.approx(accuracy_score(class_ids(y), class_ids(p)))
    assert r["baseline_mae_kmh"]["value"] == pytest.approx(mean_absolute_error(y, np.full_like(y, 21.0)))
    hi = y >= 35
    assert r["mae_over_35_kmh"]["value"] == pytest.approx(mean_absolute_error(y[hi], p[hi]))
    mid = (y >= 10) & (y < 20)
    assert r["mae_10_20_kmh"]["value"] == pytest.approx(mean_absolute_error(y[mid], p[mid]))


def test_classification_metrics_equal_sklearn(reg):
    rng = np.random.default_rng(4)
    yt = rng.integers(0, 8, 400)
    yp = np.where(rng.random(400) < 0.6, yt, rng.integers(0, 8, 400))
    yp[yp == 7] = 6  # a class never predicted: zero_division handling
    freq = np.bincount(rng.integers(0, 8, 1000), minlength=8) / 1000
    groups, _ = block_groups(reg[2])
    c = classification_report(yt, yp, groups, n_classes=8, train_freq=freq, n_boot=200)
    assert c["accuracy"]["value"] == pytest.approx(accuracy_score(yt, yp))
    assert c["macro_f1"]["value"] == pytest.approx(f1_score(yt, yp, average="macro", labels=range(8),
                                                            zero_division=0))
    p, rec, f, s = precision_recall_fscore_support(yt, yp, labels=range(8), zero_division=0)
    assert [x["recall"] for x in c["per_class"]] == pytest.approx(list(rec))
    assert [x["support"] for x in c["per_class"]] == list(s)
    assert c["confusion_counts"] == confusion_matrix(yt, yp, labels=range(8)).tolist()
    # frequency-proportional guessing: P(hit) = sum_k p_train(k) q_test(k)
    q = np.bincount(yt, minlength=8) / yt.size
    assert c["random_baseline_accuracy"]["value"] == pytest.approx(float(freq @ q))


def test_intervals_contain_the_estimate_and_shrink_with_more_days():
    rng = np.random.default_rng(5)
    widths = []
    for n_days in (10, 80):
        day_bias = rng.normal(0, 3, n_days)  # errors correlated within a day
        y = rng.uniform(0, 40, n_days * 50)
        days = np.repeat(np.arange(n_days), 50)
        p = y + day_bias[days] + rng.normal(0, 2, y.size)
        groups, _ = block_groups(days)
        r = regression_report(y, p, groups, train_mean_kmh=20.0, bins_kmh=BINS_KMH, n_boot=1000, seed=1)
        for key in ("mae_kmh", "rmse_kmh", "r2", "pearson_r", "baseline_mae_kmh"):
            iv = r[key]
            assert iv["ci95_low"] <= iv["value"] <= iv["ci95_high"], key
        widths.append(r["mae_kmh"]["ci95_high"] - r["mae_kmh"]["ci95_low"])
    assert widths[1] < 0.6 * widths[0]  # ~ 1/sqrt(8) expected


def test_few_days_fall_back_to_blocks_of_consecutive_clips():
    groups, how = block_groups(np.repeat(["2024-01-01", "2024-01-02"], 100))
    assert how == "blocks of 10 consecutive clips (20 blocks)" and groups.max() == 19
    assert np.all(np.diff(groups) >= 0)


def test_paired_difference_beats_a_baseline_it_should():
    rng = np.random.default_rng(6)
    y = rng.uniform(0, 40, 600)
    p = y + rng.normal(0, 2, 600)
    groups, _ = block_groups(np.repeat(np.arange(12), 50))
    r = regression_report(y, p, groups, train_mean_kmh=float(y.mean()), bins_kmh=BINS_KMH, n_boot=500)
    assert r["mae_minus_baseline_kmh"]["ci95_high"] < 0
    assert r["mae_over_baseline"]["value"] < 0.3


def test_per_class_intervals_hold_sklearns_values():
    rng = np.random.default_rng(8)
    yt = rng.integers(0, 8, 800)
    yp = np.where(rng.random(800) < 0.7, yt, rng.integers(0, 8, 800))
    groups, _ = block_groups(np.repeat(np.arange(16), 50))
    c = classification_report(yt, yp, groups, n_classes=8, train_freq=np.full(8, 1 / 8), n_boot=300)
    p, r, f, _ = precision_recall_fscore_support(yt, yp, labels=range(8), zero_division=0)
    for row, pk, rk, fk in zip(c["per_class"], p, r, f, strict=True):
        for name, value in (("precision", pk), ("recall", rk), ("f1", fk)):
            lo, hi = row[f"{name}_ci95"]
            assert lo <= value <= hi and hi - lo < 0.3, (row["class_id"], name)


def test_paired_difference_of_two_models_on_the_same_items():
    from windcam.evaluate.metrics import paired_difference

    rng = np.random.default_rng(9)
    days = np.repeat(np.arange(20), 30)
    shared = rng.normal(0, 3, 20)[days]  # day effects shared by both: cancel in the paired difference
    a = np.abs(shared + rng.normal(0, 1, days.size))
    b = np.abs(shared + rng.normal(0, 1, days.size)) + 1.0
    d = paired_difference(a, b, days, n_boot=500)
    assert d["value"] == pytest.approx(a.mean() - b.mean())
    assert d["ci95_low"] <= d["value"] <= d["ci95_high"] < 0
