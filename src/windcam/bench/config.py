"""Configuration of ``windcam bench``: one section per stage, a preset per size.

``--size tiny|cpu|full`` picks a preset (:data:`SIZES`); ``--config bench.yaml`` replaces
any of its values (nested keys, unknown keys rejected). Each stage's cache key is the
hash of the sections it reads (:data:`windcam.bench.stages.STAGES`), so changing one value
reruns only the stages downstream of it.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Literal

from pydantic import Field

from windcam.clips.spec import ClipSpec
from windcam.config import StageConfig, validate_config
from windcam.errors import ConfigError
from windcam.estimate.config import EstimateConfig
from windcam.sim.config import SimConfig
from windcam.train.augment import Augmentation
from windcam.train.config import GRID_TABLE_A3, TrainConfig

__all__ = ["SIZES", "BenchConfig", "load_bench_config"]

Size = Literal["tiny", "cpu", "full"]


class Phase1DataConfig(StageConfig):
    """The Phase-1 clips (§4.2.2–4.2.3): each session's crown crop (the simulator's
    sidecar), 1 s stride, split by day; the flow channel stored at build time."""

    clip: ClipSpec = Field(default_factory=lambda: ClipSpec(out_size=112), description="Clip sampling and size.")
    blur_threshold: float = Field(0.0, ge=0, description="Laplacian-variance filter (0: off, as estimate's crops).")


class TrainSection(StageConfig):
    """Training of every model (Table 4.4 recipe; only the budget is set here)."""

    epoch_clips: int | None = Field(None, ge=1, description="Clips per epoch (None: one pass, as the seed).")
    max_epochs_phase1: int = Field(50, ge=1, description="phase1-cnn epochs at most (Table 4.4: 50).")
    max_epochs_motion: int = Field(120, ge=1, description="motion-cnn epochs at most (§4.3.5: 120).")
    threads: int = Field(2, ge=1, le=256, description="torch CPU threads per run.")
    device: Literal["auto", "cpu", "cuda"] = Field("auto", description="auto = CUDA when present.")
    classifier_class_weights: Literal["none", "balanced"] = Field(
        TrainConfig.model_fields["class_weights"].default,
        description="The Phase-1 classifier's class_weights (windcam train; none: the seed's loss).")
    classifier_ordinal_sigma_bins: float | None = Field(
        TrainConfig.model_fields["ordinal_sigma_bins"].default, gt=0, le=4,
        description="The Phase-1 classifier's ordinal_sigma_bins (windcam train; none: one-hot targets, the seed's).")
    classifier_augment: list[Augmentation] = Field(
        list(TrainConfig.model_fields["augment"].default),
        description="The Phase-1 classifier's augment (windcam train; []: the clips as cut, the seed's).")


class GridSection(StageConfig):
    """The (lr, batch) grid of Table A.3 on the Phase-1 regressor."""

    enabled: bool = Field(True, description="Run the grid.")
    pairs: list[tuple[float, int]] = Field(list(GRID_TABLE_A3), min_length=1, description="(lr, batch) pairs.")
    max_epochs: int = Field(50, ge=1, description="Epochs at most per grid run.")


class DetectorSection(StageConfig):
    """The crown detector, fine-tuned on the Phase-2 footage's earlier (train) days."""

    start: str = Field("default", description="Weights to fine-tune ('default': the shipped tree-yolov8n, as the "
                                              "seed fine-tuned pretrained YOLOv8-s) or an architecture .yaml.")
    epochs: int = Field(100, ge=1, description="Training epochs (seed: 100).")
    imgsz: int = Field(640, ge=32, description="Training and inference size, px (seed: 640).")
    frame_every_s: float = Field(2.0, gt=0, description="One annotated frame every this many seconds of footage.")


class Phase2Section(StageConfig):
    """Phase 2 (§4.3): the campaign (the fixed camera and the constant-speed vehicle share
    its days and station), its day split and the pipeline settings."""

    sim: SimConfig = Field(default_factory=lambda: SimConfig(preset="phase2"), description="The campaign "
                           "(vehicle_speed_mps is set per camera).")
    vehicle_speed_mps: float = Field(6.0, gt=0, le=40, description="The vehicle campaign's speed, m/s.")
    split: tuple[float, float, float] = Field((0.4, 0.3, 0.3), description="Days for the detector (earliest), "
                                              "validation and test (final), Table 4.5.")
    estimate: EstimateConfig = Field(default_factory=EstimateConfig, description="Pipeline settings.")
    reader: str = Field("default", min_length=1, description="The shipped reader (or a model file) scored beside "
                        "the models this run trains, on the same crowns (Table 5.4's shipped-reader rows).")
    c_min_sweep: list[float] = Field([0.3, 0.4, 0.5, 0.6, 0.7], min_length=1, description="c_min values swept.")


class BenchConfig(StageConfig):
    """Every parameter of one ``windcam bench`` run."""

    phase1: SimConfig = Field(default_factory=lambda: SimConfig(preset="phase1"),
                              description="The Phase-1-like campaign (one tree per session, tripod).")
    phase1_data: Phase1DataConfig = Field(default_factory=Phase1DataConfig)
    train: TrainSection = Field(default_factory=TrainSection)
    grid: GridSection = Field(default_factory=GridSection)
    detector: DetectorSection = Field(default_factory=DetectorSection)
    phase2: Phase2Section = Field(default_factory=Phase2Section)
    n_boot: int = Field(2000, ge=100, le=100000, description="Bootstrap resamples of every interval.")


_PHASE1 = {"preset": "phase1", "crop_sidecar": True, "species": ["broadleaf", "conifer", "slender", "spruce", "palm"],
           "leaf_density_range": [0.0, 1.0], "day_mean_range_kmh": [2, 50]}
_PHASE2 = {"preset": "phase2", "fps": 30}

#: The three sizes. ``tiny``: the test suite's end-to-end run (< 5 min on 2 cores; fills
#: every table, says nothing about accuracy). ``cpu``: the committed docs/results.md run
#: (about an hour on 2 cores). ``full``: the seed's scale (meant for a GPU).
SIZES: dict[str, dict[str, Any]] = {
    "tiny": {
        "phase1": {**_PHASE1, "days": 8, "minutes": 0.08, "seed": 5, "width": 192, "height": 144, "fps": 15,
                   "split": [4, 2, 2]},
        "phase1_data": {"clip": {"out_size": 32}},
        "train": {"epoch_clips": 64, "max_epochs_phase1": 2, "max_epochs_motion": 2, "threads": 2},
        "grid": {"pairs": [[1e-3, 16], [1e-4, 16]], "max_epochs": 1},
        "detector": {"epochs": 1, "imgsz": 160, "frame_every_s": 3.0},
        "phase2": {"sim": {**_PHASE2, "days": 6, "minutes": 0.1, "seed": 6, "width": 320, "height": 180,
                           "fps": 15, "n_trees": 3},
                   "split": [2, 2, 2], "c_min_sweep": [0.3, 0.5]},
        "n_boot": 200,
    },
    "cpu": {
        "phase1": {**_PHASE1, "days": 200, "minutes": 0.12, "seed": 41, "width": 480, "height": 360,
                   "start_date": "2023-01-01", "end_date": "2024-12-31"},
        "phase1_data": {"clip": {"out_size": 112}},
        "train": {"epoch_clips": 4000, "max_epochs_phase1": 25, "max_epochs_motion": 30, "threads": 2},
        "grid": {"max_epochs": 6},
        "detector": {"epochs": 8, "imgsz": 320, "frame_every_s": 4.0},
        # seed 909: the 8 test days' mean winds span every regime of Table 5.5 (checked on the
        # day plan, windcam.sim.run.plan_days, before anything was rendered or scored)
        "phase2": {"sim": {**_PHASE2, "days": 24, "minutes": 0.5, "seed": 909, "width": 640, "height": 360,
                           "start_date": "2025-07-01", "end_date": "2025-12-31"},
                   "split": [0.34, 0.33, 0.33]},
    },
    "full": {
        "phase1": {**_PHASE1, "days": 14, "minutes": 60.0,
                   "seed": 42, "width": 1920, "height": 1080, "fps": 60},
        "phase1_data": {"clip": {"out_size": 224}, "blur_threshold": 80.0},
        "phase2": {"sim": {**_PHASE2, "days": 14, "minutes": 30.0, "seed": 906, "width": 1920, "height": 1080,
                           "fps": 60}},
    },
}


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def load_bench_config(size: Size = "tiny", path: str | Path | None = None) -> BenchConfig:
    """The preset of ``size``, with the values of the YAML file ``path`` (if any) replacing its own."""
    import yaml

    if size not in SIZES:
        raise ConfigError(f"bench size must be one of {', '.join(SIZES)}, got {size!r}", settings=("size",))
    data = SIZES[size]
    source = f"bench preset {size!r}"
    if path is not None:
        path = Path(path)
        try:
            over = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
        except OSError as exc:
            raise ConfigError(f"{path}: cannot read config file ({exc.strerror or exc})") from None
        except yaml.YAMLError as exc:
            raise ConfigError(f"{path}: not valid YAML ({exc})") from None
        if not isinstance(over, dict):
            raise ConfigError(f"{path}: expected a mapping of keys to values, got {type(over).__name__}")
        data, source = _merge(data, over), str(path)
    return validate_config(BenchConfig, data, source=source)
