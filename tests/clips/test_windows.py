"""Clip windows and streaming assembly against brute force, with real and irregular timestamps."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from windcam.clips import ClipAssembler, ClipSpec


def assemble(pts, spec=None):
    asm = ClipAssembler(spec or ClipSpec())
    calls = []
    open_max = 0
    clips = []

    def getter(i):
        def get():
            calls.append(i)
            return np.full((2, 2), i % 256, np.uint8)
        return get

    for i, p in enumerate(pts):
        clips += asm.push(float(p), getter(i))
        open_max = max(open_max, len(asm.open))
        assert len(asm._cache) <= 1  # only the previous frame is ever kept
    clips += asm.finish()
    return clips, calls, open_max, asm


def brute(pts, start, spec):
    """Index of the frame nearest each sampling instant: start + k * clip_s / n (ties, within
    a nanosecond: earlier)."""
    out = []
    for k in range(spec.n_frames):
        d = np.abs(pts - (start + k * spec.clip_s / spec.n_frames))
        out.append(int(np.flatnonzero(d <= d.min() + 1e-9)[0]))
    return out


def test_counts_and_sampling_cfr():
    pts = np.arange(360) / 30.0  # 12 s at 30 fps
    spec = ClipSpec()
    clips, calls, open_max, asm = assemble(pts)
    assert asm.duration_s() == pytest.approx(12.0)
    assert len(clips) == spec.count(12.0) == 10  # floor((12 - 2.7) / 1) + 1
    assert [c.start_s for c in clips] == list(np.arange(10.0))
    for c in clips:
        assert c.frame_index.tolist() == brute(pts, c.start_s, spec)
        assert c.stack()[:, 0, 0].tolist() == [i % 256 for i in c.frame_index]
    assert len(calls) == len(set(calls))  # each frame processed at most once
    assert open_max <= 4


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0.005, 0.2), min_size=30, max_size=400),
       st.sampled_from([(2.7, 1.0), (2.7, 2.7), (1.0, 0.5)]))
def test_nearest_frames_vfr(gaps, windows):
    spec = ClipSpec(clip_s=windows[0], stride_s=windows[1])
    pts = np.cumsum([0.0, *gaps])
    clips, calls, _, asm = assemble(pts, spec)
    assert len(clips) == spec.count(asm.duration_s())
    for c in clips:
        assert c.frame_index.tolist() == brute(pts, c.start_s, spec)
    assert len(calls) == len(set(calls))


def test_ties_go_to_the_earlier_frame_despite_rounding():
    # 10 fps, 20 instants per 1 s clip: every other instant falls midway between two frames,
    # and the summed timestamps (0.1 + 0.1 + …) put it a rounding error to either side
    pts = np.cumsum([0.0] + [0.1] * 60)
    spec = ClipSpec(clip_s=1.0, stride_s=0.5)
    clips, *_ = assemble(pts, spec)
    assert len(clips) == 11
    for c in clips:
        assert c.frame_index.tolist() == brute(pts, c.start_s, spec)
        assert c.frame_index[1::2].tolist() == c.frame_index[0::2].tolist()  # a midpoint takes the frame before


def test_push_registers_the_frame_without_iteration():
    """push() returns a list: calling it and ignoring the result still counts the frame
    (a generator would silently drop it)."""
    asm = ClipAssembler(ClipSpec(clip_s=0.2, stride_s=0.2, n_frames=2))
    for i in range(10):
        asm.push(i * 0.1, lambda: np.zeros((2, 2), np.uint8))  # result ignored on purpose
    assert asm.frames_seen == 10
    out = asm.push(1.0, lambda: np.zeros((2, 2), np.uint8))
    assert isinstance(out, list)
    assert asm.duration_s() == pytest.approx(1.1)


def test_memory_stays_bounded_on_a_long_stream():
    asm = ClipAssembler(ClipSpec(n_frames=4))
    img = np.zeros((1, 1), np.uint8)
    n = 0
    for i in range(20_000):  # 11 minutes at 30 fps
        n += len(asm.push(i / 30.0, lambda: img))
    assert len(asm._intervals) <= 512 and len(asm.open) <= 3
    assert n == ClipSpec().count(20_000 / 30.0) - len(asm.finish())
