"""Per-frame and per-clip features: crop, greyscale resize, quality measures, the flow channel."""

from windcam.features.flow import FlowParams, flow_magnitude
from windcam.features.quality import blur_variance, occlusion_fraction
from windcam.features.transform import crop_box, preprocess

__all__ = ["FlowParams", "blur_variance", "crop_box", "flow_magnitude", "occlusion_fraction", "preprocess"]
