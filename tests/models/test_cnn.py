"""The seed's networks: Table 4.3 layer by layer, parameter counts, registry."""

from __future__ import annotations

import pytest
import torch

from windcam.models import create_model, list_models, model_entry, parameter_count

# Table 4.3 by hand: conv1 20·32·7·7+32 = 31,392; conv2 32·64·9+64 = 18,496; conv3 64·128·9+128 = 73,856;
# conv4 128·256·9+256 = 295,168; dense 256·128+128 = 32,896; output 128·8+8 = 1,032 (or 128+1 = 129).
TABLE_4_3_CLASSIFIER = 452_840
TABLE_4_3_REGRESSOR = 451_937
# motion-cnn: conv1 has 21 input channels (+1,568), no dense layer: 256+1 output weights
MOTION_CNN = 420_737


def test_registry_lists_the_models():
    assert list_models() == ["motion-cnn", "motion-cnn-grey", "phase1-cnn"]
    assert model_entry("motion-cnn").uses_flow and not model_entry("phase1-cnn").uses_flow
    grey = model_entry("motion-cnn-grey")  # the ablation twin: the same network, no flow channel
    assert grey.in_channels == 20 and not grey.uses_flow
    from windcam.models import create_model, parameter_count

    assert parameter_count(create_model("motion-cnn")) - parameter_count(create_model("motion-cnn-grey")) == 7 * 7 * 32
    with pytest.raises(ValueError, match="did you mean 'motion-cnn'"):
        model_entry("motion_cnn")


@pytest.mark.parametrize(("name", "task", "params", "out_shape"), [
    ("phase1-cnn", "classification", TABLE_4_3_CLASSIFIER, (2, 8)),
    ("phase1-cnn", "regression", TABLE_4_3_REGRESSOR, (2,)),
    ("motion-cnn", "regression", MOTION_CNN, (2,)),
])
def test_shapes_and_parameter_counts(name, task, params, out_shape):
    model = create_model(name, task=task).eval()
    assert parameter_count(model) == params
    x = torch.zeros(2, model.in_channels, 224, 224)
    sizes = []
    h = x
    for layer in model.trunk.layers:
        h = layer(h)
        if isinstance(layer, (torch.nn.Conv2d, torch.nn.MaxPool2d)):
            sizes.append(tuple(h.shape[1:]))
    assert sizes == [(32, 112, 112), (32, 56, 56), (64, 56, 56), (128, 28, 28), (256, 14, 14)]
    feats = model.forward_features(x)
    assert feats.shape == (2, 256)
    assert tuple(model.forward_head(feats).shape) == out_shape
    assert tuple(model(x).shape) == out_shape


def test_motion_cnn_refuses_classification():
    with pytest.raises(ValueError, match="regressor"):
        create_model("motion-cnn", task="classification")
