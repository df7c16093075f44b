"""Motion models per capture condition (issue #30): held-out simulated tripod days filmed by
cameras from a clean 30 fps one to a 5 fps webcam, a 160x120 sensor, MJPEG blocking,
heavy noise, interlacing and exposure drift, and storm days; MAE against the trees' true wind for each
model and the classical flow baseline side by side, and the calm floor (the highest
per-session median reading of sessions whose true wind is < 10 km/h).

    python benchmarks/motion/conditions.py OUT --train-dataset DS [--model NAME=CHECKPOINT ...]
    python benchmarks/motion/conditions.py OUT --render-only      (the footage alone, ~25 min on 2 cores)

It reads the models that take the dataset's clip tensors (the CNNs; by default the shipped
``default-cnn`` and ``default-grey``); the default gradient-boosted reader is read per capture
condition by ``benchmarks/estimate/reader.py``. ``DS`` is the training dataset the flow
baseline is fitted on (its train split, as in
``windcam bench``). Each condition is rendered once into ``OUT/<condition>/`` (seed 933,
24 sessions on days of 2025: none seen in training; two at a time) and reused. It also
renders the same broadleaf from the same spot at three sizes on the same days (40, 150
and 340 px crowns: 340 fills the 360-row frame) and reports how far each model's readings
move from the nearest. Writes ``OUT/conditions.json`` and prints a markdown table.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

BASE = {
    "preset": "phase1",
    "days": 24,
    "minutes": 0.12,
    "seed": 933,
    "width": 480,
    "height": 360,
    "species": ["broadleaf", "conifer", "slender", "spruce", "palm"],
    "start_date": "2025-01-01",
    "end_date": "2025-12-31",
    "leaf_density_range": [0.0, 1.0],
    "day_mean_range_kmh": [1, 36],
    "crop_sidecar": True,
    "occluders_per_min": 0,
    "defocus_per_min": 0,
}
CALM = {
    "ae_drift": [0, 0],
    "wb_drift": [0, 0],
    "noise_flicker": [0, 0],
    "interlace_share": 0,
    "mjpeg_share": 0,
    "min_crown_px": 8,
}


def _cam(fps: float, scale: float, crf: int, **kw: object) -> dict[str, object]:
    c = {"share": 1.0, "fps": [fps], "scale": [scale, scale], "crf": [crf, crf], "noise_sigma": [1.0, 1.0]} | CALM
    for k, v in kw.items():
        c[k] = v
    return c


#: condition → (what it is, sim overrides)
CONDITIONS: dict[str, tuple[str, dict[str, object]]] = {
    "clean": ("30 fps, 480x360, CRF 23, the simulator's default look", {"fps": 30, "crf": 23}),
    "hd60": ("60 fps, 480x360, CRF 18", {"fps": 60, "crf": 18}),
    "webcam10": ("10 fps, 360x240 sensor, CRF 35", {"randomize": {"capture": _cam(10, 2 / 3, 35)}}),
    "tiny15": ("15 fps, 160x120 sensor, CRF 30", {"randomize": {"capture": _cam(15, 1 / 3, 30)}}),
    "fps5": ("5 fps, full sensor, CRF 28", {"randomize": {"capture": _cam(5, 1.0, 28)}}),
    "mjpeg": (
        "15 fps, 360x240, JPEG quality 15 per frame, CRF 30",
        {"randomize": {"capture": _cam(15, 2 / 3, 30, mjpeg_share=1.0, mjpeg_quality=[15, 15])}},
    ),
    "noisy": (
        "25 fps, noise 5 grey levels flickering ±40 %, CRF 30",
        {"randomize": {"capture": _cam(25, 1.0, 30, noise_sigma=[5.0, 5.0], noise_flicker=[0.4, 0.4])}},
    ),
    "crf40": ("25 fps, full sensor, CRF 40", {"randomize": {"capture": _cam(25, 1.0, 40)}}),
    "interlaced": ("25 fps, interlaced, CRF 28", {"randomize": {"capture": _cam(25, 1.0, 28, interlace_share=1.0)}}),
    "drift": (
        "25 fps, exposure ±8 % and white balance ±6 % drifting over 6 s, CRF 28",
        {"randomize": {"capture": _cam(25, 1.0, 28, ae_drift=[0.08, 0.08], wb_drift=[0.06, 0.06], drift_s=[6.0, 6.0])}},
    ),
    "storm": (
        "days of 45-100 km/h (Beaufort 6-10), 60 % cheap cameras as in training",
        {"day_mean_range_kmh": [45, 100], "randomize": {"capture": {"share": 0.6}}},
    ),
}
DISTANCES = {
    f"distance{px}": {
        "same_tree": True,
        "days": 16,
        "species": ["broadleaf"],
        "fps": 30,
        "crf": 23,
        "randomize": {"crown_px": [px, px]},
    }
    for px in (40, 150, 340)
}


def _merge(a: dict, b: dict) -> dict:
    out = dict(a)
    for k, v in b.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _sim_and_dataset(windcam: str, out: Path, name: str, overrides: dict) -> Path:
    folder = out / name
    folder.mkdir(parents=True, exist_ok=True)
    cfg = _merge(BASE | {"randomize": {"crown_px": [120, 340], "crown_per_session": True}}, overrides)
    (folder / "sim.yaml").write_text(yaml.safe_dump(cfg))
    if not (folder / "sim" / "floor.json").is_file():
        subprocess.run(
            [windcam, "sim", "-c", str(folder / "sim.yaml"), "--out", str(folder / "sim"), "--overwrite"],
            check=True,
            stdout=subprocess.DEVNULL,
        )
    ds = {
        "videos": [str(folder / "sim" / "videos" / "*.mp4")],
        "station": [str(folder / "sim" / "station" / "en_climate_hourly_*.csv")],
        "clip": {"out_size": 112},
        "flow": True,
        "blur_threshold": 0,
        "split": [0, 0, 1],
    }
    (folder / "dataset.yaml").write_text(yaml.safe_dump(ds))
    if not (folder / "dataset" / "stats.json").is_file():
        subprocess.run(
            [
                windcam,
                "dataset",
                "build",
                str(folder / "dataset.yaml"),
                "--out",
                str(folder / "dataset"),
            ],
            check=True,
            stdout=subprocess.DEVNULL,
        )
    return folder


def _readings(models: dict[str, str], baseline, folder: Path) -> pd.DataFrame:
    from windcam.clips import ClipSpec
    from windcam.evaluate.baselines import dataset_flow_features
    from windcam.evaluate.floor import true_wind_for_clips
    from windcam.evaluate.run import predict_split
    from windcam.models.backend import open_backend, wind_kmh
    from windcam.train.data import ClipDataset, Norm

    root = folder / "dataset"
    meta = dataset_flow_features(root, "test")
    meta["true_kmh"] = true_wind_for_clips(meta, folder / "sim", ClipSpec(out_size=112))
    meta["flow baseline"] = baseline.predict(meta["flow_mean"].to_numpy())
    for name, ckpt in models.items():
        backend = open_backend(ckpt, backend="onnx", threads=2)
        h = backend.header
        ds = ClipDataset(root, "test", Norm.from_dict(h["norm"]), task=h["task"], bins_kmh=tuple(h["bins_kmh"]))
        meta[name] = wind_kmh(predict_split(backend, ds))  # as windcam estimate reads it: never below 0
    return meta


def _score(meta: pd.DataFrame, names: list[str]) -> dict[str, dict[str, float]]:
    ok = np.isfinite(meta["true_kmh"])
    m = meta[ok]
    by_session = m.groupby("video")
    true_s = by_session["true_kmh"].mean()
    calm = true_s[true_s < 10].index
    out = {}
    for n in names:
        med = by_session[n].median()
        out[n] = {
            "mae_kmh": float(np.mean(np.abs(m[n] - m["true_kmh"]))),
            "bias_kmh": float(np.mean(m[n] - m["true_kmh"])),
            "calm_max_kmh": float(med[calm].max()) if len(calm) else float("nan"),
            "calm_median_kmh": float(med[calm].median()) if len(calm) else float("nan"),
            "pearson_r": float(np.corrcoef(m[n], m["true_kmh"])[0, 1]),
        }
    out["_n"] = {"clips": int(ok.sum()), "sessions": int(true_s.size), "calm_sessions": int(len(calm))}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--train-dataset", type=Path)
    ap.add_argument("--render-only", action="store_true", help="render and build every condition, then stop")
    ap.add_argument("--model", action="append", default=[], help="NAME=CHECKPOINT (default: the shipped two)")
    ap.add_argument("--only", nargs="*", help="conditions to run (default: all, and the distances)")
    ap.add_argument("--days", type=int, help="sessions per condition (a smoke test; default 24, distances 16)")
    a = ap.parse_args()
    from windcam.evaluate.baselines import dataset_flow_features, fit_flow_baseline
    from windcam.models.shipped import resolve_motion_model

    windcam = str(Path(sys.executable).with_name("windcam"))
    models = dict(m.split("=", 1) for m in a.model) or {
        n: str(resolve_motion_model(n, backend="onnx")[1]) for n in ("default-cnn", "default-grey")
    }
    conds = {k: v for k, v in CONDITIONS.items() if not a.only or k in a.only}
    todo = {name: over for name, (_, over) in conds.items()} | ({} if a.only else DISTANCES)
    if a.days:
        todo = {name: over | {"days": a.days} for name, over in todo.items()}
    with ThreadPoolExecutor(2) as pool:  # two renders at a time: one per core
        folders = dict(zip(todo, pool.map(lambda kv: _sim_and_dataset(windcam, a.out, *kv), todo.items()), strict=True))
    if a.render_only:
        return
    if a.train_dataset is None:
        ap.error("--train-dataset is required (the flow baseline is fitted on its train split)")
    train = dataset_flow_features(a.train_dataset, "train")
    baseline = fit_flow_baseline(train["flow_mean"].to_numpy(), train["wind_kmh"].to_numpy())
    names = list(models) + ["flow baseline"]
    results: dict[str, object] = {}
    for name, (what, _) in conds.items():
        results[name] = {"what": what} | _score(_readings(models, baseline, folders[name]), names)
        print(name, json.dumps(results[name]), flush=True)
    if not a.only:
        frames = {name: _readings(models, baseline, folders[name]).set_index("t_mid_utc") for name in DISTANCES}
        near = frames["distance340"]
        for name, f in frames.items():
            common = f.index.intersection(near.index)
            results[name] = (
                {"what": f"the same tree, crown {name[8:]} px"}
                | _score(f.reset_index(), names)
                | {
                    "vs_320px_mean_abs_kmh": {
                        n: float(np.mean(np.abs(f.loc[common, n] - near.loc[common, n]))) for n in names
                    }
                }
            )
            print(name, json.dumps(results[name]), flush=True)
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "conditions.json").write_text(json.dumps(results, indent=1))
    print("\n| condition | " + " | ".join(f"{n} MAE / calm max" for n in names) + " |")
    print("| --- |" + " --- |" * len(names))
    for name, r in results.items():
        print(
            f"| {name}: {r['what']} | "
            + " | ".join(f"{r[n]['mae_kmh']:.2f} / {r[n]['calm_max_kmh']:.1f}" for n in names)
            + " |"
        )


if __name__ == "__main__":
    main()
