"""Configuration of a dataset build (SPEC §2; defaults from the seed, §4.2.2–4.2.3)."""

from __future__ import annotations

from pydantic import Field, field_validator, model_validator

from windcam.clips.windows import BINS_KMH
from windcam.config import StageConfig

__all__ = ["DatasetConfig"]


class DatasetConfig(StageConfig):
    """Inputs and every parameter of ``windcam dataset build``. Paths are relative to the
    YAML file's folder."""

    videos: list[str] = Field(..., min_length=1, description="Video files or glob patterns.")
    station: list[str] = Field(..., min_length=1, description="Station files (any format windcam reads) or globs.")
    lst_offset_h: float | None = Field(None, ge=-12, le=14,
                                       description="LST offset for station files without coordinates, hours.")
    max_gap_s: float | None = Field(None, gt=0, description="Longest label gap bridged, s; default 2 x cadence.")
    name_pattern: str | None = Field(None, description="strftime pattern of the file-name stem (UTC); default: "
                                     "the built-in patterns (20240501T093512Z, 2024-05-01_09-35-12, ...).")
    start_times: dict[str, str] = Field(default_factory=dict,
                                        description="File name (or path) -> ISO-8601 UTC start, for names without one.")
    clip_s: float = Field(2.7, gt=0, le=60, description="Clip length, s.")
    stride_s: float = Field(1.0, gt=0, le=600, description="Clip stride, s (= clip_s for disjoint Phase 2 segments).")
    frames: int = Field(20, ge=2, le=256, description="Equally spaced frames per clip.")
    crop_xyxy: tuple[int, int, int, int] | None = Field(
        None, description="Crop box x1,y1,x2,y2 in source pixels; default: a crop_size box centred, clamped.")
    crop_size: tuple[int, int] = Field((1280, 720), description="Width, height of the default centred crop, px.")
    out_size: int = Field(224, ge=16, le=1024, description="Output frame size (square), px.")
    blur_threshold: float = Field(80.0, ge=0, description="Drop if the Laplacian variance of the first frame is below.")
    occlusion_delta: int = Field(20, ge=0, le=255, description="Grey-level change that counts a pixel as changed.")
    occlusion_frac: float = Field(0.4, gt=0, le=1, description="Drop if more than this share of pixels changes "
                                  "between two consecutive sampled frames.")
    bins_kmh: tuple[float, ...] = Field(BINS_KMH, description="Upper bin edges, km/h (Table 4.1).")
    split: tuple[float, float, float] = Field(
        (9, 2, 3), description="Train/val/test by recording day: day counts (when they add up to the number of "
                               "days) or proportions.")
    seed: int = Field(42, ge=0, description="Seed for any random choice (the build itself makes none).")
    decode_threads: int = Field(0, ge=0, le=64, description="Decoder threads per video (0 = FFmpeg's choice).")

    @field_validator("bins_kmh")
    @classmethod
    def _increasing(cls, v: tuple[float, ...]) -> tuple[float, ...]:
        if any(b <= a for a, b in zip(v, v[1:], strict=False)):
            raise ValueError(f"bin edges must increase, got {v}")
        return v

    @model_validator(mode="after")
    def _split(self) -> DatasetConfig:
        if any(x < 0 for x in self.split) or sum(self.split) <= 0:
            raise ValueError(f"split must be three non-negative numbers with a positive sum, got {self.split}")
        return self
