"""The model-input contract's class centres (windcam.models.inputs)."""

import numpy as np

from windcam.models.inputs import bin_centres_kmh


def test_bin_centres_are_bin_middles_and_the_top_bin_extends_the_last_width():
    assert bin_centres_kmh((5.0, 10.0, 20.0)).tolist() == [2.5, 7.5, 15.0, 25.0]


def test_one_bin_edge_is_enough():  # raised IndexError (bins[-2]) before
    assert np.allclose(bin_centres_kmh((10.0,)), [5.0, 15.0])
