"""A tiny synthetic dataset in the layout `windcam dataset build` writes, whose label is in
the motion: a random texture drifts by ``wind_kmh / 10`` px per sampled frame."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from windcam.clips import class_ids

SIZE, FRAMES = 32, 20


def clip_for(rng: np.random.Generator, wind_kmh: float) -> np.ndarray:
    texture = rng.integers(0, 256, (SIZE * 3, SIZE * 3)).astype(np.float32)
    texture = (texture + np.roll(texture, 1, 0) + np.roll(texture, 1, 1)) / 3
    step = wind_kmh / 10.0
    frames = [texture[SIZE: 2 * SIZE, int(round(SIZE + k * step)) % SIZE: int(round(SIZE + k * step)) % SIZE + SIZE]
              for k in range(FRAMES)]
    return np.clip(np.stack(frames), 0, 255).astype(np.uint8)


def make_dataset(root: Path, *, days: int = 6, per_day: int = 12, seed: int = 0) -> Path:
    rng = np.random.default_rng(seed)
    rows, pix = [], []
    splits = ["train"] * (days - 2) + ["val", "test"]
    for d in range(days):
        split = splits[d]
        (root / split).mkdir(parents=True, exist_ok=True)
        for k in range(per_day):
            wind = float(rng.uniform(0, 45))
            clip = clip_for(rng, wind)
            name = f"clip_202401{d + 1:02d}_{k:06d}.npy"
            np.save(root / split / name, clip)
            if split == "train":
                pix.append(clip)
            rows.append({"filename": name, "split": split, "t_mid_utc": f"2024-01-{d + 1:02d}T12:00:{k:02d}Z",
                         "wind_kmh": round(wind, 3), "class_id": int(class_ids(np.array([wind]))[0]),
                         "video": f"v{d}.mp4", "start_pts_s": float(k), "start_frame": k * 30, "blur_var": 500.0,
                         "occlusion_frac": 0.0, "day": f"2024-01-{d + 1:02d}",
                         "t_start_utc": f"2024-01-{d + 1:02d}T12:00:{k:02d}Z"})
    pd.DataFrame(rows).to_csv(root / "clips_metadata.csv", index=False)
    px = np.concatenate([p.ravel() for p in pix]) / 255.0
    (root / "stats.json").write_text(json.dumps({"mean": float(px.mean()), "std": float(px.std())}))
    cfg = {"videos": ["v*.mp4"], "station": ["s.csv"], "clip": {"n_frames": FRAMES, "out_size": SIZE}}
    (root / "cfg.yaml").write_text(yaml.safe_dump(cfg))
    (root / "build.json").write_text(json.dumps({"synthetic": True}))
    return root
