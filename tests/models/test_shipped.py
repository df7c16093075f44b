"""The shipped motion models (package assets): present, small, what their names say, and
their ONNX and PyTorch forms agree."""

import numpy as np
import pytest

from windcam.errors import CheckpointError
from windcam.models.backend import open_backend
from windcam.models.shipped import MOTION_ASSETS, SHIPPED_MOTION, resolve_motion_model


@pytest.mark.parametrize(("name", "model", "channels"), [("default-cnn", "motion-cnn", 21),
                                                          ("default-grey", "motion-cnn-grey", 20),
                                                          ("default-moving", "motion-cnn", 21)])
def test_shipped_motion_models(name, model, channels):
    backend, onnx = resolve_motion_model(name)
    assert backend == "onnx" and onnx == MOTION_ASSETS / f"{SHIPPED_MOTION[name]}.onnx"
    _, ckpt = resolve_motion_model(name, "torch")
    assert ckpt.suffix == ".safetensors"
    assert onnx.stat().st_size + ckpt.stat().st_size <= 20e6
    a, b = open_backend(ckpt, backend="torch", threads=1), open_backend(onnx, backend="onnx", threads=1)
    assert onnx.stem == SHIPPED_MOTION[name] and a.header["model"] == b.header["model"] == model
    assert a.header["in_channels"] == channels and a.header["task"] == "regression"
    size = a.header["clip"]["out_size"]
    x = np.random.default_rng(0).normal(size=(3, channels, size, size)).astype(np.float32)
    np.testing.assert_allclose(np.asarray(a(x)).reshape(-1), np.asarray(b(x)).reshape(-1), atol=1e-3)


def test_the_default_reader_is_the_gradient_boosted_one_read_with_numpy():
    from windcam.estimate.run import open_motion_model
    from windcam.models.gbm import GbmBackend
    from windcam.models.shipped import lower_bound_kmh

    backend, path = resolve_motion_model("default")
    assert backend == "numpy" and path == MOTION_ASSETS / "motion-gbm.safetensors"
    assert path.stat().st_size <= 20e6
    main = open_motion_model("default", threads=1, backend="onnx")  # any backend: the trees are numpy's
    assert isinstance(main.net, GbmBackend) and main.net.header["task"] == "regression"
    cnn = open_motion_model("default-cnn", threads=1)
    assert main.spec.same_sampling(cnn.spec)  # the moving-camera CNN twin cuts the same segments
    # it reads a lower bound only above the strongest wind it was trained on
    assert lower_bound_kmh(main.path, main.net.header) == main.net.header["label_max_kmh"] >= 100
    assert lower_bound_kmh(cnn.path, cnn.net.header) == 40.0 and lower_bound_kmh("mine.onnx", {}) is None


def test_paths_and_unknown_backends():
    assert resolve_motion_model("run/best.onnx") == ("onnx", resolve_motion_model("run/best.onnx")[1])
    assert resolve_motion_model("run/best.safetensors")[0] == "torch"
    with pytest.raises(CheckpointError, match="auto, torch or onnx"):
        resolve_motion_model("run/best.safetensors", "tensorrt")  # type: ignore[arg-type]


def test_the_shipped_moving_camera_model_reads_the_default_models_segments():
    from windcam.estimate.run import open_motion_model

    main, twin = open_motion_model("default-cnn", threads=1), open_motion_model("default-moving", threads=1)
    main.check_twin(twin)  # no error: it cuts the same segments
    open_motion_model("default", threads=1).check_twin(twin)  # nor for the default reader
    assert twin.norm.flow_mean is not None and twin.path.name == "motion-cnn-moving.onnx"
    # its flow channel leaves out what sweeps past the crown; the default model's keeps every pair
    assert twin.norm.flow_params["max_step_px"] == 2.0 and main.norm.flow_params.get("max_step_px") is None
