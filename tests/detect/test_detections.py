import numpy as np
import pytest

from windcam.detect import Detections


def test_shapes_are_validated_and_dtypes_fixed():
    d = Detections([[0, 0, 10, 20], [5, 5, 8, 9]], [0.9, 0.2])
    assert d.xyxy.dtype == np.float32 and d.confidence.dtype == np.float32
    assert len(d) == 2
    with pytest.raises(ValueError, match=r"shape \(n, 4\)"):
        Detections([[0, 0, 10]], [0.5])
    with pytest.raises(ValueError, match="2 boxes but 1 confidences"):
        Detections([[0, 0, 1, 1], [0, 0, 2, 2]], [0.5])
    with pytest.raises(ValueError, match="x2 >= x1"):
        Detections([[10, 0, 5, 5]], [0.5])
    with pytest.raises(ValueError, match="NaN"):
        Detections([[0, 0, np.nan, 5]], [0.5])
    with pytest.raises(ValueError, match="track ids"):
        Detections([[0, 0, 1, 1]], [0.5], track_id=[1, 2])


def test_indexing_like_numpy():
    d = Detections([[0, 0, 10, 20], [5, 5, 8, 9], [1, 1, 2, 2]], [0.9, 0.2, 0.5], track_id=[7, 8, 9])
    kept = d[d.confidence >= 0.35]
    assert len(kept) == 2 and kept.track_id.tolist() == [7, 9]
    assert d[1].xyxy.tolist() == [[5, 5, 8, 9]]
    assert d[np.array([2, 0])].confidence.tolist() == pytest.approx([0.5, 0.9])
    assert d[:0].xyxy.shape == (0, 4)
    assert d.area.tolist() == [200, 12, 1]
    assert d.center[0].tolist() == [5, 10]


def test_empty():
    e = Detections.empty()
    assert len(e) == 0 and e.xyxy.shape == (0, 4)
    assert len(Detections([], [])) == 0
