"""Clips: windows over a video, the frames they sample, their labels."""

from windcam.clips.windows import (
                                   BINS_KMH,
                                   ClipAssembler,
                                   ClipWindow,
                                   class_ids,
                                   clip_windows,
                                   expected_clip_count,
                                   sample_instants,
)

__all__ = ["BINS_KMH", "ClipAssembler", "ClipWindow", "class_ids", "clip_windows", "expected_clip_count",
           "sample_instants"]
