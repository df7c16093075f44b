"""Configuration of the scene simulator (``windcam sim``); every flag has a field here."""

from __future__ import annotations

import datetime as dt
from pathlib import Path
from typing import Any, Literal

from pydantic import Field, field_validator, model_validator

from windcam.clips.spec import ClipSpec
from windcam.config import StageConfig
from windcam.sim.look import RandomizeConfig, X264Preset

__all__ = ["PRESET_DEFAULTS", "SimConfig", "StationSimConfig"]

Preset = Literal["phase1", "phase2", "vehicle-turns", "photo"]
SpeciesName = Literal["broadleaf", "conifer", "slender", "spruce", "palm"]

#: Defaults that depend on the preset (used where a field is left as None).
PRESET_DEFAULTS: dict[str, dict[str, object]] = {
    "phase1": {"fps": 30.0, "n_trees": 1, "species": ["broadleaf"], "vehicle_speed_mps": 0.0},
    "phase2": {"fps": 60.0, "n_trees": 8, "species": ["broadleaf", "conifer", "slender"], "vehicle_speed_mps": 6.0},
    "vehicle-turns": {"fps": 60.0, "n_trees": 8, "species": ["broadleaf", "conifer", "slender"],
                      "vehicle_speed_mps": 6.0},
    "photo": {"fps": 30.0, "n_trees": 12, "species": ["broadleaf"], "vehicle_speed_mps": 0.0},
}


class StationSimConfig(StageConfig):
    """The simulated weather station some kilometres from the trees."""

    climate_id: str = Field("7099999", description="Climate id written to the ECCC file.")
    name: str = Field("WINDCAM SIM STATION", description="Station name in the ECCC file.")
    province: str = Field("ON", description="Province code in the ECCC file name.")
    lat: float = Field(45.32, ge=-90, le=90, description="Latitude, degrees (sets the LST offset).")
    lon: float = Field(-75.67, ge=-180, le=180, description="Longitude, degrees.")
    averaging_min: Literal[2, 10] = Field(10, description="Minutes averaged before each hour (ECCC: 2 or 10).")
    offset_range: tuple[float, float] = Field(
        (0.10, 0.20), description="Amplitude range of the slowly varying relative offset from the trees' wind.")
    turbulence_intensity: float = Field(0.15, ge=0, le=0.6, description="The station's own turbulence intensity.")
    missing_hours_frac: float = Field(0.0, ge=0, le=0.9, description="Share of hours written as missing (M).")
    exposure: float = Field(1.0, gt=0, le=5, description="The station's wind ÷ the trees' on average: above 1 for "
                                                         "an open station (an airport mast at 10 m) and sheltered "
                                                         "or lower trees, below 1 the other way round. What a "
                                                         "site calibration learns.")


class SimConfig(StageConfig):
    """A synthetic recording campaign: days, sessions, trees, camera, station."""

    preset: Preset = Field("phase1", description="phase1: tripod, one tree; phase2: vehicle, 3-12 crowns; "
                           "vehicle-turns: phase2 with turns and speed changes; photo: animate the vegetation of "
                           "a real still (backdrop).")
    backdrop: Path | None = Field(None, description="photo preset: an image, or a video whose first frame is used.")
    days: int = Field(3, ge=1, le=2000, description="Recording days (non-consecutive, across the season).")
    minutes: float = Field(3.0, gt=0, le=240, description="Length of each session, minutes.")
    sessions_per_day: int = Field(1, ge=1, le=8, description="Sessions on each recording day, each at its own hour "
                                  "(09–16 UTC) with its own scene and look: a webcam filming through the day.")
    seed: int = Field(42, ge=0, description="Seed of every random choice.")
    fps: float | None = Field(None, gt=0, le=240, description="Frame rate; default: drawn per session from "
                                                             "randomize.fps (or 30 / 60 with randomize off).")
    width: int = Field(1280, ge=64, le=7680, description="Frame width, pixels (even).")
    height: int = Field(720, ge=64, le=4320, description="Frame height, pixels (even).")
    species: list[SpeciesName] | None = Field(
        None, description="Species to draw trees from; default broadleaf (phase1) or all.")
    leaf_density_range: tuple[float, float] = Field(
        (0.0, 1.0), description="Leaf density on the first and last recording day (0 bare, 1 full leaf).")
    turbulence_intensity: float = Field(0.2, ge=0.0, le=0.6, description="σ_u / U at the trees.")
    tree_correlation: float = Field(0.7, ge=0.0, le=1.0, description="Share of turbulence common to two trees.")
    n_trees: int | None = Field(None, ge=1, le=12, description="Trees in view (phase2 target; phase1: 1).")
    same_tree: bool = Field(False, description="phase1: one tree on one tripod spot for the whole campaign (the "
                                               "seed's Phase 1): its species, shape and placement are drawn once; "
                                               "leaf density, wind and the look still change per session.")
    crop_sidecar: bool = Field(False, description="phase1: write each video's crop — the crown's median box over "
                                                  "the session padded by clip.crop_margin — into its JSON sidecar, "
                                                  "so a dataset built from it holds per-tree crops like the "
                                                  "estimate's (the training data of a motion model).")
    start_date: dt.date = Field(dt.date(2024, 1, 15), description="First possible recording day.")
    end_date: dt.date = Field(dt.date(2024, 6, 20), description="Last possible recording day.")
    day_mean_range_kmh: tuple[float, float] = Field(
        (1.5, 45.0), description="Range spanned by the recording days' mean wind, km/h.")
    vogel_exponent: float = Field(-0.7, ge=-1.5, le=0.0, description="Drag ∝ U^(2+V) reconfiguration exponent.")
    vehicle_speed_mps: float | None = Field(None, ge=0, le=40, description="Vehicle speed, m/s (0: fixed camera).")
    occluders_per_min: float = Field(0.5, ge=0, le=20, description="Passers-by per minute (phase1 quality tests).")
    defocus_per_min: float = Field(0.5, ge=0, le=20, description="Defocus episodes per minute.")
    noise_sigma: float | None = Field(None, ge=0, le=20, description="Sensor noise, grey levels (1σ); default: "
                                                                     "drawn from randomize.noise_sigma.")
    crf: int | None = Field(None, ge=0, le=51, description="x264 constant rate factor; default: drawn from "
                                                           "randomize.crf.")
    x264_preset: X264Preset | None = Field(None, description="x264 speed preset; default: drawn from "
                                                             "randomize.x264_presets.")
    deblock: bool = Field(True, description="x264 loop filter on, strength +2 (real cameras' encoders deblock; "
                                            "ultrafast alone does not, which leaves 8-px block edges: blockiness "
                                            "up to 1.4 vs 0.93-1.05).")
    threads: int = Field(1, ge=1, le=64, description="Encoder threads.")
    station: StationSimConfig = Field(default_factory=StationSimConfig)
    randomize: RandomizeConfig = Field(default_factory=RandomizeConfig,
                                       description="Per-session ranges of look, camera and encoding.")
    clip: ClipSpec = Field(default_factory=ClipSpec,
                           description="Windows of the truth and the floor: the ClipSpec your dataset uses.")
    split: tuple[float, float, float] = Field(
        (9, 2, 3), description="Train/val/test by recording day for --export-yolo: the dataset build's rule "
                               "(day counts when they add up, else proportions), so test days stay unseen.")

    @field_validator("width", "height")
    @classmethod
    def _even(cls, v: int) -> int:
        if v % 2:
            raise ValueError(f"frame sizes must be even numbers (yuv420p video), got {v}")
        return v

    @field_validator("leaf_density_range")
    @classmethod
    def _densities(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not all(0.0 <= d <= 1.0 for d in v):
            raise ValueError(f"leaf densities must lie in [0, 1] (0 bare, 1 full leaf), got {list(v)}")
        return v

    @model_validator(mode="after")
    def _dates(self) -> SimConfig:
        if self.end_date <= self.start_date:
            raise ValueError(f"end_date {self.end_date} must be after start_date {self.start_date}")
        span = (self.end_date - self.start_date).days + 1
        if self.days > span:
            raise ValueError(f"days = {self.days}, but start_date {self.start_date} .. end_date {self.end_date} "
                             f"holds only {span} days; give fewer days or a longer span")
        lo, hi = self.day_mean_range_kmh
        if not 0 <= lo <= hi:
            raise ValueError(f"day_mean_range_kmh must satisfy 0 <= low <= high, got {self.day_mean_range_kmh}")
        if self.preset == "photo" and self.backdrop is None:
            raise ValueError("preset photo animates a real still: give backdrop (an image or a video)")
        if self.preset == "phase1" and self.n_trees not in (None, 1):
            raise ValueError(f"n_trees = {self.n_trees}: phase1 films one tree; n_trees applies to phase2 and "
                             "vehicle-turns")
        return self

    def x264_options(self) -> dict[str, str]:
        """libx264 options beyond preset and CRF (the loop filter, see ``deblock``)."""
        return {"deblock": "2:2"} if self.deblock else {}

    def resolved(self, key: str) -> Any:
        """A preset-dependent field: its value, or the preset's default when left as None."""
        value = getattr(self, key)
        return PRESET_DEFAULTS[self.preset][key] if value is None else value
