"""windcam.models.gbm: a fitted reader's trees, saved as safetensors and read back with
numpy, predict what scikit-learn predicts; a foreign or older file is refused."""

from __future__ import annotations

import numpy as np
import pytest

from windcam.clips.spec import ClipSpec
from windcam.errors import CheckpointError
from windcam.features.crown_motion import FEATURE_NAMES
from windcam.models.backend import open_backend
from windcam.models.checkpoint import load_checkpoint, save_checkpoint
from windcam.models.gbm import GbmBackend, fit_gbm_reader, gbm_arrays, predict_arrays, save_gbm_reader

F = len(FEATURE_NAMES)


def _data(seed: int, n: int = 600) -> tuple[np.ndarray, np.ndarray]:
    """Statistics and winds whose noise is 1 km/h where x[:, 5] < 0 and 6 km/h elsewhere."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, F))
    noise = np.where(x[:, 5] < 0, 1.0, 6.0)
    y = 20 + 8 * x[:, 0] - 5 * np.abs(x[:, 3]) + 3 * (x[:, 7] > 0.5) + rng.normal(0, 1, n) * noise
    return x, y


DAYS = np.arange(600) // 30


def test_the_saved_trees_predict_what_scikit_learn_predicts(tmp_path):
    from sklearn.ensemble import HistGradientBoostingRegressor

    x, y = _data(1)
    x[::17, 2] = np.nan  # missing values follow each split's learnt branch
    gbm = HistGradientBoostingRegressor(loss="absolute_error", max_iter=60, random_state=0).fit(x, y)
    test, _ = _data(2, 200)
    test[::5, 2] = np.nan
    np.testing.assert_allclose(predict_arrays(gbm_arrays(gbm), test), gbm.predict(test), rtol=1e-9, atol=1e-9)


def test_a_reader_round_trips_through_its_file_and_open_backend(tmp_path):
    x, y = _data(3)
    reader = fit_gbm_reader(x, y, groups=DAYS, clip=ClipSpec(out_size=112).model_dump(), label_max_kmh=100.0)
    path = save_gbm_reader(tmp_path / "r.safetensors", reader)
    backend = open_backend(path, backend="onnx")  # trees are read with numpy whatever the backend
    assert isinstance(backend, GbmBackend)
    assert backend.header["label_max_kmh"] == 100.0 and backend.header["clip"]["out_size"] == 112
    test, truth = _data(4, 300)
    err = np.abs(backend(test) - truth)
    assert err.mean() < 4.0  # it learnt the relation (the spread of y ~ 11)
    np.testing.assert_allclose(backend(test), reader.predict(test))
    # the expected error follows the noise: the noisy half is expected to be far worse
    expected = backend.expected_error_kmh(test, backend(test))
    quiet, noisy = expected[test[:, 5] < 0].mean(), expected[test[:, 5] >= 0].mean()
    assert noisy > 2.5 * quiet
    assert abs(noisy - err[test[:, 5] >= 0].mean()) < 0.35 * noisy  # and is about its size


def test_a_file_of_other_statistics_or_without_its_trees_is_refused(tmp_path):
    x, y = _data(5)
    reader = fit_gbm_reader(x, y, groups=DAYS, clip=ClipSpec().model_dump(), label_max_kmh=60.0)
    old = tmp_path / "old.safetensors"
    save_checkpoint(old, {**reader.header, "features": list(FEATURE_NAMES[:-1])},
                    {f"gbm.{k}": v for k, v in reader.arrays.items()})
    with pytest.raises(CheckpointError, match="other statistics"):
        GbmBackend(old)
    bare = tmp_path / "bare.safetensors"
    save_checkpoint(bare, reader.header, {"gbm.baseline": reader.arrays["baseline"]})
    with pytest.raises(CheckpointError, match="without its"):
        GbmBackend(bare)
    assert load_checkpoint(bare).header["model"] == "motion-gbm"


def test_fit_refuses_rows_of_another_width():
    with pytest.raises(ValueError, match="crown motion statistics"):
        fit_gbm_reader(np.zeros((10, 3)), np.zeros(10), groups=np.zeros(10), clip={}, label_max_kmh=1.0)
