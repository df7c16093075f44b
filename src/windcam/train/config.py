"""Configuration of ``windcam train`` and ``windcam grid`` (SPEC §3; Table 4.4, Table A.3)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from windcam.config import StageConfig
from windcam.train.augment import AUGMENTATIONS, Augmentation

__all__ = ["GRID_TABLE_A3", "GridConfig", "TrainConfig"]

#: (lr, batch) pairs of the seed's grid search (Appendix A.3).
GRID_TABLE_A3: tuple[tuple[float, int], ...] = ((1e-3, 16), (1e-3, 32), (1e-4, 16), (1e-4, 32), (1e-5, 32))


class TrainConfig(StageConfig):
    """Every parameter of one training run; paths are relative to the YAML's folder."""

    dataset: str = Field(..., description="A built dataset folder (windcam dataset build).")
    model: str = Field("phase1-cnn", description="Registered model name (windcam models).")
    task: Literal["classification", "regression"] | None = Field(
        None, description="classification (8 classes, Table 4.1) or regression (km/h); default: "
                          "classification for phase1-cnn, regression for motion-cnn.")
    lr: float | None = Field(None, gt=0, le=1, description="Adam initial learning rate; default 1e-4 (Table 4.4), "
                                                       "3e-5 when fine-tuning (init).")
    betas: tuple[float, float] = Field((0.9, 0.999), description="Adam β1, β2.")
    weight_decay: float = Field(1e-4, ge=0, description="L2 weight decay (Adam's coupled decay).")
    batch_size: int = Field(32, ge=1, le=4096, description="Clips per batch.")
    max_epochs: int | None = Field(None, ge=1, le=10000, description="Epochs at most; default 50 (phase1-cnn), "
                                                                      "120 (motion-cnn), 15 when fine-tuning "
                                                                      "(init).")
    plateau_factor: float = Field(0.5, gt=0, lt=1, description="ReduceLROnPlateau factor.")
    plateau_patience: int = Field(3, ge=0, description="ReduceLROnPlateau patience, epochs.")
    early_stop_patience: int = Field(5, ge=1, description="Stop after this many epochs without improvement.")
    early_stop_min_delta: float = Field(1e-3, ge=0, description="Improvement of early_stop_metric that counts "
                                                               "(its own unit: loss, km/h or F1).")
    early_stop_metric: Literal["val_loss", "val_mae", "val_macro_f1"] | None = Field(
        None, description="What early stopping, the learning-rate plateau and best.safetensors watch on the "
                          "validation split: val_loss (the seed's rule), val_mae (km/h) or val_macro_f1 "
                          "(classification); default val_mae for regression, val_macro_f1 for classification.")
    huber_delta: float | None = Field(None, gt=0, description="Smooth-L1 δ, km/h; default 1 (phase1-cnn), "
                                                              "3.6 (motion-cnn).")
    class_weights: Literal["none", "balanced"] = Field(
        "none", description="Classification: weight each class's cross-entropy by none (the seed: 'no class "
                            "rebalancing') or balanced (n / (classes × the class's training clips), "
                            "sklearn's rule), which is what macro F1 rewards.")
    ordinal_sigma_bins: float | None = Field(
        None, gt=0, le=4, description="Classification: train on soft targets, a Gaussian over the bins centred "
                                      "on the true one with this σ in bins (neighbouring bins share the "
                                      "credit: the bins are ordered); default none, one-hot targets (the seed).")
    seed: int = Field(42, description="Seed of Python, NumPy and torch.")
    deterministic: bool = Field(True, description="torch deterministic algorithms.")
    workers: int = Field(0, ge=0, le=64, description="DataLoader worker processes (0 = in the main process).")
    threads: int | None = Field(None, ge=1, le=256, description="torch CPU threads (default: torch's choice).")
    device: Literal["auto", "cpu", "cuda"] = Field("auto", description="auto = CUDA when present.")
    epoch_clips: int | None = Field(
        None, ge=1, description="Clips per epoch (successive shuffled passes over the training split); default: one "
                                "pass. The seed's epochs held 26,800 clips: a smaller dataset keeps the schedule "
                                "of Table 4.4 (plateau and early-stopping patience, in epochs) by setting this.")
    max_train_clips: int | None = Field(None, ge=1, description="Use only the first N training clips "
                                                                "(quick runs); default all.")
    init: str | None = Field(None, description="Start from this model's weights (fine-tuning): a shipped motion "
                                               "model name (default, default-grey, default-moving) or a "
                                               ".safetensors checkpoint (relative to the config). Its model, "
                                               "task, clip sampling and flow channel must match the dataset's; "
                                               "its normalisation is kept. Default: random weights.")
    freeze_stem: bool = Field(False, description="Fine-tuning: keep conv 1 (the 7×7 stem reading the frames and "
                                                 "the flow channel) at the init model's weights; only the layers "
                                                 "above it learn.")
    augment: list[Augmentation] = Field(
        [], description="Label-preserving augmentation of the training clips, each applied to a random half of "
                        "every batch: " + "; ".join(f"{k}: {v}" for k, v in AUGMENTATIONS.items())
                        + ". Not in the seed's recipe; default none.")

    @model_validator(mode="after")
    def _task_fits(self) -> TrainConfig:
        if self.model.startswith("motion-cnn") and self.task == "classification":
            raise ValueError("motion-cnn is a regressor: task must be 'regression'")
        if self.freeze_stem and not self.init:
            raise ValueError("freeze_stem keeps the init model's stem: it needs init (a model to fine-tune)")
        if self.resolved_task == "regression" and (self.class_weights != "none" or self.ordinal_sigma_bins):
            raise ValueError("class_weights and ordinal_sigma_bins shape a classifier's loss; task is regression")
        if self.early_stop_metric == "val_macro_f1" and self.resolved_task == "regression":
            raise ValueError("early_stop_metric val_macro_f1 needs task classification; a regressor stops on "
                             "val_mae or val_loss")
        return self

    @property
    def resolved_task(self) -> str:
        return self.task or ("regression" if self.model.startswith("motion-cnn") else "classification")

    @property
    def resolved_stop_metric(self) -> str:
        return self.early_stop_metric or ("val_mae" if self.resolved_task == "regression" else "val_macro_f1")

    @property
    def resolved_lr(self) -> float:
        return self.lr or (3e-5 if self.init else 1e-4)

    @property
    def resolved_epochs(self) -> int:
        return self.max_epochs or (15 if self.init else 120 if self.model.startswith("motion-cnn") else 50)

    @property
    def resolved_delta(self) -> float:
        return self.huber_delta or (3.6 if self.model.startswith("motion-cnn") else 1.0)


class GridConfig(StageConfig):
    """``windcam grid``: one training config and the (lr, batch) pairs to try."""

    train: TrainConfig = Field(..., description="The base training run.")
    pairs: list[tuple[float, int]] = Field(list(GRID_TABLE_A3), min_length=1,
                                           description="(lr, batch) pairs; default Table A.3's five.")
