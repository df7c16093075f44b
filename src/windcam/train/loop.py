"""Training (SPEC §3, Table 4.4): Adam, ReduceLROnPlateau, early stopping, safe checkpoints.

A run writes to its folder ``history.csv`` (one row per epoch), ``training_curves.png``,
``best.safetensors`` (the best epoch by ``early_stop_metric``) and ``last.safetensors`` (the last epoch,
with the optimiser's state: ``resume=True`` continues from it). Every epoch seeds torch
from ``(seed, epoch)`` and shuffles with its own generator, so an interrupted run resumed
from ``last`` gives bit-identical weights on CPU.
"""

from __future__ import annotations

import csv
import hashlib
import logging
import math
import os
import random
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from windcam.clips import ClipSpec
from windcam.errors import CheckpointError, ConfigError
from windcam.models import build_model, model_entry, parameter_count
from windcam.models.checkpoint import Checkpoint, load_checkpoint, package_versions, save_checkpoint
from windcam.models.inputs import Norm, bin_centres_kmh
from windcam.progress import Progress, ProgressUpdate
from windcam.train.augment import augment_batch
from windcam.train.config import TrainConfig
from windcam.train.data import ClipDataset, dataset_config, read_norm
from windcam.train.losses import balanced_class_weights, classification_loss

logger = logging.getLogger(__name__)

__all__ = ["TrainResult", "bin_centres_kmh", "data_digest", "epoch_order", "resolve_device", "train"]

HISTORY_COLUMNS = ["epoch", "lr", "train_loss", "val_loss", "val_mae_kmh", "val_accuracy", "val_macro_f1",
                   "seconds", "train_clips_per_s"]
#: Each early-stopping metric as a score to lower: its history column and sign.
STOP_SCORES = {"val_loss": ("val_loss", 1.0), "val_mae": ("val_mae_kmh", 1.0), "val_macro_f1": ("val_macro_f1", -1.0)}


@dataclass(frozen=True)
class TrainResult:
    """A finished run: its best epoch by ``metric`` (and that epoch's validation loss);
    ``best_epoch`` 0: no epoch beat the ``init`` model, whose validation is ``init_val``."""

    out: Path
    best_epoch: int
    best_val_loss: float
    epochs: int
    history: list[dict[str, float]]
    stopped_early: bool
    metric: str = "val_loss"
    init_val: dict[str, float] | None = None

    @property
    def best_row(self) -> dict[str, float]:
        """The validation figures of the model in best.safetensors."""
        if self.best_epoch:
            return self.history[self.best_epoch - 1]
        return self.init_val or (self.history[-1] if self.history else {})


def resolve_device(name: str) -> str:
    import torch

    if name == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if name == "cuda" and not torch.cuda.is_available():
        raise ConfigError("device 'cuda' was asked for but torch sees no CUDA device", settings=("device",))
    return name


def data_digest(root: Path) -> str:
    """sha256 over the dataset's manifest, stats and build record (names the training data)."""
    h = hashlib.sha256()
    for name in ("clips_metadata.csv", "stats.json", "build.json"):
        p = root / name
        if p.is_file():
            h.update(name.encode() + b"\0" + p.read_bytes())
    return h.hexdigest()


def epoch_order(n: int, epoch_clips: int | None, *, seed: int, epoch: int) -> np.ndarray:
    """Clip indices of one epoch: ``epoch_clips`` (default ``n``) taken from successive
    permutations of the ``n`` training clips, drawn from (seed, epoch) alone."""
    rng = np.random.default_rng([seed, epoch])
    want = epoch_clips or n
    return np.concatenate([rng.permutation(n) for _ in range(-(-want // n))])[:want]


def _seed_all(seed: int) -> None:
    import torch

    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)


class _Run:
    """Everything one training run holds: data, model, optimiser, scheduler, bookkeeping."""

    def __init__(self, cfg: TrainConfig, root: Path, out: Path, base_dir: Path = Path(".")) -> None:
        import torch

        self.cfg, self.root, self.out = cfg, root, out
        self.task = cfg.resolved_task
        entry = model_entry(cfg.model)
        if self.task not in entry.tasks:
            raise ConfigError(f"model {cfg.model} does not do {self.task} (it does {', '.join(entry.tasks)})",
                              settings=("task",))
        self.device = resolve_device(cfg.device)
        if cfg.threads:
            torch.set_num_threads(cfg.threads)
        if cfg.deterministic and self.device == "cuda":
            os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")  # cuBLAS's condition for determinism
        torch.use_deterministic_algorithms(cfg.deterministic, warn_only=True)
        self.norm: Norm = read_norm(root, flow=entry.uses_flow)
        built = dataset_config(root)
        self.bins = tuple(built.bins_kmh)  # the dataset's own classes, stored in every checkpoint
        self.clip = built.clip.model_dump(mode="json")
        parent = _parent(cfg, base_dir, self.task, self.norm, built.clip) if cfg.init else None
        if parent is not None:
            self.norm = Norm.from_dict(parent.header["norm"])  # the weights expect the parent's input scaling
        self.train_ds = ClipDataset(root, "train", self.norm, task=self.task, bins_kmh=self.bins,
                                    limit=cfg.max_train_clips)
        self.val_ds = ClipDataset(root, "val", self.norm, task=self.task, bins_kmh=self.bins)
        in_channels = self.train_ds.shape[0]
        _seed_all(cfg.seed)
        self.model = build_model(cfg.model, in_channels=in_channels, task=self.task,
                                 bins_kmh=self.bins).to(self.device)
        self.in_channels = in_channels
        # what every checkpoint of the run repeats: computed once, not per save
        self.provenance = {"versions": package_versions(), "data_digest": data_digest(root), "dataset": str(root),
                           "train_config": cfg.model_dump(mode="json")}
        if parent is not None:
            self.model.load_state_dict({k: torch.from_numpy(v) for k, v in parent.model_state.items()})
            self.provenance["init"] = {"path": str(parent.path), "sha256": _sha256(parent.path)}
        if cfg.freeze_stem:
            for p in self.model.trunk.stem.parameters():
                p.requires_grad_(False)
        trainable = [p for p in self.model.parameters() if p.requires_grad]
        self.opt = torch.optim.Adam(trainable, lr=cfg.resolved_lr, betas=cfg.betas,
                                    weight_decay=cfg.weight_decay)
        self.sched = torch.optim.lr_scheduler.ReduceLROnPlateau(self.opt, mode="min", factor=cfg.plateau_factor,
                                                                patience=cfg.plateau_patience)
        if self.task == "classification":
            n_classes = len(self.bins) + 1
            weights = (balanced_class_weights(self.train_ds.class_id, n_classes)
                       if cfg.class_weights == "balanced" else None)
            self.loss_fn = classification_loss(n_classes=n_classes, class_weights=weights,
                                               sigma_bins=cfg.ordinal_sigma_bins)
        else:
            self.loss_fn = torch.nn.SmoothL1Loss(beta=cfg.resolved_delta)
        self.history: list[dict[str, float]] = []
        self.metric = cfg.resolved_stop_metric
        self.best_score, self.best_epoch, self.bad_epochs, self.epoch = math.inf, 0, 0, 0
        self.init_val: dict[str, float] | None = None  # the init model's validation (fine-tuning)

    # ---------------------------------------------------------------- epochs
    def _loader(self, ds: ClipDataset, order: np.ndarray | None) -> Any:
        import torch

        dataset: Any = ds  # map-style: __len__ and __getitem__, no torch base class
        return torch.utils.data.DataLoader(dataset, batch_size=self.cfg.batch_size, shuffle=False,
                                           sampler=None if order is None else order.tolist(),
                                           num_workers=self.cfg.workers, persistent_workers=False)

    def train_epoch(self, epoch: int, progress: Progress | None) -> tuple[float, float]:
        import torch

        torch.manual_seed(self.cfg.seed * 100003 + epoch)  # dropout of this epoch
        order = epoch_order(len(self.train_ds), self.cfg.epoch_clips, seed=self.cfg.seed, epoch=epoch)
        self.model.train()
        draws = torch.Generator().manual_seed(self.cfg.seed * 100019 + epoch)  # which clips are augmented
        n_frames = self.in_channels - (self.norm.flow_mean is not None)
        total, n, t0 = 0.0, 0, time.perf_counter()
        for x, y in self._loader(self.train_ds, order):
            if self.cfg.augment:
                x = augment_batch(x, self.cfg.augment, n_frames=n_frames, generator=draws)
            x, y = x.to(self.device), y.to(self.device)
            self.opt.zero_grad(set_to_none=True)
            loss = self.loss_fn(self.model(x), y)
            loss.backward()
            self.opt.step()
            total += float(loss.detach()) * len(y)
            n += len(y)
            if progress is not None:
                progress(ProgressUpdate(f"epoch {epoch}", n, len(order), {"loss": total / n}))
        return total / n, n / max(time.perf_counter() - t0, 1e-9)

    def predict(self, ds: ClipDataset) -> np.ndarray:
        """Raw outputs over a split: (N, classes) logits or (N,) km/h."""
        import torch

        self.model.eval()
        outs = []
        with torch.no_grad():
            for x, _ in self._loader(ds, None):
                outs.append(self.model(x.to(self.device)).float().cpu().numpy())
        return np.concatenate(outs)

    def validate(self) -> dict[str, float]:
        """``val_loss``, ``val_mae_kmh``, ``val_accuracy`` and ``val_macro_f1`` (NaN for a
        regressor) on the validation split."""
        import torch

        from windcam.evaluate.metrics import macro_f1

        out = self.predict(self.val_ds)
        target = self.val_ds.class_id if self.task == "classification" else self.val_ds.wind_kmh
        loss = float(self.loss_fn(torch.from_numpy(out), torch.from_numpy(target)))
        if self.task == "classification":
            pred_cls = out.argmax(axis=1)
            mae = float(np.abs(bin_centres_kmh(self.bins)[pred_cls] - self.val_ds.wind_kmh).mean())
            return {"val_loss": loss, "val_mae_kmh": mae, "val_accuracy": float((pred_cls == target).mean()),
                    "val_macro_f1": macro_f1(target, pred_cls, n_classes=len(self.bins) + 1)}
        return {"val_loss": loss, "val_mae_kmh": float(np.abs(out - target).mean()), "val_accuracy": math.nan,
                "val_macro_f1": math.nan}

    def score(self, row: dict[str, float]) -> float:
        """The epoch's early-stopping score (lower is better)."""
        column, sign = STOP_SCORES[self.metric]
        return sign * row[column]

    # ---------------------------------------------------------------- state
    def header(self) -> dict[str, Any]:
        cfg = self.cfg
        return {"model": cfg.model, "in_channels": self.in_channels, "task": self.task,
                "bins_kmh": list(self.bins), "norm": self.norm.to_dict(), "clip": self.clip,
                "uses_flow": self.norm.flow_mean is not None, "history": self.history,
                "best_epoch": self.best_epoch, "best_val_loss": self.best_val_loss,
                "early_stop": {"metric": self.metric, "best_score": self.best_score, "init_val": self.init_val},
                "parameters": parameter_count(self.model), **self.provenance}

    def save(self, name: str, *, with_optimiser: bool) -> None:
        tensors = {f"model.{k}": v for k, v in self.model.state_dict().items()}
        header = self.header()
        if with_optimiser:
            state = self.opt.state_dict()
            for idx, st in state["state"].items():
                for key, value in st.items():
                    tensors[f"optim.{idx}.{key}"] = value
            header["resume"] = {"epoch": self.epoch, "param_groups": state["param_groups"],
                                "scheduler": self.sched.state_dict(), "bad_epochs": self.bad_epochs}
        save_checkpoint(self.out / name, header, tensors)

    def restore(self, path: Path) -> None:
        import torch

        ck = load_checkpoint(path)
        h = ck.header
        if "resume" not in h:
            raise CheckpointError(f"{path} holds no optimiser state: only a run's last.safetensors can be resumed")
        if h["train_config"] != self.cfg.model_dump(mode="json"):
            raise CheckpointError(f"{path} was written by a different training config; resume needs the same one")
        self.model.load_state_dict({k: torch.from_numpy(v) for k, v in ck.model_state.items()})
        state: dict[str, Any] = {"state": {}, "param_groups": h["resume"]["param_groups"]}
        for key, value in ck.optim_tensors.items():
            idx, name = key.split(".", 1)
            state["state"].setdefault(int(idx), {})[name] = torch.from_numpy(value)
        self.opt.load_state_dict(state)
        self.sched.load_state_dict(h["resume"]["scheduler"])
        self.history = h["history"]
        self.epoch, self.bad_epochs = h["resume"]["epoch"], h["resume"]["bad_epochs"]
        self.best_epoch = h["best_epoch"]
        self.best_score = h.get("early_stop", {}).get("best_score", h["best_val_loss"])
        self.init_val = h.get("early_stop", {}).get("init_val")

    @property
    def best_val_loss(self) -> float:
        if self.best_epoch:
            return self.history[self.best_epoch - 1]["val_loss"]
        return self.init_val["val_loss"] if self.init_val else math.inf

    def start_from_init(self) -> None:
        """Fine-tuning: score the init model first, so that best.safetensors stays the parent
        unless an epoch beats it (a fine-tune never hands back a worse model than it got)."""
        self.init_val = self.validate()
        self.best_score = self.score(self.init_val)
        self.save("best.safetensors", with_optimiser=False)
        logger.info("init model: val %.4f (MAE %.2f km/h)", self.init_val["val_loss"], self.init_val["val_mae_kmh"])


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _flow_of(norm: dict[str, Any]) -> dict[str, Any] | None:
    """The flow channel's parameters, defaults filled in and the thread count left out (it
    does not change the values)."""
    from windcam.features.flow import FlowParams

    params = norm.get("flow_params")
    return None if params is None else FlowParams(**params).model_dump(exclude={"threads"})


def _parent(cfg: TrainConfig, base_dir: Path, task: str, norm: Norm, clip: ClipSpec) -> Checkpoint:
    """The checkpoint ``cfg.init`` names, checked against this run: same model, task, clip
    sampling and flow channel (its weights read clips cut and scaled as its own were)."""
    from windcam.models.shipped import SHIPPED_MOTION, resolve_motion_model

    name = str(cfg.init)
    path = resolve_motion_model(name, "torch")[1] if name in SHIPPED_MOTION else (base_dir / name).resolve()
    if not path.is_file():
        raise CheckpointError(f"init checkpoint {path} does not exist", settings=("init",))
    ck = load_checkpoint(path)
    h = ck.header
    if h.get("model") == "motion-gbm":
        raise CheckpointError(f"init {name!r} ({path}) is a gradient-boosted reader, which windcam train does not "
                              "fine-tune (it is refitted by benchmarks/motion/run_gbm.sh); start from the shipped "
                              "CNN, default-cnn (init)", settings=("init",))
    problems = []
    if h.get("model") != cfg.model:
        problems.append(f"model {h.get('model')!r}, this run {cfg.model!r}")
    if h.get("task") != task:
        problems.append(f"task {h.get('task')!r}, this run {task!r}")
    if not ClipSpec.model_validate(h.get("clip", {})).same_sampling(clip):
        problems.append("a different clip sampling than the dataset's")
    if _flow_of(h.get("norm") or {}) != _flow_of(norm.to_dict()):
        problems.append("a different flow channel than the dataset's (flow params)")
    if problems:
        raise CheckpointError(f"init checkpoint {path} cannot start this run: it has " + "; ".join(problems),
                              settings=("init",))
    return ck


def _write_history(out: Path, history: list[dict[str, float]]) -> None:
    from windcam.io import atomic_path

    with atomic_path(out / "history.csv") as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, HISTORY_COLUMNS, lineterminator="\n")
        w.writeheader()
        w.writerows(history)


def train(cfg: TrainConfig, out: str | Path, *, base_dir: str | Path = ".", resume: bool = False,
          progress: Progress | None = None) -> TrainResult:
    """Train one model as ``cfg`` says, writing checkpoints and history to ``out``.

    With ``resume``, continue from ``out/last.safetensors`` (same config required).
    """
    from windcam.train.plots import plot_history

    root = (Path(base_dir) / cfg.dataset).resolve()
    from windcam.io import check_out_folder

    out = check_out_folder(out, what="training run")
    run = _Run(cfg, root, out, Path(base_dir))  # reads the dataset: nothing is written before it is found sound
    out.mkdir(parents=True, exist_ok=True)
    if resume:
        if not (out / "last.safetensors").is_file():
            raise CheckpointError(f"nothing to resume: {out / 'last.safetensors'} does not exist")
        run.restore(out / "last.safetensors")
    elif (out / "last.safetensors").exists():
        raise ConfigError(f"{out} already holds a training run: continue it (resume) or choose another folder "
                          "(out)", settings=("resume", "out"))
    elif cfg.init:
        run.start_from_init()
    stopped = run.bad_epochs >= cfg.early_stop_patience
    while run.epoch < cfg.resolved_epochs and not stopped:
        epoch = run.epoch + 1
        t0 = time.perf_counter()
        train_loss, speed = run.train_epoch(epoch, progress)
        val = run.validate()
        score = run.score(val)
        run.sched.step(score)
        run.epoch = epoch
        run.history.append({"epoch": epoch, "lr": run.opt.param_groups[0]["lr"], "train_loss": train_loss, **val,
                            "seconds": time.perf_counter() - t0, "train_clips_per_s": speed})
        if score < run.best_score - cfg.early_stop_min_delta:
            run.best_score, run.best_epoch, run.bad_epochs = score, epoch, 0
            run.save("best.safetensors", with_optimiser=False)
        else:
            run.bad_epochs += 1
        stopped = run.bad_epochs >= cfg.early_stop_patience
        run.save("last.safetensors", with_optimiser=True)
        _write_history(out, run.history)
        logger.info("epoch %d: train %.4f val %.4f (MAE %.2f km/h, macro F1 %.3f)", epoch, train_loss,
                    val["val_loss"], val["val_mae_kmh"], val["val_macro_f1"])
        if progress is not None:
            progress(ProgressUpdate("overall", epoch, cfg.resolved_epochs,
                                    {"val_loss": val["val_loss"], "val_mae_kmh": val["val_mae_kmh"]}))
    plot_history(run.history, out / "training_curves.png", task=run.task)
    if cfg.init and run.best_epoch == 0:
        logger.warning("no epoch beat the init model on the validation split (%s %.4g): best.safetensors holds "
                       "it unchanged", run.metric, abs(run.best_score))
    return TrainResult(out, run.best_epoch, run.best_val_loss, run.epoch, run.history, stopped, run.metric,
                       run.init_val)


