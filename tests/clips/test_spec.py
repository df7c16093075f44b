"""ClipSpec: the one owner of window timing, validated like every config."""

from __future__ import annotations

import numpy as np
import pytest

from windcam.clips import BINS_KMH, ClipSpec, bin_names, class_ids
from windcam.config import validate_config
from windcam.errors import ConfigError


def test_defaults_are_the_seeds():
    spec = ClipSpec()
    assert (spec.clip_s, spec.stride_s, spec.n_frames, spec.out_size) == (2.7, 1.0, 20, 224)
    assert spec.crop_xyxy is None and spec.crop_size == (1280, 720)
    assert spec.t_mid_offset_s == pytest.approx(1.35)
    np.testing.assert_allclose(spec.sample_instants(10.0)[[0, 1, -1]], [10.0, 10.135, 12.565])


def test_counts_and_starts():
    spec = ClipSpec()
    assert [spec.count(d) for d in (2.69, 2.7, 3.69, 3.7, 180)] == [0, 1, 1, 2, 178]
    assert ClipSpec(stride_s=2.7).window_starts(5.4).tolist() == [0.0, 2.7]
    assert ClipSpec(stride_s=2.7).window_starts(5.39, first_pts_s=1.0).tolist() == [1.0]


def test_frame_ranges_cover_the_window():
    ranges = ClipSpec().frame_ranges(300, 30.0)  # 10 s at 30 fps: 8 windows
    assert ranges.shape == (8, 2)
    assert ranges[0].tolist() == [0, 81] and ranges[-1].tolist() == [210, 291]
    assert (ranges[:, 1] - ranges[:, 0] == 81).all()  # 2.7 s x 30 fps


def test_validation():
    with pytest.raises(ConfigError, match=r"n_frames = 1 is out of range; allowed range is \[2, 256\]"):
        validate_config(ClipSpec, {"n_frames": 1})
    with pytest.raises(ConfigError, match="crop_xyxy must be"):
        validate_config(ClipSpec, {"crop_xyxy": [10, 10, 5, 50]})
    with pytest.raises(ConfigError, match="did you mean 'stride_s'"):
        validate_config(ClipSpec, {"stride": 1})


def test_bins():
    assert class_ids(np.array([0, 4.99, 5, 34.9, 35, 80, np.nan])).tolist() == [0, 0, 1, 6, 7, 7, -1]
    assert len(BINS_KMH) == 7
    assert bin_names()[0] == "[0,5)" and bin_names()[-1] == ">=35"


def test_same_sampling_ignores_the_crop_and_size():
    base = ClipSpec()
    assert base.same_sampling(ClipSpec(out_size=112, crop_margin=0.2))
    assert not base.same_sampling(ClipSpec(n_frames=16))
    assert not base.same_sampling(ClipSpec(clip_s=3.0))
