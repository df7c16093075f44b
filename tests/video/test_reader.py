"""The PyAV reader: failure paths end promptly, timestamps, pixel formats, VFR."""

from __future__ import annotations

import threading
import time
from fractions import Fraction

import av
import numpy as np
import pytest

from windcam.errors import VideoError
from windcam.video import reader
from windcam.video.reader import iter_frames, luma, probe


def write_video(path, values, *, pix_fmt="yuv420p", pts=None, rate=25, size=(64, 48)):
    """An H.264 MP4 whose frame k is a flat grey of ``values[k]``, with the given pts."""
    w, h = size
    with av.open(str(path), "w") as c:
        s = c.add_stream("libx264", rate=rate)
        s.width, s.height, s.pix_fmt = w, h, pix_fmt
        s.codec_context.time_base = Fraction(1, 1000) if pts is not None else Fraction(1, rate)
        for k, v in enumerate(values):
            f = av.VideoFrame.from_ndarray(np.full((h, w, 3), v, np.uint8), format="rgb24").reformat(format=pix_fmt)
            f.pts = pts[k] if pts is not None else k
            f.time_base = s.codec_context.time_base
            for p in s.encode(f):
                c.mux(p)
        for p in s.encode():
            c.mux(p)
    return path


def decode_threads() -> int:
    return sum(1 for t in threading.enumerate() if t.name.startswith("decode:"))


@pytest.mark.parametrize("error", [RuntimeError("consumer broke"), KeyboardInterrupt()])
def test_consumer_failure_near_the_end_stops_the_reader_promptly(tmp_path, error):
    path = write_video(tmp_path / "v.mp4", [100] * 60)
    before = decode_threads()
    t0 = time.monotonic()
    with pytest.raises(type(error)):
        for k, _ in enumerate(iter_frames(path, prefetch=2)):
            if k == 55:
                time.sleep(0.3)  # the decoder has filled the queue and waits on it
                raise error
    assert time.monotonic() - t0 < 2.5 + 0.3
    deadline = time.monotonic() + 2.0
    while decode_threads() > before and time.monotonic() < deadline:
        time.sleep(0.02)
    assert decode_threads() == before


def test_abandoned_iterator_stops_the_reader(tmp_path):
    path = write_video(tmp_path / "v.mp4", [100] * 60)
    before = decode_threads()
    it = iter_frames(path, prefetch=1)
    next(it)
    time.sleep(0.2)
    t0 = time.monotonic()
    it.close()
    assert time.monotonic() - t0 < 2.1 and decode_threads() == before


def test_decoding_error_reaches_the_consumer(tmp_path):
    raw = write_video(tmp_path / "v.mp4", list(range(0, 250, 5))).read_bytes()
    (tmp_path / "cut.mp4").write_bytes(raw[: len(raw) // 2])
    with pytest.raises(VideoError, match=r"cut\.mp4"):
        list(iter_frames(tmp_path / "cut.mp4", prefetch=4))


def test_file_without_video_says_what_it_was_read_as(tmp_path):
    path = tmp_path / "song.mp4"
    path.write_text("[00:01.00]first line\n[00:02.50]second line\n")  # lyrics (LRC) under a video's name
    for read in (probe, lambda p: list(iter_frames(p))):
        with pytest.raises(VideoError, match=r"song\.mp4: no video stream \(read as LRC lyrics: 1 subtitle stream\)"):
            read(path)


@pytest.mark.parametrize("pix_fmt", ["yuv420p", "yuvj420p", "yuv444p", "nv12", "yuv420p9le", "yuv420p10le",
                                     "yuv422p10le", "yuv444p12le", "yuv420p14le", "yuv420p16le", "p010le", "gray",
                                     "gray10le", "rgb24", "yuyv422"])
def test_pixel_formats_give_8bit_grey(tmp_path, pix_fmt):
    rgb = np.full((48, 64, 3), 180, np.uint8)
    frame = av.VideoFrame.from_ndarray(rgb, format="rgb24").reformat(format=pix_fmt)
    grey = luma(frame)
    assert grey.dtype == np.uint8 and grey.shape == (48, 64)
    full_range = pix_fmt in ("yuvj420p", "gray")  # JPEG-range luma, 0-255 as coded
    eight = av.VideoFrame.from_ndarray(rgb, format="rgb24").reformat(format="yuvj420p" if full_range else "yuv420p")
    expected = float(luma(eight).mean())  # what an 8-bit video of the same scene gives
    assert abs(float(grey.mean()) - expected) <= 2


@pytest.mark.parametrize("pix_fmt", ["yuv420p10le", "yuv444p"])
def test_high_bit_depth_video_end_to_end(tmp_path, pix_fmt):
    path = write_video(tmp_path / f"{pix_fmt}.mp4", [20, 120, 220], pix_fmt=pix_fmt)
    means = [float(luma(f).mean()) for _, f in iter_frames(path)]
    assert len(means) == 3 and means[0] < means[1] < means[2]
    assert probe(path).width == 64


def test_variable_frame_rate_uses_the_timestamps(tmp_path):
    pts_ms = [0, 40, 80, 200, 210, 220, 500, 533]
    path = write_video(tmp_path / "vfr.mp4", [50] * len(pts_ms), pts=pts_ms)
    times = [t for t, _ in iter_frames(path)]
    np.testing.assert_allclose(times, np.array(pts_ms) / 1000.0, atol=1e-6)


class _Frame:
    def __init__(self, pts, dts=None):
        self.pts, self.dts = pts, dts


class _Container:
    """Stands in for av.open(): a stream whose frames carry chosen timestamps."""

    def __init__(self, frames):
        self._frames = frames
        stream = type("S", (), {"time_base": Fraction(1, 10), "thread_type": None})()
        stream.codec_context = type("C", (), {"thread_count": 0})()
        self.streams = type("Streams", (), {"video": [stream]})()

    def decode(self, _stream):
        yield from self._frames

    def close(self):
        pass


def test_non_increasing_timestamps_skipped_and_logged_once(monkeypatch, caplog):
    frames = [_Frame(0), _Frame(1), _Frame(1), _Frame(0), _Frame(None, dts=2), _Frame(3)]
    monkeypatch.setattr(reader, "_open", lambda path: _Container(frames))
    with caplog.at_level("WARNING"):
        times = [t for t, _ in iter_frames("x.mp4")]
    assert times == [0.0, 0.1, 0.2, 0.3]
    assert sum("non-increasing" in r.message for r in caplog.records) == 2  # the first one, then the count
    assert "2 frame(s)" in caplog.records[-1].message


def test_leading_frames_without_a_timestamp_get_one_from_the_next_two(monkeypatch):
    """An RTSP stream's first frame comes before its clock (no pts, no dts): it is given the
    time one frame spacing before the first timestamp, so no frame is lost."""
    monkeypatch.setattr(reader, "_open", lambda path: _Container([_Frame(None), _Frame(None), _Frame(2), _Frame(3),
                                                                  _Frame(4)]))
    assert [t for t, _ in iter_frames("x.mp4")] == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4])
    monkeypatch.setattr(reader, "_open", lambda path: _Container([_Frame(None), _Frame(5)]))
    assert [t for t, _ in iter_frames("x.mp4")] == [0.5]  # no spacing known: the first timestamp only


def test_a_live_clock_that_restarts_continues_the_timeline(monkeypatch):
    from windcam.video.reader import decode_container

    frames = [_Frame(0), _Frame(1), _Frame(2), _Frame(0), _Frame(1)]  # the encoder restarted at 0.3 s
    times = [t for t, _ in decode_container(_Container(frames), "cam", rebase_after_s=0.15)]
    assert times == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4])
    assert [t for t, _ in decode_container(_Container(frames), "file")] == pytest.approx([0.0, 0.1, 0.2])


def test_frame_without_any_timestamp_is_an_error(monkeypatch):
    monkeypatch.setattr(reader, "_open", lambda path: _Container([_Frame(0), _Frame(None)]))
    with pytest.raises(VideoError, match="frame 1 has no timestamp"):
        list(iter_frames("x.mp4"))
