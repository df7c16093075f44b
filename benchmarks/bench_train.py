"""Training and inference speed of phase1-cnn and motion-cnn on 2 threads (issue #10).

- **training**: clips/s of a full Adam step (forward, backward, update) at batch 32, from
  scratch and fine-tuning the shipped weights with ``freeze_stem`` (conv 1 frozen: no
  backward pass through it; a fine-tune without it costs what training from scratch does);
- **loader**: clips/s of the training loader (memory-mapped uint8 clip → z-scored tensor),
  with the flow channel read from ``flow/`` (stored at build time) and computed at load
  time, against the model's training clips/s timed in the same run (target: loader ≥ 3×);
- **inference**: ms per clip at batch 1 in PyTorch and ONNX Runtime (target: motion-cnn ≤
  15 ms/clip); the ratio ORT / PyTorch is printed.

All on synthetic clips of the seed's size (20 × 224 × 224) written to a temporary dataset.

    python benchmarks/bench_train.py [--size 224] [--repeat 5]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parent.parent))
from tests.tiny_dataset import make_dataset

from _util import best_of, machine
from windcam.clips import BINS_KMH, ClipSpec
from windcam.dataset.flow import add_flow
from windcam.models import create_model
from windcam.models.backend import OnnxBackend, TorchBackend, export_onnx
from windcam.models.checkpoint import save_checkpoint
from windcam.train.data import ClipDataset, read_norm

THREADS = 2


def train_speed(name: str, size: int, batch: int = 32, steps: int = 3, *, freeze_stem: bool = False) -> float:
    model = create_model(name, task="regression")
    if freeze_stem:  # as windcam.train.loop does for freeze_stem: true
        for p in model.trunk.stem.parameters():
            p.requires_grad_(False)
    opt = torch.optim.Adam([p for p in model.parameters() if p.requires_grad], lr=1e-4)
    x, y = torch.randn(batch, model.in_channels, size, size), torch.rand(batch) * 40
    loss_fn = torch.nn.SmoothL1Loss()

    def step() -> None:
        opt.zero_grad()
        loss_fn(model(x), y).backward()
        opt.step()

    step()
    return batch / best_of(step, repeat=steps)


def loader_speed(ds: ClipDataset, n: int) -> float:
    t0 = time.perf_counter()
    for i in range(n):
        ds[i % len(ds)]
    return n / (time.perf_counter() - t0)


def inference_ms(root: Path, name: str, size: int, repeat: int) -> tuple[float, float]:
    model = create_model(name, task="regression").eval()
    channels = model.in_channels
    header = {"model": name, "in_channels": channels, "task": "regression", "bins_kmh": list(BINS_KMH),
              "norm": {"mean": 0.5, "std": 0.2}, "clip": ClipSpec(out_size=size).model_dump()}
    path = save_checkpoint(root / f"{name}.safetensors", header,
                           {f"model.{k}": v for k, v in model.state_dict().items()})
    export_onnx(path)
    x = np.random.default_rng(0).normal(size=(1, channels, size, size)).astype(np.float32)
    pt, ort = TorchBackend(path, threads=THREADS), OnnxBackend(path.with_suffix(".onnx"), threads=THREADS)
    pt(x), ort(x)
    return best_of(lambda: pt(x), repeat=repeat) * 1e3, best_of(lambda: ort(x), repeat=repeat) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--size", type=int, default=224)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    torch.set_num_threads(THREADS)
    print(f"machine: {machine()}, torch {torch.__version__}, {THREADS} threads, clips 20 x {args.size}^2")
    with tempfile.TemporaryDirectory() as tmp:
        import tests.tiny_dataset as tiny

        tiny.SIZE = args.size
        root = make_dataset(Path(tmp) / "ds", days=3, per_day=24)
        add_flow(root)
        for name, flow in (("phase1-cnn", False), ("motion-cnn", True)):
            train = train_speed(name, args.size)
            norm = read_norm(root, flow=flow)
            stored = loader_speed(ClipDataset(root, "train", norm, task="regression", bins_kmh=(5.0,)), 48)
            frozen = train_speed(name, args.size, freeze_stem=True)
            line = (f"{name}: training {train:6.1f} clips/s (batch 32), fine-tuning with freeze_stem "
                    f"{frozen:6.1f} clips/s ({frozen / train:.2f}x); loader {stored:7.1f} clips/s "
                    f"= {stored / train:.1f}x training")
            if flow:
                live = loader_speed(ClipDataset(root, "train", norm, task="regression", bins_kmh=(5.0,),
                                                flow_source="load"), 24)
                line += f" (flow computed at load time instead: {live:.1f} clips/s = {live / train:.2f}x)"
            print(line + f" -> {'PASS' if stored >= 3 * train else 'FAIL'} (target loader >= 3x)")
            pt, ort = inference_ms(Path(tmp), name, args.size, args.repeat)
            verdict = f" -> {'PASS' if ort <= 15 else 'FAIL'} (target <= 15 ms)" if flow else ""
            print(f"{name}: inference {pt:6.1f} ms/clip PyTorch, {ort:6.1f} ms/clip ONNX Runtime "
                  f"(ORT/PyTorch {ort / pt:.2f}){verdict}")


if __name__ == "__main__":
    main()
