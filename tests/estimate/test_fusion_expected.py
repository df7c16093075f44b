"""The fusion by expected error and its conformal interval (windcam.estimate.fusion, issue #43):
a reading expected to be poor counts for little, the calibrated interval contains the truth
in its share of segments, and a reader that does not model its error cannot be asked to."""

from __future__ import annotations

import numpy as np
import pytest

from windcam.errors import ConfigError
from windcam.estimate.config import EstimateConfig
from windcam.estimate.fusion import conformal_q, fuse, segment_error_kmh
from windcam.estimate.run import check_fusion


def test_a_tree_expected_to_be_poor_counts_for_little():
    # a 30 px hedge reading 60 beside a large tree reading 20: the confidences are alike,
    # the expected errors are not
    f = fuse(np.array([20.0, 60.0]), np.array([0.6, 0.6]), method="expected", error_kmh=np.array([2.0, 20.0]))
    assert f.wind_kmh == pytest.approx((20 / 4 + 60 / 400) / (1 / 4 + 1 / 400))
    assert fuse(np.array([20.0, 60.0]), np.array([0.6, 0.6]), method="weighted").wind_kmh == pytest.approx(40.0)


def test_the_expected_fusion_needs_positive_errors():
    with pytest.raises(ValueError, match="expected error"):
        fuse(np.array([1.0, 2.0]), np.array([1.0, 1.0]), method="expected")
    with pytest.raises(ValueError, match="expected error"):
        fuse(np.array([1.0, 2.0]), np.array([1.0, 1.0]), method="expected", error_kmh=np.array([1.0, 0.0]))


def test_the_segment_error_does_not_shrink_with_alike_trees():
    assert segment_error_kmh(np.full(6, 3.0)) == pytest.approx(3.0)
    assert 2.0 < segment_error_kmh(np.array([2.0, 8.0])) < 3.0  # the better tree counts most


def test_a_conformal_interval_contains_the_truth_in_its_share_of_fresh_segments():
    rng = np.random.default_rng(7)

    def segments(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        sigma = rng.uniform(1, 8, (n, 4))  # four trees a segment, each with its own expected error
        shared = rng.normal(0, 1, (n, 1)) * sigma.mean(axis=1, keepdims=True)  # the error they share
        truth = rng.uniform(5, 60, n)
        return truth, truth[:, None] + shared + rng.normal(0, 1, (n, 4)) * sigma, sigma

    truth, readings, sigma = segments(600)
    fused = [fuse(r, np.ones(4), method="expected", error_kmh=s) for r, s in zip(readings, sigma, strict=True)]
    scores = [abs(f.wind_kmh - t) / segment_error_kmh(s) for f, t, s in zip(fused, truth, sigma, strict=True)]
    q = conformal_q(np.array(scores), level=0.9)
    truth, readings, sigma = segments(2000)
    inside = [f.lo_kmh <= t <= f.hi_kmh for r, s, t in zip(readings, sigma, truth, strict=True)
              for f in [fuse(r, np.ones(4), method="expected", error_kmh=s, interval_q=q)]]
    assert 0.87 <= np.mean(inside) <= 0.93


def test_conformal_q_is_the_finite_sample_quantile_and_refuses_too_few_scores():
    scores = np.arange(1.0, 20.0)  # 19 scores: the 90 % quantile is the ⌈20 · 0.9⌉ = 18th
    assert conformal_q(scores, level=0.9) == 18.0
    with pytest.raises(ValueError, match="cannot calibrate"):
        conformal_q(np.arange(5.0), level=0.9)


def test_the_calibrated_interval_needs_every_tree_s_expected_error_and_serves_every_fusion_but_max():
    v, c, e = np.array([20.0, 60.0]), np.array([0.6, 0.6]), np.array([2.0, 20.0])
    half = 1.5 * segment_error_kmh(e)
    for method in ("weighted", "expected", "mean"):
        f = fuse(v, c, method=method, error_kmh=e, interval_q=1.5)
        assert f.hi_kmh - f.wind_kmh == pytest.approx(half), method
    spread = fuse(v, c, method="weighted")
    assert fuse(v, c, method="weighted", error_kmh=np.array([2.0, np.nan]), interval_q=1.5) == spread  # a CNN twin
    assert fuse(v, c, method="max", error_kmh=e, interval_q=1.5) == fuse(v, c, method="max")


def test_expected_fusion_is_refused_before_reading_for_a_cnn():
    from windcam.estimate.run import open_motion_model

    cnn = open_motion_model("default-cnn", threads=1)
    check_fusion(EstimateConfig(), cnn)  # the seed's weighting needs no expected errors
    with pytest.raises(ConfigError, match=r"\(fusion\) needs a reader that models its error"):
        check_fusion(EstimateConfig(fusion="expected"), cnn)
