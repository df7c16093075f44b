"""Settings of the detection stage (SPEC §5, seed §4.3.3)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from windcam.config import StageConfig

__all__ = ["FALLBACK_IMGSZ", "DetectConfig", "VegetationConfig"]

#: A detector's input size, px, when neither the config nor the model says (Ultralytics' default).
FALLBACK_IMGSZ = 640


class VegetationConfig(StageConfig):
    """The training-free detector: foliage by colour and texture, crowns by morphology.

    ``exg_min`` and ``texture_min`` find the sky (and so the horizon) in every frame; the
    close-up fields serve frames without a level horizon, the landscape fields the others.
    """

    work_width: int = Field(320, ge=64, le=1920, description="Frames are analysed at this width, px.")
    exg_min: float = Field(0.04, ge=-1, le=1, description="Excess green (2g − r − b of chromaticities) above "
                                                          "which a pixel is foliage, not sky.")
    texture_min: float = Field(6.0, ge=0, description="Mean |Laplacian| (grey levels, after a 1 px blur) that "
                                                            "separates textured foliage from smooth sky.")
    sky_colour_dist: float = Field(18.0, ge=0, description="Close-up frames: a pixel this far (CIELAB) from "
                                                           "its row's sky colour is foliage (pale or sunlit "
                                                           "crowns that are not green).")
    ground_colour_dist: float = Field(18.0, ge=0, description="foliage_mask below a horizon: a pixel this far "
                                                              "(CIELAB) from its row's ground colour is a crown "
                                                              "in front (the detector takes the landscape route "
                                                              "there).")
    open_frac: float = Field(0.025, ge=0, le=0.2, description="Close-up frames: opening kernel, share of the "
                                                              "frame width: removes trunks, twigs and specks.")
    close_frac: float = Field(0.02, ge=0, le=0.2, description="Close-up frames: closing kernel, share of the "
                                                              "frame width: joins a crown's leaves and branches.")
    min_area_frac: float = Field(0.004, ge=0, le=0.5, description="Close-up frames: smallest crown, share of the "
                                                                  "frame area.")
    split_min_dist_frac: float = Field(1.0, ge=0, le=2, description="Close-up frames: watershed seeds "
                                                                   "(distance-transform maxima) must lie this "
                                                                   "many crown radii apart.")
    # frames with a level horizon (a landscape: sky, hills, ground in bands)
    row_span_px: int = Field(4, ge=0, le=20, description="Landscape frames: a pixel's background is the typical "
                                                         "colour of its row or of a row this many px (at "
                                                         "work_width) above or below, whichever is nearest.")
    contrast_min: float = Field(6.0, ge=0, description="Landscape frames: a crown pixel is at least this far "
                                                       "(CIELAB ΔE, L on 0–100) from its background and greener "
                                                       "than it (lower a*).")
    contrast_steps: tuple[float, ...] = Field((10.0, 15.0), description="Landscape frames: further contrast "
                                              "thresholds (ΔE) whose crowns are offered too, at step_weight × "
                                              "their confidence (touching crowns part at a higher threshold).")
    step_weight: float = Field(0.5, ge=0, le=1, description="Confidence factor of the contrast_steps crowns.")
    contrast_full: float = Field(15.0, gt=0, description="Landscape frames: a crown's mean contrast (ΔE) at "
                                                         "which its confidence is no longer lowered.")
    green_full: float = Field(10.0, gt=0, description="Landscape frames: how much greener than its background "
                                                      "(mean −Δa*) a crown must be for full confidence.")
    landscape_close_frac: float = Field(0.016, ge=0, le=0.2, description="Landscape frames: closing kernel, share "
                                                                         "of the frame width.")
    landscape_min_area_frac: float = Field(0.001, ge=0, le=0.5, description="Landscape frames: smallest crown, "
                                                                            "share of the frame area.")
    grow_colour_dist: float = Field(16.0, ge=0, description="Landscape frames: each crown grows into touching "
                                                            "pixels within this ΔE of its own mean colour and "
                                                            "nearer to it than to their row's background (a "
                                                            "crown's lower half in front of greener grass or "
                                                            "hills); 0: no growth.")
    grow_below: float = Field(1.0, ge=0, le=5, description="Landscape frames: how far below itself a crown may "
                                                           "grow, in its own heights (0.5 of its width to each "
                                                           "side, 0.2 of its height above).")
    colour_split_weight: float = Field(0.3, ge=0, le=1, description="Landscape frames: confidence factor of "
                                                                    "each crown's two colour parts, offered too "
                                                                    "(overlapping crowns seldom share a colour); "
                                                                    "0: not offered.")
    edge_weight: float = Field(0.5, ge=0, le=1, description="Landscape frames: confidence factor of a crown whose "
                                                            "box touches the frame's edge (sky gradients along "
                                                            "the top, ground texture along the bottom).")
    full_area_frac: float = Field(0.01, gt=0, le=1, description="Landscape frames: crowns smaller than this share "
                                                                "of the frame have their confidence lowered by "
                                                                "sqrt(area / full_area_frac) (specks of ground "
                                                                "texture and haze).")


class DetectConfig(StageConfig):
    """Crown detection: model, input size and the seed's post-processing."""

    conf_threshold: float = Field(0.35, ge=0, le=1, description="Keep boxes with confidence above this (seed: 0.35).")
    iou_threshold: float = Field(0.5, ge=0, le=1, description="NMS IoU threshold (seed: 0.5).")
    imgsz: int | None = Field(None, ge=32, le=4096, description="Network input, px on the long side (multiple of "
                                                               "32); default: the size the model was trained at "
                                                               "(320 for the shipped detector), else 640.")
    rect: bool = Field(True, description="Pad the short side only to a multiple of 32 (16:9 at 640 → 384×640) "
                                         "instead of a square imgsz×imgsz.")
    max_det: int = Field(300, ge=1, le=3000, description="At most this many boxes per frame.")
    batch: int = Field(8, ge=1, le=256, description="Frames per network call.")
    threads: int = Field(2, ge=1, le=256, description="CPU threads for inference (torch / ONNX Runtime).")
    device: Literal["cpu", "cuda", "auto"] = Field("cpu", description="Where the yolo backend runs.")
    vegetation: VegetationConfig = Field(default_factory=VegetationConfig)
