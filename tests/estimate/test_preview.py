"""The annotated preview: drawn and encoded in a background thread, every frame in order,
and a failure inside the thread reaches the caller with no partial file left."""

import av
import numpy as np
import pytest

from windcam.errors import VideoError
from windcam.estimate.fusion import Fused
from windcam.estimate.preview import PreviewWriter
from windcam.estimate.run import SegmentEstimate, TreeEstimate
from windcam.estimate.segments import Segment


def _segment(index: int, shape=(96, 160, 3), n=5) -> tuple[Segment, SegmentEstimate]:
    bgr = [np.full(shape, 40 * index + 4 * k, np.uint8) for k in range(n)]
    seg = Segment(index, 2.7 * index, np.arange(n) * 0.135, bgr, [b[..., 0] for b in bgr])
    tree = TreeEstimate(1, (10, 10, 60, 80), 0.8, 12.5, True, "fixed", n)
    est = SegmentEstimate(index, seg.start_s, seg.start_s + 2.7, Fused(12.5, np.nan, np.nan, 1), [tree],
                          windows={1: np.tile([10, 10, 60, 80], (n, 1))})
    return seg, est


def test_every_frame_in_order(tmp_path):
    w = PreviewWriter(tmp_path / "a.mp4", frame_wh=(161, 96), fps=7.4)  # odd width: cut to even
    for i in range(4):
        w.put(*_segment(i, shape=(96, 161, 3)))
    w.close()
    with av.open(str(tmp_path / "a.mp4")) as c:
        frames = [f.to_ndarray(format="gray") for f in c.decode(video=0)]
    assert len(frames) == 20 and frames[0].shape == (96, 160)
    # the untouched corner of each frame keeps its grey level: segments and frames in order
    levels = [int(np.median(f[-8:, -8:])) for f in frames]
    assert levels == sorted(levels) and levels[-1] - levels[0] > 100


def test_a_failure_in_the_thread_reaches_the_caller(tmp_path):
    w = PreviewWriter(tmp_path / "b.mp4", frame_wh=(160, 96), fps=7.4)
    w.put(*_segment(0))
    w.put(*_segment(1, shape=(64, 64, 3)))  # smaller than the preview: the writer refuses it
    with pytest.raises(VideoError, match="frame shape"):
        w.close()
    assert not list(tmp_path.iterdir())
