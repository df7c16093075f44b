"""The stored flow channel: windcam dataset flow, and flow: true in a build."""

from __future__ import annotations

import json
import shutil

import numpy as np

from windcam.cli import main
from windcam.dataset import DatasetConfig
from windcam.features.flow import FlowParams, flow_magnitude


def test_dataset_flow_stores_every_clip_and_train_stats(tiny_dataset, tmp_path, capsys):
    root = shutil.copytree(tiny_dataset, tmp_path / "ds")
    assert main(["dataset", "flow", str(root)]) == 0
    info = json.loads((root / "flow" / "flow.json").read_text())
    maps = sorted((root / "flow").rglob("clip_*.npy"))
    assert info["clips"] == len(maps) == 72 and info["params"] == FlowParams().model_dump(mode="json")
    name = next(p for p in maps if p.parent.name == "train")
    clip = np.load(root / "train" / name.name)
    assert np.abs(np.load(name).astype(np.float32) - flow_magnitude(clip)).max() < 1e-3
    train = np.stack([np.load(p).astype(np.float64) for p in maps if p.parent.name == "train"])
    assert abs(info["mean"] - train.mean()) < 1e-9 and abs(info["std"] - train.std()) < 1e-9
    assert "flow channel of 72 clips" in capsys.readouterr().out


def test_adding_flow_to_a_config_does_not_rebuild_the_clips(tmp_path):
    from windcam.dataset.build import _config_hash

    base = DatasetConfig(videos=["v.mp4"], station=["s.csv"])
    with_flow = DatasetConfig(videos=["v.mp4"], station=["s.csv"], flow=True, flow_params={"cap_px": 2.0})
    v = tmp_path / "v.mp4"
    s = tmp_path / "s.csv"
    v.write_bytes(b"x")
    s.write_bytes(b"y")
    assert _config_hash(base, [v], [s]) == _config_hash(with_flow, [v], [s])
    assert _config_hash(base.model_copy(update={"blur_threshold": 10.0}), [v], [s]) != _config_hash(base, [v], [s])


def test_build_with_flow_true_stores_the_channel_and_the_same_clips(sim_run, built, tmp_path):
    from tests.dataset.conftest import write_config
    from windcam.config import load_config
    from windcam.dataset import build_dataset, data_file_digests

    _, sim = sim_run
    _, plain, _ = built
    cfg_path = write_config(sim, flow=True)
    out = tmp_path / "ds"
    build_dataset(load_config(cfg_path, DatasetConfig), out, base_dir=sim, cfg_text=cfg_path.read_text())
    info = json.loads((out / "flow" / "flow.json").read_text())
    assert info["clips"] == len(list((out / "flow").rglob("clip_*.npy"))) > 0
    ours, theirs = data_file_digests(out), data_file_digests(plain)
    clips = [k for k in theirs if k.endswith(".npy")]
    assert clips and all(ours[k] == theirs[k] for k in clips)


def test_dataset_flow_resumes_an_older_flow_json_and_redoes_new_params(tiny_dataset, tmp_path):
    root = shutil.copytree(tiny_dataset, tmp_path / "ds")
    assert main(["dataset", "flow", str(root)]) == 0
    info_path = root / "flow" / "flow.json"
    info = json.loads(info_path.read_text())
    del info["params"]["max_step_px"]  # as written before the field existed
    info_path.write_text(json.dumps(info))
    name = next(p for p in sorted((root / "flow").rglob("clip_*.npy")) if p.parent.name == "train")
    sentinel = np.full(np.load(name).shape, 0.5, np.float16)
    np.save(name, sentinel)
    assert main(["dataset", "flow", str(root)]) == 0  # same parameters: the stored maps are kept
    np.testing.assert_array_equal(np.load(name), sentinel)
    assert main(["dataset", "flow", str(root), "--max-step-px", "0.5"]) == 0  # new ones: every map redone
    clip = np.load(root / "train" / name.name)
    assert np.abs(np.load(name).astype(np.float32) - flow_magnitude(clip, FlowParams(max_step_px=0.5))).max() < 1e-3
    assert json.loads(info_path.read_text())["params"]["max_step_px"] == 0.5
