"""Multi-tree wind estimation (seed §4.3.4, Algorithm 4.1): where crowns come from (a still
camera's crown map, :mod:`~windcam.estimate.crowns`; SORT per segment otherwise), per-tree
crop windows over a segment, and the fusion of the trees' estimates; the whole video
through :mod:`~windcam.estimate.pipeline` and, with its outputs, :mod:`~windcam.estimate.video`."""

from windcam.estimate.fusion import Fused, fuse
from windcam.estimate.windows import crop_windows

__all__ = ["Fused", "crop_windows", "fuse"]
