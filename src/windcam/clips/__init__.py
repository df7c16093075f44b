"""Clips: the :class:`ClipSpec` every stage samples through, streaming assembly, labels, splits."""

from windcam.clips.labels import BINS_KMH, bin_names, class_ids, n_classes
from windcam.clips.spec import ClipSpec
from windcam.clips.splits import SPLITS, split_days
from windcam.clips.windows import ClipAssembler, ClipWindow

__all__ = ["BINS_KMH", "SPLITS", "ClipAssembler", "ClipSpec", "ClipWindow", "bin_names", "class_ids", "n_classes",
           "split_days"]
