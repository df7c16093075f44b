"""Per-frame and per-clip features: crop, greyscale resize, quality measures."""

from windcam.features.quality import blur_variance, occlusion_fraction
from windcam.features.transform import crop_box, preprocess

__all__ = ["blur_variance", "crop_box", "occlusion_fraction", "preprocess"]
