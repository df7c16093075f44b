"""windcam.clips.labels: how many wind classes the bins make."""

import numpy as np

from windcam.clips.labels import BINS_KMH, bin_names, class_ids, n_classes


def test_n_classes_is_one_per_closed_bin_plus_the_open_top():
    assert n_classes() == len(bin_names()) == 8 and n_classes((10.0, 20.0)) == 3
    assert n_classes(BINS_KMH) == int(class_ids(np.array([1e6]))[0]) + 1  # the top class's id + 1
