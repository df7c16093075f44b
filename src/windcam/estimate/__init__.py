"""Multi-tree wind estimation (seed §4.3.4, Algorithm 4.1): per-tree crop windows over a
segment and the fusion of the trees' estimates. The pipeline itself (``windcam estimate``)
is being built on these (issue #12)."""

from windcam.estimate.fusion import Fused, fuse
from windcam.estimate.windows import crop_windows

__all__ = ["Fused", "crop_windows", "fuse"]
