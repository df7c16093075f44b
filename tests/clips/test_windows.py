"""Clip windows and streaming assembly against brute force, with real and irregular timestamps."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from windcam.clips import BINS_KMH, ClipAssembler, class_ids, clip_windows, expected_clip_count, sample_instants


def assemble(pts, *, clip_s=2.7, stride_s=1.0, n=20):
    asm = ClipAssembler(clip_s=clip_s, stride_s=stride_s, n=n)
    calls = []
    open_max = 0
    clips = []

    def getter(i):
        def get():
            calls.append(i)
            return np.full((2, 2), i % 256, np.uint8)
        return get

    for i, p in enumerate(pts):
        clips += list(asm.push(float(p), getter(i)))
        open_max = max(open_max, len(asm.open))
        assert len(asm._cache) <= 1  # only the previous frame is ever kept
    clips += list(asm.finish())
    return clips, calls, open_max, asm


def brute(pts, start, *, clip_s=2.7, n=20):
    inst = sample_instants(start, clip_s=clip_s, n=n)
    out = []
    for t in inst:
        d = np.abs(pts - t)
        out.append(int(np.flatnonzero(d == d.min())[0]))  # ties: the earlier frame
    return out


def test_counts_and_sampling_cfr():
    pts = np.arange(360) / 30.0  # 12 s at 30 fps
    clips, calls, open_max, asm = assemble(pts)
    assert asm.duration_s() == pytest.approx(12.0)
    assert len(clips) == expected_clip_count(12.0) == 10
    assert [c.start_s for c in clips] == list(np.arange(10.0))
    for c in clips:
        assert c.frame_index.tolist() == brute(pts, c.start_s)
        assert c.stack()[:, 0, 0].tolist() == [i % 256 for i in c.frame_index]
    assert len(calls) == len(set(calls))  # each frame processed at most once
    assert open_max <= 4


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(0.005, 0.2), min_size=30, max_size=400),
       st.sampled_from([(2.7, 1.0), (2.7, 2.7), (1.0, 0.5)]))
def test_nearest_frames_vfr(gaps, windows):
    clip_s, stride_s = windows
    pts = np.cumsum([0.0, *gaps])
    clips, calls, _, asm = assemble(pts, clip_s=clip_s, stride_s=stride_s)
    dur = asm.duration_s()
    assert len(clips) == expected_clip_count(dur, clip_s=clip_s, stride_s=stride_s)
    for c in clips:
        assert c.frame_index.tolist() == brute(pts, c.start_s, clip_s=clip_s)
    assert len(calls) == len(set(calls))


def test_windows_and_bins():
    assert expected_clip_count(2.69) == 0 and expected_clip_count(2.7) == 1 and expected_clip_count(180) == 178
    assert clip_windows(5.4, stride_s=2.7).tolist() == [0.0, 2.7]
    assert class_ids(np.array([0, 4.99, 5, 34.9, 35, 80, np.nan])).tolist() == [0, 0, 1, 6, 7, 7, -1]
    assert len(BINS_KMH) == 7
