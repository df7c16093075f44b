"""Per-tree clips from multi-tree footage (``crowns: detect`` / given boxes): cut by the
estimate's own code, so a model trained on them reads exactly what the estimate feeds it."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import yaml

from windcam.dataset import DatasetConfig, build_dataset
from windcam.models.checkpoint import load_checkpoint
from windcam.models.shipped import resolve_motion_model


def _shipped_clip() -> dict:
    return load_checkpoint(resolve_motion_model("default-cnn", "torch")[1]).header["clip"]


def _config(video, **extra) -> DatasetConfig:
    station = sorted((video.parent.parent / "station").glob("en_climate_hourly_*.csv"))
    return DatasetConfig.model_validate({"videos": [str(video)], "station": [str(p) for p in station],
                                         "clip": {k: v for k, v in _shipped_clip().items() if k != "crop_xyxy"},
                                         "split": [1, 0, 0], **extra})


@pytest.fixture(scope="module")
def per_tree(phase2_video, tmp_path_factory):
    out = tmp_path_factory.mktemp("crowns") / "ds"
    cfg = _config(phase2_video, crowns="detect", estimate={"c_min": 0.0})
    return build_dataset(cfg, out, cfg_text=yaml.safe_dump(cfg.model_dump(mode="json"))), out


def test_a_multi_tree_video_gives_one_labelled_clip_per_crown_and_segment(per_tree):
    summary, out = per_tree
    meta = pd.read_csv(out / "clips_metadata.csv")
    assert summary.kept == len(meta) >= 4  # several crowns in each of the two 2.7 s segments
    assert set(meta["segment"]) == {0, 1} and meta.groupby("segment")["crown_id"].nunique().min() >= 2
    assert not meta.duplicated(["segment", "crown_id"]).any()
    assert meta["wind_kmh"].notna().all() and (meta["confidence"] > 0).all() and (meta["camera"] == "fixed").all()
    x1, y1, x2, y2 = np.array([list(map(int, s.split())) for s in meta["crop_xyxy"]]).T
    assert ((x2 > x1) & (y2 > y1) & (x1 >= 0) & (y1 >= 0) & (x2 <= 480) & (y2 <= 270)).all()
    clip = np.load(out / "train" / meta["filename"][0])
    assert clip.shape == (20, 112, 112) and clip.dtype == np.uint8
    t = pd.to_datetime(meta["t_mid_utc"])  # labelled at each segment's middle
    assert ((t - t.min()).dt.total_seconds().round(2).unique() == [0.0, 2.7]).all()


def test_the_dataset_and_the_estimate_give_bit_identical_model_inputs(per_tree, phase2_video):
    """For the same crown and segment, the stored clip through the training input
    (input_tensor, the flow channel computed as in training) is what the estimate feeds its
    model: captured from the estimate's own model call."""
    from windcam.clips import ClipSpec
    from windcam.estimate.config import EstimateConfig
    from windcam.estimate.pipeline import iter_estimates, open_crowns, open_estimate_detector
    from windcam.estimate.run import MotionModel
    from windcam.estimate.segments import segment_spec
    from windcam.train.data import Norm, input_tensor

    _, out = per_tree
    norm = Norm.from_dict(load_checkpoint(resolve_motion_model("default-cnn", "torch")[1]).header["norm"])
    seen: list[np.ndarray] = []

    def capture(x: np.ndarray) -> np.ndarray:
        seen.extend(np.asarray(x))
        return np.zeros(len(x), np.float32)

    cfg = EstimateConfig(c_min=0.0)
    spec = segment_spec(ClipSpec(**_shipped_clip()))
    det = open_estimate_detector("default", cfg=cfg)
    crowns = open_crowns(phase2_video, spec, det, cfg, frame_wh=(480, 270))
    fed = {}
    for seg, ests in iter_estimates(phase2_video, det, {"m": MotionModel(capture, norm, spec)}, cfg, crowns=crowns):
        for tree, x in zip(ests["m"].trees, seen, strict=True):
            fed[(seg.index, tree.track_id)] = x
        seen.clear()
    meta = pd.read_csv(out / "clips_metadata.csv")
    assert set(fed) == set(zip(meta["segment"], meta["crown_id"], strict=True))
    for row in meta.itertuples():
        stored = input_tensor(np.load(out / "train" / row.filename), norm)
        assert np.array_equal(stored, fed[(row.segment, row.crown_id)]), row.filename


def test_given_crowns_cut_those_boxes_and_low_confidence_crowns_are_dropped(phase2_video, tmp_path):
    (tmp_path / "crowns.json").write_text(json.dumps({"crowns": [{"xyxy": [40, 30, 200, 250]}]}))
    cfg = _config(phase2_video, crowns="crowns.json")
    build_dataset(cfg, tmp_path / "given", base_dir=tmp_path)
    meta = pd.read_csv(tmp_path / "given" / "clips_metadata.csv")
    assert len(meta) == 2 and (meta["crown_id"] == 1).all() and (meta["confidence"] == 1.0).all()
    strict = _config(phase2_video, crowns="detect", estimate={"c_min": 0.9})
    summary = build_dataset(strict, tmp_path / "strict")
    kept = pd.read_csv(tmp_path / "strict" / "clips_metadata.csv")
    dropped = pd.read_csv(tmp_path / "strict" / "clips_dropped.csv")
    assert (kept["confidence"] >= 0.9).all() and (dropped["confidence"] < 0.9).all()
    assert summary.drops["below c_min"] == (dropped["reason"] == "below c_min").sum() >= 2


def test_a_box_crop_and_per_crown_clips_do_not_mix():
    with pytest.raises(ValueError, match=r"crop_xyxy .* is the one crop of crowns: box"):
        DatasetConfig(videos=["v.mp4"], station=["s.csv"], crowns="detect", clip={"crop_xyxy": [0, 0, 10, 10]})
