"""Settings of the multi-tree estimate (SPEC §5, seed §4.3.4, Algorithm 4.1)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from windcam.config import StageConfig
from windcam.detect.config import DetectConfig
from windcam.track.config import SortConfig

__all__ = ["CrownMapConfig", "EstimateConfig", "SortConfig"]


class CrownMapConfig(StageConfig):
    """The crown map of a still camera: crowns found once from detections gathered over many
    frames (see :mod:`windcam.estimate.crowns`)."""

    mode: Literal["map", "sort"] = Field(
        "map", description="map: a still camera's crowns come from detections voted over a window of the "
                           "video (camera fixed, or auto once judged still); sort: per-segment SORT tracks, as "
                           "for a moving camera.")
    floor: float = Field(0.05, ge=0, le=1, description="Detections down to this confidence are gathered.")
    survey_every: int = Field(2, ge=1, le=20, description="Gather detections on every n-th sampled frame.")
    window_s: float = Field(30.0, gt=0, le=3600, description="Length of the video, s, one map is gathered over "
                                                             "(a new window also starts where the view "
                                                             "changes).")
    min_share: float = Field(0.5, gt=0, le=1, description="A crown is kept when found in at least this share "
                                                          "of its window's surveyed frames.")
    match_iou: float = Field(0.3, gt=0, le=1, description="A detection joins a crown when its IoU with the "
                                                          "crown's mean box is at least this.")
    evidence_share: float = Field(0.5, gt=0, le=1, description="A crown's confidence combines its per-frame "
                                                               "confidences as 1 − Π(1 − c_k)^(1 / (share · "
                                                               "n)) over the window's n surveyed frames (0 "
                                                               "where unseen): a crown seen at c in every frame "
                                                               "reads 1 − (1 − c)^(1/share).")
    still_share: float = Field(0.5, ge=0, le=1, description="camera auto: a window is read from its map when "
                                                            "the map's crowns hold at least this share of its "
                                                            "detections above conf_threshold (otherwise its "
                                                            "crowns move: per-segment SORT).")
    cut_corr: float = Field(0.5, ge=-1, le=1, description="Two surveyed frames whose 32×24 thumbnails "
                                                          "correlate below this are a change of view (a cut).")
    occlusion_frac: float = Field(0.05, gt=0, le=1, description="A crown is left out of a segment's fusion when a "
                                                                "solid region changing by over 20 grey levels "
                                                                "between two sampled frames (a passer-by, a car; "
                                                                "not the crown's own sway) covers more than this "
                                                                "share of its window, where a SORT track would "
                                                                "have broken; 1: off.")


#: The smallest readable crown, px (``min_crown_px``): see docs/results.md#the-smallest-crown-the-reader-reads.
MIN_CROWN_PX = 16.0


class EstimateConfig(StageConfig):
    """From a video's segments to one fused wind estimate each."""

    keep_share: float = Field(0.75, gt=0, le=1, description="Keep tracks present in at least this share of a "
                                                           "segment's sampled frames.")
    c_min: float = Field(0.4, ge=0, le=1, description="Drop trees whose mean detection confidence is below this.")
    min_crown_px: float = Field(
        MIN_CROWN_PX, ge=0, le=4096,
        description="The smallest crown the motion reader reads, px (the smaller side of its box): given boxes "
                    "below it are refused, detected crowns below it are read but left out of the fusion "
                    "(trees.csv: small). Measured on the simulator: below it the per-tree error is at least "
                    "twice that of large crowns (docs/results.md, benchmarks/estimate/crown_size.py).")
    fusion: Literal["weighted", "expected", "mean", "max"] = Field(
        "weighted", description="How trees are fused: weighted: the seed's confidence-weighted mean; expected: each "
                                "reading weighed by its expected error (a reader that models it, as the shipped "
                                "default does); mean; max. With the default reader the interval is its calibrated "
                                "one whatever the fusion (but max).")
    camera: Literal["auto", "fixed", "moving"] = Field(
        "auto", description="fixed: one crop window per tree and segment; moving: a polynomial fit of the box "
                            "over the segment follows a vehicle's apparent motion; auto: moving when a tree's "
                            "box centre drifts by more than drift_frac of its width over the segment.")
    drift_frac: float = Field(0.15, ge=0, le=10, description="camera auto: drift (share of the box width) above "
                                                             "which a track is treated as seen from a moving camera.")
    fit_order: int = Field(2, ge=0, le=4, description="Polynomial order of the moving-camera box fit.")
    detect_every: int = Field(1, ge=1, le=20, description="Detect on every n-th sampled frame and reuse the "
                                                         "boxes in between (fixed cameras only; 1: every frame).")
    dark_luma: float = Field(25.0, ge=0, le=255, description="A segment whose frames' mean luma (Y, 0–255) is "
                                                             "below this is not read: too dark (night, a "
                                                             "covered lens).")
    min_contrast: float = Field(2.0, ge=0, le=128, description="A segment whose frames' luma standard deviation "
                                                              "is below this is not read: a blank or covered "
                                                              "view.")
    frozen_share: float = Field(0.8, gt=0, le=1, description="A segment at least this share of whose consecutive "
                                "frame pairs are unchanged is a frozen view (a stuck camera, a frozen stream) and "
                                "is not read (features.quality.unchanged_share).")
    batch: int = Field(16, ge=1, le=256, description="Trees per motion-model call.")
    threads: int = Field(2, ge=1, le=256, description="CPU threads of the motion model.")
    sort: SortConfig = Field(default_factory=SortConfig)
    crowns: CrownMapConfig = Field(default_factory=CrownMapConfig)
    detect: DetectConfig = Field(default_factory=DetectConfig)
