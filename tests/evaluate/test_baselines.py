"""The classical flow baseline: a monotone curve from mean flow to km/h, fitted on the
training clips, and run as a motion-model backend on the z-scored flow channel."""

import numpy as np
import pytest

from windcam.errors import DatasetError
from windcam.evaluate.baselines import FlowBaseline, FlowBaselineBackend, fit_flow_baseline
from windcam.train.data import Norm


def test_fit_is_monotone_and_recovers_a_monotone_law():
    rng = np.random.default_rng(3)
    flow = rng.uniform(0.02, 0.6, 400)
    wind = 60 * np.sqrt(flow) + rng.normal(0, 2, flow.size)  # a monotone law plus label noise
    base = fit_flow_baseline(flow, wind)
    assert np.all(np.diff(base.wind_knots_kmh) >= 0)
    grid = np.array([0.05, 0.2, 0.4, 0.55])
    assert np.allclose(base.predict(grid), 60 * np.sqrt(grid), atol=4.0)
    # flat outside the fitted range, never extrapolated
    assert base.predict(np.array([0.0]))[0] == pytest.approx(base.wind_knots_kmh[0])
    assert base.predict(np.array([5.0]))[0] == pytest.approx(base.wind_knots_kmh[-1])
    again = FlowBaseline.from_dict(base.to_dict())
    assert np.array_equal(again.predict(grid), base.predict(grid))


def test_backend_reads_the_flow_channel_of_the_model_input():
    base = FlowBaseline(np.array([0.0, 1.0]), np.array([0.0, 50.0]))  # km/h = 50 x mean flow
    norm = Norm(0.5, 0.2, flow_mean=0.1, flow_std=0.05)
    rng = np.random.default_rng(0)
    flow = rng.uniform(0, 1, (3, 8, 8))
    frames = rng.normal(size=(3, 20, 8, 8))  # the grey channels do not matter
    batch = np.concatenate([frames, ((flow - norm.flow_mean) / norm.flow_std)[:, None]], axis=1)
    backend = FlowBaselineBackend(base, norm=norm, header={"clip": {}})
    assert np.allclose(backend(batch.astype(np.float32)), 50 * flow.mean(axis=(1, 2)), atol=1e-3)
    assert backend.header["model"] == "flow-isotonic"


def test_backend_needs_a_flow_normalisation_and_fit_needs_clips():
    with pytest.raises(DatasetError, match="flow channel"):
        FlowBaselineBackend(FlowBaseline(np.zeros(2), np.zeros(2)), norm=Norm(0.5, 0.2), header={})
    with pytest.raises(DatasetError, match="at least 2"):
        fit_flow_baseline(np.array([0.1]), np.array([3.0]))
