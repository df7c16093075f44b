"""The atomic MP4 writer: complete files appear, aborted ones leave nothing."""

from __future__ import annotations

import av
import numpy as np
import pytest

from windcam.errors import VideoError
from windcam.video import VideoWriter


def frame(k: int) -> np.ndarray:
    img = np.zeros((48, 64, 3), np.uint8)
    img[:, (k * 3) % 64] = 255
    return img


def test_close_writes_a_decodable_file(tmp_path):
    path = tmp_path / "v.mp4"
    with VideoWriter(path, width=64, height=48, fps=25) as w:
        for k in range(10):
            w.write(frame(k))
    assert [p.name for p in tmp_path.iterdir()] == ["v.mp4"]
    with av.open(str(path)) as c:
        assert sum(1 for _ in c.decode(video=0)) == 10


def test_abort_and_exceptions_leave_nothing(tmp_path):
    w = VideoWriter(tmp_path / "a.mp4", width=64, height=48, fps=25)
    for k in range(80):  # past the encoder's look-ahead: packets reach the file
        w.write(frame(k))
    assert [p.name[0] for p in tmp_path.iterdir()] == ["."]  # only the hidden temporary file
    w.abort()
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(VideoError, match="frame shape"), VideoWriter(tmp_path / "b.mp4", width=64, height=48,
                                                                     fps=25) as w2:
        w2.write(frame(0))
        w2.write(np.zeros((10, 10, 3), np.uint8))
    assert list(tmp_path.iterdir()) == []


def test_odd_size_refused(tmp_path):
    with pytest.raises(VideoError, match="must be even"):
        VideoWriter(tmp_path / "c.mp4", width=63, height=48, fps=25)
